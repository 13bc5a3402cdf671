"""Bad input to the CLI and the library: one-line errors, no traceback, no rename over
something that is not a regular file, bounded runs, finite results."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest
from cli_run import run_cli

from vsa_embody.app.io import write_text
from vsa_embody.errors import InfeasibleError, ProblemError
from vsa_embody.model.problem import Motion, Problem, metric_condition
from vsa_embody.simulate.reference import simulate

SHORT = ["--horizon", "2", "--engine", "reference"]


def cli(*args: str) -> tuple[int, str]:
    """Run the CLI in-process (tests/cli_run.py); return (exit status, stderr)."""
    p = run_cli(*args)
    assert "Traceback" not in p.stderr
    return p.returncode, p.stderr


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "vsa_embody", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=120)


# -- output paths ------------------------------------------------------------------------
@pytest.fixture()
def device(tmp_path) -> Path:
    """A character device like /dev/null, made in a temporary folder (needs root)."""
    node = tmp_path / "nul"
    try:
        os.mknod(node, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except PermissionError:
        pytest.skip("mknod needs root")
    return node


def test_device_is_written_through_not_replaced(device):
    rc, err = cli("simulate", *SHORT, "--n-out", "5", "--csv", str(device))
    assert rc == 0, err
    assert stat.S_ISCHR(os.stat(device).st_mode)


def test_fifo_without_reader_is_one_line_error(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(ProblemError, match="no reader"):
        write_text(fifo, "x")
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_symlink_is_followed_and_kept(tmp_path):
    real = tmp_path / "real.txt"
    real.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(real)
    write_text(link, "new")
    assert link.is_symlink() and real.read_text() == "new"


@pytest.mark.parametrize("case", ["dir", "under-file", "too-long", "dangling", "empty"])
def test_bad_output_paths_fail_up_front(tmp_path, case):
    (tmp_path / "file").write_text("x")
    (tmp_path / "folder").mkdir()
    (tmp_path / "dangling").symlink_to(tmp_path / "missing" / "x")
    path = {"dir": tmp_path / "folder", "under-file": tmp_path / "file" / "x.csv",
            "too-long": tmp_path / ("a" * 300 + ".csv"), "dangling": tmp_path / "dangling",
            "empty": ""}[case]
    before = sorted(p.name for p in tmp_path.iterdir())
    for flag in ("--csv", "--plot"):
        rc, err = cli("simulate", *SHORT, "--n-out", "5", flag, str(path),
                      *(["--csv", str(tmp_path / "ok.csv")] if flag == "--plot" else []))
        assert rc == 2 and err.count("\n") == 1 and "error" in err, err
    rc, err = cli("optimize", *SHORT, "--out", str(path))
    assert rc == 2 and err.count("\n") == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert (tmp_path / "folder").is_dir()


def test_out_folder_that_is_a_file_fails_before_the_run(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    for command in (["reproduce", "--no-problem1", "--horizon", "2"], ["bound", *SHORT]):
        rc, err = cli(*command, "--out", str(f))
        assert rc == 2 and "not a folder" in err, err
    assert f.read_text() == "x"


def test_unwritable_folder(tmp_path, monkeypatch):
    # root passes permission bits, so deny access the way a read-only folder would
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: False if Path(p) == tmp_path
                        else real_access(p, mode))
    rc, err = cli("simulate", *SHORT, "--csv", str(tmp_path / "x.csv"))
    assert rc == 2 and "not writable" in err


def test_same_file_twice_is_usage_error(tmp_path):
    rc, err = cli("simulate", *SHORT, "--csv", str(tmp_path / "x.png"),
                  "--plot", str(tmp_path / "x.png"))
    assert rc == 2 and "same file" in err
    rc, err = cli("simulate", *SHORT, "--plot", str(tmp_path / "x.xyz"))
    assert rc == 2 and "unknown format" in err


# -- no silent wrong results -------------------------------------------------------------
def test_step_not_below_horizon_is_error():
    rc, err = cli("optimize", "--horizon", "2", "--engine", "fmu", "--step", "2")
    assert rc == 2 and "steps in the horizon" in err
    rc, err = cli("simulate", "--horizon", "2", "--engine", "fmu", "--max-step",
                  "1e-300")
    assert rc == 2 and "max_step" in err


def test_design_with_non_finite_output_is_error():
    for args in (["antagonistic-quadratic", "--param", "motor_inertia=1e308",
                  "spring_constant=1e308"], ["antagonistic-cubic", "--stiffness", "1e308"]):
        rc, err = cli("design", *args)
        assert rc == 1 and err.count("\n") == 1 and "internal error" not in err, err


def test_overflowing_stiffness_names_the_cause():
    with pytest.raises(ProblemError, match="overflows"):
        Problem(Motion.duffing(), mass=1e308).stiffness_on_manifold(0.0)


# -- no hangs ----------------------------------------------------------------------------
def test_ill_conditioned_inputs_rejected_up_front():
    assert metric_condition(1, 0, 4) == pytest.approx(4.0)
    with pytest.raises(ProblemError, match="ill-conditioned"):
        Problem(Motion.duffing(), metric=(1.0, 0.99999999999, 1.0))
    with pytest.raises(ProblemError, match="stabilisation"):
        Problem(Motion.duffing(), stabilisation=1e12)
    with pytest.raises(ProblemError, match="horizon"):
        Problem(Motion.duffing(), horizon=1e300)


def test_reference_integrator_is_bounded():
    p = Problem(Motion.duffing(), horizon=5.0)
    with pytest.raises(ProblemError, match="max_rhs = 50"):
        simulate(p, -0.1, max_rhs=50)
    with pytest.raises(ProblemError, match="max_seconds"):
        simulate(p, -0.1, max_seconds=0.0, rtol=1e-12, atol=1e-14)


def test_endless_scenario_input_is_refused(tmp_path):
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    rc, err = cli("simulate", *SHORT, "--scenario", str(fifo))
    assert rc == 2 and "not a regular file" in err
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * (2 << 20))
    rc, err = cli("simulate", *SHORT, "--scenario", str(big))
    assert rc == 2 and "larger than" in err


# -- no tracebacks: one-line messages ----------------------------------------------------
def test_raw_exceptions_are_one_line(tmp_path):
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 100000 + "]" * 100000)
    cases = [["simulate", *SHORT, "--n-out", "1"],
             ["optimize", *SHORT, "--method", "scan", "--points", "1000000000"],
             ["simulate", *SHORT, "--scenario", str(deep)],
             ["simulate", *SHORT, "--mass", "1e308", "--x3-0", "0"]]
    for args in cases:
        rc, err = cli(*args)
        assert rc in (1, 2) and err.count("\n") == 1, (args, err)
        assert "RuntimeWarning" not in err


def test_negative_scientific_notation_is_a_number(tmp_path):
    rc, err = cli("simulate", *SHORT, "--n-out", "5", "--x1-0", "-2e0",
                  "--csv", str(tmp_path / "a.csv"))
    assert rc == 0, err


def test_conflicting_and_ignored_inputs(tmp_path):
    rc, err = cli("simulate", *SHORT, "--motion", "harmonic", "--coefficients", "1", "2")
    assert rc == 2 and "contradict" in err
    rc, err = cli("simulate", *SHORT, "--omega", "2")
    assert rc == 2 and "omega" in err
    rc, err = cli("optimize", *SHORT, "--method", "linesearch", "--points", "5")
    assert rc == 2 and "--points" in err
    sc = tmp_path / "s.toml"
    sc.write_text("method = 'scan'\nn_out = 11\n")
    rc, err = cli("simulate", *SHORT, "--n-out", "5", "--scenario", str(sc),
                  "--csv", str(tmp_path / "a.csv"))
    assert rc == 0 and "warning" in err and "method" in err


def test_linesearch_reports_the_real_cause(monkeypatch):
    from vsa_embody.search.methods import linesearch
    from vsa_embody.simulate import reference
    p = Problem(Motion.duffing(), horizon=2.0)
    with pytest.raises(ProblemError, match="max_rhs = 10"):
        linesearch(p, engine="reference", max_rhs=10)

    def failing(*_a, **_k):
        raise InfeasibleError("closed loop hit a singular control (overflow)")

    monkeypatch.setattr(reference, "simulate", failing)
    with pytest.raises(InfeasibleError, match="singular control") as info:
        linesearch(p, engine="reference")
    assert "stiffness reaches zero" not in str(info.value)


@pytest.mark.subprocess
def test_cli_subprocess_never_prints_a_traceback(tmp_path):
    p = run("simulate", *SHORT, "--csv", str(tmp_path))
    assert p.returncode == 2 and "Traceback" not in p.stderr and "directory" in p.stderr
