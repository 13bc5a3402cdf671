"""Optimizers: the paper's line search, brute force, bounded Brent."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vsa_embody.errors import InfeasibleError, ProblemError
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.search.methods import default_bounds, linesearch, minimize, optimize, scan
from vsa_embody.simulate.reference import desired_mean

PAPER = {(False, "ls"): 141.374, (False, "bf"): 141.316,
         (True, "ls"): 158.397, (True, "bf"): 155.998}


@pytest.fixture(scope="module")
def paper_runs(engine_models):
    """Line search and brute force, variable and fixed stiffness, both readings of the cost,
    on the compiled engine (the 100 s horizon takes minutes on the scipy reference)."""
    compiled = {"engine": "compiled", "models": engine_models}
    runs = {}
    for cost in ("reported", "eq13"):
        for fixed in (False, True):
            p = Problem(Motion.duffing(1.0, -2.0, 3.0), cost=cost, fixed_stiffness=fixed)
            if cost == "reported":
                runs[(cost, fixed, "ls")] = linesearch(p, **compiled)
            runs[(cost, fixed, "bf")] = scan(p, points=101, **compiled)
    return runs


@pytest.mark.parametrize("fixed", [False, True])
@pytest.mark.parametrize("which", ["ls", "bf"])
def test_reported_preset_reproduces_paper(paper_runs, fixed, which):
    J = paper_runs[("reported", fixed, which)].J
    assert J == pytest.approx(PAPER[(fixed, which)], rel=5e-3)


@pytest.mark.parametrize("fixed", [False, True])
def test_eq13_as_printed_does_not(paper_runs, fixed):
    J = paper_runs[("eq13", fixed, "bf")].J
    assert abs(J - PAPER[(fixed, "bf")]) / PAPER[(fixed, "bf")] > 0.5
    # and its optimum is elsewhere
    assert abs(paper_runs[("eq13", fixed, "bf")].x3_0
               - paper_runs[("reported", fixed, "bf")].x3_0) > 0.5


def test_variable_stiffness_beats_fixed(paper_runs):
    assert paper_runs[("reported", False, "bf")].J < paper_runs[("reported", True, "bf")].J


@pytest.mark.parametrize("fixed", [False, True])
def test_linesearch_obeys_stopping_rule_and_travel_bound(paper_runs, fixed):
    r = paper_runs[("reported", fixed, "ls")]
    steps = r.extra["steps"]
    assert r.extra["x3_init"] == pytest.approx(desired_mean(r_problem(fixed)), rel=1e-9)
    for s in steps[:-1]:  # every step taken improved by at least delta
        assert s["J"] - min(s["J_plus"], s["J_minus"]) >= 0.005
    last = steps[-1]
    assert last["J"] - min(last["J_plus"], last["J_minus"]) < 0.005
    assert r.x3_0 == last["x3_0"] and r.J == last["J"]
    eps = [s["eps"] for s in steps]
    assert eps == [0.2 / 2**k for k in range(len(steps))]
    assert r.extra["travel"] <= r.extra["travel_bound"] == pytest.approx(0.4)
    assert r.evaluations == 1 + 2 * len(steps)


def r_problem(fixed):
    return Problem(Motion.duffing(1.0, -2.0, 3.0), fixed_stiffness=fixed)


def test_linesearch_travel_bound_keeps_it_from_a_far_minimum(built_default):
    # eq13's optimum lies ~1.6 away from the initial guess: beyond 2 eps1 = 0.4
    p = Problem(Motion.duffing(1.0, -2.0, 3.0), cost="eq13")
    r = linesearch(p)
    assert r.engine == "compiled"
    assert abs(r.x3_0 - r.extra["x3_init"]) <= 0.4
    best = minimize(p)  # the default engine after a build: compiled
    assert best.J < 0.5 * r.J


@pytest.mark.parametrize("fixed", [False, True])
def test_minimize_and_scan_agree(paper_runs, built_default, fixed):
    p = r_problem(fixed)
    m = minimize(p)  # the default engine after a build: compiled
    assert m.engine == "compiled"
    s = paper_runs[("reported", fixed, "bf")]
    assert m.x3_0 == pytest.approx(s.x3_0, abs=1e-4)
    assert m.J == pytest.approx(s.J, rel=1e-7)
    assert m.J <= s.J + 1e-9 * s.J
    lo, hi = default_bounds(p)
    assert lo < m.x3_0 < hi


def test_minimize_with_reference_engine(duffing, engine_models):
    """Brent on the scipy reference finds the optimum the compiled engine finds (10 s: the
    100 s paper values are asserted above, the engines' agreement per run elsewhere; both
    searches take 21 evaluations at 10 s as at 20 s, and agree to 2e-9 in x3° and 4e-16 in
    J there, measured)."""
    p = duffing.with_(horizon=10.0)
    r = minimize(p, engine="reference", grid_points=11, xatol=1e-7)
    d = minimize(p, engine="compiled", models=engine_models, grid_points=11, xatol=1e-7)
    assert r.engine == "reference"
    assert r.x3_0 == pytest.approx(d.x3_0, abs=1e-5) and r.J == pytest.approx(d.J, rel=1e-8)


def test_harmonic_optimum_is_a_priori_value():
    p = Problem(Motion.harmonic(1.0), x1_0=1.0, x2_0=0.0, horizon=20.0, cost="eq13")
    r = minimize(p, engine="batch", xatol=1e-8)
    assert r.x3_0 == pytest.approx(0.0, abs=1e-5)
    assert r.x4_0 == pytest.approx(1.0, abs=1e-4)
    assert r.J < 1e-8


def test_scan_counts_infeasible_as_infinite():
    p = Problem(Motion.polynomial([1.0, 0.0, -4.0]), x1_0=0.0, x2_0=0.0, horizon=5.0,
                metric=(1.0, 0.0, 1.0))
    r = scan(p, bounds=(0.05, 3.0), points=31, refine=1)
    first = r.extra["first_grid"]["J"]
    assert any(v is None for v in first) and any(v is not None for v in first)
    assert math.isfinite(r.J)


def test_bad_optimizer_input(duffing):
    with pytest.raises(ProblemError, match="eps1 must be > 0"):
        linesearch(duffing, eps1=0.0)
    with pytest.raises(ProblemError, match="unknown method 'newton'"):
        optimize(duffing, "newton")
    with pytest.raises(ProblemError, match="lower < upper"):
        scan(duffing, bounds=(1.0, 0.0))
    with pytest.raises(InfeasibleError, match="x3_0 = -3.0 gives stiffness"):
        linesearch(duffing, x3_init=-3.0)
    with pytest.raises(ProblemError, match="unknown engine 'gpu'"):
        minimize(duffing, engine="gpu")


def test_result_to_dict_keys(paper_runs):
    d = paper_runs[("reported", False, "bf")].to_dict()
    for key in ("x3_0", "x4_0", "J", "method", "cost", "fixed_stiffness", "evaluations", "path"):
        assert key in d
    assert np.isfinite(d["J"])
