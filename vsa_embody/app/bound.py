"""`vsa-embody bound`: how much cost the paper's restriction v = 0 leaves on the table.

For one scenario and each cost preset: J of the paper's line search, J of the
best v = 0 embodiment (bounded Brent over x3°), and J* of Problem 1 in full
(:func:`vsa_embody.problem1.solve_problem1`), with the gap in %; under a cost
without control term also the exact pointwise bound, which J* must match.
The figure shows x3(t), x4(t) and u(t) of the best v = 0 embodiment and of the
Problem 1 optimum side by side.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InfeasibleError, ProblemError
from ..model.problem import Problem
from ..problem1 import pointwise_bound, solve_problem1
from ..problem1.motion import desired_motion_dense
from ..search.methods import linesearch, minimize
from ..simulate.reference import SimulationResult, simulate


@dataclass
class BoundRow:
    """One line of the table: a method's start, cost and the gap to J*."""

    cost: str
    method: str
    x3_0: float
    x4_0: float
    J: float
    gap_percent: float | None = None
    note: str = ""


@dataclass
class PresetStudy:
    """Everything computed for one cost preset."""

    cost: str
    rows: list[BoundRow]
    v0: SimulationResult = field(repr=False)
    optimum: object = field(repr=False)
    seconds: float = 0.0
    figure: Path | None = None


def gap_percent(J: float, J_star: float, atol: float = 1e-9) -> float:
    """100 (J - J*)/J, or 0 where the two agree to ``atol`` (e.g. both 0, the harmonic case)."""
    if abs(J - J_star) <= atol * max(1.0, abs(J)):
        return 0.0
    return 100.0 * (J - J_star) / J


def study_preset(problem: Problem, cost: str, *, x4_min: float | None = None,
                 log: Callable[[str], None] | None = None) -> PresetStudy:
    """Line search, best v = 0 and Problem 1 for ``problem`` under ``cost``
    (``x4_min`` None: the registry's)."""
    say = log or (lambda _s: None)
    p = problem.with_(cost=cost)
    t0 = time.perf_counter()
    say(f"[{p.cost_label}] paper's line search (v = 0) ...")
    ls = linesearch(p)
    say(f"[{p.cost_label}]   J = {ls.J:.6f} at x3° = {ls.x3_0:.6f} ({ls.evaluations} runs); "
        "best v = 0 embodiment (Brent) ...")
    best = minimize(p)
    say(f"[{p.cost_label}]   J = {best.J:.6f} at x3° = {best.x3_0:.6f} ({best.evaluations} "
        "runs); Problem 1 by collocation ...")
    motion = desired_motion_dense(p)
    opt = solve_problem1(p, x4_min=x4_min, start=best.x3_0, motion=motion,
                         progress=lambda n, J: say(f"[{p.cost_label}]   {n} intervals: "
                                                   f"J = {J:.10g}"))
    gap, gap_ls = gap_percent(best.J, opt.J), gap_percent(ls.J, opt.J)
    rows = [BoundRow(p.cost_label, "line search, v = 0 (paper)", ls.x3_0, ls.x4_0, ls.J,
                     gap_ls, f"{ls.evaluations} runs"),
            BoundRow(p.cost_label, "best v = 0 (Brent over x3°)", best.x3_0, best.x4_0,
                     best.J, gap, f"{best.evaluations} runs"),
            BoundRow(p.cost_label, "Problem 1 (optimal v)", opt.x3_0, opt.x4_0, opt.J, None,
                     f"{opt.intervals} intervals x {opt.degree}, " +
                     ("converged" if opt.converged else "NOT converged"))]
    if p.weights[2] == 0.0:
        say(f"[{p.cost_label}] exact pointwise bound ...")
        b = pointwise_bound(p, x4_min=x4_min, motion=motion)
        rows.append(BoundRow(p.cost_label, "pointwise bound (exact)", b.x3_0, b.x4_0, b.J,
                             None, f"J* - bound = {opt.J - b.J:.2e}"))
    v0 = opt.start_run  # the best v = 0 embodiment, simulated once as Problem 1's guess
    if v0 is None:
        v0 = simulate(p, best.x3_0, n_out=opt.t.size)
    return PresetStudy(p.cost_label, rows, v0, opt, time.perf_counter() - t0)


