"""What a sweep spec, its store and its scheduler may do to the machine: the caps on the
grid and on ``--workers``, regular files only in the store, a deadline on the scheduler's
handshake, the output folder checked and locked before any cluster starts.

No test here starts a cluster: :func:`vsa_embody.app.sweep.execute.start_client` is
replaced by one that fails the test, so each check is shown to come first.
"""

from __future__ import annotations

import dataclasses
import fcntl
import json
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from cli_run import run_cli

from vsa_embody import settings as S
from vsa_embody.app.io import write_json
from vsa_embody.app.sweep import SweepStore, execute, run_sweep, spec_from_dict
from vsa_embody.app.sweep.execute import probe_scheduler
from vsa_embody.app.sweep.spec import Axis, SweepSpec
from vsa_embody.app.sweep.store import LOCK_NAME
from vsa_embody.errors import ProblemError, VsaError

BIG = 2**63 - 1  # TOML's largest integer


def _toml_spec(path: Path, axes: str, **top) -> Path:
    lines = [f"{k} = {json.dumps(v)}" for k, v in top.items()] + ["[axes]", axes]
    path.write_text("\n".join(lines) + "\n")
    return path


def _bounded(fn, seconds: float = 10.0):
    """``fn()``'s result or exception, failing the test if it takes longer than ``seconds``
    (a hang shows as a failure, not as a stuck suite)."""
    box: dict = {}

    def target() -> None:
        try:
            box["value"] = fn()
        except BaseException as exc:  # handed to the test
            box["error"] = exc

    t = threading.Thread(target=target, daemon=True)
    t0 = time.monotonic()
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"still running after {seconds} s"
    box["seconds"] = time.monotonic() - t0
    return box


def _with_setting(monkeypatch, name: str, value) -> None:
    monkeypatch.setitem(S.REGISTRY, name, dataclasses.replace(S.setting(name), default=value))


@pytest.fixture
def no_cluster(monkeypatch):
    """Starting a cluster fails the test: every refusal must come before it."""
    def start_client(*_a, **_k):
        raise AssertionError("a cluster was started")
    monkeypatch.setattr(execute, "start_client", start_client)


def _one_line_error(p, code: int, *parts: str) -> None:
    assert p.returncode == code, p.stderr
    assert p.stderr.count("\n") == 1 and "Traceback" not in p.stderr, p.stderr
    for part in parts:
        assert part in p.stderr, p.stderr


# --- the grid's point count -----------------------------------------------------------

@pytest.mark.parametrize("axes, count", [
    ({"mass": {"linspace": [1.0, 2.0, 1000]}, "gamma": {"linspace": [1.0, 3.0, 1000]}},
     1_000_000),
    ({"mass": {"linspace": [1.0, 2.0, 1_000_000_000]}}, 1_000_000_000),
    ({"mass": {"linspace": [1.0, 2.0, BIG]}}, BIG),
    ({"mass": {"geomspace": [1.0, 2.0, BIG]}, "gamma": {"logspace": [0.0, 1.0, BIG]}},
     BIG * BIG),
])
def test_a_grid_past_the_cap_is_refused_before_any_axis_is_built(monkeypatch, axes, count):
    def linspace(*_a, **_k):
        raise AssertionError("an axis was built")
    for name in ("linspace", "geomspace", "logspace"):
        monkeypatch.setattr(np, name, linspace)
    result = _bounded(lambda: spec_from_dict({"axes": axes}), 5.0)
    exc = result["error"]
    assert isinstance(exc, ProblemError), exc
    cap = S.default("limits.max_sweep_points")
    message = str(exc)
    assert f"has {count} points" in message and f"cap of {cap}" in message
    assert "limits.max_sweep_points" in message and "\n" not in message


