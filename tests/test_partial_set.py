"""A set with one valid and one refused value reference returns an error and changes
nothing: the native FMI 2 and FMI 3 layers and the pythonfmu GuardedSlave."""

from __future__ import annotations

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave

from vsa_embody.cosim.instance import FmuInstance

BAD_VR = 99_999


@pytest.mark.parametrize(("kind", "bad"), [("native", "reference"), ("native", "value"),
                                         ("python", "reference")])
def test_a_partial_fmi2_set_changes_nothing(models, kind, bad):
    fmu = FmuInstance(models / kind / "VsaActuator.fmu", "plant")
    try:
        fmu.start(1.0)
        vr = fmu.variables["mass"].valueReference
        before = fmu.get_real("mass")
        # a refused value: a NaN start (the native FMUs check it at once); a refused
        # reference: one the FMU has not
        second, value = ((BAD_VR, 1.0) if bad == "reference"
                         else (fmu.variables["position_start"].valueReference, float("nan")))
        try:
            fmu.fmu.setReal([vr, second], [before + 1.0, value])
            refused = False
        except FMICallException:
            refused = True
        # the native FMUs return fmi2Error; GuardedSlave logs the error and latches it
        assert refused or fmu.errors_since(0), fmu.messages
        assert fmu.get_real("mass") == before
    finally:
        fmu.close()


def test_a_partial_fmi3_set_changes_nothing(models):
    path = models / "native3" / "VsaActuator.fmu"
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
    slave.instantiate()
    try:
        slave.enterInitializationMode()
        before = slave.getFloat64([vr["mass"]])[0]
        with pytest.raises(FMICallException):
            slave.setFloat64([vr["mass"], BAD_VR], [before + 1.0, 1.0])
        assert slave.getFloat64([vr["mass"]])[0] == before
    finally:
        slave.freeInstance()
