"""The pythonfmu controller's rule on its gain and weights.

``lambda`` and the three cost weights must be finite and >= 0, as in the native twin.  A
set that breaks the rule is logged once, naming the variable and the value, and the stored
value is kept.  pythonfmu 0.7 answers every set that does not raise with fmi2OK (a raise
would be fmi2Fatal), so the closest to the native fmi2Error is a latch: the next doStep
is fmi2Discard.
"""

from __future__ import annotations

import math

import pytest
from fmpy.fmi1 import FMICallException

from vsa_embody.cosim.instance import FmuInstance

DISCARD = 2  # fmi2Discard


@pytest.fixture()
def controller(models):
    """The pythonfmu controller in initialisation mode (the master's FmuInstance: values
    by name, its log kept in ``messages``)."""
    inst = FmuInstance(models / "python" / "EmbodimentController.fmu", "c")
    inst.start(1.0)
    yield inst
    inst.close()


def get(inst: FmuInstance, name: str) -> list[float]:
    return list(inst.fmu.getReal([inst.variables[name].valueReference]))


def texts(inst: FmuInstance) -> list[str]:
    return [text for _status, text in inst.messages]


@pytest.mark.parametrize(("name", "value"), [
    ("lambda", -1.0), ("lambda", math.nan), ("lambda", math.inf),
    ("weight_equilibrium", -0.5), ("weight_stiffness", -1e-300),
    ("weight_control", math.nan), ("weight_control", -math.inf)])
def test_negative_or_non_finite_gain_or_weight_is_refused(controller, name, value):
    before = get(controller, name)
    controller.messages.clear()
    controller.set_values({name: value})  # fmi2OK: pythonfmu 0.7 has no fmi2Error for a set
    assert len(texts(controller)) == 1, texts(controller)
    message = texts(controller)[0]
    assert f"{name} = {value}" in message and ">= 0" in message, message
    assert get(controller, name) == before  # the stored value is kept
    controller.fmu.exitInitializationMode()
    with pytest.raises(FMICallException) as exc:
        controller.fmu.doStep(0.0, 1e-3)
    assert exc.value.status == DISCARD


@pytest.mark.parametrize(("name", "value"), [("lambda", 2.5), ("lambda", 0.0),
                                             ("weight_control", 0.0),
                                             ("weight_equilibrium", 1e3)])
def test_finite_non_negative_gain_or_weight_is_taken(controller, name, value):
    controller.messages.clear()
    controller.set_values({name: value})
    assert get(controller, name) == [value] and not controller.messages
    controller.fmu.exitInitializationMode()
    controller.fmu.doStep(0.0, 1e-3)  # raises if refused
