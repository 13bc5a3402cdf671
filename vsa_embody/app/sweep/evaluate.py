"""What a grid point computes; a chunk of points is one Dask task on a worker.

For a point's settings:

1. the optimal embodiment x3°, x4°, J with variable stiffness (the settings' method,
   ``minimize`` by default, on the settings' engine: the fastest built when unset);
2. the same with fixed stiffness (u2 = 0), and the saving 1 - J / J_fixed;
3. with ``motor_work``, the physical plant's motor work E_abs and E_sum [J]
   (:func:`vsa_embody.simulate.physical.simulate_physical`, compiled or scipy as the
   engine says) for the optimum, the line search's first guess and the fixed-stiffness
   optimum, with the controller's W = M~ of the design (as
   :func:`vsa_embody.app.workflow.motor_work_comparison`).

The optimisations of all points of a chunk run side by side
(:func:`vsa_embody.search.lockstep.optimize_many`): on the compiled engine their
simulations go to one C call per round, with the results each optimisation gives alone.

A stage that is infeasible stops the point: its row has status ``infeasible``, the
reason names the stage, and the figures of the stages before it are kept.  Input
that is only invalid in combination (axes validated one at a time) gives
``invalid``.  Both are final results (a rerun does not repeat them).
"""

from __future__ import annotations

import inspect
import math
import os
import socket
import time

from ...errors import InfeasibleError, ProblemError
from ...settings import canonical
from ..scenario import engine_options, optimizer_options, problem_from_settings
from .spec import plant_servo, worker_settings

#: Result columns of a point besides its index, key and axis values:
#: name -> (unit, description).  Costs are in the units of the problem's cost reading.
COLUMNS: dict[str, tuple[str, str]] = {
    "status": ("", "ok, infeasible (reason says where) or invalid"),
    "reason": ("", "why a point is not ok (empty when ok)"),
    "x3_0": ("m", "optimal initial equilibrium x3° (variable stiffness)"),
    "x4_0": ("N/m", "optimal initial stiffness x4° on the manifold"),
    "J": ("cost", "optimal cost J (eq. 13, the problem's cost reading)"),
    "evaluations": ("", "simulations the variable-stiffness optimisation ran"),
    "x3_0_fixed": ("m", "optimal x3° with fixed stiffness (u2 = 0)"),
    "x4_0_fixed": ("N/m", "x4° of the fixed-stiffness optimum"),
    "J_fixed": ("cost", "optimal cost with fixed stiffness"),
    "saving": ("1", "1 - J / J_fixed: what variable stiffness saves"),
    "x3_0_first_guess": ("m", "the line search's first guess (time average of x1)"),
    "J_first_guess": ("cost", "cost at the first guess"),
    "E_abs_optimal": ("J", "motor work ∫|tau.q'| dt at the optimum (physical plant)"),
    "E_sum_optimal": ("J", "motor work ∫ sum|tau_i q_i'| dt at the optimum"),
    "E_abs_first_guess": ("J", "E_abs at the first guess"),
    "E_sum_first_guess": ("J", "E_sum at the first guess"),
    "E_abs_fixed": ("J", "E_abs at the fixed-stiffness optimum"),
    "E_sum_fixed": ("J", "E_sum at the fixed-stiffness optimum"),
    "E_abs_saving_fixed": ("1", "1 - E_abs_optimal / E_abs_fixed"),
    "E_abs_saving_first_guess": ("1", "1 - E_abs_optimal / E_abs_first_guess"),
    "seconds": ("s", "wall time the worker spent on the point"),
    "cpu_seconds": ("s", "CPU time the worker process spent on it (below seconds: a shared "
                         "machine)"),
    "worker": ("", "host:pid of the worker process"),
}
#: The text columns (every other column is a float).
TEXT_COLUMNS = ("status", "reason", "worker")


def empty_row(point: dict) -> dict:
    """A row with every column present (NaN / empty), for stable table types."""
    row = {"index": point["index"], "key": point["key"], **point["values"]}
    row.update({c: ("" if c in TEXT_COLUMNS else math.nan) for c in COLUMNS})
    return row


def _ratio_saving(best: float, other: float) -> float:
    return 1.0 - best / other if other and math.isfinite(other) else math.nan


def evaluate_point(point: dict) -> dict:
    """The result row of one point (a dict with ``index``, ``key``, ``values``,
    ``settings``, ``motor_work``).  Never raises for infeasible or invalid input."""
    return evaluate_chunk([point])[0]


