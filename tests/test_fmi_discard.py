"""A discarded step: where the controller FMU stands afterwards, and how a master retries.

The controller discards a step from a degenerate state (fmi2Discard / fmi3Discard): its
own prediction once it diverges (alone at h = 0.2 s), or degenerate inputs.  A discarded
step leaves the instance exactly as it was at the step's start t: the last successful time
is t, the FMU state equals the one taken before the call, and the master may set inputs
and step again from t without restoring a state, bit-identical to a run that took that
step in the first place.  The refusal depends on the state at t, not on the step size,
so a retry with the same inputs is discarded again; the FMU asks to end the simulation
meanwhile (fmi2Terminated, fmi3DoStep's terminateSimulation), which is what lets fmpy's
simulate_fmu stop at t.  Each case runs on the native FMI 2 and FMI 3 builds and on the
pythonfmu one, whose C layer (pythonfmu's) answers the last successful time the same way
and fmi2Terminated true after a discard too, but keeps it true after a later completed
step, where the native FMUs answer false again.
"""

from __future__ import annotations

from ctypes import POINTER, byref, c_bool, c_double, c_int, c_void_p

import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated
from fmpy.fmi3 import FMU3Slave

from vsa_embody.cosim.instance import FmuInstance

OK, DISCARD, ERROR = 0, 2, 3
INPUTS = ("position", "velocity", "equilibrium", "stiffness")
OUTPUTS = ("equilibrium_rate", "stiffness_rate", "residual", "cost", "cost_equilibrium",
           "cost_stiffness", "cost_control")
BUILDS = ("native", "native3", "python")


class Fmi2:
    """One FMI 2 controller instance through fmpy's FMU2Slave, stepped by the raw call."""

    def __init__(self, path, native: bool, parameters):
        self.slave = FmuInstance(path, "controller")
        self.fmu = self.slave.fmu
        self.native = native
        self.vr = {n: v.valueReference for n, v in self.slave.variables.items()}
        self._do_step = self.slave.raw("fmi2DoStep")
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.set(**parameters)
        self.fmu.exitInitializationMode()

    def get(self, *names):
        return list(self.fmu.getReal([self.vr[n] for n in names]))

    def set(self, **values):
        self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def step(self, t, h):
        return self._do_step(c_void_p(self.fmu.component), c_double(t), c_double(h), c_int(1))

    def last_successful_time(self):
        return self.fmu.getRealStatus(fmi2LastSuccessfulTime)

    def terminated(self):
        return self.fmu.getBooleanStatus(fmi2Terminated)

    def get_state(self):
        return self.fmu.getFMUstate()

    def set_state(self, state):
        self.fmu.setFMUstate(state)

    def state_bytes(self):
        state = self.fmu.getFMUstate()
        blob = bytes(self.fmu.serializeFMUstate(state))
        self.fmu.freeFMUstate(state)
        return blob


class Fmi3:
    """One FMI 3 controller instance through fmpy's FMU3Slave; fmi3DoStep is called raw,
    so that its outputs (lastSuccessfulTime, terminateSimulation) survive a discard."""

    native = True

    def __init__(self, path, parameters):
        md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                             modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName="controller")
        self.fmu.instantiate(logMessage=lambda *args: None)
        self._do_step = self.fmu.dll["fmi3DoStep"]
        self._do_step.restype = c_int
        self._do_step.argtypes = [c_void_p, c_double, c_double, c_bool, POINTER(c_bool),
                                  POINTER(c_bool), POINTER(c_bool), POINTER(c_double)]
        self._last = (None, None)
        self.fmu.enterInitializationMode(startTime=0.0)
        self.set(**parameters)
        self.fmu.exitInitializationMode()

    def get(self, *names):
        return list(self.fmu.getFloat64([self.vr[n] for n in names]))

    def set(self, **values):
        self.fmu.setFloat64([self.vr[n] for n in values], list(values.values()))

    def step(self, t, h):
        event, terminate, early, last = c_bool(), c_bool(), c_bool(), c_double()
        status = self._do_step(self.fmu.component, t, h, True, byref(event),
                               byref(terminate), byref(early), byref(last))
        assert not event.value and not early.value
        self._last = (last.value, terminate.value)
        return status

    def last_successful_time(self):
        return self._last[0]

    def terminated(self):
        return self._last[1]

    def get_state(self):
        return self.fmu.getFMUState()

    def set_state(self, state):
        self.fmu.setFMUState(state)

    def state_bytes(self):
        state = self.fmu.getFMUState()
        blob = bytes(self.fmu.serializeFMUState(state))
        self.fmu.freeFMUState(state)
        return blob


def controller(models, build, **parameters):
    """An initialised controller of one build, with parameters set before the end of
    initialisation."""
    path = models / build / "EmbodimentController.fmu"
    if build == "native3":
        return Fmi3(path, parameters)
    return Fmi2(path, build == "native", parameters)


