"""The FMU-state round trip both plant tests check (tests/test_fmus.py, test_physical_fmu.py)."""

from __future__ import annotations

from collections.abc import Callable, Sequence


def assert_state_round_trip(fmu, read: Callable[[], Sequence[float]], before: int,
                            after: int, step: float = 0.1) -> None:
    """Step ``before`` steps, save the state (and its serialised bytes), step to ``after``;
    restoring either the state or its bytes and stepping again gives the same outputs bit
    for bit.  ``read()`` returns the outputs compared; ``fmu`` is an initialised fmpy slave."""
    for k in range(before):
        fmu.doStep(k * step, step)
    saved = fmu.getFMUstate()
    blob = fmu.serializeFMUstate(saved)
    for k in range(before, after):
        fmu.doStep(k * step, step)
    at_end = list(read())
    fmu.setFMUstate(saved)
    assert list(read()) != at_end
    for k in range(before, after):
        fmu.doStep(k * step, step)
    assert list(read()) == at_end  # bit for bit
    restored = fmu.deSerializeFMUstate(blob)
    fmu.setFMUstate(restored)
    for k in range(before, after):
        fmu.doStep(k * step, step)
    assert list(read()) == at_end
    fmu.freeFMUstate(saved)
    fmu.freeFMUstate(restored)
