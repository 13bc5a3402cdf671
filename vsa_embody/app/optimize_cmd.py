"""``vsa-embody optimize``: its flags, the rule that a flag of another method is an error,
and its runner (the optimisers are :mod:`vsa_embody.search.methods`)."""

from __future__ import annotations

import argparse
import time

from .. import settings as S
from ..errors import ProblemError
from .io import check_output, to_json, write_json
from .progress import optimizer_progress
from .scenario import (
    PROBLEM_KEYS,
    add_problem_options,
    optimizer_options,
    problem_from_settings,
    settings_from_args,
)

#: The optimiser options each method takes.
METHOD_OPTIONS = {"linesearch": ("x3_init", "eps1", "delta", "max_iter"),
                  "scan": ("bounds", "points", "refine"),
                  "minimize": ("bounds", "grid_points", "xatol")}
KEYS = PROBLEM_KEYS + ("method", *dict.fromkeys(k for v in METHOD_OPTIONS.values() for k in v))


def create_command_parser(sub) -> None:
    p = sub.add_parser("optimize", help="find the optimal initial equilibrium and stiffness")
    add_problem_options(p)
    o = p.add_argument_group("optimizer")
    for name in ("method", "x3_init", "eps1", "delta", "max_iter", "bounds", "points",
                 "refine", "grid_points", "xatol"):
        S.add_option(o, name)
    o.add_argument("--json", action="store_true", help="print one JSON object")
    o.add_argument("--out", metavar="FILE", help="also write the JSON result to FILE")
    o.add_argument("-v", "--verbose", action="store_true", help="show every simulation")
    p.set_defaults(func=run)


def check_method_options(args: argparse.Namespace, method: object) -> None:
    """A flag of another optimiser method than the one that runs is an error."""
    takes = METHOD_OPTIONS.get(str(method), ())
    for key in sorted({k for opts in METHOD_OPTIONS.values() for k in opts} - set(takes)):
        if getattr(args, key, None) is not None:
            raise ProblemError(f"--{key.replace('_', '-')} is not used by --method {method}")


def run(args: argparse.Namespace) -> int:
    check_output(args.out, "--out")
    from .joints_scenario import is_joints_scenario, run_optimize
    if is_joints_scenario(args.scenario):
        return run_optimize(args, KEYS)
    s = settings_from_args(args, KEYS)
    check_method_options(args, s["method"])
    problem = problem_from_settings(s)
    opts = optimizer_options(s)
    from ..search.methods import optimize  # after the checks: bad input fails at once
    t0 = time.perf_counter()
    res = optimize(problem, s["method"], progress=optimizer_progress(args.verbose), **opts)
    d = res.to_dict()
    d["seconds"] = time.perf_counter() - t0
    if args.out:
        write_json(args.out, d)
    if args.json:
        print(to_json(d, indent=None))
    else:
        print(f"method      {res.method} (engine {res.engine})\n"
              f"cost        {res.cost} weights {list(res.weights)}\n"
              f"stiffness   {'fixed (u2 = 0)' if res.fixed_stiffness else 'variable'}\n"
              f"x3_0        {res.x3_0:.9g}\n"
              f"x4_0        {res.x4_0:.9g}\n"
              f"J           {res.J:.9g}\n"
              f"simulations {res.evaluations}\n"
              f"message     {res.message}")
    return 0
