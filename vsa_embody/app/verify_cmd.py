"""``vsa-embody verify``: its flags, their rules and its runner (the check is :mod:`.verify`)."""

from __future__ import annotations

import argparse

from .. import settings as S
from ..errors import ProblemError
from .scenario import (
    PROBLEM_KEYS,
    add_problem_options,
    engine_options,
    problem_from_settings,
    settings_from_args,
)


def create_command_parser(sub) -> None:
    p = sub.add_parser("verify", help="CI check: co-simulate the FMUs (or --plant) under "
                       "Gauss-Seidel and Jacobi ordering, compare with the reference")
    add_problem_options(p)
    v = p.add_argument_group("verify")
    S.add_option(v, "x3_0")
    S.add_option(v, "verify.steps", with_default=True)
    v.add_argument("--orderings", nargs="+", choices=("gauss-seidel", "jacobi"),
                   default=["gauss-seidel", "jacobi"], help="master orderings (both)")
    S.add_option(v, "verify.tolerance", with_default=True)
    S.add_option(v, "verify.trajectory_tolerance", with_default=True)
    v.add_argument("--junit", metavar="XML", help="also write the cases as JUnit XML")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Co-simulate under both orderings at each step; compare with the reference; exit 1
    when a case is beyond the tolerances."""
    from ..model.problem import check_finite
    from ..simulate.reference import desired_mean
    from .io import write_text
    from .verify import format_table, junit_xml, verify
    s = settings_from_args(args, PROBLEM_KEYS + ("x3_0",))
    if s.get("engine") not in (None, "fmu"):
        raise ProblemError(f"verify co-simulates FMUs; --engine {s['engine']} does not apply")
    if s.get("step") is not None:
        raise ProblemError("verify takes its communication steps from --steps, not --step")
    s["engine"] = "fmu"
    opts = engine_options(s)
    problem = problem_from_settings(s)
    steps = [check_finite("--steps", v, positive=True) for v in args.steps]
    tol = check_finite("--tolerance", args.tolerance, positive=True)
    traj = check_finite("--trajectory-tolerance", args.trajectory_tolerance, positive=True)
    x3_0 = s["x3_0"] if s.get("x3_0") is not None else desired_mean(problem)
    J_ref, cases = verify(problem, x3_0, steps, orderings=args.orderings, tolerance=tol,
                          trajectory_tolerance=traj, cosim_options=opts)
    print(format_table(J_ref, cases))
    if args.junit:
        write_text(args.junit, junit_xml(J_ref, cases))
        print(f"wrote {args.junit}")
    failed = sum(not c.passed for c in cases)
    print(f"{len(cases) - failed} of {len(cases)} cases within the tolerances "
          f"(J {tol:g}, trajectory {traj:g})")
    return 1 if failed else 0
