"""Benchmark: Problem 1 in full on the paper's Duffing case (100 s), both presets.

Prints, per preset, J* on every mesh of the refinement with its wall time, the
relative change per doubling (target: the last below 1e-6), the replay of the
optimal v(t) through the reference simulator (target: J within 1e-3, |h| small)
and, for the reported preset, the exact pointwise bound and its agreement with
the OCP (target: 1e-6 relative) and its time against the OCP's (the bound needs
no NLP solver).

    python benchmarks/bench_optimal.py [--horizon T]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from vsa_embody.model.problem import Motion, Problem
from vsa_embody.problem1 import pointwise_bound, solve_problem1
from vsa_embody.problem1.motion import desired_motion_dense
from vsa_embody.problem1.replay import replay

#: Starts near the best v = 0 embodiments (the table of docs/problem1.md), so no Brent search
#: is timed.
STARTS = {"reported": -0.11667, "eq13": -1.43488}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--horizon", type=float, default=100.0)
    args = ap.parse_args()
    for cost, start in STARTS.items():
        p = Problem(Motion.duffing(1.0, -2.0, 3.0), horizon=args.horizon, cost=cost)
        motion = desired_motion_dense(p)
        stamps = [time.perf_counter()]

        def stamp(_n: int, _J: float, stamps: list = stamps) -> None:
            stamps.append(time.perf_counter())

        res = solve_problem1(p, start=start, motion=motion, progress=stamp)
        t_ocp = stamps[-1] - stamps[0]
        print(f"[{cost}] Problem 1 by collocation (degree {res.degree}):")
        prev = None
        for (n, J), t0, t1 in zip(res.history, stamps[:-1], stamps[1:]):
            change = "" if prev is None else f"  change {abs(J - prev) / abs(J):.2e}"
            print(f"  {n:6d} intervals  J = {J:.10f}  {t1 - t0:6.1f} s{change}")
            prev = J
        print(f"  J* = {res.J:.6f}, x3°* = {res.x3_0:.6f}, x4°* = {res.x4_0:.6f}, "
              f"total {t_ocp:.1f} s, converged: {res.converged}")
        t0 = time.perf_counter()
        run = replay(res)
        print(f"  replay: J = {run.J:.6f} (rel. diff {(run.J - res.J) / res.J:+.1e}), "
              f"max|h| = {np.max(np.abs(run.h)):.1e}, {time.perf_counter() - t0:.1f} s")
        if p.weights[2] == 0.0:
            t0 = time.perf_counter()
            b = pointwise_bound(p, motion=motion)
            t_b = time.perf_counter() - t0
            print(f"  pointwise bound J = {b.J:.10f} (quadrature error {b.quadrature_error:.1e})"
                  f", OCP - bound = {(res.J - b.J) / b.J:+.1e} relative; {t_b:.1f} s, "
                  f"{t_ocp / t_b:.1f}x faster than the OCP")


if __name__ == "__main__":
    main()
