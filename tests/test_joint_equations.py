"""The n-joint equations (vsa_embody.model.joint_equations): n = 1 is the one-joint model
bit for bit, and for n > 1 the law is the minimum-norm solution of dh/dt = -lambda h."""

from __future__ import annotations

import random

import numpy as np
import pytest

from vsa_embody.errors import InfeasibleError, ProblemError
from vsa_embody.model import equations as eq
from vsa_embody.model import joint_equations as jeq
from vsa_embody.model.joints import JointsMotion, JointsProblem
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.simulate.joints import simulate_joints
from vsa_embody.simulate.reference import closed_loop_rhs, simulate

ONE = Problem(Motion.polynomial((0.7, -1.3, 0.2, -0.9)), mass=1.3, x1_0=-1.5, x2_0=0.4,
              metric=(1.0, 0.3, 4.0), stabilisation=0.7, horizon=4.0)
W3 = [[1.0, 0.2, 0.1, 0.0, 0.0, 0.05], [0.2, 4.0, 0.0, 0.3, 0.0, 0.0],
      [0.1, 0.0, 1.5, 0.1, 0.2, 0.0], [0.0, 0.3, 0.1, 3.0, 0.0, 0.1],
      [0.0, 0.0, 0.2, 0.0, 2.0, 0.3], [0.05, 0.0, 0.0, 0.1, 0.3, 2.5]]
THREE = JointsProblem(JointsMotion.coupled_duffing([1.0, 0.8, 1.2], [-2.0, -1.5, -1.0],
                                                   [3.0, 2.0, 2.5], 0.5),
                      [[1.2, 0.3, 0.1], [0.3, 0.8, 0.2], [0.1, 0.2, 1.0]],
                      [-2.0, -1.8, -1.6], [0.0, 0.1, -0.2], W3, horizon=5.0,
                      stabilisation=0.4)


def test_one_joint_functions_are_bitwise_the_one_joint_model():
    jp = JointsProblem.from_problem(ONE)
    M, c, K, Q, W = (jp.mass_matrix, jp.motion.coefficients, jp.motion.coupling,
                     jp.metric_inverse, jp.metric)
    m, c1 = ONE.mass, ONE.motion.coefficients
    rhs = closed_loop_rhs(ONE, -0.4, 2.1)
    rng = random.Random(3)
    for _ in range(500):
        x1, x2, x3 = (rng.uniform(-3.0, 3.0) for _ in range(3))
        x4 = rng.uniform(0.05, 20.0)
        assert tuple(jp.control([x1], [x2], [x3], [x4])) == ONE.control(x1, x2, x3, x4)
        assert jeq.manifold_residual(M, c, K, [x1], [x3], [x4]) == [
            eq.manifold_residual(m, c1, x1, x2, x3, x4)]
        assert jeq.drift_derivative(M, c, K, [x1], [x2], [x4]) == [
            eq.drift_derivative(m, c1, x1, x2, x3, x4)]
        assert jeq.manifold_stiffness(M, c, K, [x1], [x3]) == [
            eq.manifold_stiffness(m, c1, x1, x2, x3)]
        y = [x1, x2, x3, x4, 0.0, 0.0, 0.0]
        assert jeq.closed_loop_rhs(M, c, K, Q, W, ONE.stabilisation, [-0.4], [2.1], y) == \
            rhs(0.0, np.array(y)).tolist()


def test_one_joint_run_is_bitwise_the_one_joint_reference():
    ref = simulate(ONE, -0.4, n_out=51)
    run = simulate_joints(JointsProblem.from_problem(ONE), [-0.4], n_out=51)
    assert run.J == ref.J
    assert np.array_equal(np.vstack([run.x1, run.x2, run.x3, run.x4]), ref.x)
    assert np.array_equal(run.u, ref.u) and np.array_equal(run.cost_terms, ref.cost_terms)


def _state(rng, n):
    x1 = np.array([rng.uniform(-2, 2) for _ in range(n)])
    x2 = np.array([rng.uniform(-2, 2) for _ in range(n)])
    x3 = x1 + np.array([rng.uniform(0.3, 2) for _ in range(n)])
    x4 = np.array([rng.uniform(0.5, 6) for _ in range(n)])
    return x1, x2, x3, x4