def test_the_cap_is_the_registry_setting_and_counts_list_axes(monkeypatch):
    _with_setting(monkeypatch, "limits.max_sweep_points", 6)
    assert spec_from_dict({"axes": {"mass": [1.0, 2.0], "gamma": [1, 2, 3]}}).size == 6
    with pytest.raises(ProblemError, match=r"has 8 points \(2 x 4 over mass, gamma\)"):
        spec_from_dict({"axes": {"mass": [1.0, 2.0], "gamma": [1, 2, 3, 4]}})
    with pytest.raises(ProblemError, match="has 7 points"):
        spec_from_dict({"axes": {"mass": {"linspace": [1.0, 2.0, 7]}}})


def test_run_sweep_refuses_a_spec_built_in_code_past_the_cap(monkeypatch, tmp_path,
                                                             no_cluster):
    _with_setting(monkeypatch, "limits.max_sweep_points", 3)
    spec = SweepSpec(base={}, axes=[Axis("mass", (1.0, 2.0)), Axis("gamma", (1.0, 2.0))],
                     out=tmp_path / "out")
    with pytest.raises(ProblemError, match="has 4 points"):
        run_sweep(spec, progress=False, log=None)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("axes, count", [
    ("mass = { linspace = [1.0, 2.0, 1000] }\ngamma = { linspace = [1.0, 3.0, 1000] }",
     "1000000 points (1000 x 1000"),
    (f"mass = {{ linspace = [1.0, 2.0, {BIG}] }}", f"{BIG} points"),
])
def test_cli_grid_past_the_cap_exit_2(tmp_path, no_cluster, axes, count):
    spec = _toml_spec(tmp_path / "big.toml", axes, out=str(tmp_path / "out"))
    p = _bounded(lambda: run_cli("sweep", str(spec)), 10.0)["value"]
    _one_line_error(p, 2, count, f"cap of {S.default('limits.max_sweep_points')}")
    assert not (tmp_path / "out").exists()


# --- workers ----------------------------------------------------------------------------

def test_workers_past_the_cap_are_refused(tmp_path, no_cluster):
    cap = S.default("limits.max_workers")
    assert spec_from_dict({"axes": {"mass": [1.0]}, "workers": cap}).workers == cap
    with pytest.raises(ProblemError, match=f"workers in sweep spec is {cap + 1}, more than "
                                           f"the cap of {cap}"):
        spec_from_dict({"axes": {"mass": [1.0]}, "workers": cap + 1})
    spec = spec_from_dict({"axes": {"mass": [1.0]}, "out": str(tmp_path / "out")})
    with pytest.raises(ProblemError, match="limits.max_workers"):
        run_sweep(spec, workers=10**9, progress=False, log=None)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("workers, message", [
    ("100000", "--workers is 100000, more than the cap of"),
    ("0", "--workers must be a positive integer, got 0"),
])
def test_cli_workers_exit_2_at_once(tmp_path, no_cluster, workers, message):
    spec = _toml_spec(tmp_path / "s.toml", "mass = [1.0]", out=str(tmp_path / "out"))
    p = run_cli("sweep", str(spec), "--workers", workers)
    _one_line_error(p, 2, message)
    assert not (tmp_path / "out").exists()


# --- the store reads regular files only ------------------------------------------------

def _small_spec(out: Path):
    return spec_from_dict({"axes": {"gamma": [2.0, 3.0]}, "out": str(out)})


def _plant(points: Path, kind: str) -> Path:
    points.mkdir(parents=True, exist_ok=True)
    entry = points / "planted.json"
    if kind == "fifo":
        os.mkfifo(entry)
    elif kind == "zero":
        entry.symlink_to("/dev/zero")
    elif kind == "link":
        (points.parent / "elsewhere.json").write_text("[]")
        entry.symlink_to(points.parent / "elsewhere.json")
    else:
        entry.mkdir()
    return entry


@pytest.mark.parametrize("kind, what", [("fifo", "a FIFO"), ("zero", "a symlink"),
                                        ("link", "a symlink"), ("folder", "a folder")])