def _stderr_log(line: str) -> None:
    """The progress log of a preset studied in a worker process: a line on stderr."""
    import sys
    print(line, file=sys.stderr, flush=True)


def bound_study(problem: Problem, costs: Sequence[str] = ("reported", "eq13"), *,
                x4_min: float | None = None, log: Callable[[str], None] | None = None,
                workers: int | None = None, figures: str | Path | None = None
                ) -> list[PresetStudy]:
    """:func:`study_preset` for each cost preset, in that order; with ``figures`` (a folder)
    each study also draws its :func:`bound_figure` there as ``bound_<preset>.png``
    (``PresetStudy.figure``).

    The presets are independent, so they run in parallel processes, one per preset up to
    ``workers`` (default: the number of cores); there a given ``log`` becomes a line on
    stderr per message.  ``workers`` = 1, or a platform without ``fork``, runs them here
    one after the other.
    """
    import multiprocessing
    import os

    from ..search.motion import motion_mean
    costs = list(costs)
    # bad input (a start the problem's scale cannot hold, a ProblemError) fails here, in
    # one line, before any process starts: the line search's first start, the motion's mean
    # (an infeasible one is the optimisers' to handle)
    try:
        problem.initial_state(motion_mean(problem))
    except InfeasibleError:
        pass
    n = min(len(costs), workers or os.cpu_count() or 1)
    if n <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        return [_study_and_figure(problem, c, x4_min, log, figures) for c in costs]
    from concurrent.futures import ProcessPoolExecutor
    worker_log = _stderr_log if log is not None else None
    with ProcessPoolExecutor(n, mp_context=multiprocessing.get_context("fork")) as pool:
        futures = [pool.submit(_study_and_figure, problem, c, x4_min, worker_log, figures)
                   for c in costs]
        return [f.result() for f in futures]


def _study_and_figure(problem: Problem, cost: str, x4_min: float | None,
                      log: Callable[[str], None] | None,
                      figures: str | Path | None) -> PresetStudy:
    """:func:`study_preset`, and its figure in the folder ``figures`` unless None."""
    study = study_preset(problem, cost, x4_min=x4_min, log=log)
    if figures is not None:
        study.figure = bound_figure(study, Path(figures) / f"bound_{study.cost}.png")
    return study


def format_bound_table(studies: Sequence[PresetStudy]) -> str:
    """Markdown table: one row per method and preset; gap = (J - J*)/J."""
    lines = ["| cost | method | x3° [m] | x4° [N/m] | J | gap to J* | note |",
             "|---|---|---:|---:|---:|---:|---|"]
    for s in studies:
        for r in s.rows:
            gap = "" if r.gap_percent is None else f"{r.gap_percent:.3f} %"
            lines.append(f"| {r.cost} | {r.method} | {r.x3_0:.5f} | {r.x4_0:.5f} | "
                         f"{r.J:.4f} | {gap} | {r.note} |")
    return "\n".join(lines)


def bound_figure(study: PresetStudy, path: str | Path, window: float | None = None) -> Path:
    """x3, x4, u of the best v = 0 embodiment (left) and of the Problem 1 optimum (right).

    ``window`` [s] limits the time axis (default: four periods of the desired motion).
    """
    from .plotting import plt, save_figure
    opt, v0 = study.optimum, study.v0
    period = opt.motion.period or opt.problem.horizon
    window = min(window or 4 * period, opt.problem.horizon)
    fig, axes = plt.subplots(3, 2, figsize=(10, 7), sharex=True, sharey="row")
    series = [("best v = 0 embodiment", v0.t, v0.x[2], v0.x[3], v0.u, v0.x3_0, v0.x4_0, v0.J),
              ("Problem 1 optimum (optimal v)", opt.t, opt.x3, opt.x4, opt.u, opt.x3_0,
               opt.x4_0, opt.J)]
    for col, (title, t, x3, x4, u, x3_0, x4_0, J) in enumerate(series):
        sel = t <= window
        axes[0, col].plot(t[sel], x3[sel], "k", lw=1)
        axes[0, col].axhline(x3_0, color="0.5", ls="--", lw=0.8)
        axes[1, col].plot(t[sel], x4[sel], "k", lw=1)
        axes[1, col].axhline(x4_0, color="0.5", ls="--", lw=0.8)
        axes[2, col].plot(t[sel], u[0][sel], lw=1, label="$u_1 = \\dot x_3$ [m/s]")
        axes[2, col].plot(t[sel], u[1][sel], lw=1, label="$u_2 = \\dot x_4$ [N/(m s)]")
        axes[0, col].set_title(f"{title}\nJ ({study.cost}) = {J:.4f} over "
                               f"{opt.problem.horizon:g} s", fontsize=9)
        axes[2, col].set_xlabel("t [s]")
        for ax in axes[:, col]:
            ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("$x_3$ = r̄ [m]")
    axes[1, 0].set_ylabel("$x_4$ = k [N/m]")
    axes[2, 0].set_ylabel("u")
    axes[2, 1].legend(fontsize=8, loc="upper right")
    fig.suptitle(f"v = 0 against Problem 1 ({study.cost} cost), first {window:.1f} s; "
                 "dashed: initial values", fontsize=10)
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out


