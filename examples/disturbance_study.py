"""Disturbance study: a force pulse on the load under the embodiment law, lambda = 0 and 1.

Runs the paper's Duffing case (x3° = -0.1, the FMU default) through the reference and the
EmbodiedActuator FMU for each lambda, prints what happened to the energy level E of the
desired dynamics, to h and to the control power, and draws docs/images/disturbance.png.
Needs the FMUs (`vsa-embody build-fmus`).
Usage: python examples/disturbance_study.py [FIGURE [HORIZON]]  (HORIZON: 60 s by default,
after the pulse's end at 20.5 s and a whole number of the 0.02 s output interval, so the
reference's and the FMU's output grids are the same)
"""

from __future__ import annotations

import math
import sys

from vsa_embody.app.disturbed import compare, figure, run_both, summary
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.simulate.disturbance import Disturbance

#: The study's initial equilibrium [m] (docs/disturbance.md: the paper's case from x3° = -0.1,
#: a start near the optimum; the finding does not depend on it).
X3_0 = -0.1

#: Output interval [s]: 20 of the FMU's 1 ms communication steps.
OUTPUT_INTERVAL = 0.02


def main(out: str = "docs/images/disturbance.png", horizon: str | float = 60.0) -> int:
    """Run both lambdas over ``horizon`` seconds, print the findings, write the figure."""
    d = Disturbance("pulse", 1.0, 20.0, 0.5)
    horizon = float(horizon)
    intervals = horizon / OUTPUT_INTERVAL
    if not (horizon > d.start + d.duration and math.isfinite(intervals)
            and intervals == round(intervals)):
        print(f"horizon must exceed the pulse's end {d.start + d.duration:g} s and be a whole "
              f"number of {OUTPUT_INTERVAL:g} s, got {horizon:g}", file=sys.stderr)
        return 2
    n_out = round(intervals) + 1
    runs = {}
    for lam in (0.0, 1.0):
        problem = Problem(Motion.duffing(), cost="reported", stabilisation=lam, horizon=horizon)
        ref, fmu = run_both(problem, X3_0, d, n_out=n_out)
        s, diff = summary(ref, d), compare(ref, fmu)
        print(f"lambda = {lam:g}: E {s['energy_before']:.9g} -> {s['energy_after']:.9g}, "
              f"max|h| = {s['max_abs_h']:.3g}, h(T) = {s['h_end']:.3g}, mean u^T W u = "
              f"{s['mean_control_power']:.6g} J, J = {s['J']:.9g}; FMU vs reference: "
              f"state {diff['max_state_difference']:.2g}, J {diff['J_difference']:.2g}")
        runs[f"λ = {lam:g} (reference)"] = ref
        runs[f"λ = {lam:g} (FMU)"] = fmu
    undisturbed = Problem(Motion.duffing(), cost="reported", horizon=horizon)
    base, _ = run_both(undisturbed, X3_0, Disturbance("step", 0.0, 0.0),
                       n_out=n_out)
    print(f"undisturbed: mean u^T W u = {base.power.mean():.6g} J, J = {base.J:.9g}")
    runs["undisturbed"] = base
    figure(runs, d, out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
