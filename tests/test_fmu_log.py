"""The bounded log of an FMU (vsa_embody/cosim/log.py): the first messages and the most
recent are kept within ``limits.fmu_log_messages`` and ``limits.fmu_log_bytes``, one entry
counts what was dropped between, and marks (``len(log)``) stay the indices of the messages
as logged.  The hostile plant that logs 1 MB per step (tests/fmus/hostile_plant.c,
``HOSTILE_FLOOD``) keeps the log within its budget in process and in a child process,
with every message logged accounted for."""

from __future__ import annotations

import dataclasses
import re
from ctypes import c_double, c_int, c_void_p

import pytest

from vsa_embody import settings
from vsa_embody.cosim.instance import FmuInstance
from vsa_embody.cosim.isolated import IsolatedFmu
from vsa_embody.cosim.log import FmuLog, dropped_entry
from vsa_embody.cosim.plant_host import MAX_MESSAGES


def texts(log: FmuLog) -> list[str]:
    return [text for _status, text in log]


def test_the_first_and_the_latest_are_kept_and_the_rest_counted() -> None:
    log = FmuLog(6, 4096)
    for i in range(10):
        log.append((1 if i == 9 else 0, f"m{i}"))
    assert len(log) == 10 and log.dropped == (4, 8)
    assert texts(log) == ["m0", "m1", "m2", "… 4 messages (8 bytes) dropped", "m7", "m8", "m9"]
    # a mark is an index as logged: what came after it, as far as it is kept
    assert log[8:] == [(0, "m8"), (1, "m9")]
    assert texts(log[2:]) == ["m2", "… 4 messages (8 bytes) dropped", "m7", "m8", "m9"]
    assert log[10:] == []
    log.clear()
    assert len(log) == 0 and not log and list(log) == []


def test_the_byte_budget_holds_and_a_long_message_is_cut() -> None:
    log = FmuLog(100, 2048)
    log.append((3, "é" * 5000))  # 10000 bytes: cut to half the budget
    [(status, text)] = log
    assert status == 3 and len(text.encode()) <= 1024
    assert text.endswith(" … (cut to 1024 of 10000 bytes)")
    for i in range(50):
        log.append((0, f"{i:03d}" + "y" * 97))  # 100 bytes each
    kept = [t for t in texts(log) if "dropped" not in t]
    assert sum(len(t.encode()) for t in kept) <= 2048
    assert kept[0] == text and kept[-1].startswith("049")
    assert log.dropped == (50 - len(kept) + 1, 100 * (50 - len(kept) + 1))


def test_messages_a_child_dropped_are_counted_where_they_fell() -> None:
    log = FmuLog(6, 4096)
    for i in range(3):
        log.append((0, f"m{i}"))
    log.note_dropped(5, 500)
    log.append((3, "err"))
    log.note_dropped(1, 7)
    log.note_dropped(2, 3)  # next to the last: one entry
    assert len(log) == 12 and log.dropped == (8, 510)
    assert log[:] == [(0, "m0"), (0, "m1"), (0, "m2"), dropped_entry(5, 500), (3, "err"),
                      dropped_entry(3, 10)]
    assert log[8:] == [(3, "err"), dropped_entry(3, 10)]
    assert log[10:] == [dropped_entry(3, 10)]
    with pytest.raises(TypeError):
        log[2:4]


def test_an_error_names_a_message_not_a_dropped_entry() -> None:
    """The tail of an error message is the FMU's last message, never the dropped entry."""
    instance = FmuInstance.__new__(FmuInstance)
    instance.messages = FmuLog(4, 4096)
    instance.messages.append((0, "started"))
    instance.messages.note_dropped(40, 400)
    assert instance.last_message(0) == ": started"
    assert instance.last_message(1) == ""
    instance.messages.append((3, "diverged"))
    assert instance.last_message(1) == ": diverged"


@pytest.fixture(scope="module")
def flood_fmu(models, c_compiler, tmp_path_factory):
    """The hostile plant that logs 100 messages of 10 kB (1 MB) per fmi2DoStep."""
    from hostile_plant import build_hostile_plants
    return build_hostile_plants(models / "native" / "VsaActuator.fmu",
                                tmp_path_factory.mktemp("flood"), c_compiler, ("flood",))["flood"]


#: The budget of the flood tests: 40 messages and 64 kB (a 10 kB message is not cut).
BUDGET = {"limits.fmu_log_messages": 40, "limits.fmu_log_bytes": 64 << 10}
STEPS, PER_STEP, MESSAGE_BYTES = 30, 100, 10240


@pytest.fixture()
def small_budget(monkeypatch) -> None:
    for name, value in BUDGET.items():
        monkeypatch.setitem(settings.REGISTRY, name,
                            dataclasses.replace(settings.REGISTRY[name], default=value))


def _flood(instance: FmuInstance) -> FmuLog:
    """STEPS steps of 1 ms of ``instance`` (from its start values); its log."""
    try:
        instance.start(1.0)
        instance.fmu.exitInitializationMode()
        step = instance.raw("fmi2DoStep")
        component = c_void_p(getattr(instance.fmu, "component", None))
        mark = len(instance.messages)
        for k in range(STEPS):
            assert step(component, c_double(k * 1e-3), c_double(1e-3), c_int(1)) == 0
        assert len(instance.messages) - mark == STEPS * PER_STEP
        return instance.messages
    finally:
        instance.close()


def _numbers(log: FmuLog) -> list[int]:
    return [int(m.group(1)) for _s, t in log if (m := re.match(r"flood (\d+) ", t))]


@pytest.mark.parametrize("where", ["in process", "child process"])
@pytest.mark.subprocess
def test_a_plant_logging_1_mb_per_step_keeps_the_log_in_budget(flood_fmu, small_budget,
                                                               where) -> None:
    isolated = where == "child process"
    log = _flood((IsolatedFmu if isolated else FmuInstance)(flood_fmu, "plant"))
    entries = list(log)
    kept = [t for _s, t in entries if t.startswith("flood ")]
    assert len(entries) <= BUDGET["limits.fmu_log_messages"] + 1
    assert sum(len(t) for t in kept) <= BUDGET["limits.fmu_log_bytes"]
    # every message logged is kept or counted as dropped
    total = STEPS * PER_STEP
    others = len(entries) - len(kept) - sum("dropped" in t for _s, t in entries)
    assert len(kept) + log.dropped[0] + others == len(log)
    # the first messages (as far as the child passed them on) and the latest are kept
    numbers = _numbers(log)
    first = PER_STEP - MAX_MESSAGES if isolated else 0
    split = next(i for i, n in enumerate(numbers) if n != first + i)
    head, tail = numbers[:split], numbers[split:]
    assert len(head) >= 3 and len(tail) >= 3, numbers
    assert tail == list(range(total - len(tail), total)), numbers
    if not isolated:
        assert all(len(t) == MESSAGE_BYTES for t in kept)
        assert log.dropped == (total - len(kept), (total - len(kept)) * MESSAGE_BYTES)
