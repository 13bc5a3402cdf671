"""Plots of a sweep's table: a heat map per pair of axes, line plots for a single axis.

Panels: the optimal cost J, the saving of variable over fixed stiffness
1 - J / J_fixed, and with motor work the physical plant's E_abs at the optimum and
its saving against the fixed-stiffness optimum.  Axes beyond the two plotted are
held at their middle value (named in the title).  Points that are not ``ok`` are
grey.  Saved atomically (:func:`vsa_embody.app.io.save_figure`).
"""

from __future__ import annotations

import itertools
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..io import save_figure  # noqa: E402
from .spec import SweepSpec  # noqa: E402

#: Panels: column, label, scale (100 for percentages).
PANELS = [("J", "optimal cost J", 1.0),
          ("saving", "saving vs fixed stiffness, 1 - J/J_fixed [%]", 100.0)]
MOTOR_PANELS = [("E_abs_optimal", "motor work E_abs at the optimum [J]", 1.0),
                ("E_abs_saving_fixed", "E_abs saving vs fixed stiffness [%]", 100.0)]
#: Panels of an n-joint sweep (:mod:`.joints`).
JOINT_PANELS = [("J", "J at the joint optimum", 1.0),
                ("saving_coordination", "saving of coordination, 1 - J/J_separate [%]", 100.0)]
JOINT_MOTOR_PANELS = [("E_abs_optimal", "motor work E_abs at the joint optimum [J]", 1.0)]
_GREY = "0.85"


def _label(name: str) -> str:
    units = {"mass": " [kg]", "x1_0": " [m]", "x2_0": " [m/s]", "horizon": " [s]",
             "omega": " [rad/s]", "spring_constant": " [N/m^p]", "motor_inertia": " [kg]",
             "inertia_1": " [kg]", "inertia_2": " [kg]", "bandwidth": " [rad/s]",
             "stabilisation": " [1/s]"}
    return name + units.get(name, "")


def _value_ticks(ax, axis, which: str) -> None:
    """Ticks at the axis values, plainly labelled (log axes get no 10^k clutter)."""
    set_scale, set_ticks = ((ax.set_xscale, ax.set_xticks) if which == "x"
                            else (ax.set_yscale, ax.set_yticks))
    set_scale("log" if axis.log else "linear")
    values = axis.values
    if len(values) > 12:  # every k-th value, about six ticks, the last one included
        step = -(-(len(values) - 1) // 6)
        values = values[::-1][::step][::-1]
    set_ticks(values, [f"{v:.3g}" for v in values])
    set_ticks([], minor=True)


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around centres (geometric means on a log axis)."""
    v = np.log(values) if log else values
    if v.size == 1:
        e = np.array([v[0] - 0.5, v[0] + 0.5]) if not log else np.array([v[0] - 0.1,
                                                                          v[0] + 0.1])
    else:
        mid = (v[1:] + v[:-1]) / 2
        e = np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])
    return np.exp(e) if log else e


def _grid_values(spec: SweepSpec, table, column: str) -> np.ndarray:
    """The column as an array of the grid's shape, NaN where the point is not ok."""
    values = np.array(table.column(column).to_pylist(), dtype=float)
    ok = np.array([s == "ok" for s in table.column("status").to_pylist()])
    return np.where(ok, values, np.nan).reshape(spec.shape)


def _held(spec: SweepSpec, keep: tuple[int, ...]) -> tuple[tuple, str]:
    """Index that holds every axis not in ``keep`` at its middle value, and a caption."""
    index, text = [], []
    for i, a in enumerate(spec.axes):
        if i in keep:
            index.append(slice(None))
        else:
            j = len(a.values) // 2
            index.append(j)
            text.append(f"{a.name} = {a.values[j]:g}")
    return tuple(index), ", ".join(text)


def plot_names(spec: SweepSpec) -> list[str]:
    """The file names :func:`plot_sweep` writes for ``spec`` (so that they can be checked
    before the sweep runs)."""
    names = [_line_name(spec.axes[0])] if len(spec.axes) == 1 else []
    return names + [_heat_map_name(spec.axes[i], spec.axes[j])
                    for i, j in itertools.combinations(range(len(spec.axes)), 2)]


def _line_name(a) -> str:
    return f"{a.name}.png"


def _heat_map_name(ax_i, ax_j) -> str:
    return f"{ax_i.name}__{ax_j.name}.png"


def plot_sweep(spec: SweepSpec, table, folder: str | Path) -> list[Path]:
    """Write the plots of ``table`` (a :meth:`SweepStore.table`) into ``folder``."""
    if spec.base.get("joints") is not None:
        panels = JOINT_PANELS + (JOINT_MOTOR_PANELS if spec.motor_work else [])
    else:
        panels = PANELS + (MOTOR_PANELS if spec.motor_work else [])
    grids = {c: _grid_values(spec, table, c) for c, _, _ in panels}
    folder = Path(folder)
    written = []
    if len(spec.axes) == 1:
        written.append(_lines(spec, grids, panels, folder))
    for i, j in itertools.combinations(range(len(spec.axes)), 2):
        written.append(_heat_maps(spec, grids, panels, (i, j), folder))
    return written


def _lines(spec, grids, panels, folder: Path) -> Path:
    a = spec.axes[0]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6))
    for ax, (col, label, scale) in zip(np.atleast_1d(axes), panels):
        ax.plot(a.values, grids[col] * scale, "o-", color="k", ms=4)
        _value_ticks(ax, a, "x")
        ax.set_xlabel(_label(a.name))
        ax.set_title(label, fontsize=9)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    out = save_figure(fig, folder / _line_name(a))
    plt.close(fig)
    return out


