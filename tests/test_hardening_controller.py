"""The pythonfmu controller's rule on its gain and weights (issue 11, item 3).

``lambda`` and the three cost weights must be finite and >= 0, as in the native twin.  A
set that breaks the rule is logged once, naming the variable and the value, and the stored
value is kept.  pythonfmu 0.7 answers every set that does not raise with fmi2OK (a raise
would be fmi2Fatal), so the closest to the native fmi2Error is a latch: the next doStep
is fmi2Discard.
"""

from __future__ import annotations

import math

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    defaultCallbacks,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

DISCARD = 2  # fmi2Discard


class Slave:
    """One FMU instance through fmpy, value references by name, its log kept."""

    def __init__(self, fmu, unzipdir: str, name: str) -> None:
        md = read_model_description(fmu)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages: list[str] = []
        self._logger = fmi2CallbackLoggerTYPE(self._log)  # alive as long as the instance
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self.callbacks.freeMemory = defaultCallbacks.freeMemory
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, instanceName=name,
                             modelIdentifier=md.coSimulation.modelIdentifier)
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=True)

    def _log(self, _env, _name, _status, _category, message) -> None:
        self.messages.append(message.decode())

    def get(self, *names: str) -> list[float]:
        return list(self.fmu.getReal([self.vr[n] for n in names]))

    def set(self, **values: float) -> None:
        self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def free(self) -> None:
        self.fmu.freeInstance()


@pytest.fixture()
def controller(models, tmp_path):
    path = models / "python" / "EmbodimentController.fmu"
    slave = Slave(path, extract(str(path), str(tmp_path / "unzip")), "c")
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    yield slave
    slave.free()


@pytest.mark.parametrize(("name", "value"), [
    ("lambda", -1.0), ("lambda", math.nan), ("lambda", math.inf),
    ("weight_equilibrium", -0.5), ("weight_stiffness", -1e-300),
    ("weight_control", math.nan), ("weight_control", -math.inf)])
def test_negative_or_non_finite_gain_or_weight_is_refused(controller, name, value):
    before = controller.get(name)
    controller.messages.clear()
    controller.set(**{name: value})  # fmi2OK: pythonfmu 0.7 has no fmi2Error for a set
    assert len(controller.messages) == 1, controller.messages
    message = controller.messages[0]
    assert f"{name} = {value}" in message and ">= 0" in message, message
    assert controller.get(name) == before  # the stored value is kept
    controller.fmu.exitInitializationMode()
    with pytest.raises(FMICallException) as exc:
        controller.fmu.doStep(0.0, 1e-3)
    assert exc.value.status == DISCARD


@pytest.mark.parametrize(("name", "value"), [("lambda", 2.5), ("lambda", 0.0),
                                             ("weight_control", 0.0),
                                             ("weight_equilibrium", 1e3)])
def test_finite_non_negative_gain_or_weight_is_taken(controller, name, value):
    controller.messages.clear()
    controller.set(**{name: value})
    assert controller.get(name) == [value] and not controller.messages
    controller.fmu.exitInitializationMode()
    controller.fmu.doStep(0.0, 1e-3)  # raises if refused
