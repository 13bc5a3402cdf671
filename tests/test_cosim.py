"""The co-simulation master: FMUs against the reference, variable maps, errors, engines."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vsa_embody import (
    InfeasibleError,
    Motion,
    Problem,
    ProblemError,
    linesearch,
    scan,
)
from vsa_embody.cosim.master import CosimRunner, cosimulate
from vsa_embody.cosim.wiring import COLUMNS, parse_variable_map
from vsa_embody.fmus import MODELS_ENV
from vsa_embody.model import equations as eq
from vsa_embody.search.engines import CostEvaluator
from vsa_embody.simulate import simulate
from vsa_embody.simulate.sampled import sampled_closed_loop

DUFFING = Problem(Motion.duffing(1.0, -2.0, 3.0))
X3_OPT = -0.1167  # near the paper's optimum


def zero_order_hold(problem: Problem, x3_0: float, step: float, horizon: float):
    """The co-simulation scheme in plain Python (:mod:`vsa_embody.simulate.sampled`): (J, x(T))."""
    res = sampled_closed_loop(problem, x3_0, step=step, stop_time=horizon)
    return res.J, list(res.x)


# --- against the reference ------------------------------------------------------------

def test_harmonic_needs_no_control(models):
    """Section 6.1: x3° = 0, x4° = 1 keep u = 0 and J = 0 through the FMUs."""
    problem = Problem(Motion.harmonic(), x1_0=-2.0, x2_0=0.7, cost="eq13")
    res = cosimulate(problem, 0.0, step=1e-3, models_dir=models, output_interval=0.05)
    assert res.x4_0 == 1.0
    assert np.abs(res.result["equilibrium_rate"]).max() < 1e-12
    assert np.abs(res.result["stiffness_rate"]).max() < 1e-12
    assert abs(res.J) < 1e-12 and max(map(abs, res.cost_terms)) < 1e-12
    # and the output is the unit-frequency oscillation through (x1°, x2°)
    t = res.result["time"]
    exact = -2.0 * np.cos(t) + 0.7 * np.sin(t)
    assert np.abs(res.result["position"] - exact).max() < 1e-9


@pytest.mark.parametrize("changes", [
    {}, {"fixed_stiffness": True}, {"stabilisation": 2.0, "cost": "eq13"},
    {"mass": 2.5, "metric": (1.5, 0.4, 3.0), "x2_0": 0.3, "cost": (0.2, 0.7, 0.1)},
])
def test_cosimulation_is_exactly_the_zero_order_hold_scheme(models, changes):
    """The FMUs and master compute the sampled loop exactly: a plain-Python zero-order
    hold of the same law agrees to rounding, so any gap to the reference is the scheme's.
    Every problem setting reaches the FMUs (law, gain, weights, mass, metric, start)."""
    problem = DUFFING.with_(horizon=10.0, **changes)
    with CosimRunner(problem, step=1e-3, models_dir=models) as runner:
        res = runner.run(X3_OPT, output_interval=10.0)
    J, x = zero_order_hold(problem, X3_OPT, 1e-3, 10.0)
    assert res.J == pytest.approx(J, rel=1e-11)
    last = res.result[-1]
    assert [last[n] for n in ("position", "velocity", "equilibrium", "stiffness")] == \
        pytest.approx(x, rel=1e-10, abs=1e-12)


def test_duffing_cost_converges_to_the_reference(models):
    """The paper's 100 s Duffing case: the error of J falls as the step shrinks.

    With the controller's hold compensation the sampled loop is second order
    (measured, native FMUs, the master announcing its step as ``hold_start``:
    -5.8e-5 at 4e-3 s, -1.6e-5 at 2e-3 s, -4.1e-6 at 1e-3 s;
    tests/test_cost_integral_order.py).  Holding the plain law instead
    is first order and 1.5 % off at 1e-3 s.  Run on the native FMUs; the pythonfmu
    FMUs compute the same 100 s loop (next test).
    """
    ref = simulate(DUFFING, X3_OPT).J
    errors = {}
    for step in (4e-3, 2e-3, 1e-3):
        with CosimRunner(DUFFING, step=step, models_dir=models, fmus="native") as runner:
            errors[step] = abs(runner.cost(X3_OPT) - ref) / ref
    assert errors[4e-3] > errors[2e-3] > errors[1e-3]
    assert errors[1e-3] < 0.01
    plain = cosimulate(DUFFING, X3_OPT, step=1e-3, models_dir=models, fmus="native",
                       output_interval=DUFFING.horizon,   # J only: no 100 000 rows
                       controller_parameters={"hold_compensation": False})
    assert abs(plain.J - ref) / ref > 100 * errors[1e-3]


@pytest.mark.parametrize("compensation", [True, False])
def test_python_fmus_compute_the_native_100_s_loop(models, compensation):
    """Over the whole 100 s Duffing case the pythonfmu pair gives the native pair's J and
    final state to rounding, with and without hold compensation, so the convergence
    shown above for the native FMUs holds for them.  At the coarsest step of that test
    (4e-3 s) to keep the pure-Python run short; tests/test_ordering.py checks the
    pythonfmu pair against the sampled scheme at 1e-3 s."""
    runs = {kind: cosimulate(DUFFING, X3_OPT, step=4e-3, models_dir=models, fmus=kind,
                             output_interval=100.0,
                             controller_parameters={"hold_compensation": compensation})
            for kind in ("native", "python")}
    assert runs["python"].J == pytest.approx(runs["native"].J, rel=1e-10)
    names = ("position", "velocity", "equilibrium", "stiffness")
    last = {kind: [r.result[-1][n] for n in names] for kind, r in runs.items()}
    assert last["python"] == pytest.approx(last["native"], rel=1e-9, abs=1e-12)


def test_stabilisation_keeps_the_residual_bounded(models):
    """With lambda > 0 the residual h stays bounded over 100 s; holding the plain
    law with lambda = 0 lets it drift."""
    peak = {}
    for lam, comp in ((0.0, False), (1.0, False), (1.0, True)):
        res = cosimulate(DUFFING.with_(stabilisation=lam), X3_OPT, step=1e-3,
                         models_dir=models, output_interval=0.01,
                         controller_parameters={"hold_compensation": comp})
        h = np.abs(res.result["residual"])
        half = h.size // 2
        peak[(lam, comp)] = (h[:half].max(), h[half:].max())
    for key in ((1.0, False), (1.0, True)):
        first, second = peak[key]
        assert second < 1.5 * first and second < 0.1  # bounded, not growing
    drift = peak[(0.0, False)]
    assert drift[1] > 2.0 * drift[0] > 0  # the plain paper law drifts...
    assert drift[1] > 5.0 * peak[(1.0, False)][1]  # ...well beyond the stabilised one


# --- results ------------------------------------------------------------------------

def test_result_is_a_structured_array_like_fmpy(models, tmp_path):
    problem = DUFFING.with_(horizon=1.0)
    out = tmp_path / "run.csv"
    res = cosimulate(problem, X3_OPT, step=1e-3, models_dir=models, output_interval=0.1,
                     output_file=out)
    assert res.result.dtype.names == COLUMNS and COLUMNS[0] == "time"
    assert res.result["time"] == pytest.approx(np.linspace(0.0, 1.0, 11))
    assert res.J == res.result["cost"][-1] and res.steps == 1000
    assert res.result["position"][0] == -2.0 and res.result["stiffness"][0] == res.x4_0
    force = eq.spring_force(res.result["position"], res.result["equilibrium"],
                            res.result["stiffness"])
    assert res.result["force"] == pytest.approx(force, rel=1e-13)
    header = out.read_text().splitlines()[0]
    assert header == ",".join(f'"{c}"' for c in COLUMNS)
    back = np.genfromtxt(out, delimiter=",", names=True)
    assert back["cost"] == pytest.approx(res.result["cost"], rel=1e-12)
    assert res.cost((1.0, 1.0, 0.0)) == pytest.approx(res.J, rel=1e-14)


def test_runner_reuses_its_fmus(models):
    """Repeated and failed runs reset the instances: the same x3° gives the same J."""
    problem = DUFFING.with_(horizon=5.0)
    with CosimRunner(problem, step=1e-3, models_dir=models) as runner:
        first = runner.cost(X3_OPT)
        other = runner.cost(0.2)
        with pytest.raises(InfeasibleError):
            runner.cost(-2.5)  # below x1° = -2: negative manifold stiffness
        assert runner.cost(X3_OPT) == first and other != first
        dirs = [Path(s.unzipdir) for s in (runner.plant, runner.controller)]
        assert all(d.is_dir() for d in dirs)
    assert not any(d.exists() for d in dirs)  # close() deleted the extracted FMUs


# --- a plant named differently ---------------------------------------------------------

RENAMED = {"m": "mass", "q0": "position_start", "dq0": "velocity_start",
           "rbar0": "equilibrium_start", "k0": "stiffness_start",
           "rbar_dot": "equilibrium_rate", "k_dot": "stiffness_rate", "q": "position",
           "dq": "velocity", "rbar": "equilibrium", "k": "stiffness"}


def test_renamed_plant_runs_through_the_map(models, renamed_plant_fmu, in_process_fmus):
    problem = DUFFING.with_(horizon=5.0)
    ours = cosimulate(problem, X3_OPT, step=1e-3, models_dir=models, output_interval=1.0)
    theirs = cosimulate(problem, X3_OPT, step=1e-3, models_dir=models,
                        plant=renamed_plant_fmu, variable_map=RENAMED, output_interval=1.0)
    assert theirs.variable_map["position"] == "q" and "max_step" not in theirs.variable_map
    assert theirs.J == pytest.approx(ours.J, rel=1e-12)
    for name in ("position", "stiffness", "force", "residual"):
        assert theirs.result[name] == pytest.approx(ours.result[name], rel=1e-11, abs=1e-12)


def test_map_from_the_cli_form(models, renamed_plant_fmu):
    items = [f"{k}={v}" for k, v in RENAMED.items()]
    assert parse_variable_map(items) == RENAMED
    with pytest.raises(ProblemError, match="plant_variable=our_name"):
        parse_variable_map(["q"])


def test_map_naming_a_missing_variable_fails_clearly(models, renamed_plant_fmu, in_process_fmus):
    bad = {**RENAMED, "x1": "position"}
    del bad["q"]
    with pytest.raises(ProblemError) as info:
        CosimRunner(DUFFING, models_dir=models, plant=renamed_plant_fmu, variable_map=bad)
    text = str(info.value)
    assert "no variable 'x1'" in text and "q (output)" in text and "rbar_dot (input)" in text


def test_unmapped_plant_variables_fail_clearly(models, renamed_plant_fmu, in_process_fmus):
    with pytest.raises(ProblemError) as info:
        CosimRunner(DUFFING, models_dir=models, plant=renamed_plant_fmu)
    assert "no variable for 'mass'" in str(info.value) and "--map" in str(info.value)
    with pytest.raises(ProblemError, match="not one of our plant variables"):
        CosimRunner(DUFFING, models_dir=models, plant=renamed_plant_fmu,
                    variable_map={**RENAMED, "q": "x1"})
    swapped = {**RENAMED, "q": "equilibrium_rate", "rbar_dot": "position"}
    with pytest.raises(ProblemError, match="causality"):
        CosimRunner(DUFFING, models_dir=models, plant=renamed_plant_fmu, variable_map=swapped)


# --- FMU errors become clear exceptions ------------------------------------------------

def test_stiffness_reaching_zero_is_infeasible(models):
    """x1'' = 1 - 4 x1^2 from rest at 0 with the equilibrium far above the motion: the
    manifold stiffness phi/(x3 - x1) must cross zero where x1 passes 0.5 (t = 1.039 s)."""
    problem = Problem(Motion.polynomial([1.0, 0.0, -4.0]), x1_0=0.0, x2_0=0.0, horizon=5.0,
                      metric=(1.0, 0.0, 1.0))
    with pytest.raises(InfeasibleError) as info:
        cosimulate(problem, 2.0, step=1e-3, models_dir=models)
    err = info.value
    assert "plant FMU" in str(err) and "stiffness x4 =" in str(err) and "<= 0" in str(err)
    assert err.time == pytest.approx(1.039, abs=5e-3) and err.value <= 0.0
    assert f"{err.time:.6g}" in str(err)


@pytest.mark.parametrize("fmus", ["native", "python"])
@pytest.mark.parametrize("where, values, words", [
    ("plant", {"max_step": 0.0}, ["plant FMU", "max_step = 0", "must be > 0"]),
    ("plant", {"mass": float("nan")}, ["plant FMU", "mass = nan", "not finite"]),
    ("plant", {"stiffness_start": -1.0}, ["plant FMU", "stiffness_start = -1", "must be > 0"]),
    ("controller", {"W22": -1.0}, ["controller FMU", "positive definite"]),
    ("controller", {"equilibrium_start": -2.0}, ["controller FMU", "equilibrium_start",
                                                 "undefined"]),
])
def test_rejected_start_values_are_problem_errors(models, fmus, where, values, words):
    options = {f"{where}_parameters": values}
    with pytest.raises(ProblemError) as info:
        cosimulate(DUFFING.with_(horizon=1.0), X3_OPT, models_dir=models, fmus=fmus, **options)
    assert all(w in str(info.value) for w in words), str(info.value)


def test_bad_master_arguments(models, tmp_path, monkeypatch):
    with pytest.raises(ProblemError, match="step must be > 0"):
        CosimRunner(DUFFING, step=0.0, models_dir=models)
    with pytest.raises(ProblemError, match="exceeds the horizon"):
        CosimRunner(DUFFING.with_(horizon=1.0), step=2.0, models_dir=models)
    with pytest.raises(ProblemError, match="unknown co-simulation option.*rtol"):
        CosimRunner(DUFFING, models_dir=models, rtol=1e-8)
    with pytest.raises(ProblemError, match="has no variable 'nope'"):
        CosimRunner(DUFFING, models_dir=models, plant_parameters={"nope": 1.0})
    with pytest.raises(InfeasibleError, match="x3_0 = x1_0 = -2.0"):
        cosimulate(DUFFING, -2.0, models_dir=models)  # x3° = x1°: caught before the FMUs
    monkeypatch.setenv(MODELS_ENV, str(tmp_path))
    with pytest.raises(ProblemError) as info:
        CosimRunner(DUFFING)
    assert "vsa-embody build-fmus" in str(info.value) and str(tmp_path) in str(info.value)
    with pytest.raises(ProblemError, match="unknown FMU kind"):
        CosimRunner(DUFFING, fmus="java")


def test_models_folder_from_the_environment(models, monkeypatch):
    monkeypatch.setenv(MODELS_ENV, str(models))
    res = cosimulate(DUFFING.with_(horizon=0.5), X3_OPT)
    assert res.plant == models / "native" / "VsaActuator.fmu"  # native is the default


# --- the fmu engine in the optimizers --------------------------------------------------

def test_cost_evaluator_fmu_engine(models):
    problem = DUFFING.with_(horizon=5.0)
    with CostEvaluator(problem, "fmu", step=1e-3, models_dir=models) as ev:
        J = ev.many([X3_OPT, -2.5])
    assert J[0] == pytest.approx(zero_order_hold(problem, X3_OPT, 1e-3, 5.0)[0], rel=1e-11)
    assert math.isinf(J[1])


def test_optimizers_run_on_the_fmus(models, renamed_plant_fmu, built_default, in_process_fmus):
    problem = DUFFING.with_(horizon=10.0)
    ref = linesearch(problem)
    fmu = linesearch(problem, engine="fmu", step=1e-3, models_dir=models)
    assert fmu.engine == "fmu" and fmu.evaluations >= 3
    assert fmu.x3_0 == pytest.approx(ref.x3_0, abs=0.05)
    assert fmu.J == pytest.approx(simulate(problem, fmu.x3_0).J, rel=0.02)
    grid = scan(problem, bounds=(-0.5, 0.3), points=5, refine=0, engine="fmu", step=1e-3,
                models_dir=models, plant=renamed_plant_fmu, variable_map=RENAMED)
    grid_ref = scan(problem, bounds=(-0.5, 0.3), points=5, refine=0, engine="reference")
    assert grid.x3_0 == grid_ref.x3_0
    assert grid.J == pytest.approx(grid_ref.J, rel=0.02)


def test_controller_start_values_cover_its_parameters():
    from vsa_embody.cosim.wiring import (
        CONTROLLER_PARAMETERS,
        PLANT_OUTPUTS,
        controller_start_values,
    )
    values = controller_start_values(DUFFING, DUFFING.initial_state(X3_OPT))
    assert list(values) == [*CONTROLLER_PARAMETERS, *PLANT_OUTPUTS]