def first_discard(c, h, limit=10_000):
    """Step the controller alone by h until it discards; the start of that step."""
    for k in range(limit):
        t = k * h
        status = c.step(t, h)
        if status == DISCARD:
            return t
        assert status == OK, (t, status)
    raise AssertionError(f"no discard in {limit} steps of {h}")


@pytest.mark.parametrize("build", BUILDS)
def test_a_discarded_step_leaves_the_instance_at_its_start(models, build):
    """Alone at h = 0.2 s the controller's prediction degenerates and a step is
    discarded: the last successful time is that step's start (not its end), the FMU
    state is the one before the call, and the instance stays there."""
    h = 0.2
    c = controller(models, build)
    t = first_discard(c, h)
    assert t > 0.0
    assert c.last_successful_time() == t
    assert c.terminated() is True
    # the same as an instance that completed the same steps and stopped at t
    c2 = controller(models, build)
    for k in range(round(t / h)):
        assert c2.step(k * h, h) == OK
    assert c.state_bytes() == c2.state_bytes()
    assert c.get(*OUTPUTS) == c2.get(*OUTPUTS)
    # a retry with the same (predicted) state is discarded again, whatever the step size
    for retry in (h, h / 8):
        assert c.step(t, retry) == DISCARD
        assert c.last_successful_time() == t
    if c.native:  # the native FMUs check the communication point: the FMU time is t
        assert c.step(t + h, h) == ERROR
        assert c.step(t, h) == DISCARD


def good_inputs(c):
    """A state the law accepts: the inputs' start values (the Duffing start)."""
    return dict(zip(INPUTS, c.get(*INPUTS), strict=True))


def run_from(c, t, h, n):
    """n steps of h from t (the controller predicting); the outputs after each."""
    rows = []
    for k in range(n):
        assert c.step(t + k * h, h) == OK
        rows.append(c.get(*OUTPUTS))
    return rows


@pytest.mark.parametrize("build", BUILDS)
@pytest.mark.parametrize("restore", [False, True], ids=["no-restore", "restore"])
def test_a_retry_from_the_step_start_equals_the_step_taken_there(models, build, restore):
    """Degenerate inputs at t discard the step; with valid inputs set again, a retry from
    t with a smaller step (without a state restore, or after restoring the state taken
    at t as a strict FMI 2 master does) is bit-identical to a run that set those inputs
    and took the smaller step at t in the first place."""
    h, n_before, n_after = 1e-3, 20, 30
    t = n_before * h

    reference = controller(models, build)
    good = good_inputs(reference)
    run_from(reference, 0.0, h, n_before)
    reference.set(**good)
    expected = run_from(reference, t, h / 2, n_after)

    c = controller(models, build)
    run_from(c, 0.0, h, n_before)
    saved = c.get_state()
    c.set(**{**good, "stiffness": 0.0})
    before = c.state_bytes()
    assert c.step(t, h) == DISCARD
    assert c.last_successful_time() == t
    assert c.state_bytes() == before
    if restore:
        c.set_state(saved)
        if build == "native":
            assert c.terminated() is False
    c.set(**good)
    assert run_from(c, t, h / 2, n_after) == expected  # bit for bit
    assert c.last_successful_time() == t + n_after * h / 2
    if c.native:
        assert c.terminated() is False


def test_fmpy_simulate_ends_at_the_discarded_step(models):
    """fmpy's simulate_fmu retries a discarded FMI 2 step unless the FMU says it has
    terminated: the native controller does, so the run ends at the last successful time
    with the rows up to it, as with the pythonfmu controller."""
    h = 0.2
    c = controller(models, "native")
    t = first_discard(c, h)
    calls = []

    def guard(time, _recorder):
        calls.append(time)
        return len(calls) < 10 * round(100.0 / h)   # a retry loop would end here

    result = simulate_fmu(str(models / "native" / "EmbodimentController.fmu"),
                          stop_time=100.0, output_interval=h, step_finished=guard)
    assert len(calls) < 10 * round(100.0 / h)
    assert result["time"][-1] == t
    # the row fmpy adds at the last successful time is the instance at t, untouched
    assert result[-1].tolist() == result[-2].tolist()


@pytest.mark.parametrize("build", BUILDS)
def test_a_discard_after_the_model_wrote_leaves_the_state_as_before(models, build):
    """Degenerate inputs before the first step make the controller fall back to its
    start values with a once-only warning, a flag it records during the step; start
    values whose law overflows then discard that step.  The instance is still the one
    before the call: the native core puts the data back."""
    c = controller(models, build, position_start=0.0, equilibrium_start=1e200,
                   stiffness_start=1e200)
    c.set(**dict.fromkeys(INPUTS, 0.0))
    before = c.state_bytes()
    assert c.step(0.0, 1e-3) == DISCARD
    assert c.last_successful_time() == 0.0
    assert c.state_bytes() == before