def test_a_store_entry_that_is_not_a_regular_file_is_refused_unread(tmp_path, no_cluster,
                                                                    kind, what):
    out = tmp_path / "out"
    entry = _plant(out / "points", kind)
    result = _bounded(lambda: SweepStore(out).finished(), 5.0)
    exc = result["error"]
    assert isinstance(exc, ProblemError), exc
    assert f"{str(entry)!r} is {what}, not a regular file" in str(exc)
    # a rerun is refused the same way before any cluster starts
    rerun = _bounded(lambda: run_sweep(_small_spec(out), progress=False, log=None), 5.0)
    assert isinstance(rerun["error"], ProblemError) and what in str(rerun["error"])


def test_cli_rerun_with_a_fifo_in_the_store_exit_2(tmp_path, no_cluster):
    out = tmp_path / "out"
    entry = _plant(out / "points", "fifo")
    spec = _toml_spec(tmp_path / "s.toml", "gamma = [2.0, 3.0]", out=str(out))
    p = _bounded(lambda: run_cli("sweep", str(spec)), 10.0)["value"]
    _one_line_error(p, 2, str(entry), "is a FIFO, not a regular file")


def test_points_and_tables_that_are_not_files_and_folders_are_refused(tmp_path, no_cluster):
    out = tmp_path / "out"
    out.mkdir()
    (out / "points").symlink_to("/dev")
    with pytest.raises(ProblemError, match="points' is a symlink, not a folder"):
        run_sweep(_small_spec(out), progress=False, log=None)
    (out / "points").unlink()
    os.mkfifo(out / "results.csv")
    exc = _bounded(lambda: run_sweep(_small_spec(out), progress=False, log=None), 5.0)["error"]
    assert isinstance(exc, ProblemError)
    assert "results.csv' is a FIFO, not a regular file" in str(exc)


def test_stored_regular_files_are_read_and_a_finished_grid_starts_no_cluster(tmp_path,
                                                                             no_cluster):
    out = tmp_path / "out"
    spec = _small_spec(out)
    rows = [{"index": p.index, "key": p.key, "status": "ok", "J": 1.5 + p.index}
            for p in spec.points()]
    write_json(out / "points" / "done.json", rows)
    res = run_sweep(spec, progress=False, log=None)
    assert res.skipped == 2 and res.computed == 0 and res.counts == {"ok": 2}
    assert res.table.column("J").to_pylist() == [1.5, 2.5]


def test_a_store_file_that_is_not_a_list_of_rows_is_reported(tmp_path):
    out = tmp_path / "out"
    write_json(out / "points" / "odd.json", {"key": "x"})
    with pytest.raises(VsaError, match="odd.json: not a list of rows"):
        SweepStore(out).finished()


# --- the scheduler's handshake -----------------------------------------------------------

@pytest.fixture
def server():
    """Start a loopback TCP server that accepts and then either says nothing
    (``silent``) or answers one HTTP line (``http``); yields a factory of addresses."""
    sockets: list[socket.socket] = []
    stop = threading.Event()

    def start(mode: str) -> str:
        srv = socket.socket()
        srv.bind(("127.0.0.1", 0))
        srv.listen(8)
        srv.settimeout(0.1)
        sockets.append(srv)

        def serve() -> None:
            while not stop.is_set():
                try:
                    conn, _ = srv.accept()
                except (TimeoutError, OSError):
                    continue
                sockets.append(conn)
                if mode == "http":
                    conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")

        threading.Thread(target=serve, daemon=True).start()
        return f"tcp://127.0.0.1:{srv.getsockname()[1]}"

    yield start
    stop.set()
    for s in sockets:
        s.close()


def test_a_scheduler_that_never_answers_times_out(server):
    address = server("silent")
    result = _bounded(lambda: probe_scheduler(address, timeout=0.5), 10.0)
    exc = result["error"]
    assert isinstance(exc, VsaError) and not isinstance(exc, ProblemError), exc
    assert f"{address!r} accepted the connection but did not answer the handshake within " \
           f"0.5 s" in str(exc) and "\n" not in str(exc)