def test_law_is_the_minimum_norm_solution_in_w():
    p, n = THREE, THREE.n
    M, W = np.array(p.mass_matrix), np.array(p.metric)
    rng = random.Random(5)
    for _ in range(50):
        x1, x2, x3, x4 = _state(rng, n)
        B = np.zeros((n, 2 * n))
        for i in range(n):
            B[i, 2 * i], B[i, 2 * i + 1] = x4[i], x3[i] - x1[i]
        A = np.linalg.solve(M, B)
        phi = np.array(p.motion.phi(x1))
        Dphi = np.array(jeq.dphi(p.motion.coefficients, p.motion.coupling, list(x1)))
        h = np.linalg.solve(M, x4 * (x3 - x1)) - phi
        lf = -np.linalg.solve(M, np.diag(x4)) @ x2 - Dphi @ x2
        Wi = np.linalg.inv(W)
        u_ref = -Wi @ A.T @ np.linalg.solve(A @ Wi @ A.T, lf + p.stabilisation * h)
        u = np.array(p.control(x1, x2, x3, x4))
        np.testing.assert_allclose(u, u_ref, rtol=1e-11, atol=1e-12)
        np.testing.assert_allclose(A @ u, -(lf + p.stabilisation * h), atol=1e-11)
        N = np.array(jeq.null_basis(list(x1), list(x3), list(x4)))
        assert np.linalg.matrix_rank(N) == n
        np.testing.assert_allclose(A @ N, 0.0, atol=1e-13)
        np.testing.assert_allclose(N.T @ W @ u, 0.0, atol=1e-10 * np.abs(u).max())


def test_h_decays_at_rate_lambda_along_the_loop():
    """dh/dt along the closed loop, by central differences of h over the flow, is -lambda h."""
    p, n = THREE, THREE.n
    M, c, K = p.mass_matrix, p.motion.coefficients, p.motion.coupling
    rng = random.Random(7)
    x1, x2, x3, x4 = (list(v) for v in _state(rng, n))
    y = np.array([*x1, *x2, *x3, *x4, 0.0, 0.0, 0.0])
    f = np.array(jeq.closed_loop_rhs(M, c, K, p.metric_inverse, p.metric, p.stabilisation,
                                     x3, x4, list(y)))

    def h(z):
        return np.array(jeq.manifold_residual(M, c, K, list(z[:n]), list(z[2 * n:3 * n]),
                                              list(z[3 * n:4 * n])))
    e = 1e-6
    dh = (h(y + e * f) - h(y - e * f)) / (2 * e)
    np.testing.assert_allclose(dh, -p.stabilisation * h(y), atol=1e-7)


def test_manifold_start_and_coupled_duffing_preset():
    p = THREE
    x3 = [-1.0, -0.9, -0.7]
    x4 = p.stiffness_on_manifold(x3)
    h = jeq.manifold_residual(p.mass_matrix, p.motion.coefficients, p.motion.coupling,
                              list(p.x1_0), x3, list(x4))
    assert max(abs(v) for v in h) < 1e-13
    x = [0.3, -0.7, 1.1]
    kappa = 0.5
    expect = [3.0 + 2.0 * x[0] - x[0] ** 3 + kappa * (x[1] - x[0]),
              2.0 + 1.5 * x[1] - 0.8 * x[1] ** 3 + kappa * (x[0] - x[1]) + kappa * (x[2] - x[1]),
              2.5 + 1.0 * x[2] - 1.2 * x[2] ** 3 + kappa * (x[1] - x[2])]
    np.testing.assert_allclose(p.motion.phi(x), expect, rtol=1e-14)


def test_bad_input_is_named():
    mot = JointsMotion.coupled_duffing([1.0, 1.0], [-2.0, -2.0], [3.0, 3.0])
    W = np.eye(4).tolist()
    with pytest.raises(ProblemError, match="mass_matrix must be positive definite"):
        JointsProblem(mot, [[1.0, 2.0], [2.0, 1.0]], [-2, -2], [0, 0], W)
    with pytest.raises(ProblemError, match="x1_0 needs 2 entries"):
        JointsProblem(mot, np.eye(2).tolist(), [-2], [0, 0], W)
    with pytest.raises(ProblemError, match="metric must be 4 x 4"):
        JointsProblem(mot, np.eye(2).tolist(), [-2, -2], [0, 0], np.eye(2).tolist())
    with pytest.raises(ProblemError, match="beta needs 2 entries"):
        JointsMotion.coupled_duffing([1.0, 1.0], [-2.0], [3.0, 3.0])
    with pytest.raises(ProblemError, match="depends on the positions only"):
        JointsMotion("polynomial", (((0.0, 1.0), (-1.0, 0.0)), (0.0, -1.0)),
                     ((0.0, 0.0), (0.0, 0.0)))
    p = JointsProblem(mot, np.eye(2).tolist(), [-2, -2], [0, 0], W)
    with pytest.raises(InfeasibleError, match=r"x4_0\[1\]"):
        p.stiffness_on_manifold([-1.0, -3.0])
