"""Problem 1 in full (vsa_embody.problem1): the reduction, the collocation OCP,
the pointwise bound, and the replay of the optimal v(t) through the reference
simulator.  Short horizons (a few seconds) keep each test within seconds; the
paper's 100 s case is in `make reproduce` and benchmarks/bench_optimal.py."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vsa_embody.errors import ProblemError
from vsa_embody.model import equations as eq
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.problem1 import pointwise_bound, solve_problem1
from vsa_embody.problem1.motion import desired_motion_dense
from vsa_embody.problem1.replay import replay
from vsa_embody.search.methods import minimize
from vsa_embody.simulate.reference import simulate

DUFFING = Motion.duffing()


def duffing(horizon: float, cost) -> Problem:
    return Problem(DUFFING, horizon=horizon, cost=cost)


@pytest.fixture(scope="module")
def eq13_short():
    """Problem 1 under eq13 on 5 s, started from the v = 0 loop near its optimum."""
    p = duffing(5.0, "eq13")
    return p, solve_problem1(p, start=-1.4)


# --- the reduction ----------------------------------------------------------

def test_reduction_keeps_the_manifold_and_its_derivative():
    """x3 from x4 gives h = 0 (also where phi = 0) and the rates give A u + L_f h = 0."""
    rng = np.random.default_rng(1)
    m, c = 1.3, DUFFING.coefficients
    x1 = np.append(rng.uniform(-2, 3, 50), np.roots(c[::-1]).real[0])  # last: phi(x1) ≈ 0
    x2, x4, rate = rng.normal(size=51), rng.uniform(0.5, 5, 51), rng.normal(size=51)
    x3 = eq.manifold_equilibrium(m, c, x1, x2, x4)
    u1, u2 = eq.manifold_rates(m, c, x1, x2, x4, rate)
    assert np.max(np.abs(eq.manifold_residual(m, c, x1, x2, x3, x4))) < 1e-12
    a1, a2 = eq.input_map(m, x1, x3, x4)
    lfh = eq.drift_derivative(m, c, x1, x2, x3, x4)
    assert np.max(np.abs(a1 * u1 + a2 * u2 + lfh)) < 1e-11


def test_null_direction_is_w_unit_and_w_orthogonal_to_the_nominal_law():
    w = (1.0, 0.3, 4.0)
    m, c = 1.0, DUFFING.coefficients
    x1, x2, x3, x4 = -1.2, 0.7, 0.4, 2.5
    n1, n2 = eq.null_direction(*w, x1, x3, x4)
    a1, a2 = eq.input_map(m, x1, x3, x4)
    assert abs(a1 * n1 + a2 * n2) < 1e-14
    assert eq.metric_inner(*w, n1, n2, n1, n2) == pytest.approx(1.0, abs=1e-14)
    u1, u2 = eq.nominal_control(m, c, *w, 0.0, x1, x2, x3, x4)
    assert abs(eq.null_input(*w, x1, x3, x4, u1, u2)) < 1e-13
    v = 0.37  # u = nominal + n v recovers v and splits the norm
    assert eq.null_input(*w, x1, x3, x4, u1 + n1 * v, u2 + n2 * v) == pytest.approx(v)
    assert eq.control_norm2(*w, u1 + n1 * v, u2 + n2 * v) == pytest.approx(
        eq.control_norm2(*w, u1, u2) + v * v)


def test_desired_motion_period_of_the_duffing_case():
    motion = desired_motion_dense(duffing(10.0, "reported"))
    x1, x2 = motion([0.0, motion.period])
    assert 3.0 < motion.period < 4.0
    assert abs(x1[1] - x1[0]) < 1e-8 and abs(x2[1]) < 1e-8


# --- validation of the OCP --------------------------------------------------

@pytest.mark.parametrize("interpolation", ["spline", "exact"])
def test_replayed_optimum_stays_on_the_manifold_and_reproduces_J(eq13_short, interpolation):
    p, res = eq13_short
    run = replay(res, interpolation=interpolation)
    assert np.max(np.abs(run.h)) < 1e-7
    assert run.J == pytest.approx(res.J, rel=1e-3)
    assert np.max(np.abs(run.x[3] - np.interp(run.t, res.t, res.x4))) < 1e-4


def test_optimum_is_no_worse_than_the_best_v0_embodiment(eq13_short):
    p, res = eq13_short
    best_v0 = minimize(p)
    assert res.J <= best_v0.J + 1e-9 * best_v0.J
    # and v is really used: the optimum is not the v = 0 loop
    assert np.max(np.abs(res.v)) > 1e-3


def test_optimum_beats_v0_under_custom_weights():
    p = duffing(4.0, (1.0, 1.0, 0.1))
    res = solve_problem1(p, start=0.0)
    best_v0 = minimize(p)
    assert res.J < best_v0.J


def test_harmonic_motion_reaches_zero_from_a_wrong_guess():
    p = Problem(Motion.harmonic(), x1_0=1.0, horizon=2 * math.pi, cost="eq13")
    res = solve_problem1(p, guess=lambda t: 1.5 + 0.2 * np.sin(t))
    assert res.J < 1e-9
    assert res.x3_0 == pytest.approx(0.0, abs=1e-4)
    assert res.x4_0 == pytest.approx(1.0, abs=1e-4)


def test_mesh_refinement_converges(eq13_short):
    _, res = eq13_short
    assert res.converged
    J = [j for _, j in res.history]
    assert len(J) >= 3
    changes = np.abs(np.diff(J))
    assert changes[-1] <= 1e-6 * abs(J[-1])
    assert changes[-1] < changes[0]


# --- the pointwise bound ----------------------------------------------------

@pytest.mark.slow
def test_pointwise_bound_is_the_limit_of_the_ocp_as_the_control_weight_vanishes(built_default):
    p = duffing(4.0, "reported")
    motion = desired_motion_dense(p)
    bound = pointwise_bound(p, motion=motion)
    assert bound.quadrature_error < 1e-8 * bound.J
    gaps = []
    for eps in (1e-4, 1e-6):
        res = solve_problem1(p.with_(cost=(1.0, 1.0, eps)), motion=motion,
                             guess=lambda t: np.interp(t, bound.t, bound.x4))
        deviation = res.terms[0] + res.terms[1]
        assert deviation >= bound.J - 1e-7 * bound.J  # the bound is a lower bound
        gaps.append(res.J - bound.J)
    # J_eps - J_bound = O(eps): the pointwise optimum has finite control energy
    assert 30 < gaps[0] / gaps[1] < 300
    assert gaps[1] < 1e-4 * bound.J
    assert res.x3_0 == pytest.approx(bound.x3_0, abs=1e-3)
    # and it improves on the v = 0 embodiment
    assert bound.J < minimize(p).J


def test_pointwise_bound_respects_the_stiffness_bound():
    p = duffing(4.0, "reported")
    free = pointwise_bound(p)
    x4_min = float(np.quantile(free.x4, 0.5))  # binding on half the horizon
    tight = pointwise_bound(p, x4_min=x4_min)
    assert np.min(tight.x4) >= x4_min
    assert tight.J > free.J


def test_pointwise_bound_of_the_harmonic_motion_is_zero():
    p = Problem(Motion.harmonic(), x1_0=1.0, horizon=2 * math.pi, cost="reported")
    assert pointwise_bound(p).J < 1e-12


def test_v0_optimum_reaches_the_bound_value_only_from_above():
    """The bound's x4°* run with v = 0 costs at least the bound."""
    p = duffing(4.0, "reported")
    bound = pointwise_bound(p)
    assert simulate(p, bound.x3_0).J >= bound.J


