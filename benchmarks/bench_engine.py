"""Benchmark: the compiled closed loop (engine="compiled") against solve_ivp and the batch engine.

The paper's Duffing case (T = 100 s, reported cost), candidates x3° spread over
the default search interval, every engine at rtol 1e-10, atol 1e-12 (equal
accuracy).  Prints per-simulation wall and CPU times of

- solve_ivp: one :func:`vsa_embody.simulate.reference.simulate` per candidate,
- batch: :func:`vsa_embody.simulate.batch.batch_costs`, all candidates in one solve_ivp,
- compiled: one :func:`vsa_embody.simulate.compiled.compiled_run` per candidate,
- compiled-batched: one :func:`vsa_embody.simulate.compiled.compiled_batch` call for all,

their ratios to solve_ivp (target: compiled >= 100x) and the largest relative
difference of J from solve_ivp (target 1e-9).  The machine is shared: the load
average is printed, and CPU times beside wall times.

    python benchmarks/bench_engine.py [--candidates N] [--compiled-candidates M]
                                      [--fixed-stiffness] [--models-dir DIR]

The engine is taken from the models folder, or built into a temporary one.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

import numpy as np

from vsa_embody.model.problem import Motion, Problem
from vsa_embody.search.methods import default_bounds
from vsa_embody.simulate import compiled
from vsa_embody.simulate.batch import batch_costs
from vsa_embody.simulate.reference import simulate

RTOL, ATOL = 1e-10, 1e-12


def timed(fn):
    """(result, wall seconds, CPU seconds of this process) of fn()."""
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def engine_folder(models: str | None, tmp: str) -> str:
    ok, reason = compiled.availability(models)
    if ok:
        return str(compiled.library_path(models).parent.parent)
    from vsa_embody.fmubuild.engine import build_engine
    print(f"({reason}: building the engine into {tmp})", file=sys.stderr)
    build_engine(tmp)
    return tmp


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--candidates", type=int, default=8,
                    help="candidates for solve_ivp and batch (8)")
    ap.add_argument("--compiled-candidates", type=int, default=201,
                    help="candidates for the compiled runs (201)")
    ap.add_argument("--fixed-stiffness", action="store_true")
    ap.add_argument("--models-dir", help="models folder holding engine/ (default: the project's)")
    args = ap.parse_args()
    p = Problem(Motion.duffing(1.0, -2.0, 3.0), fixed_stiffness=args.fixed_stiffness)
    lo, hi = default_bounds(p)
    small = np.linspace(lo, hi, args.candidates)
    large = np.linspace(lo, hi, args.compiled_candidates)
    with tempfile.TemporaryDirectory(prefix="bench-engine-") as tmp:
        models = engine_folder(args.models_dir, tmp)
        opts = {"rtol": RTOL, "atol": ATOL, "models": models}
        compiled.compiled_batch(p, small[:1], **opts)  # load the library outside the timings
        print(f"Duffing case, T = {p.horizon:g} s, {'fixed' if p.fixed_stiffness else 'variable'}"
              f" stiffness, x3° in [{lo:.4f}, {hi:.4f}], rtol {RTOL:g}, atol {ATOL:g}; "
              f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
        ref, w_ref, c_ref = timed(lambda: np.array(
            [simulate(p, x, rtol=RTOL, atol=ATOL, n_out=2).J for x in small]))
        bat, w_bat, c_bat = timed(lambda: batch_costs(p, small, rtol=RTOL, atol=ATOL).J)
        one, w_one, c_one = timed(lambda: np.array(
            [compiled.compiled_run(p, x, **opts).J for x in small]))
        nb_small = compiled.compiled_batch(p, small, **opts).J
        big, w_big, c_big = timed(lambda: compiled.compiled_batch(p, large, **opts))
        n, m = small.size, large.size
        rows = [("solve_ivp (reference, per candidate)", w_ref / n, c_ref / n),
                ("batch (one solve_ivp for all)", w_bat / n, c_bat / n),
                ("compiled (one C call per candidate)", w_one / n, c_one / n),
                (f"compiled-batched ({m} candidates, one C call)", w_big / m, c_big / m)]
        print(f"{'engine':46s} {'wall/sim':>11s} {'CPU/sim':>11s}  vs solve_ivp (wall, CPU)")
        for name, w, c in rows:
            print(f"{name:46s} {w * 1e3:8.3f} ms {c * 1e3:8.3f} ms "
                  f"{rows[0][1] / w:11.1f}x {rows[0][2] / c:11.1f}x")
        diffs = {"batch": bat, "compiled": one, "compiled-batched": nb_small}
        for name, J in diffs.items():
            rel = np.max(np.abs(J - ref) / np.abs(ref))
            print(f"largest |J - J_solve_ivp| / J_solve_ivp, {name:15s}: {rel:.2e} "
                  f"(target <= 1e-9)")
        print(f"compiled: {big.nfev.mean():.0f} right-hand-side evaluations per run, "
              f"{w_big / big.nfev.sum() * 1e9:.0f} ns each (wall); "
              f"ratio compiled-batched vs solve_ivp {rows[0][1] / rows[3][1]:.0f}x "
              f"(target >= 100x)")


if __name__ == "__main__":
    main()