def evaluate_chunk(points: list[dict]) -> list[dict]:
    """The rows of a chunk of points (one Dask task), in order.  The wall and CPU time
    of the chunk is shared equally among its points (``seconds``, ``cpu_seconds``)."""
    from ...search.lockstep import Job, optimize_many
    t0, c0 = time.perf_counter(), time.process_time()
    worker = f"{socket.gethostname()}:{os.getpid()}"
    rows = [empty_row(p) for p in points]
    live: list[tuple[dict, dict, object]] = []  # (point, row, problem) of points still ok
    jobs = []
    for point, row in zip(points, rows):
        row["worker"] = worker
        s = point["settings"]
        try:
            problem = problem_from_settings(s)
            opts = optimizer_options(worker_settings(s))
        except ProblemError as exc:
            row.update(status="invalid", reason=f"settings: {exc}")
            continue
        method = str(s["method"])
        jobs += [Job(problem, method, opts),
                 Job(problem.with_(fixed_stiffness=True), method, opts)]
        live.append((point, row, problem))
    results = optimize_many(jobs)
    for k, (point, row, problem) in enumerate(live):
        best, fixed = results[2 * k], results[2 * k + 1]
        if _failed(row, "variable stiffness", best):
            continue
        row.update(x3_0=best.x3_0, x4_0=best.x4_0, J=best.J, evaluations=best.evaluations)
        if _failed(row, "fixed stiffness", fixed):
            continue
        row.update(x3_0_fixed=fixed.x3_0, x4_0_fixed=fixed.x4_0, J_fixed=fixed.J,
                   saving=_ratio_saving(best.J, fixed.J))
        if point["motor_work"]:
            try:
                _motor_work(row, point["settings"], problem, best.x3_0, fixed.x3_0)
            except InfeasibleError as exc:
                row.update(status="infeasible", reason=f"physical plant: {exc}")
                continue
            except ProblemError as exc:
                row.update(status="invalid", reason=f"physical plant: {exc}")
                continue
        row["status"] = "ok"
    share = 1.0 / max(len(rows), 1)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    for row in rows:
        row["seconds"], row["cpu_seconds"] = seconds * share, cpu * share
    return rows


def _failed(row: dict, stage: str, result) -> bool:
    """Mark ``row`` infeasible / invalid when ``result`` is the exception a stage raised;
    anything else an optimisation raised is a bug, raised here."""
    if isinstance(result, InfeasibleError):
        row.update(status="infeasible", reason=f"{stage}: {result}")
        return True
    if isinstance(result, ProblemError):
        row.update(status="invalid", reason=f"{stage}: {result}")
        return True
    if isinstance(result, BaseException):
        raise result
    return False


def physical_engine(engine: object) -> str | None:
    """The physical plant's engine for a point's ``engine`` setting: ``compiled`` for the
    compiled engine, ``reference`` (scipy) for the others, None (the fastest built) when
    unset."""
    if engine is None:
        return None
    return "compiled" if canonical("engine", str(engine)) == "compiled" else "reference"


def _motor_work(row: dict, s: dict, problem, x3_optimal: float, x3_fixed: float) -> None:
    """E_abs and E_sum of the optimum, the first guess and the fixed-stiffness optimum on
    the design's physical plant, and the first guess's ideal J (all on the point's
    engine)."""
    from ...designs.registry import get_design
    from ...search.engines import CostEvaluator, resolve_engine
    from ...search.motion import motion_mean
    from ...simulate.physical import problem_for_design
    design = get_design(str(s["design"]), **dict(s.get("design_params") or {}))
    base = problem_for_design(problem.with_(fixed_stiffness=False), design)
    fixed = base.with_(fixed_stiffness=True)
    x3_first = motion_mean(base)
    options = engine_options(worker_settings(s))
    engine = resolve_engine(s.get("engine"), "reference", options)  # type: ignore[arg-type]
    with CostEvaluator(base, engine, **options) as ev:
        J_first = ev(x3_first)
    if not math.isfinite(J_first):
        raise InfeasibleError(f"the first guess x3_0 = {x3_first:.6g} has no finite cost: "
                              f"{ev.last_error or 'the run lost its stiffness'}")
    servo = plant_servo(s)
    plant = physical_engine(s.get("engine"))
    for suffix, prob, x3 in (("optimal", base, x3_optimal), ("first_guess", base, x3_first),
                             ("fixed", fixed, x3_fixed)):
        res = run_physical(prob, design, x3, engine=plant, **servo)
        row[f"E_abs_{suffix}"] = res.motor_work
        row[f"E_sum_{suffix}"] = res.motor_work_per_motor
    row["x3_0_first_guess"] = x3_first
    row["J_first_guess"] = J_first
    row["E_abs_saving_fixed"] = _ratio_saving(row["E_abs_optimal"], row["E_abs_fixed"])
    row["E_abs_saving_first_guess"] = _ratio_saving(row["E_abs_optimal"],
                                                    row["E_abs_first_guess"])


def run_physical(problem, design, x3_0: float, *, engine: str | None, **servo):
    """One physical-plant run for its motor work (two output samples: E_abs and E_sum are
    integrated as states, so the output grid does not change them)."""
    from ...simulate.physical import simulate_physical
    kwargs = dict(servo, n_out=2)
    if "engine" in inspect.signature(simulate_physical).parameters:
        kwargs["engine"] = engine
    return simulate_physical(problem, design, x3_0, **kwargs)


__all__ = ["COLUMNS", "empty_row", "evaluate_chunk", "evaluate_point", "physical_engine",
           "run_physical"]
