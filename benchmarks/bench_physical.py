"""Benchmark: the physical plant's targets, each beside its baseline, in one run.

1. **A sweep point with motor work** (the README study's point: the paper's Duffing motion,
   T = 20 s, antagonistic-quadratic design, servo 100 rad/s, ``minimize``): the optimum with
   variable and with fixed stiffness, then the motor work of the three embodiments of
   :func:`vsa_embody.app.workflow.motor_work_comparison`.  Baseline: everything on
   ``engine = "reference"`` (scipy); target: the compiled engine, >= 50x faster, with J,
   J_fixed and E_abs equal to 1e-6 relative.
2. **One point of the paper's 100 s case with motor work**, the same on the compiled engine:
   target <= 1.5 s on a worker (one process); baseline: the reference's cost of that point
   (skipped with ``--quick``, it takes minutes).
3. **`vsa-embody bound` on the paper case**: wall time of the command (target < 30 s), with
   its CPU time (the children's included).

Every line gives the load average (1 min) before and after, and the core count: on the
shared 2-core machine the wall times scale with the load, the CPU times much less.

    python benchmarks/bench_physical.py [--quick] [--skip-bound]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time

from vsa_embody import Motion, Problem
from vsa_embody.app.workflow import motor_work_comparison
from vsa_embody.designs import AntagonisticQuadratic
from vsa_embody.search.methods import minimize
from vsa_embody.simulate.physical import problem_for_design


def _load() -> str:
    return f"{os.getloadavg()[0]:.1f}"


def sweep_point(horizon: float, engine: str) -> dict:
    """The work of one sweep point with motor work on ``engine`` ("reference"/"compiled")."""
    design = AntagonisticQuadratic()
    problem = problem_for_design(
        Problem(Motion.duffing(alpha=1.0, beta=-2.0, gamma=3.0), mass=1.0, x1_0=-2.0,
                x2_0=0.0, horizon=horizon, cost="reported"), design)
    best = minimize(problem, engine=engine)
    fixed = minimize(problem.with_(fixed_stiffness=True), engine=engine)
    rows = motor_work_comparison(problem, design, bandwidth=100.0, x3_optimal=best.x3_0,
                                 x3_fixed=fixed.x3_0, n_out=201, engine=engine)
    by = {r["case"]: r for r in rows}
    return {"J": best.J, "J_fixed": fixed.J, "E_abs": by["optimal"]["motor_work"],
            "E_abs_fixed": by["fixed stiffness"]["motor_work"]}


def timed(fn, *args) -> tuple[dict, float, float, str]:
    load = _load()
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn(*args)
    return out, time.perf_counter() - t0, time.process_time() - c0, load


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-300)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="skip the reference run of the 100 s paper point (minutes)")
    ap.add_argument("--skip-bound", action="store_true", help="skip `vsa-embody bound`")
    args = ap.parse_args()
    print(f"{os.cpu_count()} cores; load average (1 min) before -> after each figure")

    compiled_warm = sweep_point(1.0, "compiled")  # loads the engine, imports scipy
    del compiled_warm
    ref, t_ref, c_ref, l0 = timed(sweep_point, 20.0, "reference")
    fast, t_fast, c_fast, l1 = timed(sweep_point, 20.0, "compiled")
    worst = max(_rel(fast[k], ref[k]) for k in ("J", "J_fixed", "E_abs"))
    print(f"sweep point with motor work (T = 20 s): reference {t_ref:.2f} s wall "
          f"({c_ref:.2f} s CPU, load {l0} -> {_load()}); compiled {t_fast:.3f} s wall "
          f"({c_fast:.3f} s CPU, load {l1} -> {_load()}); ratio {t_ref / t_fast:.0f}x wall, "
          f"{c_ref / c_fast:.0f}x CPU (target >= 50x)")
    print(f"  J = {fast['J']:.10g}, J_fixed = {fast['J_fixed']:.10g}, E_abs = "
          f"{fast['E_abs']:.10g} J; largest relative difference to the reference "
          f"{worst:.1e} (target <= 1e-6)")

    paper, t_p, c_p, l2 = timed(sweep_point, 100.0, "compiled")
    print(f"paper point (100 s, motor work at 100 rad/s), compiled: {t_p:.3f} s wall, "
          f"{c_p:.3f} s CPU on one process (load {l2} -> {_load()}; target <= 1.5 s); "
          f"J = {paper['J']:.6f}, J_fixed = {paper['J_fixed']:.6f}, "
          f"E_abs = {paper['E_abs']:.3f} J")
    if not args.quick:
        pref, t_pr, c_pr, l3 = timed(sweep_point, 100.0, "reference")
        print(f"  baseline, reference: {t_pr:.1f} s wall, {c_pr:.1f} s CPU (load {l3} -> "
              f"{_load()}): ratio {c_pr / c_p:.0f}x CPU; largest relative difference "
              f"{max(_rel(paper[k], pref[k]) for k in ('J', 'J_fixed', 'E_abs')):.1e}")

    if not args.skip_bound:
        with tempfile.TemporaryDirectory(prefix="bench-bound-") as out:
            load = _load()
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "vsa_embody", "bound", "--out", out, "-q"],
                           check=True, stdout=subprocess.DEVNULL)
            wall = time.perf_counter() - t0
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
            print(f"vsa-embody bound (paper case, both presets, figures): {wall:.1f} s wall, "
                  f"{cpu:.1f} s CPU (load {load} -> {_load()}; target < 30 s wall)")


if __name__ == "__main__":
    main()
