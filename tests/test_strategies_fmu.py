"""The strategies in the EmbodiedActuator FMU: restore and limitcycle are the paper's law for
a polynomial phi(x1, x2) (``strategies.law_problem``), so the FMU with that table as its
c<i>, c<i>_<j> and that stabilisation runs them, and agrees with the library's run under
the same pulse.  Here restore goes in as phĩ's table itself, on a motion whose phĩ fits the
FMUs' c<i>_<j> (phi quadratic in x1: terms up to x1^3 x2; the Duffing's needs x1^4 x2, which
no c<i>_<j> holds); the FMUs' own restore_gain and restore_energy, which run it on any phi,
are tests/test_restore_fmu.py's.
"""

from __future__ import annotations

import numpy as np
import pytest

from vsa_embody import Motion, Problem
from vsa_embody.cosim.disturbance import fmu_disturbed
from vsa_embody.cosim.wiring import phi_parameters
from vsa_embody.errors import ProblemError
from vsa_embody.simulate.disturbance import Disturbance
from vsa_embody.simulate.strategies import law_problem, make_strategy, run_strategy

pytestmark = [pytest.mark.fmu, pytest.mark.native]


def test_restore_runs_in_the_embodied_actuator(models) -> None:
    p = Problem(Motion.polynomial([0.5, -2.0, 0.2]), mass=1.3, x1_0=-1.0, x2_0=0.0,
                metric=(1.0, 0.2, 3.0), horizon=5.0)
    d = Disturbance("pulse", 0.8, 1.0, 0.3)
    s = make_strategy("restore", p, 0.0, restore_rate=2.0)
    ref = run_strategy(s, d, n_out=51)
    lp = law_problem(s)
    assert phi_parameters(lp.motion)["c3_1"] != 0.0 and lp.stabilisation == 2.0
    run = fmu_disturbed(lp, 0.0, d, models / "native" / "EmbodiedActuator.fmu", step=0.01,
                        n_out=51)
    assert np.max(np.abs(run.x - ref.x)) < 1e-6
    assert abs(run.J - ref.J) < 1e-6 * ref.J
    assert abs(ref.energy[-1] / ref.E_d - 1) < abs(ref.energy[31] / ref.E_d - 1)  # restoring
    duffing = make_strategy("restore", Problem(Motion.duffing(), horizon=5.0), -0.11667)
    with pytest.raises(ProblemError, match="x1\\^4 x2\\^1"):
        phi_parameters(law_problem(duffing).motion)
