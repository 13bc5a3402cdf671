"""The pythonfmu glue's state machine and no-raise guard (fmu_src/python/vsa_fmu_common.py),
without pythonfmu's C layer: what a bad call does to an instance, and SIGINT is not
swallowed."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest
from pythonfmu import Fmi2Causality, Fmi2Variability, Real

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fmu_src" / "python"))
import vsa_fmu_common as common  # noqa: E402


class Toy(common.GuardedSlave):
    """One fixed parameter, one input, one output; its step raises on demand."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.k, self.u, self._error, self.raise_ = 1.0, 0.0, "", None
        self.register_variable(Real("k", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output,
                                    getter=lambda: self.k * self.u))
        self.guard_variables()

    def step(self, current_time, step_size):
        if self.raise_ is not None:
            raise self.raise_
        why = common.step_refusal(self, current_time, step_size, {"u": self.u})
        return common.fail(self, why) if why else True


@pytest.fixture()
def toy():
    return Toy(instance_name="toy")


def ready(slave):
    slave.setup_experiment(0.0, None, None)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()


def test_step_needs_initialisation_and_stops_after_terminate(toy):
    assert toy.do_step(0.0, 0.1) is False
    toy = Toy(instance_name="t2")
    ready(toy)
    assert toy.do_step(0.0, 0.1) is True
    toy.terminate()
    assert toy.do_step(0.1, 0.1) is False


def test_unknown_reference_and_late_fixed_parameter_latch(toy):
    ready(toy)
    assert math.isnan(toy.get_real([99])[0])
    assert toy.do_step(0.0, 0.1) is False
    toy = Toy(instance_name="t2")
    ready(toy)
    toy.set_real([0], [5.0])  # k is fixed: refused after initialisation
    assert toy.k == 1.0 and toy.do_step(0.0, 0.1) is False


def test_foreign_and_corrupt_states_are_refused(toy):
    ready(toy)
    toy.set_real([1], [2.0])
    state = toy._get_fmu_state()
    other = Toy(instance_name="other")
    ready(other)
    other._set_fmu_state({"u": 7.0})  # not a state of this FMU (no tag)
    assert other.u == 0.0 and other.do_step(0.0, 0.1) is False
    assert Toy._fmu_state_from_bytes(b"\xff garbage")["_invalid"]
    fresh = Toy(instance_name="fresh")
    fresh._set_fmu_state(state)
    assert fresh.u == 2.0 and fresh._phase == common.STEP_COMPLETE


def test_exceptions_never_escape(toy):
    ready(toy)
    toy.raise_ = ZeroDivisionError("boom")
    assert toy.do_step(0.0, 0.1) is False
    assert "boom" in toy._error


def test_sigint_is_logged_for_the_master_not_swallowed(toy):
    from vsa_embody.cosim.instance import SIGINT_MESSAGE
    logged = []
    toy.log = lambda msg, status=None, **_: logged.append(msg)
    ready(toy)
    toy.raise_ = KeyboardInterrupt()
    assert toy.do_step(0.0, 0.1) is False  # the FMI call itself returns normally
    assert logged[-1].endswith(SIGINT_MESSAGE)
    toy.raise_ = None
    assert toy.do_step(0.1, 0.1) is False  # latched until a reset


def test_a_model_that_overrides_an_entry_point_is_refused():
    """The guard owns what pythonfmu calls: a model implements the hook instead."""
    with pytest.raises(TypeError, match="Bypass overrides do_step, which GuardedSlave "
                                        "guards: implement step"):
        class Bypass(common.GuardedSlave):
            def do_step(self, current_time, step_size):
                return True
    with pytest.raises(TypeError, match="overrides get_real"):
        class Reader(common.GuardedSlave):
            def get_real(self, vrs):
                return []


def test_a_model_without_a_step_cannot_be_instantiated():
    class Stepless(common.GuardedSlave):
        pass
    with pytest.raises(TypeError, match="step"):
        Stepless(instance_name="stepless")
