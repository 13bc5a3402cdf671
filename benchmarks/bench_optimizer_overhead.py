"""Benchmark: what a compiled ``minimize`` costs beyond its simulations, on the paper's case.

The paper's Duffing case (T = 100 s, reported cost, variable stiffness), ``minimize`` with
``engine="compiled"`` from a cold start of its desired motion (the memos of
:mod:`vsa_embody.search.motion` and of the reference's desired motion cleared before each
run; the engine library loaded once, outside the timings).  Prints, per source of the
desired motion (the compiled engine, and the reference's solve_ivp as the baseline), the
wall and CPU time of the whole ``minimize``, the time of its simulations alone (the
engine's C calls) and their ratio, against the target ``minimize`` <= 1.5x its
simulations.  Each figure is the median of ``--repeats`` runs; the machine is shared, so
the load average is printed beside them.

Then it times ``vsa-embody bound`` on the paper case as a user runs it (a subprocess, figures
included), wall and CPU, against the target of 30 s wall (``--skip-bound``: not).

    python benchmarks/bench_optimizer_overhead.py [--repeats N] [--fixed-stiffness]
                                                  [--skip-bound]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

from vsa_embody.model.problem import Motion, Problem
from vsa_embody.search import methods, motion
from vsa_embody.simulate import compiled, reference

TARGET = 1.5
#: Target wall time of `vsa-embody bound` on the paper case [s].
BOUND_TARGET = 30.0


class EngineClock:
    """Adds up the wall time spent in the compiled engine's C calls (``compiled._run_c``)."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self._run_c = compiled._run_c

    def __enter__(self) -> EngineClock:
        def timed_run_c(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return self._run_c(*args, **kwargs)
            finally:
                self.seconds += time.perf_counter() - t0

        compiled._run_c = timed_run_c
        return self

    def __exit__(self, *exc) -> None:
        compiled._run_c = self._run_c


def one_run(problem: Problem, source: str) -> tuple[float, float, float, methods.EmbodimentResult]:
    """(wall, CPU, engine seconds, result) of one cold ``minimize`` with the motion from
    ``source``."""
    motion.clear_cache()
    reference._desired_motion.cache_clear()  # the reference's own memo of the motion
    reference._desired_mean.cache_clear()
    chosen = motion.motion_source
    motion.motion_source = lambda: source
    try:
        with EngineClock() as clock:
            w, c = time.perf_counter(), time.process_time()
            res = methods.minimize(problem, engine="compiled")
            w, c = time.perf_counter() - w, time.process_time() - c
    finally:
        motion.motion_source = chosen
    return w, c, clock.seconds, res


def time_bound() -> None:
    """Run `vsa-embody bound` on the paper case in a subprocess; print its wall and CPU."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="bench-bound-") as out:
        w = time.perf_counter()
        subprocess.run([sys.executable, "-m", "vsa_embody", "bound", "--out", out, "-q"],
                       check=True, stdout=subprocess.DEVNULL)
        w = time.perf_counter() - w
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    verdict = "met" if w <= BOUND_TARGET else "NOT met"
    print(f"vsa-embody bound (paper case, both presets, figures): {w:.1f} s wall, {cpu:.1f} s "
          f"CPU; target <= {BOUND_TARGET:g} s wall: {verdict} (load average {load:.2f} at "
          f"start, {os.getloadavg()[0]:.2f} at the end)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="runs per source, median shown (5)")
    ap.add_argument("--fixed-stiffness", action="store_true")
    ap.add_argument("--skip-bound", action="store_true", help="do not time `vsa-embody bound`")
    args = ap.parse_args()
    p = Problem(Motion.duffing(1.0, -2.0, 3.0), fixed_stiffness=args.fixed_stiffness)
    compiled.load()
    print(f"Duffing case, T = {p.horizon:g} s, {'fixed' if p.fixed_stiffness else 'variable'} "
          f"stiffness, minimize on the compiled engine; load average "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"{'desired motion by':24s} {'wall':>9s} {'CPU':>9s} {'sims':>9s} {'ratio':>7s}  "
          f"target <= {TARGET}x   result")
    for source in ("compiled", "reference"):
        runs = [one_run(p, source) for _ in range(args.repeats)]
        w, c, e = (statistics.median(r[i] for r in runs) for i in range(3))
        ratio = statistics.median(r[0] / r[2] for r in runs)
        res = runs[-1][3]
        verdict = "met" if ratio <= TARGET else "NOT met"
        print(f"{source:24s} {w * 1e3:6.1f} ms {c * 1e3:6.1f} ms {e * 1e3:6.1f} ms "
              f"{ratio:6.2f}x  {verdict:15s}   x3° = {res.x3_0:.5f}, J = {res.J:.3f}, "
              f"{res.evaluations} sims")
    print(f"load average now {os.getloadavg()[0]:.2f}")
    if not args.skip_bound:
        time_bound()


if __name__ == "__main__":
    main()
