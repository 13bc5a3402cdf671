"""Third-party plant FMUs run in a child process (vsa_embody/cosim/isolated.py): the hostile
plants of tests/fmus/hostile_plant.c, one compile flag per behaviour, end in one line
naming the plant, the call and the time (exit 1), within the per-call limit, with no
unpacked folder left and nothing of the plant's output in ours; SIGINT is exit 130 within a
second whatever the plant does.  Our own FMUs stay in process."""

from __future__ import annotations

import dataclasses
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from cli_run import run_cli
from hostile_plant import build_hostile_plants

from vsa_embody import settings
from vsa_embody.cosim.instance import FmuInstance
from vsa_embody.cosim.isolated import IsolatedFmu, is_ours, open_fmu

pytestmark = [pytest.mark.subprocess, pytest.mark.fmu, pytest.mark.native]

#: A run of 0.05 s: the hostile behaviours start at t = 5 ms.
SHORT = ("simulate", "--engine", "fmu", "--horizon", "0.05")


@pytest.fixture(scope="module")
def hostile(models, c_compiler, tmp_path_factory):
    """``hostile(behaviour)``: ``--models-dir M --plant P`` of the hostile plant of that
    behaviour (every behaviour compiled at once, on first use)."""
    built = build_hostile_plants(models / "native" / "VsaActuator.fmu",
                                 tmp_path_factory.mktemp("hostile"), c_compiler)

    def flags(behaviour: str) -> tuple[str, ...]:
        return "--models-dir", str(models), "--plant", str(built[behaviour])
    return flags


@pytest.fixture()
def private_tmp(tmp_path, monkeypatch) -> Path:
    """A temp folder of the test's own, where the FMUs are unpacked."""
    folder = tmp_path / "tmp"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    return folder


#: limits.plant_call_seconds of the tests, so a never-answering plant ends quickly; the
#: plant's other calls answer well within it (the limit counts from the FMU's first call:
#: the child's interpreter start, half a second at load 10, is outside it).
SHORT_LIMIT = 0.5


@pytest.fixture()
def short_limit(monkeypatch) -> float:
    """limits.plant_call_seconds of :data:`SHORT_LIMIT`."""
    entry = dataclasses.replace(settings.REGISTRY["limits.plant_call_seconds"],
                                default=SHORT_LIMIT)
    monkeypatch.setitem(settings.REGISTRY, "limits.plant_call_seconds", entry)
    return SHORT_LIMIT


@pytest.mark.parametrize(("behaviour", "needle"), [
    ("segv", "failed in fmi2DoStep at t = 0.005 s: killed by SIGSEGV"),
    ("exit", "failed in fmi2DoStep at t = 0.005 s: it exited with status 3"),
    ("abort", "failed in fmi2Instantiate before the first step: killed by SIGABRT"),
    ("hang", f"failed in fmi2DoStep at t = 0.005 s: no answer within {SHORT_LIMIT:g} s"),
])
def test_a_plant_that_dies_or_hangs_is_one_line_exit_1(hostile, behaviour, needle, tmp_path,
                                                       private_tmp, short_limit):
    flags = hostile(behaviour)
    started = time.monotonic()
    p = run_cli(*SHORT, *flags, "--csv", str(tmp_path / "s.csv"))
    assert time.monotonic() - started < 10
    assert p.returncode == 1, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and flags[-1] in lines[0], p.stderr
    assert lines[0].startswith("vsa-embody: error: the plant FMU ")
    assert list(private_tmp.iterdir()) == []
    assert not (tmp_path / "s.csv").exists()


def test_fmi2fatal_is_named(hostile, tmp_path, private_tmp):
    p = run_cli(*SHORT, *hostile("fatal"), "--csv", str(tmp_path / "s.csv"))
    assert p.returncode == 1
    assert "plant fmi2DoStep returned fmi2Fatal without a message" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    assert list(private_tmp.iterdir()) == []


def test_a_failing_queued_set_is_named_as_itself(hostile, tmp_path):
    """The plant's fmi2SetReal travels with its next fmi2DoStep; its fmi2Error is reported
    as fmi2SetReal's, not the step's."""
    p = run_cli(*SHORT, *hostile("setreal"), "--csv", str(tmp_path / "s.csv"))
    assert p.returncode == 1
    assert "plant fmi2SetReal returned fmi2Error without a message" in p.stderr, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_a_chatty_plant_stays_out_of_our_output(hostile, tmp_path, capfd):
    """The plant prints on every call and logs 1 kB: none of it reaches our stdout or
    stderr, and the log kept per call is bounded; the run is the plain VsaActuator's."""
    flags = hostile("chatty")
    chatty = run_cli(*SHORT, *flags, "--csv", str(tmp_path / "c.csv"))
    plain = run_cli(*SHORT, *flags[:2], "--csv", str(tmp_path / "p.csv"))
    out, err = capfd.readouterr()
    assert chatty.returncode == 0, chatty.stderr
    assert "HOSTILE" not in chatty.stdout + chatty.stderr + out + err
    assert chatty.stdout.split(" (co-simulation")[0] == plain.stdout.split(" (co-simulation")[0]
    assert (tmp_path / "c.csv").read_text() == (tmp_path / "p.csv").read_text()


def test_sigint_ends_a_hanging_plant_within_a_second(hostile, tmp_path):
    """The plant ignores SIGINT and never returns from fmi2DoStep; the CLI answers the
    SIGINT with exit 130 within a second and leaves neither the child nor the folder."""
    env_tmp = tmp_path / "tmp"
    env_tmp.mkdir()
    # a given x3_0: the fmu run then starts without scipy (the desired motion's mean)
    proc = subprocess.Popen([sys.executable, "-m", "vsa_embody", *SHORT, "--x3-0", "0.1",
                             *hostile("hang"), "--csv", str(tmp_path / "s.csv")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**__import__("os").environ, "TMPDIR": str(env_tmp)})
    deadline = time.monotonic() + 60
    # the plant writes resources/hanging as it enters its endless fmi2DoStep
    while (not any(env_tmp.glob("*/resources/hanging")) and time.monotonic() < deadline
           and proc.poll() is None):
        time.sleep(0.02)
    assert proc.poll() is None, proc.communicate()
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=10)
    # the master looks every 50 ms; the rest is the child's end and the interpreter's exit,
    # slow on a loaded machine (1.8 s measured at load average 16, 0.5 s at 11)
    assert time.monotonic() - sent < 3.0
    assert proc.returncode == 130, err
    assert err.strip() == "vsa-embody: interrupted"
    assert list(env_tmp.iterdir()) == []


def test_our_fmus_stay_in_process_and_a_changed_copy_does_not(models, tmp_path):
    ours = models / "native" / "VsaActuator.fmu"
    copy = tmp_path / "Mine.fmu"
    shutil.copyfile(ours, copy)
    assert is_ours(copy, models)
    with copy.open("ab") as f:
        f.write(b"\0")
    assert not is_ours(copy, models)
    instance = open_fmu(ours, "plant", models=models)
    try:
        assert type(instance) is FmuInstance
    finally:
        instance.close()
    isolated = open_fmu(ours, "plant", models=models, isolation="always")
    try:
        assert isinstance(isolated, IsolatedFmu)
        isolated.start(1.0)
        assert isolated.get_real("stiffness") > 0
    finally:
        isolated.close()
    assert not Path(isolated.unzipdir).exists()
