"""Benchmark: batched brute-force scan against a per-point solve_ivp loop.

The paper's Duffing case, 201 candidates x3° over the default interval, 100 s.
Prints both wall times, their ratio, and the largest relative difference of J
(target: every J within 1e-4 of the per-point solve_ivp at rtol 1e-10, batch
at least 20x faster).

    python benchmarks/bench_scan.py [--points N] [--fixed-stiffness]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from vsa_embody.model.problem import Motion, Problem
from vsa_embody.search.methods import default_bounds
from vsa_embody.simulate.batch import batch_costs
from vsa_embody.simulate.reference import simulate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=201)
    ap.add_argument("--fixed-stiffness", action="store_true")
    args = ap.parse_args()
    p = Problem(Motion.duffing(1.0, -2.0, 3.0), fixed_stiffness=args.fixed_stiffness)
    grid = np.linspace(*default_bounds(p), args.points)

    t0 = time.perf_counter()
    batch = batch_costs(p, grid)
    t_batch = time.perf_counter() - t0

    t0 = time.perf_counter()
    loop = np.array([simulate(p, x, rtol=1e-10, atol=1e-12, n_out=2).J for x in grid])
    t_loop = time.perf_counter() - t0

    rel = np.abs(batch.J - loop) / np.abs(loop)
    print(f"Duffing scan, {args.points} candidates x3° in [{grid[0]:.4f}, {grid[-1]:.4f}], "
          f"T = {p.horizon:g} s, {'fixed' if p.fixed_stiffness else 'variable'} stiffness")
    print(f"  per-point solve_ivp (DOP853, rtol 1e-10): {t_loop:8.2f} s")
    print(f"  batched (one DOP853 over the batch, rtol 1e-9): {t_batch:8.2f} s "
          f"({batch.nfev} batch evaluations)")
    print(f"  speed-up: {t_loop / t_batch:.1f}x")
    print(f"  max relative difference of J: {rel.max():.2e} (target < 1e-4)")
    print(f"  best x3° = {grid[np.argmin(batch.J)]:.6f}, J = {batch.J.min():.6f}")


if __name__ == "__main__":
    main()
