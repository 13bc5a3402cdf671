"""``vsa-embody simulate``: its flags, their rules and its runner: one closed-loop run on
the reference or the fmu engine, an SSP package (``--ssp``) or a disturbed pair of runs
(``--disturbance``, :mod:`.disturbed`)."""

from __future__ import annotations

import argparse
import dataclasses
import sys

from .. import settings as S
from ..errors import ProblemError
from .io import check_distinct, check_figure_format, check_output, write_csv
from .progress import run_progress
from .scenario import (
    PROBLEM_KEYS,
    add_problem_options,
    engine_options,
    problem_from_settings,
    settings_from_args,
)

KEYS = PROBLEM_KEYS + ("x3_0", "x4_0", "n_out")


def create_command_parser(sub) -> None:
    p = sub.add_parser("simulate", help="one closed-loop run; CSV and optional plot")
    add_problem_options(p)
    r = p.add_argument_group("run")
    for name in ("x3_0", "x4_0", "n_out"):
        S.add_option(r, name)
    r.add_argument("--csv", default="simulation.csv", help="CSV output (simulation.csv)")
    r.add_argument("--plot", metavar="PNG", help="also plot the run to PNG")
    r.add_argument("--ssp", metavar="FILE", help="run an SSP package of a plant and our "
                   "controller (build-fmus writes ours to models/ssp/) through our master, "
                   "wired by its connections, with its parameters; takes --step, "
                   "--ordering, --n-out, --csv, --progress, --quiet")
    r.add_argument("--ordering", choices=("gauss-seidel", "jacobi"), default=None,
                   help="--ssp: the master's ordering (gauss-seidel)")
    r.add_argument("--disturbance", metavar="KIND:AMP:START[:DUR]",
                   help="force on the load, pulse or step [N, s]: run the reference and the "
                   "EmbodiedActuator FMU, which must agree (e.g. pulse:1:20:0.5)")
    for name in ("strategy", "restore_rate", "reembody_rate"):
        S.add_option(r, name)
    r.add_argument("--progress", action="store_true", help="show the run's progress on "
                   "stderr also when it is not a terminal (a few lines at most)")
    r.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.progress and args.quiet:
        raise ProblemError("--progress and --quiet contradict each other; give one")
    for flag, value in (("--disturbance", args.disturbance), ("--scenario", args.scenario),
                        ("--ssp", args.ssp)):
        if value is not None and not value.strip():
            raise ProblemError(f"{flag} is empty; give a value or leave the flag out")
    if args.ssp is not None:
        return _simulate_ssp(args)
    if args.ordering is not None:
        raise ProblemError("--ordering is the --ssp master's; the fmu engine runs "
                           "Gauss-Seidel")
    check_output(args.csv, "--csv")
    check_output(args.plot, "--plot")
    check_figure_format(args.plot)
    check_distinct({"--csv": args.csv, "--plot": args.plot})
    from .joints_scenario import is_joints_scenario, run_simulate
    if is_joints_scenario(args.scenario):
        if args.plot or args.disturbance or args.progress:
            raise ProblemError("--plot, --disturbance and --progress take one-joint scenarios")
        return run_simulate(args, tuple(k for k in KEYS if k != "n_out"))
    s = settings_from_args(args, KEYS)
    if args.plot and s.get("engine") == "fmu":
        raise ProblemError("--plot draws reference runs; plot the CSV of an fmu run instead")
    problem = problem_from_settings(s)
    strategy_flags = [f for f, v in (("--strategy", args.strategy),
                                     ("--restore-rate", args.restore_rate),
                                     ("--reembody-rate", args.reembody_rate)) if v is not None]
    if strategy_flags and not getattr(args, "disturbance", None):
        raise ProblemError(f"{strategy_flags[0]} says what to do after a disturbance; give "
                           "--disturbance too")
    disturbance = None
    if getattr(args, "disturbance", None):
        from ..simulate.disturbance import Disturbance
        if args.progress:
            raise ProblemError("--progress shows the reference or fmu engine's run, not "
                               "--disturbance's pair of runs")
        disturbance = Disturbance.parse(args.disturbance)  # before the desired motion's run
    # scipy is imported once the settings are valid, so bad input fails at once
    from ..simulate.reference import check_finite_columns, desired_mean, simulate
    x3_0 = s["x3_0"] if s["x3_0"] is not None else desired_mean(problem)
    if disturbance is not None and args.strategy is not None:
        return _simulate_strategy(args, s, problem, x3_0, disturbance)
    if disturbance is not None:
        return _simulate_disturbed(args, s, problem, x3_0, disturbance)
    opts = engine_options(s)
    if s.get("engine") == "fmu":
        from ..cosim.master import cosimulate
        res = cosimulate(problem, x3_0, s["x4_0"], output_interval=problem.horizon
                         / (s["n_out"] - 1),
                         progress=run_progress(args, problem.horizon, "fmu"), **opts)
        columns = {name: res.result[name] for name in res.result.dtype.names}
        where = f" (co-simulation of {res.plant.name} and {res.controller.name}, " \
                f"step {res.step:g} s)"
    elif s.get("engine") in ("batch", "compiled"):
        raise ProblemError(f"simulate runs the reference or the fmu engine, not "
                           f"{s['engine']} (it returns costs, not trajectories)")
    else:
        res = simulate(problem, x3_0, s["x4_0"], n_out=s["n_out"],
                       progress=run_progress(args, problem.horizon, "reference"), **opts)
        columns, where = res.columns(), ""
    check_finite_columns(columns, where)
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


