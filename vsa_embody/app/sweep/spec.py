"""Sweep specifications: base scenario settings, axes, and the grid of points they span.

A spec is a TOML file::

    out = "results/sweep-spring-inertia"   # output folder (default: results/sweep-<stem>)
    motor_work = true                      # also run the physical plant (E_abs, E_sum)
    workers = 2                            # local cluster size (default: this machine's cores)
    # scheduler = "tcp://host:8786"        # an existing Dask cluster instead
    # chunk = 8                            # grid points per Dask task (default: auto)

    [base]                                 # scenario settings (keys of a scenario file)
    motion = "duffing"
    horizon = 20.0
    design = "antagonistic-quadratic"
    bandwidth = 100.0                      # the physical plant's servo [rad/s]

    [axes]                                 # one grid dimension each, in this order
    spring_constant = { geomspace = [0.0625, 0.25, 5] }
    motor_inertia = [0.25, 0.5, 1.0]

An axis is a list of numbers or a table ``{ linspace = [start, stop, num] }``,
``{ geomspace = [start, stop, num] }`` (values) or ``{ logspace = [a, b, num] }``
(exponents of 10, as ``numpy.logspace``).  Its name is a numeric problem setting
(:data:`PROBLEM_AXES`), a parameter of the base design, a physical-plant setting
(``bandwidth``, ``damping``) or an entry of a list setting, ``coefficients.2`` or
``metric.1``; ``coefficients.I.J`` is the entry c[I][J] of x1^I x2^J of phi's table
(velocity-dependent motions, e.g. ``coefficients.0.1``, the mu of a Van der Pol motion).
The grid is their Cartesian product, the first axis slowest.  Its point count, the
product of the axes' lengths, is checked against ``limits.max_sweep_points`` from the
spec alone, before any axis's values are built, and ``workers`` against
``limits.max_workers``.

Each point has a key: a hash of every setting that determines its result, so a
rerun recognises finished points even when axes were extended.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ... import settings as S
from ...errors import ProblemError
from ..scenario import (
    DEFAULTS,
    check_settings,
    merge_settings,
    optimizer_options,
    problem_from_settings,
    read_toml,
)

#: Scalar problem settings an axis may vary (the registry's ``axis="problem"`` settings).
PROBLEM_AXES = S.axes("problem")
#: Physical-plant settings an axis may vary (need ``motor_work = true``).
PLANT_AXES = S.axes("plant")
#: List settings whose entries an axis may vary as ``NAME.INDEX``.
LIST_AXES = S.axes("list")
#: Top-level keys of a spec and what they are.
SPEC_KEYS = {"out": "output folder", "motor_work": "run the physical plant too",
             "workers": "local cluster size", "scheduler": "address of an existing cluster",
             "chunk": "grid points per task", "base": "base settings", "axes": "grid axes"}
#: The design the physical plant uses when the spec names none.
DEFAULT_PLANT_DESIGN = "antagonistic-quadratic"


@dataclass(frozen=True)
class Axis:
    """One grid dimension: a setting ``name`` and its ``values``; ``log``: spaced in ratio."""

    name: str
    values: tuple[float, ...]
    log: bool = False


@dataclass
class Point:
    """One grid point: its position ``index`` in the grid, its axis ``values``, the full
    merged ``settings`` and the ``key`` (hash) that identifies its result."""

    index: int
    values: dict[str, float]
    settings: dict[str, object]
    key: str


@dataclass
class SweepSpec:
    """A parsed spec (see the module docstring).

    Attributes:
        base: the base settings (validated scenario keys, the sweep's defaults applied).
        axes: the grid axes in order.
        motor_work: whether every point also runs the physical plant.
        out: output folder; workers / scheduler: where to run; chunk: points per task
            (None: :func:`auto_chunk`).
        source: the spec file (None for a spec built in code).
    """

    base: dict[str, object]
    axes: list[Axis]
    motor_work: bool = False
    out: Path = Path("results/sweep")
    workers: int | None = None
    scheduler: str | None = None
    chunk: int | None = None
    source: Path | None = None
    _points: list[Point] | None = field(default=None, repr=False, compare=False)

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values of each axis."""
        return tuple(len(a.values) for a in self.axes)

    @property
    def size(self) -> int:
        """Number of grid points."""
        return int(np.prod(self.shape)) if self.axes else 1

    def points(self) -> list[Point]:
        """Every grid point, first axis slowest."""
        if self._points is None:
            self._points = list(_grid(self))
        return self._points


def load_spec(path: str | os.PathLike) -> SweepSpec:
    """Read and validate a sweep spec file; errors name the offending key or value."""
    p = Path(path)
    data = read_toml(p, "sweep spec")  # bounded: a device or a stalled pipe cannot hang it
    spec = spec_from_dict(data, where=f"sweep spec {p.name}",
                          default_out=Path("results") / f"sweep-{p.stem}")
    spec.source = p
    return spec


def spec_from_dict(data: dict, where: str = "sweep spec",
                   default_out: str | os.PathLike = "results/sweep") -> SweepSpec:
    """Validate a spec given as a dictionary (the parsed TOML)."""
    unknown = sorted(set(data) - set(SPEC_KEYS))
    if unknown:
        raise ProblemError(f"unknown key {unknown[0]!r} in {where}; known keys: "
                           f"{', '.join(SPEC_KEYS)}")
    base_raw = data.get("base", {})
    axes_raw = data.get("axes", {})
    for name, table in (("base", base_raw), ("axes", axes_raw)):
        if not isinstance(table, dict):
            raise ProblemError(f"[{name}] in {where} must be a table, got {table!r}")
    if not axes_raw:
        raise ProblemError(f"{where} has no [axes]: give at least one axis to sweep")
    motor_work = data.get("motor_work", False)
    if not isinstance(motor_work, bool):
        raise ProblemError(f"motor_work in {where} must be true or false, got {motor_work!r}")
    if base_raw.get("joints") is not None:
        return _joints_spec(data, base_raw, axes_raw, motor_work, where, default_out)
    base = check_settings(base_raw, where=f"[base] of {where}")
    if base.get("fixed_stiffness"):
        raise ProblemError(f"fixed_stiffness in [base] of {where}: every point is optimised "
                           f"with variable and with fixed stiffness; leave it out")
    base.setdefault("method", "minimize")
    engines = S.setting("engine").choices
    if base.get("engine") is not None and base["engine"] not in engines:
        raise ProblemError(f"unknown engine {base['engine']!r} in [base] of {where}; this "
                           f"build has {', '.join(engines)}")
    if motor_work and base.get("design") is None:
        if base.get("metric") is not None:
            raise ProblemError(f"motor_work in {where} needs a design (the physical plant's "
                               f"springs and motors), not a metric")
        base["design"] = DEFAULT_PLANT_DESIGN
    workers = _capped_workers(data, axes_raw, where)
    axes = [_axis(name, value, base, motor_work, where) for name, value in axes_raw.items()]
    spec = SweepSpec(base=base, axes=axes, motor_work=motor_work,
                     out=Path(_string(data, "out", where) or default_out),
                     workers=workers,
                     scheduler=_string(data, "scheduler", where),
                     chunk=_positive_int(data, "chunk", where))
    if not motor_work:
        plant = [k for k in PLANT_AXES if base.get(k) is not None]
        if plant:
            raise ProblemError(f"{plant[0]} in [base] of {where} sets the physical plant's "
                               f"servo; set motor_work = true to run it")
    _check_axis_values(spec, where)
    return spec


def _joints_spec(data: dict, base_raw: dict, axes_raw: dict, motor_work: bool, where: str,
                 default_out: str | os.PathLike) -> SweepSpec:
    """The spec of an n-joint [base] (:mod:`.joints`): its own axes, the same limits."""
    from . import joints
    base = joints.base_settings(base_raw, where)
    workers = _capped_workers(data, axes_raw, where)
    axes = []
    for name, raw in axes_raw.items():
        joints.check_axis_name(name, base, where)
        axes.append(_axis_of_values(name, raw, where))
    spec = SweepSpec(base=base, axes=axes, motor_work=motor_work,
                     out=Path(_string(data, "out", where) or default_out), workers=workers,
                     scheduler=_string(data, "scheduler", where),
                     chunk=_positive_int(data, "chunk", where) or 1)
    joints.check_values(spec, where)
    return spec


def _capped_workers(data: dict, axes_raw: dict, where: str) -> int | None:
    """The spec's ``workers``, with it and the grid's point count (read from the axes'
    specs, before any is built) checked against their caps."""
    check_grid_size({name: _axis_size(name, value, where) for name, value in axes_raw.items()},
                    where)
    workers = _positive_int(data, "workers", where)
    check_workers(workers, f"workers in {where}")
    return workers


def _string(data: dict, key: str, where: str) -> str | None:
    value = data.get(key)
    if value is not None and not isinstance(value, str):
        raise ProblemError(f"{key} in {where} must be a string, got {value!r}")
    return value


def _positive_int(data: dict, key: str, where: str) -> int | None:
    value = data.get(key)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ProblemError(f"{key} in {where} must be a positive integer, got {value!r}")
    return value


#: Tasks per worker that :func:`auto_chunk` aims at, and its largest chunk.
TASKS_PER_WORKER = 4
MAX_AUTO_CHUNK = 32


def auto_chunk(points: int, workers: int) -> int:
    """Points per task when the spec sets no ``chunk``: about :data:`TASKS_PER_WORKER`
    tasks per worker (a task's points share their compiled calls, and fewer tasks cost
    the scheduler less), at most :data:`MAX_AUTO_CHUNK` points (a finished task is what
    the store saves, the progress line counts and a lost worker loses)."""
    per_task = math.ceil(points / (TASKS_PER_WORKER * max(workers, 1)))
    return max(1, min(MAX_AUTO_CHUNK, per_task))


def check_grid_size(sizes: dict[str, int], where: str = "sweep spec") -> int:
    """The point count of a grid whose axes have ``sizes`` values (by axis name); above
    ``limits.max_sweep_points`` a one-line ProblemError naming the count and the cap."""
    total = math.prod(sizes.values())  # exact: Python integers
    cap = S.get("limits.max_sweep_points")
    if total > cap:
        shape = " x ".join(str(n) for n in sizes.values())
        raise ProblemError(f"the grid of {where} has {total} points ({shape} over "
                           f"{', '.join(sizes)}), more than the cap of {cap} "
                           f"(limits.max_sweep_points); coarsen an axis or split the sweep")
    return total


def check_workers(workers: int | None, what: str = "workers") -> int | None:
    """``workers`` (None: unset) must be an integer in [1, ``limits.max_workers``]; else a
    one-line ProblemError naming ``what`` and the value."""
    if workers is None:
        return None
    cap = S.get("limits.max_workers")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ProblemError(f"{what} must be a positive integer, got {workers!r}")
    if workers > cap:
        raise ProblemError(f"{what} is {workers}, more than the cap of {cap} worker "
                           f"processes (limits.max_workers)")
    return workers


def axis_names(base: dict[str, object], motor_work: bool) -> list[str]:
    """Names an axis may take for these base settings."""
    names = list(PROBLEM_AXES) + (list(PLANT_AXES) if motor_work else [])
    if base.get("design") is not None:
        from ...designs.registry import design_parameters
        names += list(design_parameters(str(base["design"])))
    return names + [f"{n}.INDEX" for n in LIST_AXES] + [
        f"{n}.I.J" for n in LIST_AXES if S.setting(n).nested]


def _axis(name: str, raw, base: dict, motor_work: bool, where: str) -> Axis:
    list_name, _, index = name.partition(".")
    if list_name in LIST_AXES and index:
        parts = index.split(".")
        if not (all(p.isdigit() for p in parts)
                and (len(parts) == 1 or (len(parts) == 2 and S.setting(list_name).nested))):
            what = ("a non-negative integer I, or I.J for a table entry"
                    if S.setting(list_name).nested else "a non-negative integer")
            raise ProblemError(f"axis {name!r} in {where}: the index after '.' must be "
                               f"{what}")
        if list_name == "metric" and base.get("design") is not None:
            raise ProblemError(f"axis {name!r} in {where}: the design sets the metric; vary "
                               f"its parameters instead")
    elif name not in axis_names(base, motor_work):
        hint = "" if motor_work or name not in PLANT_AXES else " (set motor_work = true)"
        raise ProblemError(f"unknown axis {name!r} in {where}{hint}; axes: "
                           f"{', '.join(axis_names(base, motor_work))}")
    return _axis_of_values(name, raw, where)


def _axis_of_values(name: str, raw, where: str) -> Axis:
    """The axis ``name`` with the values its spec ``raw`` gives, none repeated."""
    values, log = _axis_values(name, raw, where)
    if len(set(values)) != len(values):
        raise ProblemError(f"axis {name!r} in {where} repeats a value: {list(values)}")
    return Axis(name, values, log)


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _axis_size(name: str, raw, where: str) -> int:
    """How many values axis ``name`` has, read from its spec without building them;
    a malformed axis is a one-line ProblemError."""
    if isinstance(raw, list):
        if not raw or not all(_number(v) for v in raw):
            raise ProblemError(f"axis {name!r} in {where} must be a non-empty list of finite "
                               f"numbers, got {raw!r}")
        return len(raw)
    kinds = ("linspace", "geomspace", "logspace")
    if not isinstance(raw, dict) or len(raw) != 1 or next(iter(raw)) not in kinds:
        raise ProblemError(f"axis {name!r} in {where} must be a list of numbers or one of "
                           f"{{ linspace | geomspace | logspace = [start, stop, num] }}, "
                           f"got {raw!r}")
    kind, args = next(iter(raw.items()))
    if (not isinstance(args, list) or len(args) != 3 or not all(_number(v) for v in args)
            or isinstance(args[2], float) or args[2] < 1):
        raise ProblemError(f"axis {name!r} in {where}: {kind} takes [start, stop, num] with "
                           f"an integer num >= 1, got {args!r}")
    if kind == "geomspace" and (args[0] <= 0 or args[1] <= 0):
        raise ProblemError(f"axis {name!r} in {where}: geomspace needs positive start and "
                           f"stop, got {args!r}")
    return int(args[2])


def _axis_values(name: str, raw, where: str) -> tuple[tuple[float, ...], bool]:
    num = _axis_size(name, raw, where)
    check_grid_size({name: num}, where)
    if isinstance(raw, list):
        return tuple(float(v) for v in raw), False
    kind, args = next(iter(raw.items()))
    start, stop = float(args[0]), float(args[1])
    fn = {"linspace": np.linspace, "geomspace": np.geomspace, "logspace": np.logspace}[kind]
    return tuple(float(v) for v in fn(start, stop, num)), kind != "linspace"


def point_settings(base: dict[str, object], values: dict[str, float]) -> dict[str, object]:
    """The merged settings of one point: defaults < base < the axis values."""
    layer: dict[str, object] = {}
    lists: dict[str, list[float]] = {}
    for name, v in values.items():
        list_name, _, index = name.partition(".")
        if list_name in LIST_AXES and index:
            current = lists.setdefault(list_name, list(base.get(list_name) or DEFAULTS[list_name]
                                                       or []))
            i, _, j = index.partition(".")
            _set_entry(current, int(i), int(j) if j else None, v)
        elif name in DEFAULTS:
            layer[name] = v
        else:  # a design parameter
            layer.setdefault("design_params", dict(base.get("design_params") or {}))
            layer["design_params"][name] = v  # type: ignore[index]
    layer.update(lists)
    if "coefficients" in lists:
        layer["motion"] = "polynomial"
    return merge_settings(base, layer)


def _set_entry(values: list, i: int, j: int | None, v: float) -> None:
    """values[i] = v, or with ``j`` the table entry values[i][j] = v (a number entry is the
    row [number]); missing entries are 0."""
    if i >= len(values):
        values.extend([0.0] * (i + 1 - len(values)))
    if j is None and not isinstance(values[i], list):
        values[i] = v
        return
    row = values[i] = list(values[i]) if isinstance(values[i], list) else [values[i]]
    j = 0 if j is None else j
    if j >= len(row):
        row.extend([0.0] * (j + 1 - len(row)))
    row[j] = v


def point_key(settings: dict[str, object], motor_work: bool) -> str:
    """A hash of everything that determines a point's result."""
    blob = json.dumps({"settings": settings, "motor_work": motor_work}, sort_keys=True,
                      default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def _grid(spec: SweepSpec) -> Iterator[Point]:
    from . import joints
    names = [a.name for a in spec.axes]
    settle = joints.point_settings if joints.is_joints(spec.base) else point_settings
    for index, combo in enumerate(itertools.product(*(a.values for a in spec.axes))):
        values = dict(zip(names, combo))
        s = settle(spec.base, values)
        yield Point(index, values, s, point_key(s, spec.motor_work))


def _check_axis_values(spec: SweepSpec, where: str) -> None:
    """Build the problem at every value of every axis (others at their first value), so
    a bad value (a mass of 0, a negative spring constant) is a spec error, not a grid
    full of failures."""
    first = {a.name: a.values[0] for a in spec.axes}
    for axis in spec.axes:
        for v in axis.values:
            s = point_settings(spec.base, {**first, axis.name: v})
            try:
                problem_from_settings(s)
                optimizer_options(worker_settings(s))
                if spec.motor_work:
                    plant_servo(s)
            except ProblemError as exc:
                raise ProblemError(f"axis {axis.name!r} = {v:g} in {where}: {exc}") from None


def worker_settings(s: dict[str, object]) -> dict[str, object]:
    """Settings without the physical plant's servo (which the optimizers do not take)."""
    return {k: v for k, v in s.items() if k not in PLANT_AXES}


def plant_servo(s: dict[str, object]) -> dict[str, float]:
    """The physical plant's servo (``bandwidth`` [rad/s], ``damping``), checked; unset, the
    registry's defaults (:mod:`vsa_embody.settings`)."""
    from ...model.problem import check_finite
    bandwidth = S.get("bandwidth", s.get("bandwidth"))
    damping = S.get("damping", s.get("damping"))
    return {"bandwidth": check_finite("servo bandwidth", bandwidth, positive=True),  # type: ignore[arg-type]
            "damping": check_finite("servo damping", damping, positive=True)}  # type: ignore[arg-type]


__all__ = ["Axis", "DEFAULT_PLANT_DESIGN", "LIST_AXES", "MAX_AUTO_CHUNK", "PLANT_AXES",
           "PROBLEM_AXES", "Point", "SweepSpec", "TASKS_PER_WORKER", "auto_chunk",
           "axis_names", "check_grid_size", "check_workers", "load_spec", "plant_servo",
           "point_key", "point_settings", "spec_from_dict", "worker_settings"]
