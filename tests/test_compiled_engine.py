"""The compiled closed loop (engine="compiled") against the scipy reference.

The engine comes from the session's build (the ``engine_models`` fixture of
tests/conftest.py); without a C compiler every test here is skipped with that reason.
Agreement is asserted to 1e-9 relative in J (and the three cost terms) on the paper case
over its full 100 s, on asymmetric polynomial motions and on harmonic motions, for
variable and fixed stiffness and lambda > 0.
"""

from __future__ import annotations

import ctypes
import logging
import math

import numpy as np
import pytest

from vsa_embody import Motion, Problem
from vsa_embody.app.cli import main
from vsa_embody.errors import InfeasibleError, ProblemError
from vsa_embody.search import engines
from vsa_embody.search.methods import linesearch, minimize, scan
from vsa_embody.simulate import compiled
from vsa_embody.simulate.reference import simulate

REL = 1e-9


def _asymmetric(fixed: bool, lam: float) -> Problem:
    """phi = 0.5 - x1 + 0.3 x1^2 - 0.2 x1^3 (no symmetry), m = 0.7, W non-diagonal,
    eq. 13's weights (so u^T W u counts)."""
    return Problem(Motion.polynomial((0.5, -1.0, 0.3, -0.2)), mass=0.7, x1_0=1.5, x2_0=0.3,
                   metric=(1.0, 0.3, 2.0), horizon=10.0, cost="eq13", fixed_stiffness=fixed,
                   stabilisation=lam)


def _harmonic(fixed: bool, lam: float) -> Problem:
    """omega = 2, m = 0.5, a start off the trivial embodiment, custom weights."""
    return Problem(Motion.harmonic(2.0), mass=0.5, x1_0=1.0, x2_0=-0.4,
                   metric=(2.0, -0.5, 1.0), horizon=10.0, cost=(1.0, 0.5, 0.25),
                   fixed_stiffness=fixed, stabilisation=lam)


CASES = [
    ("asymmetric variable", _asymmetric(False, 0.0), 0.4),
    ("asymmetric variable lambda", _asymmetric(False, 2.0), 0.4),
    ("asymmetric fixed lambda", _asymmetric(True, 0.7), -0.5),
    ("harmonic variable", _harmonic(False, 0.0), 0.3),
    ("harmonic fixed lambda", _harmonic(True, 1.5), 0.3),
]


