"""The README's one-liner ``fmpy simulate models/native/EmbodiedActuator.fmu --show-plot``.

fmpy draws ``--show-plot`` with plotly (a project dependency for this reason).  These tests
run fmpy's own plotting on a short horizon: the figure has one panel per output, and the
command itself ends cleanly on a machine without a browser (plotly then shows nothing).
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.util import create_plotly_figure


@pytest.fixture(scope="module")
def embodied_fmu(models):
    """The native FMI 2 EmbodiedActuator of the session's build."""
    return models / "native" / "EmbodiedActuator.fmu"


def test_fmpy_plotly_figure_has_a_trace_per_output(embodied_fmu):
    md = read_model_description(str(embodied_fmu))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    res = simulate_fmu(str(embodied_fmu), stop_time=1.0)
    fig = create_plotly_figure(res)
    names = [trace.name for trace in fig.data]
    assert sorted(names) == sorted(outputs)
    cost = next(t for t in fig.data if t.name == "cost")
    assert len(cost.y) == len(res) and cost.y[-1] == res["cost"][-1] > 0


@pytest.mark.subprocess
def test_one_liner_ends_cleanly_without_a_browser(embodied_fmu, tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("BROWSER", "DISPLAY")}
    fmpy_cli = [sys.executable, "-m", "fmpy.cli"]
    done = subprocess.run([*fmpy_cli, "simulate", str(embodied_fmu), "--stop-time", "1",
                           "--show-plot"], capture_output=True, text=True, env=env,
                          cwd=tmp_path, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
