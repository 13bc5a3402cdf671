"""The law's gain and the cost weights of the native FMUs: finite and >= 0.

``lambda`` / ``stabilisation`` and ``weight_equilibrium``, ``weight_stiffness``,
``weight_control`` of EmbodimentController and EmbodiedActuator, in the FMI 2.0 and the
FMI 3.0 builds: a set that breaks the rule returns an error, logs one message naming the
variable and the value, leaves the stored value unchanged and the instance usable.
"""

from __future__ import annotations

import math
import struct
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from native_helpers import Slave

WEIGHTS = ("weight_equilibrium", "weight_stiffness", "weight_control")
#: (model, variable, settable after initialisation)
CASES = [("EmbodimentController", "lambda", False),
         *(("EmbodimentController", w, False) for w in WEIGHTS),
         ("EmbodiedActuator", "stabilisation", True),
         *(("EmbodiedActuator", w, False) for w in WEIGHTS)]
BAD = (-1.0, -1e-300, -math.inf, math.inf, math.nan)


@pytest.fixture(scope="module")
def fmus(models: Path) -> dict[tuple[str, int], Path]:
    """{(model, FMI version): path} of the two models with the law, from the session's
    build (tests/conftest.py)."""
    return {(model, version): models / folder / f"{model}.fmu"
            for model in ("EmbodimentController", "EmbodiedActuator")
            for version, folder in ((2, "native"), (3, "native3"))}


class Slave3:
    """The FMI 3 counterpart of native_helpers.Slave (the calls these tests make)."""

    def __init__(self, fmu: Path, name: str) -> None:
        md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages: list[str] = []
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(fmu)),
                             modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate(logMessage=self._log)

    def _log(self, _env, _status, category, message) -> None:
        self.messages.append(f"{category.decode()}: {message.decode()}")

    def get(self, *names: str) -> list[float]:
        return list(self.fmu.getFloat64([self.vr[n] for n in names]))

    def set(self, **values: float) -> None:
        self.fmu.setFloat64([self.vr[n] for n in values], list(values.values()))

    def enter(self) -> None:
        self.fmu.enterInitializationMode(startTime=0.0)


def _instance(fmus, model: str, version: int):
    """A fresh instance in initialisation mode."""
    if version == 3:
        s = Slave3(fmus[model, 3], f"{model}3")
        s.enter()
        return s
    s = Slave(fmus[model, 2], Path(extract(str(fmus[model, 2]))), f"{model}2")
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    return s


def _refused(s, name: str, bad: float, before: float) -> None:
    s.messages.clear()
    with pytest.raises(FMICallException):
        s.set(**{name: bad})
    assert s.get(name) == [before], f"{name} changed by the refused value {bad}"
    assert len(s.messages) == 1, s.messages
    assert f"{name} = {bad:g}" in s.messages[0], s.messages[0]


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize(("model", "name", "input_"), CASES)
def test_negative_or_non_finite_values_are_refused(fmus, version, model, name, input_):
    s = _instance(fmus, model, version)
    (before,) = s.get(name)
    for bad in BAD:
        _refused(s, name, bad, before)
    s.set(**{name: 0.0})  # the bound itself is allowed
    assert s.get(name) == [0.0]
    s.set(**{name: 2.5})
    assert s.get(name) == [2.5]
    s.fmu.exitInitializationMode()  # the refusals left the instance usable
    if input_:  # an input is also checked in step mode
        _refused(s, name, -3.0, 2.5)
    s.fmu.doStep(0.0, 1e-3)
    assert all(math.isfinite(v) for v in s.get("cost", "equilibrium_rate"))
    s.fmu.terminate()
    s.fmu.freeInstance()


@pytest.mark.parametrize("version", [2, 3])
def test_a_restored_non_finite_parameter_is_refused_at_the_end_of_initialisation(fmus, version):
    """The probe after each step skips the parameters because none can be non-finite in
    step mode; a corrupt state restored during initialisation is caught when it ends."""
    s = _instance(fmus, "EmbodimentController", version)
    marker = 0.123456789  # a value whose bytes occur once in the state
    s.set(c5=marker)
    fmu = s.fmu
    if version == 3:
        get, ser, des, put = (fmu.getFMUState, fmu.serializeFMUState, fmu.deserializeFMUState,
                              fmu.setFMUState)
    else:
        get, ser, des, put = (fmu.getFMUstate, fmu.serializeFMUstate, fmu.deSerializeFMUstate,
                              fmu.setFMUstate)
    blob = bytes(ser(get()))
    packed = struct.pack("=d", marker)
    assert blob.count(packed) == 1
    put(des(blob.replace(packed, struct.pack("=d", math.nan))))
    assert math.isnan(s.get("c5")[0])
    s.messages.clear()
    with pytest.raises(FMICallException):
        fmu.exitInitializationMode()
    assert any("parameter c5 = nan is not finite" in m for m in s.messages), s.messages