# --- bad input --------------------------------------------------------------

@pytest.mark.parametrize("kwargs, match", [
    ({"x4_min": 0.0}, "x4_min must be > 0"),
    ({"degree": 0}, "degree must be >= 1"),
    ({"mesh_rtol": float("nan")}, "mesh_rtol must be finite"),
])
def test_bad_settings_are_one_line_errors(kwargs, match):
    with pytest.raises(ProblemError, match=match):
        solve_problem1(duffing(1.0, "eq13"), **kwargs)


def test_fixed_stiffness_and_control_weight_are_rejected_where_meaningless():
    with pytest.raises(ProblemError, match="fixed stiffness"):
        solve_problem1(Problem(DUFFING, horizon=1.0, fixed_stiffness=True))
    with pytest.raises(ProblemError, match="control weight 0"):
        pointwise_bound(duffing(1.0, "eq13"))


# --- the `bound` command ----------------------------------------------------

@pytest.mark.slow
@pytest.mark.subprocess  # the presets run in parallel processes
def test_bound_command_prints_both_presets(tmp_path, capsys, built_default):
    from vsa_embody.app.cli import main
    assert main(["bound", "--horizon", "2", "--out", str(tmp_path), "--no-figures",
                 "-q"]) == 0
    out = capsys.readouterr().out
    for text in ("| reported | Problem 1", "| eq13 | Problem 1", "pointwise bound",
                 "best v = 0", "line search"):
        assert text in out
    assert (tmp_path / "bound.json").exists() and (tmp_path / "bound.md").exists()


@pytest.mark.parametrize("argv, message", [
    (["--cost", "eq13"], "with --presets"),
    (["--presets", "median"], "unknown cost preset 'median'"),
    (["--x4-min", "-1"], "x4_min must be > 0"),
    (["--engine", "fmu"], "reference engine only"),
])
def test_bound_command_bad_input_exits_2(argv, message, capsys, tmp_path):
    from vsa_embody.app.cli import main
    assert main(["bound", "--horizon", "1", "--out", str(tmp_path), "-q", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


# --- a periodic v(phase) in the loop -----------------------------------------

def test_periodic_fit_recovers_a_periodic_input(eq13_short):
    from vsa_embody.problem1.periodic import PeriodicInput
    _, res = eq13_short
    P = res.motion.period
    vp = PeriodicInput(P, 0.3, np.array([1.0, 0.0, -0.5]), np.array([0.0, 2.0, 0.0]), 0, 0)
    t = np.linspace(0, 5, 11)
    assert vp(t) == pytest.approx(0.3 + np.cos(2 * np.pi * t / P) + 2 * np.sin(4 * np.pi * t / P)
                                  - 0.5 * np.cos(6 * np.pi * t / P))
    assert vp(1.0) == pytest.approx(vp(np.array([1.0]))[0])


@pytest.mark.slow
def test_periodic_v_keeps_most_of_the_gap_in_both_loops(built_default):
    from vsa_embody.problem1.periodic import periodic_study
    p = duffing(12.0, "reported")
    best = minimize(p)
    res = solve_problem1(p, start=best.x3_0)
    study = periodic_study(res, best.J, best.x3_0, harmonics=20, step=2e-3)
    assert study.J_star < best.J
    assert study.kept_reference > 0.9
    assert study.kept_sampled > 0.9
    assert study.max_h_reference < 1e-6


def test_gap_is_zero_where_both_costs_vanish():
    from vsa_embody.app.bound import gap_percent
    assert gap_percent(1e-13, 1e-18) == 0.0
    assert gap_percent(141.2373, 131.7912) == pytest.approx(6.688, abs=1e-3)
