"""Benchmark: sweep throughput on a Dask local cluster with 1 and 2 workers.

The same grid of the paper's Duffing case (x1° varied, horizon ``--horizon``, every
point: ``minimize`` with variable and with fixed stiffness on ``--engine``) runs on a
fresh ``LocalCluster`` of 1 and of 2 single-threaded worker processes; the store is
emptied in between.  Prints the throughput (points per second of wall time, cluster
start-up excluded), the scaling ratio 2 workers / 1 worker (target >= 1.7 on the
2-core development machine) and the per-point cost (a worker's wall time per
point).  Then, unless ``--no-paper-point``, the cost of one point of the paper's
100 s case with the physical plant's motor work, run directly (no Dask), which
docs/sweeps.md scales to a 10^6-point study.

    python benchmarks/bench_sweep.py [--points 10] [--horizon 10] [--engine reference]
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

from vsa_embody.app.sweep import run_sweep, spec_from_dict
from vsa_embody.app.sweep.evaluate import evaluate_point


def _spec(points: int, horizon: float, engine: str, out: Path, workers: int):
    return spec_from_dict({
        "out": str(out), "workers": workers,
        "base": {"horizon": horizon, "engine": engine},
        "axes": {"x1_0": {"linspace": [-2.2, -1.8, points]}}})


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=10, help="grid points (10)")
    ap.add_argument("--horizon", type=float, default=10.0, help="T [s] of every point (10)")
    ap.add_argument("--engine", default="reference", help="optimiser engine (reference)")
    ap.add_argument("--no-paper-point", action="store_true",
                    help="skip the 100 s paper point with motor work")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench_sweep."))
    results = {}
    try:
        for workers in (1, 2):
            out = tmp / f"w{workers}"
            load = os.getloadavg()[0]
            res = run_sweep(_spec(args.points, args.horizon, args.engine, out, workers),
                            progress=False, log=None)
            if res.counts.get("ok") != args.points:
                raise SystemExit(f"sweep with {workers} worker(s) did not finish every point: "
                                 f"{res.counts}")
            results[workers] = res
            print(f"{workers} worker(s): {res.computed} points in {res.compute_seconds:.2f} s "
                  f"(cluster start {res.startup_seconds:.1f} s, not counted): "
                  f"{res.throughput:.3f} points/s, per point on a worker "
                  f"{res.worker_seconds / res.computed:.3f} s (CPU "
                  f"{res.cpu_seconds / res.computed:.3f} s); load average before "
                  f"{load:.1f}, after {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores",
                  flush=True)
        ratio = results[2].throughput / results[1].throughput
        per_point = results[1].worker_seconds / results[1].computed
        cpu_point = results[1].cpu_seconds / results[1].computed
        print(f"scaling 2 workers / 1 worker: {ratio:.2f}x (target >= 1.7x) "
              f"{'MET' if ratio >= 1.7 else 'NOT MET'}")
        overhead = results[1].compute_seconds / results[1].worker_seconds - 1
        print(f"per-point cost ({args.horizon:g} s horizon, {args.engine} engine, variable + "
              f"fixed stiffness): {per_point:.3f} s wall, {cpu_point:.3f} s CPU; Dask overhead on "
              f"1 worker {overhead:+.1%}")
        if not args.no_paper_point:
            spec = spec_from_dict({"out": str(tmp / "paper"), "motor_work": True,
                                   "base": {"engine": args.engine, "bandwidth": 100.0,
                                            "design": "antagonistic-quadratic"},
                                   "axes": {"spring_constant": [0.125]}})
            p = spec.points()[0]
            t0, c0 = time.perf_counter(), time.process_time()
            row = evaluate_point({"index": 0, "key": p.key, "values": p.values,
                                  "settings": p.settings, "motor_work": True})
            total, cpu = time.perf_counter() - t0, time.process_time() - c0
            print(f"paper point (100 s, {args.engine} engine, motor work at 100 rad/s): "
                  f"{total:.1f} s wall, {cpu:.1f} s CPU, status {row['status']}, "
                  f"J = {row['J']:.4f}, J_fixed = {row['J_fixed']:.4f}, "
                  f"E_abs = {row['E_abs_optimal']:.1f} J")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
