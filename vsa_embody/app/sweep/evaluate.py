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
    from . import joints
    if points and joints.is_joints(points[0]["settings"]):  # an n-joint sweep: its stages
        return [joints.evaluate_point(p) for p in points]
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
    plants: list[dict] = []  # the physical plant's cases of the points with motor work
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
                plants.append(_plant_cases(row, point["settings"], problem, best.x3_0,
                                           fixed.x3_0))
            except (InfeasibleError, ProblemError) as exc:
                _failed(row, "physical plant", exc)
            continue
        row["status"] = "ok"
    _run_plants(plants)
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


#: The physical plant's cases of a point: row suffix, which problem (variable / fixed).
PLANT_CASES = (("optimal", "base"), ("first_guess", "base"), ("fixed", "fixed"))


def _plant_cases(row: dict, s: dict, problem, x3_optimal: float, x3_fixed: float) -> dict:
    """A point's three physical-plant cases (the optimum, the first guess, the fixed-
    stiffness optimum), with the controller's W = M~ of the design, and the first guess's
    ideal J on the point's engine (written into ``row``)."""
    from ...designs.physical import Servo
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
    row["x3_0_first_guess"], row["J_first_guess"] = x3_first, J_first
    servo = plant_servo(s)
    return {"row": row, "design": design, "problems": {"base": base, "fixed": fixed},
            "x3": {"optimal": x3_optimal, "first_guess": x3_first, "fixed": x3_fixed},
            "servo": Servo.from_bandwidth(design, servo["bandwidth"], servo["damping"]),
            "engine": physical_engine(s.get("engine"))}


def _on_compiled_plant(case: dict) -> bool:
    """Whether a point's plant runs in the compiled engine (see ``simulate_physical``'s
    ``engine``: None takes it where it is built and knows the design)."""
    from ...simulate import compiled_physical as cp
    if case["engine"] == "reference":
        return False
    reason = cp.unsupported_reason(case["problems"]["base"], case["design"])
    if case["engine"] == "compiled" and reason is not None:
        raise ProblemError(f"engine 'compiled' cannot run this physical plant: {reason}")
    return reason is None and (case["engine"] == "compiled" or cp.availability()[0])


def _run_plants(cases: list[dict]) -> None:
    """Run the physical cases of a chunk's points and fill their rows: those on the compiled
    plant in one batched C call, the others one by one (scipy)."""
    compiled, single = [], []
    for case in cases:
        try:
            (compiled if _on_compiled_plant(case) else single).append(case)
        except ProblemError as exc:
            _failed(case["row"], "physical plant", exc)
    if compiled:
        _run_compiled_plants(compiled)
    for case in single:
        try:
            for suffix, which in PLANT_CASES:
                res = run_physical(case["problems"][which], case["design"], case["x3"][suffix],
                                   engine="reference", servo=case["servo"])
                _store_work(case["row"], suffix, res.motor_work, res.motor_work_per_motor)
        except (InfeasibleError, ProblemError) as exc:
            _failed(case["row"], "physical plant", exc)
            continue
        _finish(case["row"])


def _run_compiled_plants(cases: list[dict]) -> None:
    from ...simulate.compiled_physical import compiled_physical_batch
    probs, designs, servos, x3 = [], [], [], []
    for case in cases:
        for suffix, which in PLANT_CASES:
            probs.append(case["problems"][which])
            designs.append(case["design"])
            servos.append(case["servo"])
            x3.append(case["x3"][suffix])
    batch = compiled_physical_batch(probs, designs, x3, servos=servos)
    messages = batch.messages()
    for k, case in enumerate(cases):
        lost = [i for i in range(3 * k, 3 * k + 3) if not batch.feasible[i]]
        if lost:
            i = lost[0]
            case["row"].update(status="infeasible", reason=(
                f"physical plant: {case['design'].name!r} from x3_0 = {x3[i]} left its valid "
                f"range: {messages[i]}"))
            continue
        for j, (suffix, _) in enumerate(PLANT_CASES):
            _store_work(case["row"], suffix, float(batch.motor_work[3 * k + j]),
                        float(batch.motor_work_per_motor[3 * k + j]))
        _finish(case["row"])


def _store_work(row: dict, suffix: str, e_abs: float, e_sum: float) -> None:
    row[f"E_abs_{suffix}"], row[f"E_sum_{suffix}"] = e_abs, e_sum


def _finish(row: dict) -> None:
    """The motor work's savings; the point is ok."""
    row["E_abs_saving_fixed"] = _ratio_saving(row["E_abs_optimal"], row["E_abs_fixed"])
    row["E_abs_saving_first_guess"] = _ratio_saving(row["E_abs_optimal"],
                                                    row["E_abs_first_guess"])
    row["status"] = "ok"


def run_physical(problem, design, x3_0: float, *, engine: str | None, **servo):
    """One physical-plant run for its motor work (two output samples: E_abs and E_sum are
    integrated as states, so the output grid does not change them)."""
    from ...simulate.physical import simulate_physical
    return simulate_physical(problem, design, x3_0, n_out=2, engine=engine, **servo)


__all__ = ["COLUMNS", "empty_row", "evaluate_chunk", "evaluate_point", "physical_engine",
           "run_physical"]
