"""Sweeps of n-joint scenarios: a spec whose ``[base]`` sets ``joints = n``.

The base is an n-joint scenario (:func:`vsa_embody.app.joints_scenario.joints_settings`)::

    [base]
    joints = 2
    mass_matrix = [[1.2, 0.3], [0.3, 0.8]]
    alpha = [1.0, 0.8]
    beta = [-2.0, -1.5]
    gamma = [3.0, 2.0]
    x1_0 = [-2.0, -1.8]
    metric = [[1, 0.2, 0, 0], [0.2, 4, 0, 0], [0, 0, 1.5, 0], [0, 0, 0, 3]]
    horizon = 10.0

    [axes]
    coupling = [0.0, 0.25, 0.5]
    "mass_matrix.0.1" = [0.0, 0.3]

An axis is a scalar n-joint setting (:data:`SCALAR_AXES`: the chain's ``coupling``, the
``horizon``, ``stabilisation``), one joint's entry of a per-joint list, ``alpha.1`` (index
from 0, as the one-joint list axes), or an off-diagonal or diagonal entry of the mass
matrix or the metric, ``mass_matrix.0.1`` / ``metric.1.2``, which sets both symmetric
entries.  Every point runs the joint optimum (:func:`vsa_embody.search.joints.optimize_joints`)
and each joint embodied alone (:func:`~vsa_embody.search.joints.separate_joints`); with
``motor_work`` also their motor work E_abs on a quadratic antagonistic design per joint
(:func:`vsa_embody.simulate.joints.motor_work`).  The result rows hold x3° and x4° as
lists (:data:`LIST_COLUMNS`): list columns in ``results.parquet``, JSON text in
``results.csv``.
"""

from __future__ import annotations

import copy
import math
import os
import socket
import time

from ...errors import InfeasibleError, ProblemError
from ..joints_scenario import PER_JOINT, joints_engine, joints_problem, joints_settings

#: Scalar n-joint settings an axis may vary.
SCALAR_AXES = ("coupling", "horizon", "stabilisation")
#: Matrices whose entries an axis may vary as ``NAME.I.J`` (both symmetric entries).
MATRIX_AXES = ("mass_matrix", "metric")
#: Result columns of an n-joint point besides its index, key and axis values.
COLUMNS: dict[str, tuple[str, str]] = {
    "status": ("", "ok, infeasible (reason says where) or invalid"),
    "reason": ("", "why a point is not ok (empty when ok)"),
    "x3_0": ("m", "joint optimum x3° per joint (a list)"),
    "x4_0": ("N/m", "x4° per joint on the manifold at the joint optimum (a list)"),
    "J": ("cost", "J at the joint optimum (the problem's cost reading)"),
    "evaluations": ("", "simulations the joint optimisation ran"),
    "agree": ("", "Nelder-Mead starts that ended at the joint optimum"),
    "x3_0_separate": ("m", "x3° of each joint embodied alone (a list)"),
    "J_separate": ("cost", "J of the joined separate x3° on the coupled problem"),
    "saving_coordination": ("1", "1 - J / J_separate: what coordination saves"),
    "E_abs_optimal": ("J", "motor work E_abs at the joint optimum (motor_work)"),
    "E_abs_separate": ("J", "motor work E_abs at the separate x3° (motor_work)"),
    "seconds": ("s", "wall time the worker spent on the point"),
    "cpu_seconds": ("s", "CPU time the worker process spent on it"),
    "worker": ("", "host:pid of the worker process"),
}
#: The text columns (as the one-joint sweep's).
TEXT_COLUMNS = ("status", "reason", "worker")
#: Columns holding one value per joint.
LIST_COLUMNS = ("x3_0", "x4_0", "x3_0_separate")
#: Samples of the runs the motor work integrates.
MOTOR_WORK_SAMPLES = 2001


def is_joints(base: dict) -> bool:
    """Whether a spec's (checked or raw) base is an n-joint scenario."""
    return base.get("joints") is not None


def axis_names(base: dict) -> list[str]:
    """Names an axis of an n-joint sweep may take (INDEX from 0)."""
    return [*SCALAR_AXES, *(f"{k}.INDEX" for k in PER_JOINT),
            *(f"{k}.I.J" for k in MATRIX_AXES)]


