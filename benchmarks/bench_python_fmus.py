#!/usr/bin/env python3
"""Benchmark: time per communication step of the pythonfmu FMUs against the native ones.

Two co-simulations through our master (``vsa_embody.cosim``, fmpy underneath), each run
with the pythonfmu FMUs and with the native C FMUs, best of ``--repeat`` runs:
- the closed loop VsaActuator + EmbodimentController, the paper's Duffing case
  (x3° = -0.11, x4° on the manifold), both master orderings;
- PhysicalActuator (antagonistic quadratic design, servo 100 rad/s) + EmbodimentController,
  driven as ``vsa_embody.app.workflow.cosimulate_physical`` does.
The time per step is the master's stepping-loop wall time (``CosimResult.wall_time``)
divided by the number of communication steps; no output is recorded during the loop.
Prints J (so a run that went wrong shows), µs per step and the ratio python / native.

Uses the FMUs of ``--models`` (default: the project's ``models/``, built by
``vsa-embody build-fmus``).

    python benchmarks/bench_python_fmus.py [--stop-time T] [--step H] [--repeat N]
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from vsa_embody import Motion, Problem
from vsa_embody.app.workflow import cosimulate_physical
from vsa_embody.cosim.master import CosimResult, cosimulate
from vsa_embody.designs import AntagonisticQuadratic
from vsa_embody.simulate.physical import problem_for_design

ROOT = Path(__file__).resolve().parents[1]
X3_LOOP = -0.11
X3_PHYSICAL = -0.1167


def best_per_step(run: Callable[[], CosimResult], repeat: int) -> tuple[float, float]:
    """(J, best seconds per communication step) over ``repeat`` runs of ``run``."""
    best, J = float("inf"), float("nan")
    for _ in range(repeat):
        res = run()
        best, J = min(best, res.wall_time / res.steps), res.J
    return J, best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop-time", type=float, default=10.0)
    parser.add_argument("--step", type=float, default=1e-3)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--models", type=Path, default=ROOT / "models")
    args = parser.parse_args()
    T, dt, models = args.stop_time, args.step, args.models
    duffing = Problem(Motion.duffing(), horizon=T)
    design = AntagonisticQuadratic()
    physical = problem_for_design(duffing, design)

    cases = {}
    for ordering in ("gauss-seidel", "jacobi"):
        cases[f"closed loop, {ordering}"] = lambda kind, o=ordering: cosimulate(
            duffing, X3_LOOP, step=dt, fmus=kind, models_dir=models, ordering=o,
            output_interval=T)
    cases["PhysicalActuator loop"] = lambda kind: cosimulate_physical(
        physical, design, X3_PHYSICAL, fmus=kind, models_dir=models, step=dt,
        bandwidth=100.0, output_interval=T)

    print(f"T = {T:g} s, step {dt:g} s ({round(T / dt)} steps), best of {args.repeat}")
    print(f"{'case':28s} {'J python':>12s} {'J native':>12s} {'python µs':>10s} "
          f"{'native µs':>10s} {'ratio':>7s}")
    for label, case in cases.items():
        J_py, py = best_per_step(lambda c=case: c("python"), args.repeat)
        J_c, c = best_per_step(lambda c=case: c("native"), args.repeat)
        print(f"{label:28s} {J_py:12.8f} {J_c:12.8f} {py * 1e6:10.2f} {c * 1e6:10.2f} "
              f"{py / c:7.2f}")


if __name__ == "__main__":
    main()