#: The FMUs that take the Problem 1 controller's parameter set (the same names in both).
CONTROLLER_FMUS = ("EmbodiedActuator", "EmbodimentController")


def v_coefficient_names(model: str = "EmbodiedActuator") -> tuple[str, ...]:
    """The scalar names of the FMU's ``v_coefficients`` (v_a0 ... v_aK, v_b1 ... v_bK)."""
    from ..contract import contract
    return tuple(v.name for v in contract(model).variables if v.array == "v_coefficients")


def fmu_parameter_set(study: PresetStudy, periodic) -> dict[str, float]:
    """The Problem 1 controller as the FMUs' parameters, name -> value.

    The problem (mass, c0 ... c7, W, the cost weights, position_start, velocity_start),
    the optimum's start (equilibrium_start, stiffness_start), v_period and the periodic
    v's coefficients padded with zero harmonics to the FMUs' K: every name is a variable
    of EmbodiedActuator and of EmbodimentController.
    """
    from ..cosim.wiring import controller_start_values
    opt = study.optimum
    p = opt.problem
    x0 = p.initial_state(opt.x3_0, opt.x4_0)
    names = v_coefficient_names()
    for model in CONTROLLER_FMUS[1:]:
        if v_coefficient_names(model) != names:
            raise ProblemError(f"{model} and {CONTROLLER_FMUS[0]} disagree on the v "
                               "coefficients' names")
    k = (len(names) - 1) // 2
    if periodic.harmonics > k:
        raise ProblemError(f"the periodic v has {periodic.harmonics} harmonics; the FMUs take "
                           f"{k}")
    common = ("mass", *(f"c{i}" for i in range(8)), "W11", "W12", "W22",
              "weight_equilibrium", "weight_stiffness", "weight_control", "position_start",
              "velocity_start", "equilibrium_start", "stiffness_start")
    start = controller_start_values(p, x0)
    values = {name: float(start[name]) for name in common}
    values["v_period"] = float(periodic.period)
    values.update(zip(names, (float(c) for c in periodic.coefficients(k)), strict=True))
    return values


def write_parameter_files(values: dict[str, float], cost: str, ssv: str | None,
                          params_json: str | None) -> list[Path]:
    """Write ``values`` as an SSP 1.0 parameter set (``ssv``, named ``problem1_<cost>``)
    and/or a flat JSON object name -> value (``params_json``), atomically."""
    from ..fmubuild.ssp import ssv_xml
    from .io import write_bytes, write_json
    written = []
    if ssv:
        written.append(write_bytes(ssv, ssv_xml(values, name=f"problem1_{cost}")))
    if params_json:
        written.append(write_json(params_json, values))
    return written


def study_dict(studies: Sequence[PresetStudy]) -> dict:
    """JSON-ready summary (rows and the optimum's scalars per preset)."""
    return {s.cost: {"rows": [r.__dict__ for r in s.rows], "optimum": s.optimum.to_dict(),
                     "seconds": s.seconds} for s in studies}


__all__ = ["BoundRow", "PresetStudy", "bound_figure", "bound_study", "fmu_parameter_set",
           "format_bound_table", "gap_percent", "study_dict", "study_preset",
           "v_coefficient_names", "write_parameter_files"]
