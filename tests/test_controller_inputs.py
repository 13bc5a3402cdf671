"""Tolerant inputs, finite outputs: both kinds of controller through the same hostile calls.

Any input may be set to any value at any time; the outputs are never NaN or inf; a
degenerate state gives fmi2Discard at fmi2DoStep with a message naming the value and the
time; zeros at the start time (fmpy's simulate_ssp) are replaced by the start values with a
warning.
"""

from __future__ import annotations

import math
from ctypes import c_double, c_int, c_void_p

import pytest

from vsa_embody.cosim.instance import FmuInstance

INPUTS = ("position", "velocity", "equilibrium", "stiffness")
OUTPUTS = ("equilibrium_rate", "stiffness_rate", "residual", "cost")
DISCARD = 2


class Controller:
    """One controller instance through fmpy's low-level calls, with its log."""

    def __init__(self, path, tmp_path):
        self.slave = FmuInstance(path, "controller")
        self.fmu = self.slave.fmu
        self.vr = {n: v.valueReference for n, v in self.slave.variables.items()}
        self.log = self.slave.messages
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def set(self, **values):
        self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def outputs(self):
        return self.fmu.getReal([self.vr[n] for n in OUTPUTS])

    def step(self, t, h):
        """fmi2DoStep as the master calls it (FmuInstance.raw: ctypes objects only)."""
        return self.slave.raw("fmi2DoStep")(c_void_p(self.fmu.component), c_double(t),
                                            c_double(h), c_int(1))


SEQUENCES = {
    "zeros at the start": [dict.fromkeys(INPUTS, 0.0)],
    "negative stiffness": [{"stiffness": -1.0}],
    "x3 = x1": [{"position": 0.5, "equilibrium": 0.5}],
    "nan input": [{"velocity": math.nan}],
    "inf input": [{"position": math.inf}],
    "huge values": [{"position": 1e300, "velocity": -1e300, "stiffness": 1e-300}],
}


@pytest.mark.parametrize("fmus", ["native", "python"])
@pytest.mark.parametrize("name", list(SEQUENCES))
def test_hostile_sequences_keep_outputs_finite(models, tmp_path, fmus, name):
    """Before the first step: start values and a warning.  After it: fmi2Discard naming
    the time.  Never an exception on set, never a non-finite output."""
    ctrl = Controller(models / fmus / "EmbodimentController.fmu", tmp_path)
    for values in SEQUENCES[name]:
        ctrl.set(**values)                                  # never fails (no exception)
        assert all(math.isfinite(v) for v in ctrl.outputs()), ctrl.outputs()
    assert ctrl.step(0.0, 1e-3) == 0
    assert any(s == 1 and "start values" in m for s, m in ctrl.log), ctrl.log
    assert all(math.isfinite(v) for v in ctrl.outputs()) and ctrl.outputs()[0] != 0.0
    for values in SEQUENCES[name]:
        ctrl.set(**values)
        assert all(math.isfinite(v) for v in ctrl.outputs()), ctrl.outputs()
    assert ctrl.step(1e-3, 1e-3) == DISCARD
    assert any("t = 0.001" in m for s, m in ctrl.log if s >= 2), ctrl.log


@pytest.mark.parametrize("fmus", ["native", "python"])
def test_degenerate_after_the_start_is_discarded_with_value_and_time(models, tmp_path, fmus):
    ctrl = Controller(models / fmus / "EmbodimentController.fmu", tmp_path)
    assert ctrl.step(0.0, 1e-3) == 0
    ctrl.set(stiffness=0.0)
    assert all(math.isfinite(v) for v in ctrl.outputs())
    assert ctrl.step(1e-3, 1e-3) == DISCARD
    message = [m for s, m in ctrl.log if s >= 2][-1]
    assert "stiffness x4 = 0" in message and "t = 0.001" in message
    # a valid state afterwards steps again: nothing latched
    ctrl.set(stiffness=3.0)
    assert all(math.isfinite(v) for v in ctrl.outputs())


def test_restoring_a_state_keeps_its_start_time_warning_to_come(models, tmp_path):
    """A state saved before the degenerate start inputs were read still warns once after
    it is restored: the native core's check of the restored state reads the outputs
    quietly and must not use up the once-only warning."""
    ctrl = Controller(models / "native" / "EmbodimentController.fmu", tmp_path)
    ctrl.set(**dict.fromkeys(INPUTS, 0.0))
    saved = ctrl.fmu.getFMUstate()
    ctrl.fmu.setFMUstate(saved)
    before = len(ctrl.log)
    assert all(math.isfinite(v) for v in ctrl.outputs())
    warnings = [m for s, m in ctrl.log[before:] if s == 1 and "start values" in m]
    assert len(warnings) == 1, ctrl.log
    ctrl.fmu.freeFMUstate(saved)
