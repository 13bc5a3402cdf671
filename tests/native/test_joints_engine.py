"""The compiled n-joint engine: its C equations are the Python ones bit for bit, n = 1 is
the one-joint engine bit for bit, and n = 2 with coupled M, W and phi agrees with scipy."""

from __future__ import annotations

import ctypes
import random

import numpy as np
import pytest
from native_helpers import cc

from vsa_embody.fmubuild.native import source_dir
from vsa_embody.model import joint_equations as jeq
from vsa_embody.model.joints import JointsMotion, JointsProblem
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.simulate.compiled import compiled_batch
from vsa_embody.simulate.joints import simulate_joints
from vsa_embody.simulate.joints_compiled import _problem, joints_batch

pytestmark = pytest.mark.native

TWO = JointsProblem(JointsMotion.coupled_duffing([1.0, 0.8], [-2.0, -1.5], [3.0, 2.0], 0.5),
                    [[1.2, 0.3], [0.3, 0.8]], [-2.0, -1.8], [0.0, 0.0],
                    [[1, 0.2, 0.1, 0], [0.2, 4, 0, 0.3], [0.1, 0, 1.5, 0], [0, 0.3, 0, 3]],
                    horizon=4.0, stabilisation=0.3)


@pytest.fixture(scope="module")
def lib(tmp_path_factory) -> ctypes.CDLL:
    """joint_equations.c with its functions visible, on the one-joint equations."""
    src = source_dir()
    lib_path = tmp_path_factory.mktemp("joints_twin") / "libjoint_equations.so"
    cc(["-std=c99", "-O0", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-shared", "-fPIC",
        "-DVSA_API=", f"-I{src}", str(src / "joint_equations.c"), str(src / "vsa_equations.c"),
        "-o", str(lib_path), "-lm"])
    return ctypes.CDLL(str(lib_path))


def test_c_equations_are_the_python_ones(lib):
    p = _problem(TWO, 1e-10, 1e-12, 10)
    lib.vsa_joints_metric_inverse(ctypes.byref(p.model))
    assert [list(r)[:4] for r in p.model.Q[:4]] == TWO.metric_inverse
    rng = random.Random(11)
    dy = (ctypes.c_double * 11)()
    D2 = ctypes.c_double * 2
    for _ in range(300):
        y = ([rng.uniform(-2, 2) for _ in range(6)] + [rng.uniform(0.3, 5) for _ in range(2)]
             + [0.0] * 3)
        x3_0, x4_0 = [-0.3, -0.4], [1.0, 2.0]
        py = jeq.closed_loop_rhs(TWO.mass_matrix, TWO.motion.coefficients,
                                 TWO.motion.coupling, TWO.metric_inverse, TWO.metric,
                                 TWO.stabilisation, x3_0, x4_0, y)
        lib.vsa_joints_closed_loop_rhs(ctypes.byref(p.model), D2(*x3_0), D2(*x4_0),
                                       (ctypes.c_double * 11)(*y), dy)
        assert list(dy) == py


def test_one_joint_is_the_one_joint_engine(engine_models):
    one = Problem(Motion.duffing(), mass=1.3, metric=(1.0, 0.3, 4.0), stabilisation=0.7,
                  horizon=20.0)
    x3 = [-0.5, -0.1, 1.0, -2.5]
    b1 = compiled_batch(one, x3, models=engine_models)
    bn = joints_batch(JointsProblem.from_problem(one), [[v] for v in x3], models=engine_models)
    assert np.array_equal(b1.J, bn.J) and np.array_equal(b1.status, bn.status)
    assert np.array_equal(b1.nfev[b1.feasible], bn.nfev[bn.feasible])


def test_two_coupled_joints_agree_with_scipy(engine_models):
    x3 = [-0.3, -0.4]
    ref = simulate_joints(TWO, x3, n_out=11)
    b = joints_batch(TWO, [x3, [-2.5, -0.4]], models=engine_models)
    assert b.status[0] == 0 and b.status[1] == -1
    assert abs(b.J[0] - ref.J) <= 1e-8 * ref.J
    np.testing.assert_allclose(b.final_state[0], np.concatenate(
        [ref.x1[:, -1], ref.x2[:, -1], ref.x3[:, -1], ref.x4[:, -1]]), rtol=1e-7, atol=1e-9)
    assert np.abs(ref.h).max() < 1e-7