def test_a_server_that_answers_http_is_not_a_scheduler(server):
    address = server("http")
    exc = _bounded(lambda: probe_scheduler(address, timeout=5.0), 10.0)["error"]
    assert isinstance(exc, VsaError), exc
    assert str(exc) == (f"the server at {address!r} is not a Dask scheduler: its answer to "
                        f"the handshake is not the Dask protocol")


def test_a_closed_port_and_a_malformed_address():
    with socket.socket() as s:  # a port that was free a moment ago: nothing listens on it
        s.bind(("127.0.0.1", 0))
        address = f"tcp://127.0.0.1:{s.getsockname()[1]}"
    result = _bounded(lambda: probe_scheduler(address, timeout=0.5), 10.0)
    assert isinstance(result["error"], VsaError)
    assert str(result["error"]).startswith(f"cannot connect to the Dask scheduler {address!r}")
    with pytest.raises(ProblemError, match="'garbage' is not a Dask address"):
        probe_scheduler("garbage", timeout=0.5)


@pytest.mark.parametrize("mode, message", [
    ("silent", "did not answer the handshake within 0.5 s"),
    ("http", "is not a Dask scheduler"),
])
def test_cli_bad_scheduler_exit_1_one_line(tmp_path, monkeypatch, server, mode, message):
    _with_setting(monkeypatch, "limits.scheduler_timeout", 0.5)
    address = server(mode)
    spec = _toml_spec(tmp_path / "s.toml", "gamma = [2.0]", out=str(tmp_path / "out"))
    p = _bounded(lambda: run_cli("sweep", str(spec), "--scheduler", address), 15.0)["value"]
    _one_line_error(p, 1, message)
    assert "MemoryError" not in p.stderr and "EiB" not in p.stderr


# --- the output folder: checked and locked before the cluster ------------------------------

@pytest.mark.parametrize("make, message", [
    (lambda t: Path("/dev/full"), "exists and is not a folder"),
    (lambda t: (t / "file").write_text("x") and t / "file", "exists and is not a folder"),
    (lambda t: (t / "file").write_text("x") and t / "file" / "sub", "is not a folder"),
    (lambda t: Path(f"/proc/{os.getpid()}/sweep-out"), "/proc"),
])
def test_a_bad_output_folder_is_refused_before_the_cluster(tmp_path, no_cluster, make,
                                                           message):
    out = make(tmp_path)
    with pytest.raises(ProblemError, match=message) as exc:
        run_sweep(_small_spec(tmp_path / "unused"), out=out, progress=False, log=None)
    assert "\n" not in str(exc.value)


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_an_unwritable_output_folder_is_refused(tmp_path, no_cluster):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(ProblemError, match="not writable"):
            run_sweep(_small_spec(ro / "out"), progress=False, log=None)
    finally:
        ro.chmod(0o700)


def test_cli_output_folder_dev_full_in_the_spec_exit_2(tmp_path, no_cluster):
    spec = _toml_spec(tmp_path / "s.toml", "gamma = [2.0]", out="/dev/full")
    _one_line_error(run_cli("sweep", str(spec)), 2, "'/dev/full' exists and is not a folder")


_HOLDER = """
import fcntl, os, sys, time
fd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT, 0o644)
fcntl.flock(fd, fcntl.LOCK_EX)
os.write(fd, f"{os.getpid()}\\n".encode())
print("locked", flush=True)
time.sleep(60)
"""


