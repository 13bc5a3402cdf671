"""Figures of the paper's Section 6 (Fig. 1, Fig. 2) and a cost curve.

matplotlib with the non-interactive Agg backend; every figure is saved
atomically through :func:`vsa_embody.app.io.save_figure`.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..simulate.reference import SimulationResult  # noqa: E402
from .io import save_figure  # noqa: E402


def phase_plane(first: SimulationResult, optimum: SimulationResult, path: str | Path) -> Path:
    """Fig. 1: solutions in (x1, x2); o marks the initial guess x3°,1, + the optimal x3°."""
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    ax.plot(first.x[0], first.x[1], color="0.6", lw=2.5, label="first line-search step")
    ax.plot(optimum.x[0], optimum.x[1], color="k", lw=0.8, label="optimum")
    ax.plot([first.x3_0], [0.0], "o", mfc="none", mec="tab:blue", ms=9,
            label=f"initial guess $x_3^{{\\circ,1}}$ = {first.x3_0:.4f}")
    ax.plot([optimum.x3_0], [0.0], "+", color="tab:red", ms=12, mew=2,
            label=f"optimal $x_3^\\circ$ = {optimum.x3_0:.4f}")
    ax.set_xlabel("$x_1$ = r [m]")
    ax.set_ylabel("$x_2$ = $\\dot r$ [m/s]")
    ax.set_title("Fig. 1: solutions in the plane $(x_1, x_2)$")
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out


def equilibrium_and_stiffness(first: SimulationResult, optimum: SimulationResult,
                              path: str | Path) -> Path:
    """Fig. 2: x3 and x4 over time, first step (grey) and optimum (black), starts dashed."""
    fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for ax, i, name in ((axes[0], 2, "$x_3$ = $\\bar r$ [m]"), (axes[1], 3, "$x_4$ = k [N/m]")):
        ax.plot(first.t, first.x[i], color="0.6", lw=1.2, label="first line-search step")
        ax.plot(optimum.t, optimum.x[i], color="k", lw=1.0, label="optimum")
        ax.axhline(first.x[i][0], color="0.6", ls="--", lw=1)
        ax.axhline(optimum.x[i][0], color="k", ls="--", lw=1)
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[0].set_title("Fig. 2: solutions $(x_3, x_4)$; dashed: initial values")
    axes[1].set_xlabel("t [s]")
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out


def cost_curves(curves: dict[str, tuple], marks: dict[str, float], path: str | Path) -> Path:
    """J(x3°) per case; ``curves[label] = (x3_grid, J)``, ``marks[label]`` = its optimum x3°."""
    n = len(curves)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5.5 * cols, 3.6 * rows), squeeze=False)
    for ax, (label, (x, J)) in zip(axes.flat, curves.items()):
        ax.plot(x, J, color="k", lw=1)
        if label in marks:
            ax.axvline(marks[label], color="tab:red", ls=":", lw=1,
                       label=f"optimum x3° = {marks[label]:.4f}")
            ax.legend(fontsize=8)
        ax.set_yscale("log")
        ax.set_xlabel("$x_3^\\circ$ [m]")
        ax.set_ylabel("J")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3, which="both")
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out


def simulation(result: SimulationResult, path: str | Path) -> Path:
    """Overview of one closed-loop run: r, r̄ and k, u, h over time."""
    fig, axes = plt.subplots(4, 1, figsize=(7, 8), sharex=True)
    axes[0].plot(result.t, result.x[0], label="r (x1)")
    axes[0].plot(result.t, result.x[2], label="equilibrium r̄ (x3)")
    axes[1].plot(result.t, result.x[3], color="tab:green", label="stiffness k (x4)")
    axes[2].plot(result.t, result.u[0], label="u1 = dr̄/dt")
    axes[2].plot(result.t, result.u[1], label="u2 = dk/dt")
    axes[3].plot(result.t, result.h, color="tab:red", label="residual h")
    for ax in axes:
        ax.legend(fontsize=8, loc="upper right")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"closed loop from x3° = {result.x3_0:.6g}, x4° = {result.x4_0:.6g}: "
                      f"J = {result.J:.6g}")
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out
