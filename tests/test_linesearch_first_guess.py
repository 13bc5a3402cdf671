"""The line search from an infeasible paper first guess: Rayleigh on the CLI.

The mean of a Rayleigh motion's transient (mu = 2, omega = 1) has no finite cost (the
stiffness reaches zero from it); ``vsa-embody optimize`` with the default method then
starts the line search from the feasible set's minimum and returns the optimum, which the
scipy reference simulator confirms.
"""

from __future__ import annotations

import json

import pytest
from cli_run import run_cli

from vsa_embody import Motion, Problem
from vsa_embody.search.engines import CostEvaluator
from vsa_embody.search.motion import motion_mean
from vsa_embody.simulate.reference import simulate

ARGS = ("--motion", "rayleigh", "--mu", "2", "--omega", "1", "--horizon", "10", "--json")


def test_default_method_finds_the_optimum_from_an_infeasible_mean(built_default) -> None:
    p = Problem(Motion.rayleigh(2.0, 1.0), horizon=10.0)
    r = run_cli("optimize", *ARGS)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["method"] == "linesearch" and out["engine"] == "compiled"
    # the paper's first guess, the motion mean, has no finite cost
    assert out["path"][0] == [pytest.approx(motion_mean(p)), None]
    assert out["extra"]["first_guess"].startswith("the feasible-set minimum")
    assert "first guess: the feasible-set minimum" in out["message"]
    brent = json.loads(run_cli("optimize", *ARGS, "--method", "minimize").stdout)
    assert abs(out["x3_0"] - brent["x3_0"]) <= 1e-5
    # no better a step of 1e-3 m either side, and the scipy reference's J there
    x = out["x3_0"]
    with CostEvaluator(p, "compiled") as ev:
        assert out["J"] < min(ev.many([x - 1e-3, x + 1e-3]))
    assert abs(simulate(p, x).J / out["J"] - 1) <= 1e-6
