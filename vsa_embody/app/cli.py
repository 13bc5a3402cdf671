"""Command line ``vsa-embody``: a thin argparse layer over the library.

Each sub-command parses its flags (and an optional TOML scenario), calls one
library function and prints.  Errors are one line on stderr: exit status 2 for
bad input, 1 for an infeasible problem.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import time
import warnings
from collections.abc import Sequence
from pathlib import Path

from .. import defaults as D
from ..errors import InfeasibleError, ProblemError, VsaError
from .io import (
    check_distinct,
    check_figure_format,
    check_output,
    check_output_dir,
    to_json,
    write_csv,
    write_json,
)
from .scenario import (
    check_consistent,
    check_settings,
    engine_options,
    load_scenario,
    merge_settings,
    optimizer_options,
    problem_from_settings,
)

PROG = D.PROG

#: A negative number as argparse should take it: also ``-1e-1``, ``-1.5E+3``, ``-.5``.
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class _Parser(argparse.ArgumentParser):
    """ArgumentParser that reads ``-1e-1`` as a negative number, not as an option."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER


def _problem_flags(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("problem (defaults: the paper's Duffing case, Table 1)")
    g.add_argument("--scenario", metavar="FILE", help="TOML scenario file (flags override it)")
    g.add_argument("--motion", help="desired motion: harmonic, duffing (default) or polynomial")
    g.add_argument("--omega", type=float, help="harmonic angular frequency [rad/s] (1)")
    g.add_argument("--alpha", type=float, help="Duffing alpha (1)")
    g.add_argument("--beta", type=float, help="Duffing beta (-2)")
    g.add_argument("--gamma", type=float, help="Duffing gamma (3)")
    g.add_argument("--coefficients", type=float, nargs="+", metavar="C",
                   help="polynomial phi(x1) = c0 + c1 x1 + c2 x1^2 + ... (lowest power first)")
    g.add_argument("--mass", type=float, help="output inertia m [kg] (1)")
    g.add_argument("--x1-0", dest="x1_0", type=float, help="initial position x1° [m] (-2)")
    g.add_argument("--x2-0", dest="x2_0", type=float, help="initial velocity x2° [m/s] (0)")
    g.add_argument("--metric", type=float, nargs="+", metavar="W",
                   help="control metric W: W11 W22 or W11 W12 W22 (1 0 4)")
    g.add_argument("--design", help="take W from a concrete design's pseudo mass matrix "
                   "(eq. 9), e.g. antagonistic-quadratic; see `vsa-embody design`")
    g.add_argument("--design-param", dest="design_params", nargs="+", metavar="KEY=VALUE",
                   type=_key_value, help="design parameters, e.g. motor_inertia=0.5 "
                   "spring_constant=0.125")
    g.add_argument("--horizon", type=float, help=f"cost horizon T [s] ({D.HORIZON:g})")
    g.add_argument("--cost", help="cost reading: reported (default) or eq13")
    g.add_argument("--weights", type=float, nargs=3, metavar=("W_EQ", "W_K", "W_U"),
                   help="explicit cost weights of (x3-x3°)^2, (x4-x4°)^2, u'Wu")
    g.add_argument("--fixed-stiffness", dest="fixed_stiffness", action="store_const",
                   const=True, help="the comparison case u2 = 0")
    g.add_argument("--stabilisation", type=float, metavar="LAMBDA",
                   help="gain lambda >= 0 [1/s] with dh/dt = -lambda h (0 = paper's law)")
    e = p.add_argument_group("engine")
    e.add_argument("--engine", choices=("reference", "batch", "native", "fmu"),
                   help="simulation engine for cost evaluations (default: native where "
                   "`vsa-embody build-fmus` built it, else reference; scan: batch)")
    e.add_argument("--rtol", type=float, help="relative tolerance of the integrator")
    e.add_argument("--atol", type=float, help="absolute tolerance of the integrator")
    e.add_argument("--step", type=float, help="fmu engine: communication step [s] (1e-3)")
    e.add_argument("--fmus", choices=("native", "python"),
                   help="fmu engine: our C FMUs (default) or the pythonfmu ones")
    e.add_argument("--plant", metavar="FMU", help="fmu engine: plant FMU to drive instead of "
                   "our VsaActuator; 'physical' for our PhysicalActuator")
    e.add_argument("--controller", metavar="FMU", help="fmu engine: controller FMU")
    e.add_argument("--map", nargs="+", metavar="PLANT_VAR=OURS",
                   help="fmu engine: connect plant variables named differently, e.g. q=position")
    e.add_argument("--models-dir", dest="models_dir", metavar="DIR",
                   help="fmu engine: folder with native/ and python/ FMUs "
                   "(default $VSA_EMBODY_MODELS or the project's models/)")
    e.add_argument("--max-step", dest="max_step", type=float,
                   help="fmu engine: the plant's largest internal RK4 sub-step [s]")
    e.add_argument("--bandwidth", type=float,
                   help=f"--plant physical: motor servo bandwidth [rad/s] ({D.SERVO_BANDWIDTH:g})")
    e.add_argument("--damping", type=float,
                   help=f"--plant physical: servo damping ratio ({D.SERVO_DAMPING:g})")


def _key_value(text: str) -> tuple[str, float]:
    key, sep, value = text.partition("=")
    try:
        if not sep or not key:
            raise ValueError
        return key, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected KEY=NUMBER, got {text!r}") from None


def _settings(args: argparse.Namespace, keys: Sequence[str]) -> dict:
    file_layer = load_scenario(args.scenario) if getattr(args, "scenario", None) else {}
    unused = sorted(k for k in file_layer if k not in keys)
    if unused:
        print(f"{PROG}: warning: scenario {args.scenario}: {', '.join(unused)} "
              f"{'is' if len(unused) == 1 else 'are'} not used by {args.command}; ignored",
              file=sys.stderr)
        file_layer = {k: v for k, v in file_layer.items() if k in keys}
    given = {k: getattr(args, k) for k in keys if getattr(args, k, None) is not None}
    if "design_params" in given:  # KEY=VALUE pairs from argparse -> a table
        given["design_params"] = dict(given["design_params"])
    if "map" in given:  # PLANT_VAR=OURS strings -> {plant_var: ours}, checked
        from ..cosim.wiring import parse_variable_map
        given["map"] = parse_variable_map(given["map"])
    flag_layer = check_settings(given, where="flags")
    if flag_layer.get("motion") is not None or flag_layer.get("coefficients") is not None:
        # a motion chosen by flag replaces the scenario's motion and its parameters
        motion_keys = ("motion", "coefficients", "omega", "alpha", "beta", "gamma")
        file_layer = {k: v for k, v in file_layer.items()
                      if k not in motion_keys or k in flag_layer}
    check_consistent({**file_layer, **flag_layer})
    if flag_layer.get("coefficients") is not None and flag_layer.get("motion") is None:
        flag_layer["motion"] = "polynomial"
    return merge_settings(file_layer, flag_layer)


_PROBLEM_KEYS = ("motion", "omega", "alpha", "beta", "gamma", "coefficients", "mass", "x1_0",
                 "x2_0", "metric", "design", "design_params", "horizon", "cost", "weights",
                 "fixed_stiffness", "stabilisation", "engine", "rtol", "atol", "step", "fmus",
                 "plant", "controller", "map", "models_dir", "max_step", "bandwidth",
                 "damping")


def _progress(enabled: bool):
    if not enabled:
        return None
    count = [0]

    def report(x3: float, J: float) -> None:
        count[0] += 1
        print(f"  simulation {count[0]}: x3° = {x3:+.6f}  J = {J:.6g}", file=sys.stderr)

    return report


def cmd_reproduce(args: argparse.Namespace) -> int:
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


def cmd_optimize(args: argparse.Namespace) -> int:
    keys = _PROBLEM_KEYS + ("method", "x3_init", "eps1", "delta", "max_iter", "bounds",
                            "points", "refine", "grid_points", "xatol")
    check_output(args.out, "--out")
    s = _settings(args, keys)
    _check_method_options(args, s["method"])
    problem = problem_from_settings(s)
    opts = optimizer_options(s)
    from ..search.methods import optimize  # after the checks: bad input fails at once
    t0 = time.perf_counter()
    res = optimize(problem, s["method"], progress=_progress(args.verbose), **opts)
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


def _simulate_ssp(args: argparse.Namespace) -> int:
    """``simulate --ssp FILE``: one of our SSP packages through our master."""
    from ..cosim.master import cosimulate
    from ..fmubuild.ssp import load_ssp
    step = 1e-3 if args.step is None else args.step
    case = load_ssp(args.ssp)
    with case.folder:
        res = cosimulate(case.problem, case.x3_0, case.x4_0, step=step, plant=case.plant,
                         controller=case.controller, ordering=args.ordering,
                         output_interval=case.problem.horizon / ((args.n_out or 2001) - 1),
                         progress=_run_progress(args, case.problem.horizon, "fmu"))
    write_csv(args.csv, {name: res.result[name] for name in res.result.dtype.names})
    print(f"x3_0 = {res.x3_0:.9g}, x4_0 = {res.x4_0:.9g}, J = {res.J:.9g} (co-simulation "
          f"of {args.ssp}, step {res.step:g} s, {args.ordering}); wrote {args.csv}")
    return 0


#: The optimiser options each method takes.
_METHOD_OPTIONS = {"linesearch": ("x3_init", "eps1", "delta", "max_iter"),
                   "scan": ("bounds", "points", "refine"),
                   "minimize": ("bounds", "grid_points", "xatol")}


def _check_method_options(args: argparse.Namespace, method: object) -> None:
    """A flag of another optimiser method than the one that runs is an error."""
    takes = _METHOD_OPTIONS.get(str(method), ())
    for key in sorted({k for opts in _METHOD_OPTIONS.values() for k in opts} - set(takes)):
        if getattr(args, key, None) is not None:
            raise ProblemError(f"--{key.replace('_', '-')} is not used by --method {method}")


def cmd_simulate(args: argparse.Namespace) -> int:
    if args.progress and args.quiet:
        raise ProblemError("--progress and --quiet contradict each other; give one")
    if args.ssp is not None:
        return _simulate_ssp(args)
    check_output(args.csv, "--csv")
    check_output(args.plot, "--plot")
    check_figure_format(args.plot)
    check_distinct({"--csv": args.csv, "--plot": args.plot})
    s = _settings(args, _PROBLEM_KEYS + ("x3_0", "x4_0", "n_out"))
    if args.plot and s.get("engine") == "fmu":
        raise ProblemError("--plot draws reference runs; plot the CSV of an fmu run instead")
    problem = problem_from_settings(s)
    # scipy is imported once the settings are valid, so bad input fails at once
    from ..simulate.reference import desired_mean, simulate
    x3_0 = s["x3_0"] if s["x3_0"] is not None else desired_mean(problem)
    if getattr(args, "disturbance", None):
        if args.progress:
            raise ProblemError("--progress shows the reference or fmu engine's run, not "
                               "--disturbance's pair of runs")
        return _simulate_disturbed(args, s, problem, x3_0)
    opts = engine_options(s)
    if s.get("engine") == "fmu":
        from ..cosim.master import cosimulate
        res = cosimulate(problem, x3_0, s["x4_0"], output_interval=problem.horizon
                         / (s["n_out"] - 1),
                         progress=_run_progress(args, problem.horizon, "fmu"), **opts)
        columns = {name: res.result[name] for name in res.result.dtype.names}
        where = f" (co-simulation of {res.plant.name} and {res.controller.name}, " \
                f"step {res.step:g} s)"
    elif s.get("engine") in ("batch", "native"):
        raise ProblemError(f"simulate runs the reference or the fmu engine, not "
                           f"{s['engine']} (it returns costs, not trajectories)")
    else:
        res = simulate(problem, x3_0, s["x4_0"], n_out=s["n_out"],
                       progress=_run_progress(args, problem.horizon, "reference"), **opts)
        columns, where = res.columns(), ""
    _check_finite_columns(columns, where)
    write_csv(args.csv, columns)
    if args.plot:
        from .plotting import simulation
        simulation(res, args.plot)
    print(f"x3_0 = {res.x3_0:.9g}, x4_0 = {res.x4_0:.9g}, J ({problem.cost_label}) = "
          f"{res.J:.9g}{where}; wrote {args.csv}" + (f" and {args.plot}" if args.plot else ""))
    work = getattr(res, "plant_final", None) or {}
    if "motor_work" in work:
        print(f"motor work E_abs = ∫|tau.q'| dt = {work['motor_work']:.6g} J, "
              f"E_sum = ∫ sum |tau_i q_i'| dt = {work['motor_work_per_motor']:.6g} J")
    return 0


class _RunProgress:
    """Throttled progress of one long simulation on stderr (``simulate``).

    A line at each tenth of the horizon T once :data:`defaults.PROGRESS_SECONDS` passed
    since the previous line (so a short run prints nothing and a long one at most nine
    lines), and one every :data:`defaults.PROGRESS_STALL_SECONDS` while t stands still.
    Each line names the run's caps, so a crawling run says how far it is from its error.
    """

    def __init__(self, horizon: float, unit: str, caps: str) -> None:
        self.horizon, self.unit, self.caps = horizon, unit, caps
        self.last = time.monotonic()
        self.t = 0.0
        self.next_tenth = 1

    def __call__(self, t: float, count: int, seconds: float) -> None:
        now = time.monotonic()
        tenth = int(10.0 * t / self.horizon) if self.horizon > 0 else 0
        advanced = tenth >= self.next_tenth and now - self.last >= D.PROGRESS_SECONDS
        stalled = t <= self.t and now - self.last >= D.PROGRESS_STALL_SECONDS
        self.t = max(self.t, t)
        if not (advanced or stalled):
            return
        self.last = now
        self.next_tenth = max(self.next_tenth, tenth + 1)
        print(f"  simulate: t = {self.t:.6g} of {self.horizon:g} s "
              f"({100.0 * self.t / self.horizon:.0f} %), {seconds:.0f} s wall, "
              f"{count} {self.unit}{' (stalled)' if stalled and not advanced else ''}; "
              f"caps {self.caps}", file=sys.stderr, flush=True)


def _run_progress(args: argparse.Namespace, horizon: float, engine: str) -> _RunProgress | None:
    """The progress reporter of ``simulate`` (None when it is off): on when stderr is a
    terminal or with ``--progress``, off with ``-q``; the engine's caps in each line."""
    if args.quiet or not (args.progress or sys.stderr.isatty()):
        return None
    if engine == "fmu":
        return _RunProgress(horizon, "communication steps",
                            f"{D.MAX_COSIM_STEPS:g} steps per horizon")
    return _RunProgress(horizon, "rhs evaluations",
                        f"max_rhs = {D.REFERENCE_MAX_RHS:g} evaluations, max_seconds = "
                        f"{D.REFERENCE_MAX_SECONDS:g} s")


def cmd_verify(args: argparse.Namespace) -> int:
    """Co-simulate under both orderings at each step; compare with the reference; exit 1
    when a case is beyond the tolerances."""
    from ..model.problem import check_finite
    from ..simulate.reference import desired_mean
    from .io import write_text
    from .verify import format_table, junit_xml, verify
    s = _settings(args, _PROBLEM_KEYS + ("x3_0",))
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


def _simulate_disturbed(args: argparse.Namespace, s: dict, problem, x3_0: float) -> int:
    """simulate --disturbance: the reference and the EmbodiedActuator FMU, which must agree."""
    from ..simulate.disturbance import Disturbance
    from .disturbed import AGREEMENT, compare, figure, run_both, summary
    if s.get("x4_0") is not None or s.get("engine") not in (None, "reference", "fmu"):
        raise ProblemError("--disturbance runs the reference and the EmbodiedActuator FMU "
                           "from the manifold stiffness; drop --x4-0 / --engine")
    d = Disturbance.parse(args.disturbance)
    ref, fmu = run_both(problem, x3_0, d, s.get("models_dir"), n_out=s["n_out"])
    diff = compare(ref, fmu)
    write_csv(args.csv, {**ref.columns(), **{f"fmu_{k}": v for k, v in fmu.columns().items()
                                             if k not in ("time", "disturbance_force")}})
    if args.plot:
        figure({"reference": ref, "EmbodiedActuator FMU": fmu}, d, args.plot)
    o = summary(ref, d)
    print(f"{d.kind} {d.amplitude:g} N at {d.start:g} s, lambda = {problem.stabilisation:g}: "
          f"E {o['energy_before']:.9g} -> {o['energy_after']:.9g}, max|h| = "
          f"{o['max_abs_h']:.3g}, mean u^T W u = {o['mean_control_power']:.6g} J, J = "
          f"{ref.J:.9g}; FMU: J off by {diff['J_difference']:.2g}, state by "
          f"{diff['max_state_difference']:.2g}; wrote {args.csv}"
          + (f" and {args.plot}" if args.plot else ""))
    if diff["max_state_difference"] > AGREEMENT:
        print(f"error: the engines disagree by {diff['max_state_difference']:.3g} > "
              f"{AGREEMENT:g}", file=sys.stderr)
        return 1
    return 0


def _check_finite_columns(columns: dict, where: str) -> None:
    """Every number of a run's output must be finite; else an error naming the column."""
    import numpy as np
    for name, values in columns.items():
        arr = np.asarray(values, dtype=float)
        bad = ~np.isfinite(arr)
        if bad.any():
            raise InfeasibleError(f"the run{where} gave a non-finite {name} = "
                                  f"{arr[bad][0]} (first at row {int(np.argmax(bad))})")


def _check_finite_tree(obj, path: str = "") -> None:
    """Raise InfeasibleError naming the first non-finite number in a nested result."""
    import math
    if isinstance(obj, dict):
        for k, v in obj.items():
            _check_finite_tree(v, f"{path}.{k}" if path else str(k))
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _check_finite_tree(v, f"{path}[{i}]")
    elif isinstance(obj, float) and not math.isfinite(obj):
        raise InfeasibleError(f"{path} = {obj}: not finite for these parameters")


def cmd_bound(args: argparse.Namespace) -> int:
    """Table and figures: paper's line search, best v = 0 and Problem 1 per cost preset."""
    from pathlib import Path

    from ..model.problem import COST_PRESETS, check_finite
    from ..problem1.reduced import X4_MIN
    from .bound import bound_figure, bound_study, format_bound_table, study_dict
    from .io import write_text
    if args.cost is not None or args.weights is not None:
        raise ProblemError("bound compares cost presets; choose them with --presets, "
                           "not --cost/--weights")
    for name in args.presets:
        if name not in COST_PRESETS:
            raise ProblemError(f"unknown cost preset {name!r} in --presets; choose from "
                               f"{', '.join(COST_PRESETS)}")
    check_output_dir(args.out, "--out")
    s = _settings(args, _PROBLEM_KEYS + ("x4_min",))
    if s.get("engine") not in (None, "reference"):
        raise ProblemError(f"bound runs the reference engine only, got --engine {s['engine']}")
    problem = problem_from_settings(s)
    x4_min = check_finite("x4_min", s["x4_min"] if s["x4_min"] is not None else X4_MIN,
                          positive=True)
    log = (lambda line: print(line, file=sys.stderr, flush=True)) if not args.quiet else None
    studies = bound_study(problem, args.presets, x4_min=x4_min, log=log)
    table = format_bound_table(studies)
    out = Path(args.out)
    data = study_dict(studies)
    written = [write_json(out / "bound.json", data), write_text(out / "bound.md", table + "\n")]
    if not args.no_figures:
        written += [bound_figure(st, out / f"bound_{st.cost}.png") for st in studies]
    if args.json:
        print(to_json(data, indent=None))
    else:
        print(table)
        print("\nwrote " + ", ".join(str(w) for w in written))
    return 0


def cmd_build_fmus(args: argparse.Namespace) -> int:
    from ..fmubuild import build_fmus
    from ..fmubuild.generate import write_generated
    from ..fmus import models_dir

    def log(line: str) -> None:
        print(line, file=sys.stderr, flush=True)

    if args.out is not None:
        check_output_dir(args.out, "--out")
    if args.generate:
        from ..fmubuild.golden import write_golden
        for path in write_generated():
            log(f"regenerated {path}")
        for path in write_golden():
            log(f"wrote golden {path}")
    built = build_fmus(args.out, kinds=args.kind, log=log, use_cache=args.cache)
    for paths in built.values():
        for path in paths:
            print(path)
    if args.out is None:
        log(f"(models folder {models_dir()})")
    return 0


def cmd_design(args: argparse.Namespace) -> int:
    from ..designs import describe_design, format_design
    params = dict(args.param or [])
    if args.workflow:
        return _design_workflow(args, params)
    import numpy as np
    try:
        info = describe_design(args.name, equilibrium=args.equilibrium,
                               stiffness=args.stiffness, **params)
    except (np.linalg.LinAlgError, ArithmeticError) as exc:
        raise InfeasibleError(f"design {args.name!r} with {params or 'its defaults'} has no "
                              f"finite description: {exc}") from None
    _check_finite_tree(info)
    print(to_json(info, indent=None) if args.json else format_design(info))
    return 0


def _design_workflow(args: argparse.Namespace, params: dict) -> int:
    from ..model.problem import Motion, Problem
    from .workflow import format_workflow_table, physical_workflow
    problem = Problem(Motion.duffing(), horizon=args.horizon)
    print(f"design {args.name}: W from the design, optimal x3° on the ideal model, then the "
          f"PhysicalActuator FMU for three cases ...", file=sys.stderr, flush=True)
    result = physical_workflow(args.name, params, problem, bandwidth=args.bandwidth,
                               damping=args.damping, fmus=args.fmus, step=args.step,
                               models_dir=args.models_dir)
    if args.json:
        print(to_json({"design": result.design.name, "parameters": result.design.parameters(),
                       "metric": list(result.metric), "rows": result.rows,
                       "bandwidth": result.bandwidth, "step": result.step,
                       "horizon": problem.horizon}, indent=None))
    else:
        print(format_workflow_table(result))
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    """A design study on Dask: every grid point of SPEC optimised, stored, plotted."""
    from .sweep import load_spec, run_sweep
    from .sweep.plots import plot_sweep
    spec = load_spec(args.spec)
    if args.out is not None:
        check_output_dir(args.out, "--out")
    if args.workers is not None and args.workers < 1:
        raise ProblemError(f"--workers must be >= 1, got {args.workers}")
    res = run_sweep(spec, scheduler=args.scheduler, workers=args.workers, out=args.out,
                    progress=not args.quiet)
    out = Path(res.tables[0]).parent   # where run_sweep wrote (--out or the spec's out)
    plots = []
    if not args.no_plots and res.computed + res.skipped > 0:
        plots = plot_sweep(spec, res.table, f"{out}/plots")
    counts = ", ".join(f"{n} {s}" for s, n in res.counts.items())
    per_point = res.worker_seconds / res.computed if res.computed else float("nan")
    ran = (f", {res.computed} computed in {res.compute_seconds:.1f} s on {res.workers} "
           f"workers ({per_point:.3g} s per point on a worker)" if res.computed else "")
    print(f"{res.total} points: {counts}; {res.skipped} were already finished{ran}\n"
          f"wrote {res.tables[0]}, {res.tables[1]}"
          + (f" and {len(plots)} plot(s) in {out}/plots" if plots else ""))
    for message in res.errors[:5]:
        print(f"{PROG}: task failed (rerun to retry): {message}", file=sys.stderr)
    if res.interrupted:
        print(f"{PROG}: interrupted; {res.computed + res.skipped} of {res.total} points are "
              f"stored, rerun the same command to continue", file=sys.stderr)
        return 130
    return 1 if res.failed else 0


def _sweep_parser(sub) -> None:
    p = sub.add_parser("sweep", help="a design study: optimise every point of a grid on Dask "
                       "(resumable; Parquet, CSV, plots)")
    p.add_argument("spec", metavar="SPEC.toml", help="sweep spec: [base] settings, [axes] "
                   "(see docs/sweeps.md)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run on this existing Dask cluster (default: the spec's, else a "
                   "local cluster)")
    p.add_argument("--workers", type=int, help="local cluster: worker processes (default: the "
                   "spec's, else this machine's cores)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: the spec's out, else "
                   "results/sweep-<spec name>)")
    p.add_argument("--no-plots", action="store_true", help="skip the plots")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_sweep)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog=PROG, description="Embody a desired periodic motion in a variable stiffness "
        "actuator with the least control effort (Visser, Stramigioli, Bicchi).")
    from .. import __version__
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("reproduce", help="reproduce the paper's Section 6 (table, JSON, figures)")
    p.add_argument("--out", default="results", help="output folder (results)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--horizon", type=float, default=D.HORIZON,
                   help="Duffing horizon T [s]; the paper's numbers are compared only at its "
                        "own T (%(default)g)")
    p.add_argument("--no-problem1", action="store_true",
                   help="skip Problem 1 in full (the `bound` step, a few minutes)")
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser("optimize", help="find the optimal initial equilibrium and stiffness")
    _problem_flags(p)
    o = p.add_argument_group("optimizer")
    o.add_argument("--method", choices=("linesearch", "scan", "minimize"),
                   help="linesearch (paper, default), scan (brute force), minimize (Brent)")
    o.add_argument("--x3-init", dest="x3_init", type=float,
                   help="line search start (default: time average of the desired motion)")
    o.add_argument("--eps1", type=float, help="line search initial step (0.2)")
    o.add_argument("--delta", type=float, help="line search threshold (0.005)")
    o.add_argument("--max-iter", dest="max_iter", type=int, help="line search steps (100)")
    o.add_argument("--bounds", type=float, nargs=2, metavar=("LO", "HI"),
                   help="x3° interval for scan/minimize (default: range of the motion)")
    o.add_argument("--points", type=int, help="scan grid points per level (201)")
    o.add_argument("--refine", type=int, help="scan refinement levels (2)")
    o.add_argument("--grid-points", dest="grid_points", type=int,
                   help="minimize bracketing grid (21)")
    o.add_argument("--xatol", type=float, help="minimize tolerance on x3° (1e-6)")
    o.add_argument("--json", action="store_true", help="print one JSON object")
    o.add_argument("--out", metavar="FILE", help="also write the JSON result to FILE")
    o.add_argument("-v", "--verbose", action="store_true", help="show every simulation")
    p.set_defaults(func=cmd_optimize)

    p = sub.add_parser("simulate", help="one closed-loop run; CSV and optional plot")
    _problem_flags(p)
    r = p.add_argument_group("run")
    r.add_argument("--x3-0", dest="x3_0", type=float,
                   help="initial equilibrium x3° (default: time average of the desired motion)")
    r.add_argument("--x4-0", dest="x4_0", type=float,
                   help="initial stiffness x4° (default: from the manifold)")
    r.add_argument("--n-out", dest="n_out", type=int, help="output points (2001)")
    r.add_argument("--csv", default="simulation.csv", help="CSV output (simulation.csv)")
    r.add_argument("--plot", metavar="PNG", help="also plot the run to PNG")
    r.add_argument("--ssp", metavar="FILE", help="run one of our SSP packages (build-fmus "
                   "writes them to models/ssp/) through our master; takes --step, --ordering")
    r.add_argument("--ordering", choices=("gauss-seidel", "jacobi"), default="gauss-seidel",
                   help="--ssp: the master's ordering (gauss-seidel)")
    r.add_argument("--disturbance", metavar="KIND:AMP:START[:DUR]",
                   help="force on the load, pulse or step [N, s]: run the reference and the "
                   "EmbodiedActuator FMU, which must agree (e.g. pulse:1:20:0.5)")
    r.add_argument("--progress", action="store_true", help="show the run's progress on "
                   "stderr also when it is not a terminal (a few lines at most)")
    r.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_simulate)
    p = sub.add_parser("verify", help="CI check: co-simulate the FMUs (or --plant) under "
                       "Gauss-Seidel and Jacobi ordering, compare with the reference")
    _problem_flags(p)
    v = p.add_argument_group("verify")
    v.add_argument("--x3-0", dest="x3_0", type=float,
                   help="initial equilibrium x3° (default: time average of the desired motion)")
    v.add_argument("--steps", type=float, nargs="+", default=[1e-3], metavar="H",
                   help="communication steps [s] (1e-3)")
    v.add_argument("--orderings", nargs="+", choices=("gauss-seidel", "jacobi"),
                   default=["gauss-seidel", "jacobi"], help="master orderings (both)")
    v.add_argument("--tolerance", type=float, default=2e-3,
                   help="largest |J - J_ref| / J_ref (2e-3)")
    v.add_argument("--trajectory-tolerance", dest="trajectory_tolerance", type=float,
                   default=1e-2, help="largest trajectory deviation, per state relative to "
                   "its largest magnitude (1e-2)")
    v.add_argument("--junit", metavar="XML", help="also write the cases as JUnit XML")
    p.set_defaults(func=cmd_verify)
    p = sub.add_parser("bound", help="Problem 1 in full: the optimal v(t) against the "
                       "paper's v = 0, table and figures per cost preset")
    _problem_flags(p)
    b = p.add_argument_group("bound")
    b.add_argument("--presets", nargs="+", default=["reported", "eq13"], metavar="COST",
                   help="cost presets to compare (reported eq13)")
    b.add_argument("--x4-min", dest="x4_min", type=float,
                   help="lower bound on the stiffness x4 in Problem 1 [N/m] (0.01)")
    b.add_argument("--out", default="results", help="folder for bound.json, bound.md and "
                   "bound_<preset>.png (results)")
    b.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_bound)

    p = sub.add_parser("build-fmus", help="build our FMUs (native C and pythonfmu)")
    p.add_argument("--out", metavar="DIR", help="models folder (default $VSA_EMBODY_MODELS "
                   "or the project's models/); FMUs go to DIR/native/ and DIR/python/")
    p.add_argument("--kind", nargs="+", choices=("native", "python"),
                   default=["native", "python"], help="which kinds to build (both)")
    p.add_argument("--no-generate", dest="generate", action="store_false",
                   help="do not rewrite the files generated from the contract (C headers, "
                        "variable tables of fmu_src/INTERFACE.md, stale "
                        "golden results)")
    p.add_argument("--no-cache", dest="cache", action="store_false",
                   help="compile everything, neither reading nor writing the compile cache "
                        "DIR/.build-cache (see docs/native-fmus.md)")
    p.set_defaults(func=cmd_build_fmus)

    p = sub.add_parser("design", help="a concrete actuator design: S, dS/dq, M~ and the W to use")
    p.add_argument("name", help="design name, e.g. antagonistic-quadratic, antagonistic-cubic")
    p.add_argument("--param", nargs="+", metavar="KEY=VALUE", type=_key_value,
                   help="design parameters, e.g. motor_inertia=0.5 spring_constant=0.125")
    p.add_argument("--equilibrium", type=float, help="operating point r̄ [m]")
    p.add_argument("--stiffness", type=float, help="operating point k [N/m]")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    w = p.add_argument_group("workflow: W -> optimal embodiment -> physical plant FMU -> motor "
                             "work (paper's Duffing case)")
    w.add_argument("--workflow", action="store_true", help="run it")
    w.add_argument("--horizon", type=float, default=D.HORIZON, help="T [s] (%(default)g)")
    w.add_argument("--bandwidth", type=float, default=D.SERVO_BANDWIDTH,
                   help="servo bandwidth [rad/s] (%(default)g)")
    w.add_argument("--damping", type=float, default=D.SERVO_DAMPING,
                   help="servo damping ratio (%(default)g)")
    w.add_argument("--step", type=float, default=D.STEP,
                   help="communication step [s] (%(default)g)")
    w.add_argument("--fmus", choices=("native", "python"), default="native")
    w.add_argument("--models-dir", dest="models_dir", metavar="DIR")
    p.set_defaults(func=cmd_design)

    _sweep_parser(sub)
    return parser


