"""The equations module: algebra checked against independent numerics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vsa_embody.model import equations as eq

RNG = np.random.default_rng(1234)
DUFFING = eq.duffing_coefficients(1.0, -2.0, 3.0)


def test_phi_matches_numpy_polynomial():
    c = tuple(RNG.normal(size=6))
    x = RNG.normal(size=50)
    assert np.allclose(eq.phi(c, x, 0.0), np.polynomial.polynomial.polyval(x, c), rtol=1e-13)
    assert np.allclose(eq.dphi(c, x, 0.0),
                       np.polynomial.polynomial.polyval(x, np.polynomial.polynomial.polyder(c)),
                       rtol=1e-12)


def test_duffing_coefficients_are_eq15():
    x = 0.7
    assert eq.phi(DUFFING, x, 0.4) == pytest.approx(3.0 + 2.0 * x - x**3)


def test_functions_work_on_plain_floats():
    u1, u2 = eq.nominal_control(1.0, DUFFING, 1.0, 0.0, 4.0, 0.0, -2.0, 0.3, -0.1, 3.7)
    assert isinstance(u1, float) and isinstance(u2, float)


def _random_states(n=200):
    x1 = RNG.uniform(-2, 3, n)
    x2 = RNG.uniform(-4, 4, n)
    x3 = RNG.uniform(-2, 3, n)
    x4 = RNG.uniform(0.5, 10, n)
    return x1, x2, x3, x4


def test_drift_derivative_is_lie_derivative_of_h():
    m = 1.7
    x1, x2, x3, x4 = _random_states()
    d = 1e-6

    def h(x1_, x3_, x4_):
        return eq.manifold_residual(m, DUFFING, x1_, 0.0, x3_, x4_)

    # d/dt h along f with u = 0: only x1 moves (x1' = x2).
    fd = (h(x1 + d * x2, x3, x4) - h(x1 - d * x2, x3, x4)) / (2 * d)
    assert np.allclose(eq.drift_derivative(m, DUFFING, x1, x2, x3, x4), fd, rtol=1e-6,
                       atol=1e-6)


@pytest.mark.parametrize("metric", [(1.0, 0.0, 4.0), (2.0, 0.3, 0.5)])
def test_nominal_control_is_min_norm_solution(metric):
    m, lam = 1.3, 0.7
    w11, w12, w22 = metric
    W = np.array([[w11, w12], [w12, w22]])
    for x1, x2, x3, x4 in zip(*_random_states(20)):
        A = np.array(eq.input_map(m, x1, x3, x4))
        b = -(eq.drift_derivative(m, DUFFING, x1, x2, x3, x4)
              + lam * eq.manifold_residual(m, DUFFING, x1, x2, x3, x4))
        Winv = np.linalg.inv(W)
        expected = Winv @ A * b / (A @ Winv @ A)
        u = np.array(eq.nominal_control(m, DUFFING, w11, w12, w22, lam, x1, x2, x3, x4))
        assert np.allclose(u, expected, rtol=1e-10, atol=1e-12)
        assert A @ u == pytest.approx(b, rel=1e-10, abs=1e-12)
        # any other solution u + t n (A n = 0) has a larger W-norm
        n = np.array([-A[1], A[0]])
        for t in (-1e-2, 1e-2):
            v = u + t * n
            assert v @ W @ v > u @ W @ u


def test_fixed_stiffness_control_solves_constraint_with_u2_zero():
    m = 0.8
    x1, x2, x3, x4 = _random_states()
    u1, u2 = eq.fixed_stiffness_control(m, DUFFING, 0.0, x1, x2, x3, x4)
    a1, a2 = eq.input_map(m, x1, x3, x4)
    assert np.all(u2 == 0)
    assert np.allclose(a1 * u1 + a2 * u2, -eq.drift_derivative(m, DUFFING, x1, x2, x3, x4))


def test_manifold_stiffness_zeroes_h():
    m = 2.0
    x1 = RNG.uniform(-2, 3, 50)
    x3 = x1 + RNG.uniform(0.1, 2, 50)
    x4 = eq.manifold_stiffness(m, DUFFING, x1, 0.3, x3)
    assert np.allclose(eq.manifold_residual(m, DUFFING, x1, 0.3, x3, x4), 0.0, atol=1e-12)


def test_cost_terms_and_weights():
    t = eq.cost_terms(1.0, 0.5, 4.0, 1.0, 2.0, 1.5, 1.0, 0.2, -0.1)
    assert t == pytest.approx((0.25, 1.0, 0.04 + 2 * 0.5 * 0.2 * -0.1 + 4 * 0.01))
    assert eq.running_cost((0.5, 0.5, 0.5), 1.0, 0.5, 4.0, 1.0, 2.0, 1.5, 1.0, 0.2, -0.1) == \
        pytest.approx(0.5 * sum(t))



def test_actuator_step_is_fourth_order():
    x = (-2.0, 0.3, 0.1, 3.5)
    *exact, elapsed = eq.actuator_step(1.0, *x, 0.2, -0.1, 0.1, 1e-4)
    assert elapsed == 0.1
    e1 = max(abs(a - b) for a, b in zip(eq.actuator_step(1.0, *x, 0.2, -0.1, 0.1, 0.02), exact))
    e2 = max(abs(a - b) for a, b in zip(eq.actuator_step(1.0, *x, 0.2, -0.1, 0.1, 0.01), exact))
    assert 12 < e1 / e2 < 20  # 2^4 = 16


def test_substep_count_is_ceil_with_a_floor_of_one():
    assert eq.substep_count(0.01, 1e-3) == 10
    assert eq.substep_count(0.0105, 1e-3) == 11
    assert eq.substep_count(1e-3, 1e-3) == 1
    assert eq.substep_count(0.0, 1e-3) == 1
    assert eq.substep_count(1e-3, math.inf) == 1
    h = 0.1
    for n in range(1, 200):  # the count splits h into sub-steps of at most max_step
        count = eq.substep_count(h, h / n)
        assert count in (n, n + 1) and h / count <= h / n


@pytest.mark.parametrize(("h", "max_step"), [(1e-3, math.nan), (1e-3, -1e-3), (1e-3, 0.0),
                                             (math.nan, 1e-3), (-1e-3, 1e-3), (1.0, 1e-300),
                                             (math.inf, 1e-3)])
def test_substep_count_refuses_what_no_step_can_take(h, max_step):
    assert eq.substep_count(h, max_step) == -1


def test_substep_count_limit_is_max_substeps():
    assert eq.substep_count(eq.MAX_SUBSTEPS * 1e-9, 1e-9) > 0
    assert eq.substep_count(eq.MAX_SUBSTEPS * 1e-9 * (1 + 1e-12), 1e-9) == -1


def test_sampled_loop_refuses_a_step_of_too_many_substeps():
    from vsa_embody.errors import ProblemError
    from vsa_embody.model.problem import Motion, Problem
    from vsa_embody.simulate.sampled import sampled_closed_loop
    p = Problem(Motion.duffing(1.0, -2.0, 3.0), horizon=1.0)
    with pytest.raises(ProblemError, match=r"step = 0.5 needs 5e\+15 RK4 sub-steps"):
        sampled_closed_loop(p, -0.1167, step=0.5, max_step=1e-16)


def test_actuator_step_stops_where_stiffness_leaves_the_valid_set():
    *x, elapsed = eq.actuator_step(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -4.0, 1.0, 1e-3)
    assert x[3] <= 0.0 and elapsed == pytest.approx(0.25, abs=1.1e-3)


def test_held_control_zero_hold_is_the_law():
    args = (1.0, DUFFING, 1.0, 0.0, 4.0, 0.3, False)
    x = (-1.2, 0.4, 0.1, 3.0)
    assert eq.held_control(*args, 0.0, *x) == eq.control_law(*args, *x)


def test_held_control_makes_the_hold_second_order():
    from vsa_embody.model.problem import Motion, Problem
    from vsa_embody.simulate.reference import simulate
    from vsa_embody.simulate.sampled import sampled_closed_loop
    p = Problem(Motion.duffing(1.0, -2.0, 3.0), horizon=10.0)
    ref = simulate(p, -0.1167, n_out=2).J

    def err(step, comp):
        return abs(sampled_closed_loop(p, -0.1167, step=step, hold_compensation=comp).J - ref)

    plain, held = err(4e-3, False), err(4e-3, True)
    assert held < plain / 10
    # first order with the plain hold, second order with compensation
    assert 1.6 < plain / err(2e-3, False) < 2.5
    assert held / err(2e-3, True) > 1.6
