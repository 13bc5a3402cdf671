"""The physical closed loop in the compiled engine against simulate_physical's scipy run.

Agreement is asserted to 1e-9 relative in J, E_abs and E_sum on both antagonistic designs
at servo bandwidths 30, 100 and 300 rad/s, over a short horizon at tight tolerances: the
kinks of |tau . q'| make the error control of either engine blind for a step now and then,
so E_abs is accurate to about 1e-8 at the default rtol = 1e-9 and to about 1e-9 at 1e-12,
and only at 1e-13 are both engines' values converged to far below 1e-9
(docs/engine.md).  The engine comes from the session's build.
"""

from __future__ import annotations

import numpy as np
import pytest

from vsa_embody import Motion, Problem
from vsa_embody.designs import AntagonisticCubic, AntagonisticQuadratic, Servo
from vsa_embody.errors import InfeasibleError, ProblemError
from vsa_embody.simulate import compiled
from vsa_embody.simulate import compiled_physical as cp
from vsa_embody.simulate.physical import problem_for_design, simulate_physical

REL = 1e-9
TIGHT = {"rtol": 1e-13, "atol": 1e-13}
DESIGNS = {"quadratic": AntagonisticQuadratic(), "cubic": AntagonisticCubic()}


def _paper(horizon: float) -> Problem:
    return Problem(Motion.duffing(alpha=1, beta=-2, gamma=3), mass=1.0, x1_0=-2.0, x2_0=0.0,
                   metric=(1.0, 0.0, 4.0), horizon=horizon, cost="reported")


@pytest.mark.parametrize("bandwidth", [30.0, 100.0, 300.0])
@pytest.mark.parametrize("name", list(DESIGNS))
def test_compiled_physical_loop_agrees_with_the_reference(built_default, name, bandwidth):
    d = DESIGNS[name]
    p = problem_for_design(_paper(0.2), d)
    ref = simulate_physical(p, d, -0.1167, bandwidth=bandwidth, engine="reference",
                            n_out=11, **TIGHT)
    run = simulate_physical(p, d, -0.1167, bandwidth=bandwidth, engine="compiled",
                            n_out=11, **TIGHT)
    assert type(run) is type(ref)
    assert run.J == pytest.approx(ref.J, rel=REL)
    assert run.motor_work == pytest.approx(ref.motor_work, rel=REL)
    assert run.motor_work_per_motor == pytest.approx(ref.motor_work_per_motor, rel=REL)
    np.testing.assert_allclose(run.cost_terms, ref.cost_terms, rtol=REL, atol=1e-14)
    np.testing.assert_array_equal(run.t, ref.t)
    for key in ("position", "stiffness", "motor_torque_1", "motor_power"):
        np.testing.assert_allclose(run.outputs[key], ref.outputs[key], rtol=1e-8, atol=1e-9)


def test_velocity_dependent_motion_agrees(built_default):
    """phi(x1, x2) (van der Pol): the law's velocity terms reach the compiled plant too."""
    d = DESIGNS["quadratic"]
    p = problem_for_design(Problem(Motion.vanderpol(mu=0.5, omega=1.0), mass=1.0, x1_0=2.0,
                                   x2_0=0.0, horizon=0.3, cost="reported"), d)
    ref = simulate_physical(p, d, 0.5, bandwidth=100.0, engine="reference", n_out=3, **TIGHT)
    run = simulate_physical(p, d, 0.5, bandwidth=100.0, engine="compiled", n_out=3, **TIGHT)
    assert run.J == pytest.approx(ref.J, rel=REL)
    assert run.motor_work == pytest.approx(ref.motor_work, rel=REL)


def test_batch_runs_mixed_cases_as_single_runs(built_default):
    q, c = DESIGNS["quadratic"], DESIGNS["cubic"]
    pq, pc = problem_for_design(_paper(0.3), q), problem_for_design(_paper(0.3), c)
    servos = [Servo.from_bandwidth(q, 100.0), Servo.from_bandwidth(c, 30.0),
              Servo.from_bandwidth(q, 300.0, 0.7, spring_feedforward=False)]
    b = cp.compiled_physical_batch([pq, pc, pq], [q, c, q], [-0.1167, 0.2, -0.3],
                                   servos=servos)
    assert b.feasible.all(), b.messages()
    for i, (p, d) in enumerate([(pq, q), (pc, c), (pq, q)]):
        one = simulate_physical(p, d, b.x3_0[i], servo=servos[i], engine="compiled", n_out=2)
        assert b.J[i] == one.J and b.motor_work[i] == one.motor_work
        assert b.motor_work_per_motor[i] == one.motor_work_per_motor
    threaded = cp.compiled_physical_batch([pq, pc, pq], [q, c, q], [-0.1167, 0.2, -0.3],
                                          servos=servos, threads=2)
    np.testing.assert_array_equal(threaded.motor_work, b.motor_work)


def test_lost_stiffness_stops_the_run_with_its_time(built_default):
    d = DESIGNS["quadratic"]
    p = problem_for_design(_paper(5.0), d).with_(x2_0=0.3, metric=(1.0, 0.3, 2.0))
    x3_0 = 3.7  # far above the motion: the law drives the stiffness demand to zero
    b = cp.compiled_physical_batch(p, d, [x3_0, -0.1167], bandwidth=30.0)
    assert list(b.status) == [compiled.STIFFNESS_ZERO, compiled.OK]
    t_end = b.t_end[0]
    assert 0.0 < b.final_state[7, 0] < 1e-9 and np.isinf(b.J[0])
    assert f"the plant's stiffness reached zero at t = {t_end:.6g} s" in b.messages()[0]
    # the reference runs up to that time and leaves the valid range just after it
    before = simulate_physical(p.with_(horizon=t_end - 1e-6), d, x3_0, bandwidth=30.0,
                               engine="reference", n_out=2)
    assert 0.0 < before.outputs["stiffness_demand"][-1] < 1e-4
    with pytest.raises(InfeasibleError, match="must be > 0"):
        simulate_physical(p.with_(horizon=t_end + 1e-3), d, x3_0, bandwidth=30.0,
                          engine="reference", n_out=2)
    with pytest.raises(InfeasibleError, match="left its valid range") as err:
        simulate_physical(p, d, x3_0, bandwidth=30.0, engine="compiled", n_out=2)
    assert err.value.time == t_end


def test_engine_choice(built_default, monkeypatch, tmp_path):
    d = DESIGNS["quadratic"]
    p = problem_for_design(_paper(0.2), d)
    with pytest.raises(ProblemError, match="unknown engine 'fast'"):
        simulate_physical(p, d, -0.1167, engine="fast")
    with pytest.raises(ProblemError, match="DOP853, not method='RK45'"):
        simulate_physical(p, d, -0.1167, engine="compiled", method="RK45")
    with pytest.raises(ProblemError, match="coordinates='numeric'"):
        simulate_physical(p, d, -0.1167, engine="compiled", coordinates="numeric")
    fast = simulate_physical(p, d, -0.1167, n_out=2)  # None: the compiled engine, built
    assert fast.J == simulate_physical(p, d, -0.1167, engine="compiled", n_out=2).J
    monkeypatch.setenv("VSA_EMBODY_MODELS", str(tmp_path))  # no engine there
    assert not cp.availability()[0]
    slow = simulate_physical(p, d, -0.1167, n_out=2)  # falls back to the reference
    assert slow.J == simulate_physical(p, d, -0.1167, engine="reference", n_out=2).J
    with pytest.raises(compiled.CompiledEngineUnavailable, match="not built"):
        simulate_physical(p, d, -0.1167, engine="compiled")
