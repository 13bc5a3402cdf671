"""Reference simulator: the closed loop behaves as the paper says."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import trapezoid

from vsa_embody.errors import InfeasibleError, ProblemError
from vsa_embody.model import equations as eq
from vsa_embody.model.problem import COST_PRESETS, Motion, Problem
from vsa_embody.simulate.reference import desired_mean, desired_motion, simulate


@pytest.mark.parametrize("m, omega, x1, x2", [(1.0, 1.0, 1.0, 0.0), (2.5, 1.7, -0.6, 1.3),
                                              (0.3, 0.4, 2.0, -3.0)])
def test_harmonic_embodiment_needs_no_control(m, omega, x1, x2):
    p = Problem(Motion.harmonic(omega), mass=m, x1_0=x1, x2_0=x2, horizon=30.0, cost="eq13")
    r = simulate(p, 0.0)
    assert r.x4_0 == pytest.approx(m * omega**2)
    assert np.abs(r.u).max() < 1e-12
    assert r.J == pytest.approx(0.0, abs=1e-12)
    assert r.cost(COST_PRESETS["reported"]) == pytest.approx(0.0, abs=1e-12)
    # and it is the analytic oscillation
    amp = np.hypot(x1, x2 / omega)
    assert np.allclose(np.hypot(r.x[0], r.x[1] / omega), amp, rtol=1e-8)


def test_harmonic_at_rest_point_takes_explicit_stiffness():
    p = Problem(Motion.harmonic(1.0), x1_0=0.0, x2_0=1.0, horizon=10.0)
    r = simulate(p, 0.0, 1.0)
    assert np.abs(r.u).max() < 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("fixed", [False, True])
def test_residual_stays_small_along_reference_runs(duffing, fixed):
    p = duffing.with_(fixed_stiffness=fixed)
    t, x1, _ = desired_motion(p)  # on the same output grid as every run below
    for x3 in (-0.8, -0.1167, 0.6):
        r = simulate(p, x3)
        assert np.abs(r.h).max() < 1e-6
        # the output follows the desired motion itself
        assert np.array_equal(r.t, t) and np.abs(r.x[0] - x1).max() < 1e-5


def test_fixed_stiffness_keeps_equilibrium_on_manifold(duffing):
    p = duffing.with_(fixed_stiffness=True)
    r = simulate(p, -0.3)
    assert np.all(r.x[3] == r.x4_0)
    expected = r.x[0] + p.mass * p.motion.phi(r.x[0], r.x[1]) / r.x4_0
    assert np.abs(r.x[2] - expected).max() < 1e-6
    assert np.all(r.u[1] == 0)


def test_stabilisation_keeps_residual_decaying(duffing):
    p = duffing.with_(stabilisation=5.0)
    r = simulate(p, -0.1167)
    assert np.abs(r.h).max() < 1e-6


@pytest.mark.slow
def test_cost_terms_recombine(duffing):
    r = simulate(duffing, -0.1167)
    eq13 = duffing.with_(cost="eq13")
    r13 = simulate(eq13, -0.1167)
    assert r.cost(COST_PRESETS["eq13"]) == pytest.approx(r13.J, rel=1e-12)
    assert r.J == pytest.approx(r.cost_terms[0, -1] + r.cost_terms[1, -1], rel=1e-14)


def test_desired_mean_is_paper_initial_guess(duffing):
    t, x1, _ = desired_motion(duffing, n_out=200001)
    assert desired_mean(duffing) == pytest.approx(trapezoid(x1, t) / 100.0, rel=1e-6)


def test_infeasible_start_names_value(duffing):
    with pytest.raises(InfeasibleError, match="x3_0 = -2.5 gives stiffness"):
        simulate(duffing, -2.5)
    with pytest.raises(InfeasibleError, match="x3_0 = x1_0 = -2.0"):
        simulate(duffing, -2.0)


def test_stiffness_reaching_zero_says_when():
    # x1'' = 1 - 4 x1^2 from rest at 0 swings to x1 = 0.866, through x1 = 0.5 where phi
    # changes sign; with the equilibrium far above the motion, x3 - x1 keeps its sign,
    # so the manifold stiffness phi/(x3 - x1) must pass through zero there.
    p = Problem(Motion.polynomial([1.0, 0.0, -4.0]), x1_0=0.0, x2_0=0.0, horizon=10.0,
                metric=(1.0, 0.0, 1.0))
    with pytest.raises(InfeasibleError, match=r"stiffness x4 reached zero at t = [0-9.]+ s") as e:
        simulate(p, 2.0)
    # it happens when the desired motion first reaches x1 = 0.5
    t, x1, _ = desired_motion(p, n_out=100001)
    t_half = t[np.argmax(x1 >= 0.5)]
    assert e.value.time == pytest.approx(t_half, abs=1e-3)


def test_off_manifold_start_rejected(duffing):
    with pytest.raises(ProblemError, match="off the manifold"):
        simulate(duffing, 0.0, 2.0)


@pytest.mark.parametrize("kw, msg", [({"rtol": 0.0}, "rtol must be > 0"),
                                     ({"atol": float("nan")}, "atol must be finite"),
                                     ({"n_out": 1}, "n_out must be >= 2")])
def test_bad_tolerances(duffing, kw, msg):
    with pytest.raises(ProblemError, match=msg):
        simulate(duffing, 0.0, **kw)


def test_columns_have_time_first(duffing):
    r = simulate(duffing.with_(horizon=1.0), -0.1, n_out=11)
    cols = r.columns()
    assert list(cols)[0] == "time" and cols["J"][-1] == pytest.approx(r.J)
    assert np.allclose(cols["force"], eq.spring_force(r.x[0], r.x[2], r.x[3]))


def test_a_non_finite_column_is_an_error_naming_it():
    """The result checks itself: simulate's CLI writes no CSV with a NaN in it."""
    run = simulate(Problem(Motion.duffing(), horizon=1.0), -0.1, n_out=5)
    run.check_finite(" (here)")
    run.h[3] = float("nan")
    with pytest.raises(InfeasibleError, match=r"the run \(here\) gave a non-finite h = nan "
                                              r"\(first at row 3\)"):
        run.check_finite(" (here)")


def test_the_desired_motion_is_bounded_like_the_reference():
    """A long horizon of a fast motion: the desired mean (simulate's default x3°) stops at
    its cap with a one-line ProblemError, instead of integrating for minutes."""
    problem = Problem(Motion.harmonic(50.0), x1_0=1.0, horizon=99_000.0)
    with pytest.raises(ProblemError, match="max_rhs = 1000"):
        desired_mean(problem, max_rhs=1000)
    with pytest.raises(ProblemError, match="max_rhs = 1000"):
        desired_motion(problem, max_rhs=1000)
