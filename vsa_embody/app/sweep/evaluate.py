"""What one grid point computes; runs on a Dask worker.

For a point's settings:

1. the optimal embodiment x3°, x4°, J with variable stiffness (the settings' method,
   ``minimize`` by default, on the settings' engine);
2. the same with fixed stiffness (u2 = 0), and the saving 1 - J / J_fixed;
3. with ``motor_work``, the physical plant's motor work E_abs and E_sum [J]
   (:func:`vsa_embody.app.workflow.motor_work_comparison`, the scipy plant) for the
   optimum, the line search's first guess and the fixed-stiffness optimum.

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
from ..scenario import optimizer_options, problem_from_settings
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
    from ...search.methods import optimize
    from . import joints
    if joints.is_joints(point["settings"]):  # an n-joint scenario: its own stages
        return joints.evaluate_point(point)
    t0, c0 = time.perf_counter(), time.process_time()
    row = empty_row(point)
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    s = point["settings"]
    stage = "settings"
    try:
        problem = problem_from_settings(s)
        opts = optimizer_options(worker_settings(s))
        method = str(s["method"])
        stage = "variable stiffness"
        best = optimize(problem, method, **opts)
        row.update(x3_0=best.x3_0, x4_0=best.x4_0, J=best.J, evaluations=best.evaluations)
        stage = "fixed stiffness"
        fixed = optimize(problem.with_(fixed_stiffness=True), method, **opts)
        row.update(x3_0_fixed=fixed.x3_0, x4_0_fixed=fixed.x4_0, J_fixed=fixed.J,
                   saving=_ratio_saving(best.J, fixed.J))
        if point["motor_work"]:
            stage = "physical plant"
            _motor_work(row, s, problem, best.x3_0, fixed.x3_0)
        row["status"] = "ok"
    except InfeasibleError as exc:
        row.update(status="infeasible", reason=f"{stage}: {exc}")
    except ProblemError as exc:
        row.update(status="invalid", reason=f"{stage}: {exc}")
    row["seconds"] = time.perf_counter() - t0
    row["cpu_seconds"] = time.process_time() - c0
    return row


def _motor_work(row: dict, s: dict, problem, x3_optimal: float, x3_fixed: float) -> None:
    from ...designs.registry import get_design
    from ..workflow import motor_work_comparison
    design = get_design(str(s["design"]), **dict(s.get("design_params") or {}))
    cases = motor_work_comparison(problem, design, x3_optimal=x3_optimal, x3_fixed=x3_fixed,
                                  n_out=201, **plant_servo(s))
    by = {c["case"]: c for c in cases}
    names = {"optimal": "optimal", "first guess": "first_guess", "fixed stiffness": "fixed"}
    for case, suffix in names.items():
        row[f"E_abs_{suffix}"] = by[case]["motor_work"]
        row[f"E_sum_{suffix}"] = by[case]["motor_work_per_motor"]
    row["x3_0_first_guess"] = by["first guess"]["x3_0"]
    row["J_first_guess"] = by["first guess"]["J_ideal"]
    row["E_abs_saving_fixed"] = _ratio_saving(row["E_abs_optimal"], row["E_abs_fixed"])
    row["E_abs_saving_first_guess"] = _ratio_saving(row["E_abs_optimal"],
                                                    row["E_abs_first_guess"])


def evaluate_chunk(points: list[dict]) -> list[dict]:
    """The rows of a chunk of points: one Dask task."""
    return [evaluate_point(p) for p in points]


__all__ = ["COLUMNS", "empty_row", "evaluate_chunk", "evaluate_point"]
