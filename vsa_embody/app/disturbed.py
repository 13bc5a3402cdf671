"""``vsa-embody simulate --disturbance``: one disturbed run by both engines, and the figure.

The run goes through the reference (:func:`~vsa_embody.simulate.disturbance.simulate_disturbed`)
and the native EmbodiedActuator FMU (:func:`~vsa_embody.cosim.disturbance.fmu_disturbed`);
:func:`compare` states how far apart they are, and :func:`summary` what the disturbance did:
the energy level E of the desired dynamics before and after, the largest |h| and the mean
control power uᵀWu.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..cosim.disturbance import fmu_disturbed
from ..errors import InfeasibleError
from ..model.problem import Problem
from ..settings import default
from ..simulate.disturbance import Disturbance, DisturbedRun, simulate_disturbed

#: Largest state difference between the two engines accepted as agreement (the
#: registry's ``disturbance.agreement``).
AGREEMENT = default("disturbance.agreement")


def embodied_fmu(models_dir: str | os.PathLike | None = None) -> Path:
    """``<models>/native/EmbodiedActuator.fmu``; ProblemError naming how to build it
    (:func:`vsa_embody.fmus.fmu_path`)."""
    from ..fmus import EMBODIED, fmu_path
    return fmu_path(EMBODIED, "native", models_dir)


def run_both(problem: Problem, x3_0: float, disturbance: Disturbance,
             models_dir: str | os.PathLike | None = None, *, n_out: int | None = None,
             step: float | None = None) -> tuple[DisturbedRun, DisturbedRun]:
    """(reference run, FMU run) on the same output grid; ``n_out``, ``step`` None: the
    registry's ``n_out`` and ``disturbance.step``."""
    ref = simulate_disturbed(problem, x3_0, disturbance, n_out=n_out)
    fmu = fmu_disturbed(problem, x3_0, disturbance, embodied_fmu(models_dir), step=step,
                        n_out=n_out)
    return ref, fmu


def compare(ref: DisturbedRun, fmu: DisturbedRun) -> dict[str, float]:
    """Largest differences of the two runs: state, h and J."""
    if ref.t.shape != fmu.t.shape or not np.allclose(ref.t, fmu.t, rtol=0, atol=1e-9):
        raise InfeasibleError("the reference and FMU runs have different output grids")
    return {"max_state_difference": float(np.max(np.abs(ref.x - fmu.x))),
            "max_h_difference": float(np.max(np.abs(ref.h - fmu.h))),
            "J_difference": abs(ref.J - fmu.J)}


def summary(run: DisturbedRun, disturbance: Disturbance) -> dict[str, float]:
    """Energy level before and after the disturbance, max |h|, mean control power, J."""
    before = run.t < disturbance.start
    after = run.t >= min(disturbance.end, run.t[-1])
    return {"energy_before": float(run.energy[before][-1]) if before.any()
            else float(run.energy[0]),
            "energy_after": float(run.energy[after][-1]),
            "max_abs_h": float(np.max(np.abs(run.h))),
            "h_end": float(run.h[-1]),
            "mean_control_power": float(np.mean(run.power)), "J": run.J}


def figure(runs: dict[str, DisturbedRun], disturbance: Disturbance, path: str | Path) -> Path:
    """x1, h, the energy level E and uᵀWu of labelled runs, over time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .io import save_figure
    fig, axes = plt.subplots(4, 1, figsize=(7, 8.5), sharex=True)
    for label, run in runs.items():
        axes[0].plot(run.t, run.x[0], label=label)
        axes[1].plot(run.t, run.h, label=label)
        axes[2].plot(run.t, run.energy, label=label)
        axes[3].plot(run.t, run.power, label=label)
    for ax in axes:
        ax.axvspan(disturbance.start, min(disturbance.end, axes[0].get_xlim()[1]),
                   color="0.85", zorder=0)
    axes[0].set_ylabel("x1 = r [m]")
    axes[1].set_ylabel("h [m/s²]")
    axes[2].set_ylabel("E = x2²/2 − Φ(x1)")
    axes[3].set_ylabel("uᵀWu [J]")
    axes[3].set_xlabel("t [s]")
    axes[0].legend(fontsize=8, loc="upper right")
    axes[0].set_title(f"{disturbance.kind} of {disturbance.amplitude:g} N at "
                      f"{disturbance.start:g} s" + (f" for {disturbance.duration:g} s"
                                                    if disturbance.kind == "pulse" else ""))
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out