def _heat_maps(spec, grids, panels, pair: tuple[int, int], folder: Path) -> Path:
    i, j = pair
    ax_i, ax_j = spec.axes[i], spec.axes[j]
    index, held = _held(spec, pair)
    cols = 2 if len(panels) > 2 else len(panels)
    rows = int(np.ceil(len(panels) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(5.0 * cols, 4.0 * rows), squeeze=False)
    x = _edges(np.array(ax_j.values), ax_j.log)
    y = _edges(np.array(ax_i.values), ax_i.log)
    for ax, (col, label, scale) in zip(axes.flat, panels):
        z = grids[col][index] * scale
        if i > j:
            z = z.T
        ax.set_facecolor(_GREY)
        finite = z[np.isfinite(z)]
        diverging = col.startswith(("saving", "E_abs_saving")) and finite.size and (
            finite.min() < 0 < finite.max())
        kw = {}
        if diverging:
            lim = float(np.max(np.abs(finite)))
            kw = {"cmap": "RdBu", "vmin": -lim, "vmax": lim}
        mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(z), shading="flat", **kw)
        fig.colorbar(mesh, ax=ax)
        for (r, c), v in np.ndenumerate(z):
            if np.isfinite(v) and z.size <= 64:
                ax.text(ax_j.values[c], ax_i.values[r], f"{v:.3g}", ha="center",
                        va="center", fontsize=7, color="k" if diverging else "w")
        _value_ticks(ax, ax_j, "x")
        _value_ticks(ax, ax_i, "y")
        ax.set_xlabel(_label(ax_j.name))
        ax.set_ylabel(_label(ax_i.name))
        ax.set_title(label, fontsize=9)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    title = f"{ax_i.name} x {ax_j.name}" + (f" ({held})" if held else "")
    fig.suptitle(title + "; grey: not ok (infeasible)", fontsize=10)
    fig.tight_layout()
    out = save_figure(fig, folder / _heat_map_name(ax_i, ax_j))
    plt.close(fig)
    return out


__all__ = ["MOTOR_PANELS", "PANELS", "plot_names", "plot_sweep"]
