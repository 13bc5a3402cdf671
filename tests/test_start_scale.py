"""Absurd starts and optimiser options are refused in one line (exit 2), never run to a
cost that measures nothing: x3° past the problem's scale, a start stiffness that
underflows, a line search step past the scale, a metric W whose entries overflow."""

from __future__ import annotations

import pytest
from cli_run import run_cli

from vsa_embody.errors import ProblemError
from vsa_embody.model.problem import Motion, Problem, metric_condition

CASES = [
    (("simulate", "--x3-0", "1e300"), "x3_0 = 1e+300 lies past the problem's scale"),
    (("simulate", "--x3-0", "-1e300"), "x3_0 = -1e+300 lies past the problem's scale"),
    (("simulate", "--x3-0", "1e300", "--x4-0", "7e-300"),
     "x3_0 = 1e+300 lies past the problem's scale"),
    (("simulate", "--mass", "1e-300"), "x4_0 = 3.24e-300 N/m that underflows"),
    (("optimize", "--x3-init", "1e308"), "x3_init = 1e+308 lies past the problem's scale"),
    (("optimize", "--eps1", "1e308"), "eps1 = 1e+308 is past the problem's scale"),
    (("optimize", "--method", "scan", "--bounds", "1", "1e300"),
     "upper bound = 1e+300 lies past"),
    (("verify", "--x3-0", "1e300"), "x3_0 = 1e+300 lies past the problem's scale"),
    (("bound", "--mass", "1e-300"), "that underflows"),
    (("simulate", "--metric", "1e308", "1e308"), "is too large: its determinant overflows"),
]


@pytest.mark.parametrize(("args", "needle"), CASES, ids=[" ".join(c[0]) for c in CASES])
def test_an_absurd_start_is_one_line_usage_error(args, needle, tmp_path):
    p = run_cli(*args, *(("--csv", str(tmp_path / "s.csv")) if args[0] == "simulate" else ()))
    assert p.returncode == 2, p.stdout + p.stderr
    errors = [line for line in p.stderr.splitlines() if line.startswith("vsa-embody: ")]
    assert len(errors) == 1 and needle in errors[0], p.stderr
    assert errors[0] == p.stderr.strip().splitlines()[-1]
    assert not (tmp_path / "s.csv").exists()


def test_a_start_within_the_scale_still_runs():
    p = Problem(Motion.duffing(), horizon=1.0)
    assert p.initial_state(1e6)[3] > 0  # 5e5 length scales out: far, but resolved
    with pytest.raises(ProblemError, match="past the problem's scale"):
        p.initial_state(2.1e8)


def test_the_condition_number_of_a_huge_metric_is_its_ratio():
    assert metric_condition(1e308, 0.0, 1e308) == 1.0
    assert metric_condition(1e308, 0.0, 1e300) == pytest.approx(1e8)
