"""``vsa-embody reproduce``: its flags and its runner (the work is :mod:`.reproduce`)."""

from __future__ import annotations

import argparse
import sys

from .. import settings as S
from .io import check_output_dir


def create_command_parser(sub) -> None:
    p = sub.add_parser("reproduce", help="reproduce the paper's Section 6 (table, JSON, figures)")
    p.add_argument("--out", default="results", help="output folder (results)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    S.add_option(p, "horizon", with_default=True,
                 help="Duffing horizon T; the paper's numbers are compared only at its "
                      "own T")
    p.add_argument("--no-problem1", action="store_true",
                   help="skip Problem 1 in full (the `bound` step, a few minutes)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .reproduce import format_table, reproduce
    check_output_dir(args.out, "--out")
    result = reproduce(args.out, figures=not args.no_figures, horizon=args.horizon,
                       problem1=not args.no_problem1,
                       log=lambda s: print(s, file=sys.stderr, flush=True))
    print(format_table(result))
    bound = "" if args.no_problem1 else f", {args.out}/bound.json, {args.out}/bound.md"
    figs = " and figures fig1-3" + ("" if args.no_problem1 else ", bound_*.png")
    print(f"\nwrote {args.out}/reproduction.json, {args.out}/reproduction.md{bound}"
          + ("" if args.no_figures else figs) + f" in {result['seconds']:.0f} s"
          f" (optimisations {result['optimisation_seconds']:.1f} s wall, "
          f"{result['optimisation_cpu_seconds']:.1f} s CPU, {'/'.join(result['engines'])} engine)")
    return 0