def check_axis_name(name: str, base: dict, where: str) -> None:
    """A one-line ProblemError unless ``name`` is an axis of this n-joint base."""
    n = int(base["joints"])
    head, *index = name.split(".")
    size = {**{k: n for k in PER_JOINT}, "mass_matrix": n, "metric": 2 * n}.get(head)
    want = 0 if head in SCALAR_AXES else 1 if head in PER_JOINT else 2 if size else None
    if want is None or len(index) != want:
        raise ProblemError(f"unknown axis {name!r} in {where} (an n-joint sweep); axes: "
                           f"{', '.join(axis_names(base))}")
    for i in index:
        if not i.isdigit() or int(i) >= size:
            raise ProblemError(f"axis {name!r} in {where}: each index must be 0..{size - 1}")
    if head in PER_JOINT and base.get(head) is None:
        raise ProblemError(f"axis {name!r} in {where}: [base] has no {head} to vary")


def base_settings(base_raw: dict, where: str) -> dict:
    """The checked n-joint base of a spec."""
    return joints_settings(base_raw, f"[base] of {where}")


def point_settings(base: dict, values: dict[str, float]) -> dict:
    """The settings of one point: the base with the axis values put in."""
    s = copy.deepcopy(base)
    for name, v in values.items():
        head, *index = name.split(".")
        if not index:
            s[head] = v
        elif len(index) == 1:
            s[head][int(index[0])] = v
        else:
            i, j = int(index[0]), int(index[1])
            s[head][i][j] = s[head][j][i] = v
    return s


def check_values(spec, where: str) -> None:
    """Build the problem at every value of every axis (the others at their first), so a bad
    value is a spec error, not a grid of failures."""
    first = {a.name: a.values[0] for a in spec.axes}
    for axis in spec.axes:
        for v in axis.values:
            try:
                joints_problem(point_settings(spec.base, {**first, axis.name: v}))
            except ProblemError as exc:
                raise ProblemError(f"axis {axis.name!r} = {v:g} in {where}: {exc}") from None


def empty_row(point: dict) -> dict:
    """A row with every column present (NaN, empty text, no list)."""
    row = {"index": point["index"], "key": point["key"], **point["values"]}
    row.update({c: ("" if c in TEXT_COLUMNS else None if c in LIST_COLUMNS else math.nan)
                for c in COLUMNS})
    return row


def evaluate_point(point: dict) -> dict:
    """The result row of one n-joint point; never raises for infeasible or invalid input."""
    from ...search.joints import optimize_joints, separate_joints
    t0, c0 = time.perf_counter(), time.process_time()
    row = empty_row(point)
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    s = point["settings"]
    stage = "settings"
    try:
        problem = joints_problem(s)
        engine = joints_engine(s)
        stage = "joint optimum"
        opt = optimize_joints(problem, grid_points=s.get("grid_points"),
                              xatol=s.get("xatol") or 1e-6, engine=engine)
        row.update(x3_0=opt.x3_0, x4_0=opt.x4_0, J=opt.J, evaluations=opt.evaluations,
                   agree=opt.agree)
        stage = "separate"
        sep = separate_joints(problem, engine=engine)
        if not math.isfinite(sep.J):  # the joined start fails on the coupled problem
            row["reason"] = f"separate: {sep.message}"
        row.update(x3_0_separate=sep.x3_0, J_separate=sep.J,
                   saving_coordination=1.0 - opt.J / sep.J if math.isfinite(sep.J)
                   else math.nan)
        if point["motor_work"]:
            from ...simulate.joints import motor_work, simulate_joints
            stage = "motor work"
            for column, x3 in (("E_abs_optimal", opt.x3_0), ("E_abs_separate", sep.x3_0)):
                if column == "E_abs_separate" and not math.isfinite(sep.J):
                    continue
                run = simulate_joints(problem, x3, n_out=MOTOR_WORK_SAMPLES)
                row[column] = motor_work(run).total
        row["status"] = "ok"
    except InfeasibleError as exc:
        row.update(status="infeasible", reason=f"{stage}: {exc}")
    except ProblemError as exc:
        row.update(status="invalid", reason=f"{stage}: {exc}")
    row["seconds"] = time.perf_counter() - t0
    row["cpu_seconds"] = time.process_time() - c0
    return row


__all__ = ["COLUMNS", "LIST_COLUMNS", "MATRIX_AXES", "SCALAR_AXES", "axis_names",
           "base_settings", "check_axis_name", "check_values", "empty_row", "evaluate_point",
           "is_joints", "point_settings"]
