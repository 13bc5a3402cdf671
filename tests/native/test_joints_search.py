"""Coordinated embodiment of n joints (vsa_embody.search.joints): the joint optimum on the
compiled engine is a minimum of the scipy reference, coordination saves nothing where the
joints do not couple, and the n-joint pointwise bound of Problem 1 bounds it from below."""

from __future__ import annotations

import numpy as np
import pytest

from vsa_embody.model.joints import JointsMotion, JointsProblem
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.problem1.joints import pointwise_bound_joints
from vsa_embody.problem1.pointwise import pointwise_bound
from vsa_embody.search.joints import optimize_joints, separate_joints
from vsa_embody.simulate.joints import simulate_joints
from vsa_embody.simulate.joints_compiled import joints_batch

pytestmark = pytest.mark.native

W_COUPLED = [[1, 0.2, 0, 0.3], [0.2, 4, 0.4, 0], [0, 0.4, 1.5, 0], [0.3, 0, 0, 3]]
W_BLOCKS = [[1, 0.2, 0, 0], [0.2, 4, 0, 0], [0, 0, 1.5, 0], [0, 0, 0, 3]]


def _two(kappa, M, W, horizon=2.0):
    return JointsProblem(JointsMotion.coupled_duffing([1.0, 0.8], [-2.0, -1.5], [3.0, 2.0],
                                                      kappa), M, [-2.0, -1.8], [0.0, 0.0], W,
                         horizon=horizon)


def test_joint_optimum_is_a_minimum_of_the_reference_and_beats_separate(engine_models):
    p = _two(0.5, [[1.2, 0.3], [0.3, 0.8]], W_COUPLED)
    opt = optimize_joints(p, grid_points=5, starts=2, xatol=1e-5, models=engine_models)
    assert opt.agree == 2 and opt.spread < 1e-3
    J0 = simulate_joints(p, opt.x3_0, n_out=2).J
    assert abs(J0 - opt.J) <= 1e-8 * J0
    around = [np.add(opt.x3_0, d) for d in ([1e-3, 0], [-1e-3, 0], [0, 1e-3], [0, -1e-3])]
    assert np.all(joints_batch(p, around, models=engine_models).J > opt.J)
    sep = separate_joints(p, engine="compiled", models=engine_models)
    assert sep.J > opt.J
    bound = pointwise_bound_joints(p, points=101)
    assert bound.J < opt.J


def test_decoupled_joints_save_nothing(engine_models):
    p = _two(0.0, [[1.2, 0.0], [0.0, 0.8]], W_BLOCKS)
    assert p.is_decoupled()
    opt = optimize_joints(p, grid_points=5, starts=2, models=engine_models)
    sep = separate_joints(p, engine="compiled", models=engine_models)
    np.testing.assert_allclose(opt.x3_0, sep.x3_0, atol=1e-5)
    assert abs(sep.J - opt.J) <= 1e-9 * opt.J
    assert abs(sum(sep.J_alone) - sep.J) <= 1e-9 * sep.J


def test_one_joint_bound_is_the_one_joint_bound():
    p = Problem(Motion.duffing(), mass=1.3, horizon=2.0)
    one = pointwise_bound(p, points=101)
    n = pointwise_bound_joints(JointsProblem.from_problem(p), points=101)
    assert abs(n.J - one.J) <= 1e-9 * one.J and abs(n.x3_0[0] - one.x3_0) < 1e-6