def _agree(run: compiled.CompiledRun, ref) -> None:
    assert run.ok, run.message
    assert run.J == pytest.approx(ref.J, rel=REL)
    np.testing.assert_allclose(run.cost_terms, ref.cost_terms[:, -1], rtol=REL, atol=1e-12)
    np.testing.assert_allclose(run.final_state, ref.x[:, -1], rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("name,problem,x3_0", CASES, ids=[c[0] for c in CASES])
def test_agrees_with_reference(engine_models, name, problem, x3_0):
    ref = simulate(problem, x3_0, n_out=2)
    run = compiled.compiled_run(problem, x3_0, models=engine_models)
    _agree(run, ref)
    assert run.cost(problem.weights) == pytest.approx(run.J, rel=1e-14)
    assert run.nfev > 100 and run.nsteps > 10


def test_paper_case_full_horizon(engine_models, duffing):
    """The paper's Duffing case over T = 100 s, variable and fixed stiffness."""
    for fixed, x3_0 in ((False, -0.1167), (True, -0.3452)):
        p = duffing.with_(fixed_stiffness=fixed)
        _agree(compiled.compiled_run(p, x3_0, models=engine_models), simulate(p, x3_0, n_out=2))


def test_batch_equals_single_runs(engine_models):
    p = _asymmetric(False, 0.5)
    xs = np.array([-1.0, -0.2, 0.4, 1.0])
    b = compiled.compiled_batch(p, xs, models=engine_models)
    for i, x in enumerate(xs):
        r = compiled.compiled_run(p, x, models=engine_models)
        assert b.J[i] == r.J and b.status[i] == r.status and b.nfev[i] == r.nfev
        np.testing.assert_array_equal(b.final_state[:, i], r.final_state)
    np.testing.assert_allclose(b.cost(p.weights), b.J, rtol=1e-14)
    threaded = compiled.compiled_batch(p, xs, threads=3, models=engine_models)
    np.testing.assert_array_equal(threaded.J, b.J)
    np.testing.assert_array_equal(threaded.nfev, b.nfev)


def test_stiffness_reaching_zero_is_reported_with_its_time(engine_models, duffing):
    p = duffing.with_(horizon=5.0, x2_0=0.3, metric=(1.0, 0.3, 2.0))
    x3_0 = 3.7  # far above the motion: the law drives the stiffness to zero near t = 1.32 s
    with pytest.raises(InfeasibleError) as ref:
        simulate(p, x3_0, n_out=2)
    run = compiled.compiled_run(p, x3_0, models=engine_models)
    assert run.status == compiled.STIFFNESS_ZERO and not run.ok
    assert run.t_end == pytest.approx(ref.value.time, rel=1e-9)
    assert abs(run.final_state[3]) < 1e-9
    assert f"stiffness x4 reached zero at t = {run.t_end:.6g} s" in run.message
    with pytest.raises(InfeasibleError, match="reached zero") as err:
        run.raise_for_status()
    assert err.value.time == run.t_end
    b = compiled.compiled_batch(p, [x3_0, -0.1], models=engine_models)
    assert math.isinf(b.J[0]) and math.isfinite(b.J[1])
    assert b.failure_time[0] == pytest.approx(run.t_end) and np.isnan(b.failure_time[1])


def test_infeasible_start_and_step_cap(engine_models, duffing):
    b = compiled.compiled_batch(duffing, [-2.5, -2.0, -0.1], models=engine_models)
    assert list(b.status[:2]) == [compiled.INFEASIBLE_START] * 2 and b.status[2] == compiled.OK
    assert math.isinf(b.J[0]) and "not > 0" in b.messages()[0]
    with pytest.raises(InfeasibleError, match="x4_0 = -7"):
        compiled.compiled_run(duffing, -3.0, models=engine_models)
    capped = compiled.compiled_run(duffing, -0.1, max_steps=5, models=engine_models)
    assert capped.status == compiled.STEP_CAP and capped.nsteps == 5
    assert 0 < capped.t_end < duffing.horizon and "step cap" in capped.message


@pytest.mark.parametrize("kwargs,match", [
    ({"rtol": 0.0}, "rtol must be > 0"), ({"atol": float("nan")}, "atol must be finite"),
    ({"max_steps": 0}, "max_steps must be an integer in 1..inf, got 0"),
    ({"threads": 0}, "threads must be an integer in 1..64, got 0"),
    ({"threads": 2.5}, "threads must be an integer"),
])
def test_bad_options_are_clear_errors(engine_models, duffing, kwargs, match):
    with pytest.raises(ProblemError, match=match):
        compiled.compiled_batch(duffing, [-0.1], models=engine_models, **kwargs)


def test_bad_candidates_and_too_long_polynomials(engine_models, duffing):
    with pytest.raises(ProblemError, match="finite and non-empty"):
        compiled.compiled_batch(duffing, [0.1, float("nan")], models=engine_models)
    long = Problem(Motion.polynomial([1.0] + [0.0] * 64), x1_0=0.0)
    with pytest.raises(ProblemError, match="at most 64 polynomial coefficients"):
        compiled.compiled_batch(long, [0.5], models=engine_models)
    wide = Problem(Motion.polynomial([[1.0] + [0.0] * 8] * 8), x1_0=0.0)  # 8 x 9 entries
    with pytest.raises(ProblemError, match="at most 64 polynomial coefficients"):
        compiled.compiled_batch(wide, [0.5], models=engine_models)


def test_c_side_rejects_a_bad_problem(engine_models):
    """The C engine checks its own inputs too (status 5), e.g. m <= 0 or W not SPD."""
    lib = compiled.load(engine_models)
    p = compiled._loop_problem(Problem(Motion.duffing()), 1e-10, 1e-12, 100)
    out = np.zeros(1, dtype=compiled.RESULT_DTYPE)
    x3, x4 = np.array([-0.1]), np.array([3.68])
    for field, value in (("mass", 0.0), ("w22", -1.0), ("rtol", 0.0), ("n_coefficients", 0)):
        bad = compiled._LoopProblem.from_buffer_copy(p)
        setattr(bad, field, value)
        lib.vsa_closed_loop_batch(ctypes.byref(bad), 1, x3.ctypes.data, x4.ctypes.data,
                                  out.ctypes.data)
        assert out["status"][0] == compiled.BAD_INPUT, field


def test_missing_engine_is_a_clear_error(tmp_path, duffing):
    ok, reason = compiled.availability(tmp_path)
    assert not ok and "compiled engine not built" in reason and str(tmp_path) in reason
    with pytest.raises(compiled.CompiledEngineUnavailable, match="vsa-embody build-fmus"):
        minimize(duffing, engine="compiled", models=tmp_path)


def test_optimisers_on_compiled_match_reference(engine_models):
    p = _asymmetric(False, 0.0)
    ref = minimize(p, engine="reference", grid_points=9, xatol=1e-7)
    nat = minimize(p, engine="compiled", models=engine_models, grid_points=9, xatol=1e-7)
    assert nat.engine == "compiled" and nat.x3_0 == pytest.approx(ref.x3_0, abs=1e-6)
    assert nat.J == pytest.approx(ref.J, rel=REL)
    s = scan(p, engine="compiled", models=engine_models, points=11, refine=0)
    assert s.engine == "compiled" and s.evaluations == 11


def test_compiled_is_the_default_only_where_built(built_default, tmp_path, monkeypatch, caplog):
    p = _harmonic(False, 0.0).with_(horizon=2.0)
    assert linesearch(p, max_iter=2).engine == "compiled"
    assert scan(p, points=5, refine=0).engine == "compiled"
    monkeypatch.setenv("VSA_EMBODY_MODELS", str(tmp_path))
    engines._fallback_reported.clear()
    with caplog.at_level(logging.WARNING, logger="vsa_embody"):
        assert linesearch(p, max_iter=2).engine == "reference"
        assert scan(p, points=5, refine=0).engine == "batch"
    assert "compiled engine not built" in caplog.text
    assert "using the reference engine" in caplog.text


def test_cli_compiled_engine(engine_models, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("VSA_EMBODY_MODELS", str(tmp_path))
    assert main(["optimize", "--engine", "compiled", "--horizon", "2"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("vsa-embody: error: compiled engine not built") and "\n" not in err
    assert main(["simulate", "--engine", "compiled", "--horizon", "2",
                 "--csv", str(tmp_path / "r.csv")]) == 2
    assert "not compiled" in capsys.readouterr().err
    monkeypatch.setenv("VSA_EMBODY_MODELS", str(engine_models))
    assert main(["optimize", "--horizon", "5", "--method", "minimize", "--json"]) == 0
    assert '"engine": "compiled"' in capsys.readouterr().out


def test_native_is_a_deprecated_name_of_the_compiled_engine(engine_models, tmp_path,
                                                             monkeypatch, capsys):
    """``engine="native"`` warns (library: DeprecationWarning; CLI: one stderr line) and
    runs the compiled engine with the same result."""
    from vsa_embody.settings import DeprecatedNameWarning
    p = _asymmetric(False, 0.0)
    with pytest.warns(DeprecatedNameWarning, match="'native' is deprecated; use 'compiled'"):
        old = scan(p, engine="native", models=engine_models, points=11, refine=0)
    new = scan(p, engine="compiled", models=engine_models, points=11, refine=0)
    assert old.engine == "compiled" and old.J == new.J and old.x3_0 == new.x3_0
    monkeypatch.setenv("VSA_EMBODY_MODELS", str(engine_models))
    args = ["optimize", "--horizon", "5", "--method", "minimize", "--json"]
    assert main([*args, "--engine", "native"]) == 0
    out, err = capsys.readouterr()
    assert err == "vsa-embody: warning: engine 'native' is deprecated; use 'compiled'\n"
    assert main([*args, "--engine", "compiled"]) == 0
    again, err = capsys.readouterr()
    assert err == "" and '"engine": "compiled"' in out
    strip = lambda s: s.split('"seconds"')[0]  # noqa: E731 (wall time differs)
    assert strip(out) == strip(again)
    scenario = tmp_path / "s.toml"
    scenario.write_text('engine = "native"\n')
    assert main([*args, "--scenario", str(scenario)]) == 0
    assert capsys.readouterr().err.count("'native' is deprecated") == 1
