"""``simulate --disturbance … --strategy NAME``: the EmbodiedActuator FMU runs the strategy's
law next to the library's reference (restore on the Duffing case included); reembody runs in
the orchestrator and ``--engine fmu`` with it is refused in one line."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from cli_run import run_cli

pytestmark = [pytest.mark.fmu, pytest.mark.native]

CASE = ("--disturbance", "pulse:1.5:0.505:0.1", "--horizon", "1.5", "--n-out", "61",
        "--x3-0", "-0.11667")


def test_restore_runs_in_the_fmu_and_agrees(models, tmp_path) -> None:
    out = tmp_path / "restore.csv"
    p = run_cli("simulate", *CASE, "--strategy", "restore", "--models-dir", str(models),
                "--csv", str(out))
    assert p.returncode == 0, p.stderr
    assert "EmbodiedActuator FMU: J off by" in p.stdout
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    ref = np.array([[float(r[k]) for k in ("r", "v", "equilibrium", "stiffness")]
                    for r in rows])
    fmu = np.array([[float(r[f"fmu_{k}"]) for k in ("r", "v", "equilibrium", "stiffness")]
                    for r in rows])
    assert len(rows) == 61 and np.max(np.abs(ref - fmu)) < 1e-6


def test_reembody_with_the_fmu_engine_is_refused(models) -> None:
    p = run_cli("simulate", *CASE, "--strategy", "reembody", "--engine", "fmu",
                "--models-dir", str(models))
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "reembody runs in the orchestrator, not in an FMU" in lines[0]
