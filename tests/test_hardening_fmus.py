"""Both kinds of plant FMU under the same hostile call sequences (issue 11).

Each kind runs tests/fmu_hostile.py in a child process, so a host crash shows as a
failed test instead of killing the suite.  Invariants: the host survives, nothing is
fmi2Fatal, no hostile sequence is followed by a successful step.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent


@pytest.mark.parametrize("kind", ["native", "python"])
@pytest.mark.parametrize("model", ["VsaActuator", "PhysicalActuator"])
def test_hostile_sequences_are_refused_by_both_kinds(models, kind, model):
    proc = subprocess.run([sys.executable, str(HERE / "fmu_hostile.py"),
                           str(models / kind / f"{model}.fmu")], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    outcome = json.loads(proc.stdout.strip().splitlines()[-1])
    assert outcome and all(v == "refused" for v in outcome.values()), outcome


def test_sigint_during_a_pythonfmu_optimisation_exits_130(models):
    """SIGINT while pythonfmu FMUs step: rc 130 and one line, no crash, no wrong cause."""
    import signal
    proc = subprocess.Popen([sys.executable, "-m", "vsa_embody", "optimize", "-v", "--engine",
                             "fmu", "--fmus", "python", "--models-dir", str(models),
                             "--horizon", "5"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    first = proc.stderr.readline()  # the first simulation is done: the FMUs are stepping
    assert "simulation 1" in first, first
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, (proc.returncode, err)
    assert err.strip() == "vsa-embody: interrupted", err
