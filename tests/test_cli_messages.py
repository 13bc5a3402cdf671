"""Messages: every usage error is one line; help and version fail on a full stdout; the
progress heartbeat comes on a crawling run; outputs get the umask's mode or keep theirs."""

from __future__ import annotations

import os
import stat
import subprocess
import sys

import pytest
from cli_run import run_cli

from vsa_embody.app.io import write_csv, write_json
from vsa_embody.atomic import output_mode


@pytest.mark.parametrize("args", [
    ("simulate", "--bogus"), ("simulate", "--n-out"), ("nosuch",), (),
    ("simulate", "--engine", "bad"), ("optimize", "--max-iter", "x"),
    ("sweep",), ("simulate", "--metric"),
])
def test_a_usage_error_is_one_line(args):
    p = run_cli(*args)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and ": error: " in lines[0] and "--help)" in lines[0], p.stderr


@pytest.mark.parametrize(("args", "needle"), [
    (("simulate", "--disturbance", "pulse:1:0.5:1e-300"), "ends where it starts"),
])
def test_a_case_that_was_an_internal_error_is_a_usage_error(args, needle, tmp_path):
    p = run_cli(*args, "--csv", str(tmp_path / "x.csv"))
    assert p.returncode == 2 and needle in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


@pytest.mark.subprocess
@pytest.mark.parametrize("flag", ["--version", "--help"])
def test_help_and_version_on_a_full_stdout_fail(flag):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    with open("/dev/full", "w") as full:
        p = subprocess.run([sys.executable, "-m", "vsa_embody", flag], stdout=full,
                           stderr=subprocess.PIPE, text=True, timeout=60)
    assert p.returncode == 1
    assert p.stderr.strip() == "vsa-embody: error: cannot write to stdout: No space left on device"


def test_the_heartbeat_comes_on_a_crawling_run(monkeypatch, capsys):
    """t creeps within one tenth of the horizon: a line every stall period all the same."""
    from vsa_embody.app import progress
    clock = [0.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock[0])
    report = progress.RunProgress(100.0, "rhs evaluations", "caps")
    for k in range(1, 200):
        clock[0] = 5.0 * k          # 5 s wall per call
        report(1.0 + 1e-3 * k, k, clock[0])
    lines = capsys.readouterr().err.splitlines()
    # 995 s in all: one line per 30 s stall period, none of them a tenth's
    assert len(lines) == 995 // 30 and all("(slow)" in line for line in lines)


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_a_new_output_follows_the_umask(tmp_path, umask):
    old = os.umask(umask)
    try:
        assert output_mode(tmp_path / "new.csv") == 0o666 & ~umask
        write_csv(tmp_path / "t.csv", {"time": [0.0, 1.0]})
        write_json(tmp_path / "t.json", {"a": 1})
    finally:
        os.umask(old)
    for name in ("t.csv", "t.json"):
        assert stat.S_IMODE(os.stat(tmp_path / name).st_mode) == 0o666 & ~umask


def test_a_replaced_output_keeps_its_mode(tmp_path):
    target = tmp_path / "t.csv"
    target.write_text("old\n")
    os.chmod(target, 0o640)
    write_csv(target, {"time": [0.0]})
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o640
    assert target.read_text().startswith("time")
