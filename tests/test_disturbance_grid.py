"""The disturbed FMU run records the reference's output grid at any horizon."""

from __future__ import annotations

import numpy as np
import pytest

from vsa_embody.contract import fmu_starts
from vsa_embody.cosim.disturbance import communication_points, fmu_disturbed
from vsa_embody.errors import ProblemError
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.simulate.disturbance import Disturbance, simulate_disturbed

STARTS = fmu_starts()


@pytest.mark.parametrize("horizon", [2.0, 5.0, 10.0, 20.0, 25.01, 50.0, 100.0])
@pytest.mark.parametrize("n_out", [2, 81, 2001])
def test_the_output_points_are_the_references_and_no_step_is_longer(horizon, n_out):
    step = 0.01
    times, recorded = communication_points(horizon, step, n_out)
    np.testing.assert_array_equal(times[recorded], np.linspace(0.0, horizon, n_out))
    gaps = np.diff(times)
    assert gaps.min() > 1e-9 and gaps.max() <= step + 1e-12
    assert times[0] == 0.0 and times[-1] == horizon


@pytest.mark.parametrize("horizon", [2.0, 5.0])
def test_the_disturbed_fmu_run_agrees_at_a_horizon_off_the_step_grid(models, horizon):
    """The default 2001 output points at T = 2 and 5 s fall between the 0.01 s steps."""
    fmu = models / "native" / "EmbodiedActuator.fmu"
    p = Problem(Motion.duffing(), cost=(STARTS["w_eq"], STARTS["w_k"], STARTS["w_u"]),
                horizon=horizon)
    d = Disturbance("pulse", 1.0, 0.5, 0.1)
    ref = simulate_disturbed(p, STARTS["x3_0"], d, n_out=2001)
    run = fmu_disturbed(p, STARTS["x3_0"], d, fmu, n_out=2001)
    np.testing.assert_array_equal(run.t, ref.t)
    assert np.max(np.abs(run.x - ref.x)) < 1e-6
    assert abs(run.J - ref.J) < 1e-6


def test_a_run_of_too_many_steps_is_refused(models):
    p = Problem(Motion.duffing(), horizon=10.0)
    with pytest.raises(ProblemError, match="more than .* communication steps"):
        fmu_disturbed(p, STARTS["x3_0"], Disturbance("step", 1.0, 1.0),
                      models / "native" / "EmbodiedActuator.fmu", step=1e-9)
