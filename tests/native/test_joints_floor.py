"""The stiffness floor of the n-joint engines: a run stops where a stiffness reaches a
design's least stiffness (the qbmove's 2 k a), in the compiled engine where the scipy
reference's event says, and a zero floor is the engine without one, bit for bit."""

from __future__ import annotations

import pytest

from vsa_embody.designs.coordinates import metric_at
from vsa_embody.designs.qbmove import QbMove
from vsa_embody.errors import InfeasibleError, ProblemError
from vsa_embody.model.joints import JointsMotion, JointsProblem, stiffness_floors
from vsa_embody.simulate.joints import simulate_joints
from vsa_embody.simulate.joints_compiled import STIFFNESS_ZERO, joints_batch

QB = QbMove()
_W = metric_at(QB, *QB.default_point)
W = [[_W[0], _W[1], 0, 0], [_W[1], _W[2], 0, 0], [0, 0, _W[0], _W[1]], [0, 0, _W[1], _W[2]]]
#: Two qbmove joints whose run from X3 dips below the qbmove's k_min at t = 1.39 s.
ARM = JointsProblem(JointsMotion.coupled_duffing([16.0, 12.0], [-2.0, -1.5], [0.75, 0.5], 0.5),
                    [[0.12, 0.03], [0.03, 0.06]], [-0.5, -0.45], [0.0, 0.0], W, horizon=2.0,
                    cost="reported")
X3 = [0.5626310491644804, -0.39177206430360395]


@pytest.mark.native
def test_floor_stops_the_compiled_run_where_the_reference_does(engine_models):
    free = joints_batch(ARM, [X3], models=engine_models)
    zero = joints_batch(ARM, [X3], models=engine_models, stiffness_floor=0.0)
    assert free.status[0] == 0 and zero.J[0] == free.J[0]
    floored = joints_batch(ARM, [X3], models=engine_models, stiffness_floor=QB.min_stiffness)
    assert floored.status[0] == STIFFNESS_ZERO and floored.joint[0] == 0
    assert "floor" in floored.message(0)
    with pytest.raises(InfeasibleError, match=r"x4\[0\] reached its floor") as exc:
        simulate_joints(ARM, X3, n_out=2, stiffness_floor=QB.min_stiffness)
    assert abs(exc.value.time - floored.t_end[0]) < 1e-6
    assert 1.0 < floored.t_end[0] < 2.0


def test_floor_values_are_checked():
    assert stiffness_floors(ARM, None) == (0.0, 0.0)
    assert stiffness_floors(ARM, 0.5) == (0.5, 0.5)
    for bad, what in [([0.1], "needs 2 values"), ([0.1, -1.0], r"stiffness_floor\[1\]"),
                      (["x", 0.1], r"stiffness_floor\[0\] must be a number"),
                      (float("nan"), r"stiffness_floor\[0\]")]:
        with pytest.raises(ProblemError, match=what):
            stiffness_floors(ARM, bad)
    with pytest.raises(InfeasibleError, match="not above its floor"):
        simulate_joints(ARM, X3, n_out=2, stiffness_floor=10.0)
