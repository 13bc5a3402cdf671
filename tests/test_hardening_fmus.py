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