#: The flags ``simulate --ssp`` takes: the package is the problem and the wiring, so every
#: other flag is refused rather than ignored.
SSP_FLAGS = ("step", "ordering", "n_out", "csv", "progress", "quiet")


def _refuse_with_ssp(args: argparse.Namespace, parser_defaults: dict) -> None:
    """ProblemError naming the first given flag that ``--ssp`` cannot honour."""
    for dest, value in vars(args).items():
        if dest in SSP_FLAGS or dest in ("command", "func", "ssp"):
            continue
        if value is not None and value is not False and value != parser_defaults.get(dest):
            flag = "--" + dest.replace("_", "-")
            raise ProblemError(f"{flag} cannot be used with --ssp: the package gives the "
                               f"problem, the parameters and the wiring (--ssp takes "
                               f"{', '.join('--' + f.replace('_', '-') for f in SSP_FLAGS)})")


def _simulate_ssp(args: argparse.Namespace) -> int:
    """``simulate --ssp FILE``: an SSP package of a plant and our controller through our
    master, wired by its connections, with its parameter bindings over the FMUs' starts."""
    _refuse_with_ssp(args, {"csv": "simulation.csv"})
    n_out = S.check_value("n_out", args.n_out if args.n_out is not None
                          else S.default("n_out"), where="--n-out")
    step = S.get("step", args.step)
    ordering = args.ordering or "gauss-seidel"
    check_output(args.csv, "--csv")
    from ..cosim.master import cosimulate
    from ..fmubuild.ssp import load_ssp
    case = load_ssp(args.ssp)
    with case.folder:
        res = cosimulate(case.problem, case.x3_0, case.x4_0, step=step,
                         plant=case.plant, controller=case.controller, ordering=ordering,
                         variable_map=case.variable_map,
                         plant_parameters=case.plant_parameters,
                         controller_parameters=case.controller_parameters,
                         output_interval=case.problem.horizon / (n_out - 1),
                         progress=run_progress(args, case.problem.horizon, "fmu"))
    write_csv(args.csv, {name: res.result[name] for name in res.result.dtype.names})
    print(f"x3_0 = {res.x3_0:.9g}, x4_0 = {res.x4_0:.9g}, J = {res.J:.9g} (co-simulation "
          f"of {args.ssp}, step {res.step:g} s, {ordering}); wrote {args.csv}")
    return 0


def _simulate_disturbed(args: argparse.Namespace, s: dict, problem, x3_0: float,
                        d) -> int:
    """simulate --disturbance: the reference and the EmbodiedActuator FMU, which must agree
    (``d`` the parsed :class:`~vsa_embody.simulate.disturbance.Disturbance`)."""
    from .disturbed import AGREEMENT, compare, figure, run_both, summary
    if s.get("x4_0") is not None or s.get("engine") not in (None, "reference", "fmu"):
        raise ProblemError("--disturbance runs the reference and the EmbodiedActuator FMU "
                           "from the manifold stiffness; drop --x4-0 / --engine")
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


