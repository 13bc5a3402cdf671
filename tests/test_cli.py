"""The command line end to end, as a user runs it.

Each case runs :func:`vsa_embody.app.cli.main` in this process, as the entry point calls it:
the same arguments, exit status, stdout and stderr, without starting an interpreter and
importing numpy and scipy again for every case.  The entry points themselves (``python -m
vsa_embody`` and the ``vsa-embody`` script, in a subprocess) are
:func:`test_the_entry_points_run_a_command` here and tests/test_cli_process.py.
"""

from __future__ import annotations

import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from cli_run import run_cli


def run(*args: str) -> subprocess.CompletedProcess:
    """``vsa-embody args`` in this process (tests/cli_run.py)."""
    return run_cli(*args)


@pytest.fixture(autouse=True)
def _in_a_scratch_folder(tmp_path, monkeypatch):
    """Run every case where a user's default output (``simulation.csv``, ``results/``) can
    land without touching the checkout."""
    monkeypatch.chdir(tmp_path)


@pytest.mark.subprocess
@pytest.mark.parametrize("entry", ["module", "script"])
def test_the_entry_points_run_a_command(entry, tmp_path):
    """A real process, as a shell starts it: the answer on stdout, a bad value as one line
    and exit status 2 on stderr."""
    script = Path(sys.executable).with_name("vsa-embody")
    if entry == "script" and not script.is_file():
        pytest.skip(f"no console script next to {sys.executable}")
    command = [sys.executable, "-m", "vsa_embody"] if entry == "module" else [str(script)]
    p = subprocess.run([*command, "simulate", "--x3-0", "-0.1", "--horizon", "1", "--n-out",
                        "3"], capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert p.returncode == 0 and "J (reported) =" in p.stdout, p.stderr
    p = subprocess.run([*command, "optimize", "--mass", "0"], capture_output=True, text=True,
                       cwd=tmp_path, timeout=120)
    assert p.returncode == 2 and p.stderr.strip().endswith("mass m must be > 0, got 0.0")
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr


def test_optimize_json_keys(built_default):
    p = run("optimize", "--method", "scan", "--points", "41", "--refine", "1", "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    for key in ("x3_0", "x4_0", "J", "method", "cost", "fixed_stiffness", "evaluations"):
        assert key in d
    assert d["method"] == "scan" and d["cost"] == "reported" and d["fixed_stiffness"] is False
    assert abs(d["J"] - 141.316) / 141.316 < 5e-3


def test_optimize_from_toml_scenario_with_flag_override(tmp_path):
    f = tmp_path / "harmonic.toml"
    f.write_text('motion = "harmonic"\nomega = 2.0\nmass = 0.5\nx1_0 = 1.0\nhorizon = 10.0\n'
                 'cost = "eq13"\nmethod = "minimize"\ngrid_points = 11\n')
    p = run("optimize", "--scenario", str(f), "--engine", "batch", "--json", "--out",
            str(tmp_path / "res.json"))
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["method"] == "minimize" and d["cost"] == "eq13"
    assert abs(d["x3_0"]) < 1e-4 and abs(d["x4_0"] - 0.5 * 4.0) < 1e-3
    assert json.loads((tmp_path / "res.json").read_text())["x3_0"] == d["x3_0"]


def test_simulate_writes_csv_and_plot(tmp_path):
    out, png = tmp_path / "run.csv", tmp_path / "run.png"
    p = run("simulate", "--x3-0", "-0.1", "--horizon", "5", "--n-out", "51", "--csv", str(out),
            "--plot", str(png))
    assert p.returncode == 0, p.stderr
    rows = list(csv.reader(out.open()))
    assert rows[0][0] == "time" and "stiffness" in rows[0] and len(rows) == 52
    assert png.stat().st_size > 1000


@pytest.mark.parametrize("args, status, text", [
    (["simulate", "--x3-0", "-2"], 1, "x3_0 = x1_0 = -2.0"),
    (["simulate", "--x3-0", "-3"], 1, "x4_0 = -7 <= 0"),
    (["simulate", "--motion", "polynomial", "--coefficients", "1", "0", "-4", "--x1-0", "0",
      "--metric", "1", "1", "--x3-0", "2", "--horizon", "5"], 1,
     "stiffness x4 reached zero at t = 1.039"),
    (["optimize", "--mass", "0"], 2, "mass m must be > 0, got 0.0"),
    (["optimize", "--mass", "nan"], 2, "mass m must be finite"),
    (["optimize", "--mass", "1e-320"], 2, "mass m = 1e-320 is below the smallest normal"),
    (["design", "antagonistic-quadratic", "--param", "motor_inertia=1e-320"], 2,
     "inertia_1 = 1e-320 is below the smallest normal"),
    (["optimize", "--horizon", "-1"], 2, "horizon T must be > 0"),
    (["optimize", "--metric", "1", "-4"], 2, "metric W must be positive definite"),
    (["optimize", "--rtol", "0"], 2, "rtol must be > 0"),
    (["optimize", "--motion", "lorenz"], 2, "unknown motion 'lorenz'"),
    (["optimize", "--cost", "half"], 2, "unknown cost preset 'half'"),
    (["optimize", "--scenario", "/nonexistent.toml"], 2, "not found"),
])
def test_bad_input_is_one_line_error(args, status, text):
    p = run(*args)
    assert p.returncode == status, p.stderr
    assert text in p.stderr
    # the one notice allowed besides the error: which engine runs where compiled is not built
    lines = [line for line in p.stderr.strip().splitlines()
             if not line.startswith("compiled engine not built")]
    assert "Traceback" not in p.stderr and len(lines) == 1


def test_malformed_toml(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("mass = = 1\n")
    p = run("optimize", "--scenario", str(f))
    assert p.returncode == 2 and "malformed TOML" in p.stderr and "Traceback" not in p.stderr
    f.write_text("masss = 1.0\n")
    p = run("optimize", "--scenario", str(f))
    assert p.returncode == 2 and "unknown key 'masss'" in p.stderr
    f.write_text('mass = "heavy"\n')
    p = run("optimize", "--scenario", str(f))
    assert p.returncode == 2 and "mass in scenario bad.toml must be a number" in p.stderr


def test_reproduce_end_to_end(tmp_path, built_default):
    """The whole pipeline on a short horizon (the 100 s paper numbers: tests/test_optimize.py;
    the full run is `make reproduce`; Problem 1: tests/test_optimal.py)."""
    p = run("reproduce", "--out", str(tmp_path), "--horizon", "2",
            "--no-problem1")
    assert p.returncode == 0, p.stderr
    assert "| variable | reported | linesearch |" in p.stdout
    assert "[12/12]" in p.stderr  # progress shown
    d = json.loads((tmp_path / "reproduction.json").read_text())
    assert d["horizon"] == 2.0 and len(d["duffing"]) == 12
    assert all(r["paper_J"] is None and r["J"] > 0 for r in d["duffing"])
    assert max(h["max_abs_u"] for h in d["harmonic"]) < 1e-12
    for name in ("fig1_phase_plane.png", "fig2_equilibrium_stiffness.png",
                 "fig3_cost_curves.png"):
        assert (tmp_path / name).stat().st_size > 10000
    assert not list(tmp_path.glob(".*"))  # no temporary files left behind


# --- FMUs, the fmu engine and designs --------------------------------------------------

@pytest.fixture(scope="module")
def built_models(models):
    """The session's FMUs (conftest builds them once; `build-fmus` itself, run as a command,
    is tests/test_contract.py's one-edit test)."""
    return models


@pytest.mark.parametrize("kind", ["native", "python"])
def test_optimize_on_the_fmus_matches_reference(built_models, built_default, kind):
    """The pythonfmu pair (Python per step) optimises over 3 s: the fmu engine's J at
    2e-3 s is 1.3e-5 off the reference's at 10 s and 1.4e-5 at 3 s (measured), the same
    distance from the 1e-4 asserted, and x3° is the reference's at both horizons."""
    args = ("optimize", "--horizon", "10" if kind == "native" else "3", "--json")
    ref = json.loads(run(*args).stdout)
    p = run(*args, "--engine", "fmu", "--fmus", kind, "--step", "2e-3", "--models-dir",
            str(built_models))
    assert p.returncode == 0, p.stderr
    fmu = json.loads(p.stdout)
    assert fmu["engine"] == "fmu" and fmu["x3_0"] == pytest.approx(ref["x3_0"], abs=1e-6)
    assert fmu["J"] == pytest.approx(ref["J"], rel=1e-4)


def test_simulate_through_fmus_with_a_user_map(built_models, tmp_path):
    # our own plant, its variables mapped explicitly onto themselves: the map is applied
    out = tmp_path / "run.csv"
    p = run("simulate", "--engine", "fmu", "--models-dir", str(built_models), "--horizon", "2",
            "--x3-0", "-0.1", "--csv", str(out), "--map", "position=position",
            "velocity=velocity")
    assert p.returncode == 0, p.stderr
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "time" and "cost" in header
    p = run("simulate", "--engine", "fmu", "--models-dir", str(built_models), "--horizon", "2",
            "--x3-0", "-0.1", "--csv", str(out), "--map", "q=position")
    assert p.returncode == 2 and "q" in p.stderr and "Traceback" not in p.stderr


@pytest.mark.parametrize("args, text", [
    (["optimize", "--step", "1e-3"], "--step needs --engine fmu"),
    (["optimize", "--engine", "fmu", "--rtol", "1e-8"], "--rtol set the integrating"),
    (["optimize", "--engine", "fmu", "--models-dir", "/nonexistent"], "vsa-embody build-fmus"),
    (["optimize", "--metric", "1", "4", "--design", "antagonistic-quadratic"],
     "either --metric or --design"),
    (["design", "nosuch"], "unknown design 'nosuch'"),
    (["simulate", "--disturbance", "step:1:5", "--models-dir", "/nonexistent"],
     "EmbodiedActuator.fmu not found: run `vsa-embody build-fmus`"),
    (["optimize", "--map", "q"], "variable map entry 'q' must read plant_variable=our_name"),
    (["optimize", "--map", "q=position", "q=velocity"], "names plant variable 'q' twice"),
])
def test_fmu_and_design_usage_errors(args, text):
    p = run(*args)
    assert p.returncode == 2, p.stderr
    assert text in p.stderr and "Traceback" not in p.stderr


def test_design_gives_the_paper_metric(built_default):
    p = run("design", "antagonistic-quadratic", "--param", "motor_inertia=0.5",
            "spring_constant=0.125", "--json")
    assert p.returncode == 0, p.stderr
    info = json.loads(p.stdout)
    assert info["metric"] == pytest.approx([1.0, 0.0, 4.0], abs=1e-8)
    assert info["assumption1"]["measure"] < 1e-8
    p = run("optimize", "--design", "antagonistic-quadratic", "--design-param",
            "motor_inertia=0.5", "spring_constant=0.125", "--method", "scan", "--points", "41",
            "--refine", "1", "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["J"] == pytest.approx(141.237, rel=1e-3)


def test_simulate_on_the_physical_plant_fmu(built_models, tmp_path):
    out = tmp_path / "phys.csv"
    p = run("simulate", "--engine", "fmu", "--plant", "physical", "--models-dir",
            str(built_models), "--horizon", "5", "--x3-0", "-0.1167", "--bandwidth", "300",
            "--csv", str(out))
    assert p.returncode == 0, p.stderr
    assert "PhysicalActuator.fmu" in p.stdout and "motor work E_abs" in p.stdout
    assert "motor_work" in out.read_text().splitlines()[0]
    ideal = run("simulate", "--horizon", "5", "--x3-0", "-0.1167", "--csv", str(out))
    J = float(re.search(r"J \(reported\) = ([0-9.e+-]+)", p.stdout).group(1))
    J_ideal = float(re.search(r"J \(reported\) = ([0-9.e+-]+)", ideal.stdout).group(1))
    assert J == pytest.approx(J_ideal, rel=0.05)  # stiff servo: close to the ideal plant


def test_design_workflow_reports_motor_work(built_models, built_default):
    p = run("design", "antagonistic-quadratic", "--param", "motor_inertia=0.5",
            "spring_constant=0.125", "--workflow", "--horizon", "5", "--models-dir",
            str(built_models), "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["metric"] == pytest.approx([1.0, 0.0, 4.0], abs=1e-8)
    cases = {r["case"]: r for r in d["rows"]}
    assert set(cases) == {"optimal", "first guess", "fixed stiffness"}
    assert all(r["motor_work_per_motor"] >= r["motor_work"] > 0 for r in cases.values())


def test_bandwidth_needs_the_physical_plant():
    p = run("optimize", "--engine", "fmu", "--bandwidth", "100")
    assert p.returncode == 2 and "--plant physical" in p.stderr