@pytest.fixture
def holder(tmp_path):
    """Another process holding the lock of ``tmp_path/out``; killed at the end."""
    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.Popen([sys.executable, "-c", _HOLDER, str(out / LOCK_NAME)],
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "locked"
    yield out, proc
    proc.kill()
    proc.wait(10)


def test_a_second_sweep_into_a_locked_folder_is_refused_at_once(holder, no_cluster):
    out, proc = holder
    result = _bounded(lambda: run_sweep(_small_spec(out), progress=False, log=None), 5.0)
    exc = result["error"]
    assert isinstance(exc, ProblemError), exc
    assert str(exc) == (f"sweep output folder {str(out)!r} is in use: another sweep (process "
                        f"{proc.pid}) holds its lock; wait for it to finish or choose another "
                        f"output folder")
    assert not (out / "points").exists()


def test_cli_second_sweep_exit_2_naming_the_folder(holder, tmp_path, no_cluster):
    out, _proc = holder
    spec = _toml_spec(tmp_path / "s.toml", "gamma = [2.0]")
    p = _bounded(lambda: run_cli("sweep", str(spec), "--out", str(out)), 10.0)["value"]
    _one_line_error(p, 2, f"sweep output folder {str(out)!r} is in use")


def test_the_lock_is_released_when_its_holder_is_killed(holder):
    out, proc = holder
    with pytest.raises(ProblemError, match="in use"):
        with SweepStore(out).lock():
            pass
    proc.send_signal(signal.SIGKILL)
    proc.wait(10)
    with SweepStore(out).lock() as path:
        assert path.read_text() == f"{os.getpid()}\n"


def _locked_elsewhere(path: Path) -> bool:
    """Whether a new open file description of ``path`` is refused the flock."""
    fd = os.open(path, os.O_RDWR)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)
    return False


def test_the_lock_is_held_through_the_run_and_may_be_nested(tmp_path, monkeypatch):
    out = tmp_path / "out"
    seen = []

    def start_client(*_a, **_k):  # where the cluster would start: the lock is held
        seen.append(_locked_elsewhere(out / LOCK_NAME))
        raise VsaError("stop here")

    monkeypatch.setattr(execute, "start_client", start_client)
    store = SweepStore(out)
    with store.lock() as path:
        with pytest.raises(VsaError, match="stop here"):
            run_sweep(_small_spec(out), progress=False, log=None)  # takes it again: nested
        assert _locked_elsewhere(path)  # the inner release kept the outer lock
    assert seen == [True]
    assert not _locked_elsewhere(path)
    assert (path.stat().st_mode & 0o777) == 0o666 & ~_umask()


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@pytest.mark.parametrize("plant, message", [
    (lambda out: os.mkfifo(out / LOCK_NAME), "lock file .* is a FIFO, not a regular file"),
    (lambda out: (out / LOCK_NAME).symlink_to("/dev/zero"),
     "lock file .* is a symlink, not a regular file"),
])
def test_a_lock_file_that_is_not_a_regular_file_is_refused(tmp_path, no_cluster, plant,
                                                           message):
    out = tmp_path / "out"
    out.mkdir()
    plant(out)
    exc = _bounded(lambda: run_sweep(_small_spec(out), progress=False, log=None), 5.0)["error"]
    assert isinstance(exc, ProblemError), exc
    assert re.search(message, str(exc)), exc


@pytest.mark.parametrize("plant, message", [
    (lambda out: (out / "plots").write_text("x"), "plots' exists and is not a folder"),
    (lambda out: (out / "plots").mkdir() or os.mkfifo(out / "plots" / "gamma.png"),
     "gamma.png' is a FIFO, not a regular file"),
])
def test_cli_plot_paths_are_checked_before_the_cluster(tmp_path, no_cluster, plant, message):
    out = tmp_path / "out"
    out.mkdir()
    plant(out)
    spec = _toml_spec(tmp_path / "s.toml", "gamma = [2.0, 3.0]", out=str(out))
    p = _bounded(lambda: run_cli("sweep", str(spec)), 10.0)["value"]
    _one_line_error(p, 2, message)
    assert not (out / "points").exists()
    with_no_plots = _bounded(lambda: run_cli("sweep", str(spec), "--no-plots"), 10.0)["value"]
    assert "a cluster was started" in with_no_plots.stderr  # --no-plots: the plots unchecked
