"""EmbodimentController's ``hold_start``: the hold its law is compensated for at the first
communication step, which a master announces (our master sets its step there).

Without it the first step holds the plain law u(x), first order; in the two-FMU loop with a
periodic v that one step's O(h²) error drifts along the manifold, where nothing pulls it
back, and over the paper's 100 s it made J +20 % off at 1e-2 s (docs/disturbance.md).
"""

from __future__ import annotations

import pytest

from vsa_embody import Motion, Problem
from vsa_embody.cosim.instance import FmuInstance
from vsa_embody.cosim.wiring import controller_start_values
from vsa_embody.model import equations as eq

pytestmark = [pytest.mark.fmu, pytest.mark.native]

STATE = ("position", "velocity", "equilibrium", "stiffness")


def _first_u(models, kind: str, p: Problem, step: float) -> list[float]:
    x0 = p.initial_state(-0.1)
    inst = FmuInstance(models / kind / "EmbodimentController.fmu", "controller")
    try:
        inst.start(1.0)
        inst.set_values(controller_start_values(p, x0, step))
        inst.fmu.exitInitializationMode()
        inst.set_values(dict(zip(STATE, x0)))
        vrs = [inst.variables[n].valueReference for n in ("equilibrium_rate",
                                                          "stiffness_rate")]
        return list(inst.fmu.getReal(vrs))
    finally:
        inst.close()


@pytest.mark.parametrize("kind", ["native", "python"])
def test_the_first_step_is_held_for_the_announced_step(models, kind) -> None:
    p = Problem(Motion.duffing(), metric=(1.0, 0.3, 4.0), stabilisation=0.5)
    x0 = p.initial_state(-0.1)
    args = (p.mass, p.motion.coefficients, *p.metric, p.stabilisation, False)
    held = eq.held_control(*args, 0.01, *x0)
    plain = eq.control_law(*args, *x0)
    assert _first_u(models, kind, p, 0.01) == pytest.approx(list(held), rel=1e-13)
    assert _first_u(models, kind, p, 0.0) == pytest.approx(list(plain), rel=1e-13)
    assert abs(held[1] - plain[1]) > 1e-4 * abs(plain[1])   # the two differ
