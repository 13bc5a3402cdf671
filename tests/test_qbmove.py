"""The qbmove design (antagonistic exponential springs) against scipy: its closed-form change
of coordinates against a numeric minimisation of the elastic energy and finite differences,
M~ (eq. 9) against its formula, Assumption 1, and its physical plant in the compiled engine
against the scipy reference, with the motor work against fixed stiffness."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from vsa_embody import Motion, Problem
from vsa_embody.app.workflow import motor_work_comparison
from vsa_embody.designs import NumericCoordinates, QbMove, describe_design, get_design
from vsa_embody.designs.coordinates import pseudo_mass_matrix
from vsa_embody.designs.qbmove import MOTOR_INERTIA, SPRING_CONSTANT, SPRING_RATE
from vsa_embody.errors import InfeasibleError, ProblemError
from vsa_embody.simulate.physical import problem_for_design, simulate_physical

D = QbMove()
POINTS = [(0.0, 0.4), (0.3, 0.1), (-1.0, 1.5), (0.2, 0.036)]


def small_duffing(horizon: float) -> Problem:
    """The paper's Duffing motion scaled to 1/20 of its amplitude (rad), load 0.1 kg m^2."""
    return problem_for_design(Problem(Motion.duffing(alpha=400.0, beta=-2.0, gamma=0.15),
                                      mass=0.1, x1_0=-0.1, x2_0=0.0, horizon=horizon,
                                      cost="reported"), D)


@pytest.mark.parametrize("rb,k", POINTS)
def test_closed_form_coordinates_against_scipy(rb, k):
    coords = D.analytic_coordinates()
    q = coords.inverse(rb, k)
    assert q[1] > q[0]
    # r̄ = argmin_r V(q, r) by scipy's bounded Brent; k = d2V/dr2 there by differences
    res = minimize_scalar(lambda r: D.potential(q, r), bounds=(q[0], q[1]), method="bounded",
                          options={"xatol": 1e-12})
    assert res.x == pytest.approx(rb, abs=1e-8)
    h = 1e-4
    k_fd = (D.potential(q, rb + h) - 2 * D.potential(q, rb) + D.potential(q, rb - h)) / h**2
    assert k_fd == pytest.approx(k, rel=1e-6)
    assert coords.S(q) == pytest.approx((rb, k), rel=1e-13, abs=1e-15)
    num = NumericCoordinates(D)
    assert num.S(q) == pytest.approx((rb, k), rel=1e-11, abs=1e-13)
    np.testing.assert_allclose(num.jacobian(q), coords.jacobian(q), rtol=1e-6, atol=1e-12)
    # M~ of eq. 9 against its formula diag(2 m, m / (2 c^2))
    c = SPRING_CONSTANT * SPRING_RATE**2 * math.sinh(SPRING_RATE * 0.5 * (q[1] - q[0]))
    np.testing.assert_allclose(pseudo_mass_matrix(D, q),
                               [[2 * MOTOR_INERTIA, 0.0], [0.0, MOTOR_INERTIA / (2 * c * c)]],
                               rtol=1e-12, atol=1e-15)


def test_stiffness_range_and_registry():
    assert D.min_stiffness == pytest.approx(2 * SPRING_CONSTANT * SPRING_RATE)
    with pytest.raises(InfeasibleError, match=r"must be > 0\.034197"):
        D.analytic_coordinates().inverse(0.0, 0.03)  # k_min = 0.034197 N m/rad
    with pytest.raises(InfeasibleError, match="q2 <= q1"):
        D.analytic_coordinates().S((0.2, 0.1))
    assert get_design("qbmove").parameters() == D.parameters()
    assert get_design("qbmove", spring_rate=5.0, motor_inertia=0.01).inertia == (0.01, 0.01)
    with pytest.raises(ProblemError, match="unknown parameter.*'w11'"):
        get_design("qbmove", w11=1.0)
    with pytest.raises(ProblemError, match="spring_rate a"):
        QbMove(spring_rate=-1.0)


def test_assumption_1_fails_in_rotary_units():
    info = describe_design("qbmove")
    assert info["coordinates"] == "analytic" and info["point"] == {"equilibrium": 0.0,
                                                                   "stiffness": 0.4}
    np.testing.assert_allclose(info["assumption1"]["box"], [[-0.5, 0.5], [0.32, 0.48]])
    assert 0.1 < info["assumption1"]["measure"] < 0.5  # dS/dq varies by tens of per cent
    assert info["force_nonlinearity"] > 1.0  # sinh(a x) over ± 0.5 rad: far from linear


@pytest.mark.parametrize("bandwidth", [30.0, 300.0])
def test_compiled_plant_agrees_with_the_scipy_reference(built_default, bandwidth):
    p = small_duffing(0.2)
    kw = {"bandwidth": bandwidth, "n_out": 5, "rtol": 1e-13, "atol": 1e-13}
    ref = simulate_physical(p, D, -0.0117, engine="reference", **kw)
    run = simulate_physical(p, D, -0.0117, engine="compiled", **kw)
    for name in ("J", "motor_work", "motor_work_per_motor"):
        assert getattr(run, name) == pytest.approx(getattr(ref, name), rel=1e-9)
    np.testing.assert_allclose(run.outputs["force"], ref.outputs["force"], rtol=1e-9,
                               atol=1e-12)


def test_motor_work_against_fixed_stiffness(built_default):
    p = small_duffing(0.5)
    rows = {r["case"]: r for r in motor_work_comparison(p, D, bandwidth=100.0, n_out=51,
                                                        x3_optimal=-0.0117,
                                                        x3_fixed=-0.0117)}
    ref = {r["case"]: r for r in motor_work_comparison(p, D, bandwidth=100.0, n_out=51,
                                                       x3_optimal=-0.0117, x3_fixed=-0.0117,
                                                       engine="reference")}
    for case in ("optimal", "fixed stiffness"):
        assert rows[case]["motor_work"] > 0.0
        assert rows[case]["motor_work"] == pytest.approx(ref[case]["motor_work"], rel=1e-6)
        assert rows[case]["J_ideal"] == pytest.approx(ref[case]["J_ideal"], rel=1e-9)
