"""The README's one-line demonstration, drawn with matplotlib: fmpy's own simulation of the
EmbodiedActuator FMU at its DefaultExperiment (the paper's Duffing case).

``fmpy simulate models/native/EmbodiedActuator.fmu --show-plot`` runs the same simulation
(its plot needs plotly); this script saves docs/images/embodied_fmpy.png from
``fmpy.simulate_fmu`` with the same defaults.  Usage: python examples/embodied_fmpy.py
"""

from __future__ import annotations

import sys

import fmpy
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from vsa_embody.fmus import models_dir  # noqa: E402

PANELS = (("position", "x1 = r [m]"), ("equilibrium", "x3 = r̄ [m]"),
          ("stiffness", "x4 = k [N/m]"), ("residual", "h [m/s²]"),
          ("control_power", "uᵀWu [J]"), ("cost", "J"))


def main(out: str = "docs/images/embodied_fmpy.png") -> int:
    """Simulate with fmpy's defaults, print the step it chose and J, save the figure."""
    res = fmpy.simulate_fmu(str(models_dir() / "native" / "EmbodiedActuator.fmu"))
    step = res["time"][1] - res["time"][0]
    print(f"fmpy step {step:g} s, {len(res)} rows, J(T) = {float(res['cost'][-1])!r}")
    fig, axes = plt.subplots(len(PANELS), 1, figsize=(7, 9), sharex=True)
    for ax, (name, label) in zip(axes, PANELS, strict=True):
        ax.plot(res["time"], res[name])
        ax.set_ylabel(label)
    axes[0].set_title(f"fmpy simulate EmbodiedActuator.fmu (communication step {step:g} s)")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
