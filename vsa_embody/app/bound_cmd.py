"""``vsa-embody bound``: its flags, their rules and its runner (the study is :mod:`.bound`)."""

from __future__ import annotations

import argparse
import sys

from .. import settings as S
from ..errors import ProblemError
from .io import check_output, check_output_dir, to_json, write_json
from .scenario import PROBLEM_KEYS, add_problem_options, problem_from_settings, settings_from_args


def create_command_parser(sub) -> None:
    p = sub.add_parser("bound", help="Problem 1 in full: the optimal v(t) against the "
                       "paper's v = 0, table and figures per cost preset")
    add_problem_options(p)
    b = p.add_argument_group("bound")
    b.add_argument("--presets", nargs="+", default=["reported", "eq13"], metavar="COST",
                   help="cost presets to compare (reported eq13)")
    S.add_option(b, "x4_min")
    b.add_argument("--out", default="results", help="folder for bound.json, bound.md and "
                   "bound_<preset>.png (results)")
    b.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    b.add_argument("--ssv", metavar="FILE", help="write the Problem 1 controller of the first "
                   "preset (the periodic v fitted to the optimum, v_period, the optimum's "
                   "equilibrium_start and stiffness_start, the problem's parameters) as an SSP "
                   "parameter set for EmbodiedActuator and EmbodimentController")
    b.add_argument("--params-json", metavar="FILE", help="the same parameter set as one flat "
                   "JSON object, FMU variable name -> value")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Table and figures: paper's line search, best v = 0 and Problem 1 per cost preset."""
    from pathlib import Path

    from ..model.problem import COST_PRESETS, check_finite
    from .bound import bound_study, format_bound_table, study_dict
    from .io import write_text
    if args.cost is not None or args.weights is not None:
        raise ProblemError("bound compares cost presets; choose them with --presets, "
                           "not --cost/--weights")
    for name in args.presets:
        if name not in COST_PRESETS:
            raise ProblemError(f"unknown cost preset {name!r} in --presets; choose from "
                               f"{', '.join(COST_PRESETS)}")
    check_output_dir(args.out, "--out")
    for flag, path in (("--ssv", args.ssv), ("--params-json", args.params_json)):
        if path is not None:
            check_output(path, flag)
    s = settings_from_args(args, PROBLEM_KEYS + ("x4_min",))
    if s.get("engine") not in (None, "reference"):
        raise ProblemError(f"bound runs the reference engine only, got --engine {s['engine']}")
    problem = problem_from_settings(s)
    x4_min = check_finite("x4_min", S.get("x4_min", s["x4_min"]), positive=True)
    log = (lambda line: print(line, file=sys.stderr, flush=True)) if not args.quiet else None
    out = Path(args.out)
    studies = bound_study(problem, args.presets, x4_min=x4_min, log=log,
                          figures=None if args.no_figures else out)
    table = format_bound_table(studies)
    data = study_dict(studies)
    written = [write_json(out / "bound.json", data), write_text(out / "bound.md", table + "\n")]
    written += [st.figure for st in studies if st.figure is not None]
    if args.ssv or args.params_json:
        written += _write_parameter_set(studies[0], args.ssv, args.params_json, log)
    if args.json:
        print(to_json(data, indent=None))
    else:
        print(table)
        print("\nwrote " + ", ".join(str(w) for w in written))
    return 0


def _write_parameter_set(study, ssv: str | None, params_json: str | None, log) -> list:
    """The first preset's Problem 1 controller as the FMUs' parameters (.ssv and/or JSON)."""
    from ..problem1.periodic import periodic_coefficients
    from ..simulate.reference import simulate
    from .bound import fmu_parameter_set, v_coefficient_names, write_parameter_files
    harmonics = (len(v_coefficient_names()) - 1) // 2
    periodic = periodic_coefficients(study.optimum, harmonics)
    values = fmu_parameter_set(study, periodic)
    if log:
        opt = study.optimum
        ref = simulate(opt.problem, opt.x3_0, opt.x4_0, null_input=periodic)
        log(f"[{study.cost}] periodic v ({harmonics} harmonics, period {periodic.period:.6g} "
            f"s) from (x3°, x4°) = ({opt.x3_0:.6g}, {opt.x4_0:.6g}): J = {ref.J:.6f} in the "
            f"reference simulator (J* = {opt.J:.6f})")
    return write_parameter_files(values, study.cost, ssv, params_json)