def _simulate_strategy(args: argparse.Namespace, s: dict, problem, x3_0: float, d) -> int:
    """simulate --disturbance --strategy NAME (``d`` the parsed disturbance): the ideal
    actuator under the strategy, and the EmbodiedActuator FMU under the same law where the
    strategy runs in one (paper, restore, limitcycle: ``strategies.fmu_law``), which must
    agree; reembody runs in the orchestrator only (``--engine reference`` skips the FMU,
    ``--engine fmu`` requires it).
    """
    from ..simulate.disturbance import Disturbance
    from ..simulate.strategies import (
        REEMBODY_IN_ORCHESTRATOR,
        make_strategy,
        run_strategy,
        settle_time,
    )
    engine = s.get("engine")
    if s.get("x4_0") is not None or engine not in (None, "reference", "fmu"):
        raise ProblemError("--strategy runs the reference and the EmbodiedActuator FMU from "
                           "the manifold stiffness; drop --x4-0, and give --engine only as "
                           "reference (no FMU) or fmu")
    if args.strategy == "reembody" and engine == "fmu":
        raise ProblemError(f"--engine fmu: {REEMBODY_IN_ORCHESTRATOR}; drop --engine fmu")
    if args.progress:
        raise ProblemError("--progress shows the reference or fmu engine's run, not "
                           "--strategy's")
    if args.plot:
        raise ProblemError("--strategy writes the CSV; the figure of every strategy is "
                           "examples/strategy_study.py's")
    if d.kind != "pulse":
        raise ProblemError(f"--strategy answers a pulse (the force passes); got a {d.kind}")
    options = {"restore_rate": S.get("restore_rate", args.restore_rate),
               "reembody_rate": S.get("reembody_rate", args.reembody_rate)}
    strategy = make_strategy(args.strategy, problem, x3_0, **options)
    quiet = dataclasses.replace(strategy)   # reembody's run records its decision in its own
    run = run_strategy(strategy, d, n_out=s["n_out"])
    undisturbed = run_strategy(quiet, Disturbance("pulse", 0.0, d.start, d.duration), n_out=2)
    columns = {"time": run.t, "r": run.x[0], "v": run.x[1], "equilibrium": run.x[2],
               "stiffness": run.x[3], "energy": run.energy,
               "disturbance_force": d.force(run.t)}
    fmu_note, disagree = _strategy_fmu(strategy, run, d, s, engine, columns)
    write_csv(args.csv, columns)
    settle = settle_time(run, d.end)
    chosen = ("" if run.new_start is None else
              f", re-embodied at {d.end:g} s on x3 = {run.new_start[0]:.6g}, "
              f"x4 = {run.new_start[1]:.6g}")
    print(f"strategy {args.strategy}: {d.kind} {d.amplitude:g} N at {d.start:g} s for "
          f"{d.duration:g} s; E {run.energy[0]:.6g} -> {run.energy[-1]:.6g} (desired "
          f"{run.E_d:.6g}); within 1 % "
          + ("never" if settle == float("inf") else f"{settle:.4g} s after the pulse")
          + f"; J ({problem.cost_label}) = {run.J:.9g} (undisturbed {undisturbed.J:.9g})"
          f"{chosen}; {fmu_note}; wrote {args.csv}")
    if disagree is not None:
        from .disturbed import AGREEMENT
        print(f"error: the reference and the EmbodiedActuator FMU disagree by "
              f"{disagree:.3g} > {AGREEMENT:g}", file=sys.stderr)
        return 1
    return 0


def _strategy_fmu(strategy, run, d, s: dict, engine: str | None,
                  columns: dict) -> tuple[str, float | None]:
    """The EmbodiedActuator FMU's run of a strategy's law next to the reference ``run``
    (its columns added to ``columns`` as fmu_<name>): (what to say, the state difference
    when it exceeds the agreement, else None).  reembody and ``--engine reference``:
    no FMU run."""
    import numpy as np

    from ..simulate.strategies import fmu_law
    if engine == "reference":
        return "FMU not run (--engine reference)", None
    if strategy.name == "reembody":
        return "reference only (reembody runs in the orchestrator, not in an FMU)", None
    from ..cosim.disturbance import fmu_disturbed
    from .disturbed import AGREEMENT, embodied_fmu
    problem, restore = fmu_law(strategy)
    fmu = fmu_disturbed(problem, strategy.x3_0, d, embodied_fmu(s.get("models_dir")),
                        n_out=s["n_out"], restore=restore)
    if fmu.t.shape != run.t.shape or not np.allclose(fmu.t, run.t, rtol=0, atol=1e-9):
        raise ProblemError("the reference and FMU runs have different output grids")
    columns.update(fmu_r=fmu.x[0], fmu_v=fmu.x[1], fmu_equilibrium=fmu.x[2],
                   fmu_stiffness=fmu.x[3])
    diff = float(np.max(np.abs(fmu.x - run.x)))
    return (f"EmbodiedActuator FMU: J off by {abs(fmu.J - run.J):.2g}, state by {diff:.2g}",
            diff if diff > AGREEMENT else None)
