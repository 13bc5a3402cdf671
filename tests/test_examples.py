"""Every script in examples/ runs to its end, as a user runs it, on short horizons.

Each script runs in a child process in a scratch folder, with ``$VSA_EMBODY_MODELS`` naming
the session's build (the FMUs the scripts read, and the compiled engine their optimisers
default to after ``vsa-embody build-fmus``).  A script added to examples/ without its
arguments in :data:`ARGS` fails here, so none goes unrun.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: Each script's arguments ({out} is the scratch folder) and what its output must hold.
ARGS = {
    "design_workflow.py": (["--quick", "--horizon", "1", "--bandwidth", "100"],
                           "optimal vs first guess"),
    "disturbance_study.py": (["{out}/disturbance.png", "25"], "wrote "),
    "embodied_fmpy.py": (["{out}/embodied_fmpy.png"], "wrote "),
    "strategy_study.py": (["{out}/strategies.png", "--quick", "--horizon", "12"], "wrote "),
}
#: The scripts that take several seconds even so (design_workflow: two designs' physical
#: plants, the cubic's through its numeric coordinates, 1 s of each: every step of the script
#: runs whatever the horizon; disturbance_study: four 25 s runs, two through the FMU).
SLOW = {"design_workflow.py", "disturbance_study.py", "strategy_study.py"}


def _scripts() -> list:
    return [pytest.param(p.name, marks=[pytest.mark.slow] if p.name in SLOW else [])
            for p in sorted(EXAMPLES.glob("*.py"))]


@pytest.mark.subprocess
@pytest.mark.parametrize("script", _scripts())
def test_example_runs(script, built_default, tmp_path):
    assert script in ARGS, f"examples/{script}: give its arguments in ARGS"
    args, expected = ARGS[script]
    proc = subprocess.run([sys.executable, str(EXAMPLES / script),
                           *(a.format(out=tmp_path) for a in args)],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert expected in proc.stdout, proc.stdout[-2000:]
    assert "Traceback" not in proc.stderr
    assert "building the" not in proc.stdout  # it found the session's FMUs
    for written in re.findall(r"^wrote (\S+)$", proc.stdout, re.M):
        assert Path(written).stat().st_size > 10_000, written
    costs = re.findall(r"\bJ(?:\(T\))? = ([^\s,;]+)", proc.stdout)
    assert all(math.isfinite(float(J)) for J in costs), costs


@pytest.mark.parametrize("horizon", ["20", "nan", "25.01"])
def test_the_disturbance_study_refuses_a_horizon_it_cannot_compare(horizon, tmp_path, capsys):
    """A run that would end before the pulse does, or off the output grid, is refused in
    one line (exit 2)."""
    import runpy
    namespace = runpy.run_path(str(EXAMPLES / "disturbance_study.py"))
    assert namespace["main"](str(tmp_path / "d.png"), horizon) == 2
    err = capsys.readouterr().err
    assert "horizon must exceed the pulse's end 20.5 s" in err and f"got {horizon}" in err