def _one_line(exc: BaseException) -> str:
    """An exception's message on one line (library messages may wrap)."""
    return " ".join(str(exc).split())


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status.

    Every failure is one line on stderr, never a traceback: 2 for bad input, 1 for an
    infeasible problem or a failure of the system (an OS error, an internal error;
    ``VSA_EMBODY_TRACEBACK=1`` shows the traceback of the latter), 130 on SIGINT.
    Numerical warnings are not printed: the results are checked for finiteness.
    numpy and scipy are first imported here, inside that handling (``vsa_embody`` and
    this module import them lazily), so a SIGINT while they load is also exit 130.
    """
    try:
        args = build_parser().parse_args(argv)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return args.func(args)
    except ProblemError as exc:
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except InfeasibleError as exc:
        print(f"{PROG}: infeasible: {_one_line(exc)}", file=sys.stderr)
        return 1
    except VsaError as exc:  # e.g. a native build that failed
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except RecursionError:
        print(f"{PROG}: error: input nested too deeply", file=sys.stderr)
        return 2
    except OSError as exc:
        where = f" {exc.filename!r}" if exc.filename else ""
        print(f"{PROG}: error:{where} {exc.strerror or exc}", file=sys.stderr)
        return 1
    except (ArithmeticError, MemoryError) as exc:
        print(f"{PROG}: error: numbers out of range ({type(exc).__name__}: {exc})",
              file=sys.stderr)
        return 1
    except Exception as exc:  # last line of defence: one line, never a traceback
        if os.environ.get("VSA_EMBODY_TRACEBACK"):
            raise
        print(f"{PROG}: internal error: {type(exc).__name__}: {_one_line(exc)}",
              file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
