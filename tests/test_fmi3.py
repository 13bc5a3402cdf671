"""The FMI 3.0 builds of the native models: validation, the closed loop against FMI 2.0,
the calling sequence and the FMU state."""

from __future__ import annotations

import math

import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from vsa_embody.contract import contract, model_names

# without a C compiler the session's `models` fixture skips every test here, with the reason
#: The models with an FMI 3.0 build.
FMI3_MODELS = model_names("native", fmi=3)
STATES = ("position", "velocity", "equilibrium", "stiffness")


@pytest.fixture(scope="module")
def fmus(models):
    """{(model, version): path} of the session's FMI 2 and FMI 3 native FMUs."""
    out = {}
    for model in FMI3_MODELS:
        out[model, 3] = models / "native3" / f"{model}.fmu"
        out[model, 2] = models / "native" / f"{model}.fmu"
    return out


class Slave3:
    """One FMI 3 instance with name-based get/set and a log of its messages."""

    def __init__(self, path, name="x"):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log: list[str] = []
        self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=extract(str(path)),
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate(logMessage=self._log)

    def _log(self, env, status, category, message):
        self.log.append(message.decode())

    def get(self, *names):
        return self.fmu.getFloat64([self.vr[n] for n in names])

    def set(self, **values):
        self.fmu.setFloat64([self.vr[n] for n in values], list(values.values()))


@pytest.mark.parametrize("model", FMI3_MODELS)
def test_fmi3_fmus_validate_and_state_the_contract(fmus, model):
    path = fmus[model, 3]
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.fmiVersion == "3.0"
    c = contract(model)
    spec = {v.name: v for v in c.variables + c.derivatives()}
    # an array (elements = [...]) is one FMI 3 variable at its first element
    arrays = {}
    for v in c.variables:
        if v.array is not None:
            arrays.setdefault(v.array, []).append(v)
    for v in md.modelVariables:
        if v.name == "time":
            assert v.causality == "independent"
            continue
        if v.name in arrays:
            first = arrays[v.name][0]
            assert [int(d.start) for d in v.dimensions] == [len(arrays[v.name])]
            assert (v.valueReference, v.causality, v.unit) == (
                first.value_reference, first.causality, first.unit)
            assert first.description.endswith(": " + v.description)
            continue
        s = spec[v.name]
        assert (v.valueReference, v.causality, v.unit, v.description) == (
            s.value_reference, s.causality, s.unit, s.description)
    assert len(md.modelVariables) == (len(c.variables) + 1 + len(c.derivatives())
                                      - sum(len(e) - 1 for e in arrays.values()))


def _closed_loop(fmus, version, n=2000, h=1e-3):
    """J of the actuator-controller loop of one FMI version, stepped by hand."""
    if version == 3:
        plant, ctrl = Slave3(fmus["VsaActuator", 3], "p"), Slave3(fmus["EmbodimentController", 3])
        for s in (plant, ctrl):
            s.fmu.enterInitializationMode(startTime=0.0)
        get = {s: s.get for s in (plant, ctrl)}
        put = {s: s.set for s in (plant, ctrl)}
    else:
        from fmpy.fmi2 import FMU2Slave
        slaves = []
        for m in ("VsaActuator", "EmbodimentController"):
            md = read_model_description(str(fmus[m, 2]))
            f = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmus[m, 2])),
                          modelIdentifier=m, instanceName=m)
            f.instantiate()
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
            vr = {v.name: v.valueReference for v in md.modelVariables}
            f.vr, f.fmu = vr, f
            slaves.append(f)
        plant, ctrl = slaves
        get = {s: (lambda *names, s=s: s.getReal([s.vr[k] for k in names])) for s in slaves}
        put = {s: (lambda s=s, **kw: s.setReal([s.vr[k] for k in kw], list(kw.values())))
               for s in slaves}
    put[ctrl](**dict(zip(STATES, get[plant](*STATES), strict=True)))
    plant.fmu.exitInitializationMode()
    ctrl.fmu.exitInitializationMode()
    for i in range(n):
        put[ctrl](**dict(zip(STATES, get[plant](*STATES), strict=True)))
        u1, u2 = get[ctrl]("equilibrium_rate", "stiffness_rate")
        put[plant](equilibrium_rate=u1, stiffness_rate=u2)
        plant.fmu.doStep(i * h, h)
        ctrl.fmu.doStep(i * h, h)
    put[ctrl](**dict(zip(STATES, get[plant](*STATES), strict=True)))
    return get[ctrl]("cost")[0]


def test_fmi3_closed_loop_equals_fmi2(fmus):
    j2, j3 = _closed_loop(fmus, 2), _closed_loop(fmus, 3)
    assert j2 > 0
    assert abs(j3 - j2) <= 1e-12 * abs(j2)


def test_fmpy_simulates_every_fmi3_fmu(fmus):
    for model in FMI3_MODELS:
        res = simulate_fmu(str(fmus[model, 3]), stop_time=0.5)
        assert len(res) > 2 and all(math.isfinite(x) for x in res[-1])


def test_fmi3_calling_sequence_is_checked(fmus):
    a = Slave3(fmus["VsaActuator", 3])
    with pytest.raises(FMICallException):
        a.fmu.doStep(0.0, 1e-3)
    assert any("fmi3DoStep must not be called in state 'instantiated'" in m for m in a.log)
    with pytest.raises(FMICallException):
        a.fmu.exitInitializationMode()
    a.fmu.enterInitializationMode(startTime=0.0)
    a.fmu.exitInitializationMode()
    with pytest.raises(FMICallException):
        a.set(mass=2.0)
    assert any("fixed parameter mass cannot be set" in m for m in a.log)
    with pytest.raises(FMICallException):
        a.fmu.doStep(1.0, 1e-3)
    assert any("differs from the FMU time" in m for m in a.log)
    a.fmu.doStep(0.0, 1e-3)  # the refused calls left it usable
    assert a.fmu.getFloat64([a.vr["time"]])[0] == pytest.approx(1e-3)
    with pytest.raises(FMICallException):
        a.set(stiffness_rate=math.inf)
    with pytest.raises(FMICallException):  # now in the error state
        a.fmu.doStep(1e-3, 1e-3)
    assert any("state 'error'" in m for m in a.log)
    a.fmu.reset()
    a.fmu.enterInitializationMode(startTime=0.0)
    a.fmu.exitInitializationMode()
    a.fmu.terminate()
    a.fmu.freeInstance()


def test_fmi3_state_roundtrip(fmus):
    a = Slave3(fmus["VsaActuator", 3])
    a.fmu.enterInitializationMode(startTime=0.0)
    a.fmu.exitInitializationMode()
    a.set(equilibrium_rate=0.3, stiffness_rate=-0.2)
    a.fmu.doStep(0.0, 0.1)
    state = a.fmu.getFMUState()
    blob = a.fmu.serializeFMUState(state)
    a.fmu.doStep(0.1, 0.1)
    first = a.get(*STATES)
    a.fmu.setFMUState(a.fmu.deserializeFMUState(blob))
    a.fmu.doStep(0.1, 0.1)
    assert a.get(*STATES) == first
    a.fmu.freeFMUState(state)
    a.fmu.freeInstance()
