"""The PhysicalActuator FMUs (pythonfmu and native) with the qbmove's exponential springs
(``exponential_springs = true``) in co-simulation against the physical plant's reference."""

from __future__ import annotations

import numpy as np
import pytest

from vsa_embody import Motion, Problem, ProblemError
from vsa_embody.app.workflow import cosimulate_physical, physical_fmu_parameters
from vsa_embody.designs import QbMove
from vsa_embody.simulate.physical import problem_for_design, simulate_physical

pytestmark = pytest.mark.fmu

D = QbMove()
KINDS = ["python", "native"]


@pytest.mark.parametrize("kind", KINDS)
def test_qbmove_fmu_reproduces_the_reference(kind, models, built_default):
    fmu = models / kind / "PhysicalActuator.fmu"
    if not fmu.is_file():
        pytest.skip(f"no {kind} PhysicalActuator built")
    p = problem_for_design(Problem(Motion.duffing(alpha=400.0, beta=-2.0, gamma=0.15),
                                   mass=0.1, x1_0=-0.1, x2_0=0.0, horizon=1.0,
                                   cost="reported"), D)
    ref = simulate_physical(p, D, -0.0117, bandwidth=100.0, n_out=201)
    res = cosimulate_physical(p, D, -0.0117, plant=fmu, models_dir=models, bandwidth=100.0)
    r = res.result
    dev = np.max(np.abs(np.interp(ref.t, r["time"], r["position"]) - ref.outputs["position"]))
    assert dev < 1e-3 * np.ptp(ref.outputs["position"])
    assert res.plant_final["motor_work"] == pytest.approx(ref.motor_work, rel=5e-3)
    # the torque on the output is the sinh law's, not k (r̄ - r)
    k, rb, x = r["stiffness"], r["equilibrium"], r["position"]
    np.testing.assert_allclose(r["force"], -(k / D.spring_rate) * np.sinh(D.spring_rate *
                                                                          (x - rb)),
                               rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("kind", KINDS)
def test_qbmove_fmu_refuses_a_stiffness_below_its_least(kind, models):
    fmu = models / kind / "PhysicalActuator.fmu"
    if not fmu.is_file():
        pytest.skip(f"no {kind} PhysicalActuator built")
    assert physical_fmu_parameters(D, bandwidth=100.0)["exponential_springs"] is True
    p = problem_for_design(Problem(Motion.duffing(alpha=400.0, beta=-2.0, gamma=0.15),
                                   mass=0.1, x1_0=-0.1, horizon=0.1), D)
    with pytest.raises(ProblemError) as info:
        cosimulate_physical(p, D, -0.0117, plant=fmu, models_dir=models, bandwidth=100.0,
                            plant_parameters={"stiffness_start": 0.03})
    message = str(info.value)
    assert "stiffness_start = 0.03" in message and "0.0341" in message, message
