"""Benchmark: the README's 25-point study on 2 local workers, fast engine against reference.

Runs ``vsa-embody sweep examples/sweeps/spring_inertia.toml --workers 2`` as a user does
(a child process; wall time from its start to its exit, cluster and dashboard start-up,
tables and plots included) on the default engine, the fastest built (target: under 30 s).  Then the
baseline: the same spec with ``engine = "reference"`` (scipy for the optimisations and
the physical plant) on ``--baseline-points`` of its points (default 2, one per worker:
the full 25 take several minutes), whose per-point cost on a worker gives the 25-point
wall time it implies, start-up added (an estimate, printed as one); ``--full-baseline``
runs all 25.  The points both runs computed are compared (J, J_fixed, E_abs of the three
cases to 1e-6).  The load average is printed beside every figure: the machine is shared,
and a figure means little without it.

    python benchmarks/bench_sweep_study.py [--baseline-points 2] [--full-baseline]
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import pyarrow.parquet as pq

from vsa_embody.app.scenario import read_toml

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "examples" / "sweeps" / "spring_inertia.toml"
TARGET_SECONDS = 30.0
COMPARED = ("J", "J_fixed", "E_abs_optimal", "E_abs_first_guess", "E_abs_fixed")


class LoadSampler:
    """The 1-minute load average sampled every second while a block runs (min, max)."""

    def __init__(self) -> None:
        self.samples: list[float] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        while not self._stop.is_set():
            self.samples.append(os.getloadavg()[0])
            self._stop.wait(1.0)

    def __enter__(self) -> LoadSampler:
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()

    def text(self) -> str:
        return f"load average {min(self.samples):.1f}-{max(self.samples):.1f}"


def _write_spec(path: Path, out: Path, engine: str | None, points: int | None) -> None:
    """The example spec with its ``out``, and optionally the engine and fewer points (the
    first ``points`` of the grid: the second axis cut to that many values)."""
    data = read_toml(SPEC, "sweep spec")
    lines = [f'out = "{out}"', f"motor_work = {str(data['motor_work']).lower()}", "[base]"]
    base = dict(data["base"])
    if engine is not None:
        base["engine"] = engine
    lines += [f"{k} = {_toml(v)}" for k, v in base.items()]
    lines.append("[axes]")
    axes = dict(data["axes"])
    if points is not None:
        first, second = list(axes)
        axes[first] = [_values(axes[first])[0]]
        axes[second] = _values(axes[second])[:points]
    lines += [f"{k} = {_toml(v)}" for k, v in axes.items()]
    path.write_text("\n".join(lines) + "\n")


def _values(axis) -> list[float]:
    import numpy as np
    if isinstance(axis, list):
        return axis
    kind, (a, b, n) = next(iter(axis.items()))
    return [float(v) for v in getattr(np, kind)(a, b, n)]


def _toml(v) -> str:
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml(x)}" for k, x in v.items()) + " }"
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return repr(v)


def _run(spec: Path) -> tuple[float, str, str]:
    cmd = [sys.executable, "-m", "vsa_embody", "sweep", str(spec), "--workers", "2", "-q"]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    return wall, p.stdout, p.stderr


def _startup(stderr: str) -> float:
    for line in stderr.splitlines():
        if "(started in " in line:
            return float(line.rsplit("(started in ", 1)[1].split()[0])
    return math.nan


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline-points", type=int, default=2,
                    help="points of the reference-engine baseline (2)")
    ap.add_argument("--full-baseline", action="store_true",
                    help="run the baseline on all 25 points (several minutes)")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench_sweep_study."))
    try:
        fast_spec, fast_out = tmp / "fast.toml", tmp / "fast"
        _write_spec(fast_spec, fast_out, None, None)
        with LoadSampler() as load_fast:
            wall, _, err = _run(fast_spec)
        fast = pq.read_table(fast_out / "results.parquet").to_pylist()
        n = len(fast)
        assert all(r["status"] == "ok" for r in fast), "a point of the fast study is not ok"
        per_point_fast = sum(r["seconds"] for r in fast) / n
        print(f"README study, {n} points, 2 local workers, fastest engine: {wall:.1f} s wall "
              f"(cluster start {_startup(err):.1f} s; per point on a worker "
              f"{per_point_fast:.3f} s wall, {sum(r['cpu_seconds'] for r in fast) / n:.3f} s "
              f"CPU); {load_fast.text()}")

        points = None if args.full_baseline else args.baseline_points
        ref_spec, ref_out = tmp / "ref.toml", tmp / "ref"
        _write_spec(ref_spec, ref_out, "reference", points)
        with LoadSampler() as load_ref:
            ref_wall, _, ref_err = _run(ref_spec)
        ref = pq.read_table(ref_out / "results.parquet").to_pylist()
        m = len(ref)
        per_point_ref = sum(r["seconds"] for r in ref) / m
        if m == n:
            baseline = f"{ref_wall:.1f} s wall (measured)"
            base_seconds = ref_wall
        else:
            base_seconds = _startup(ref_err) + math.ceil(n / 2) * per_point_ref
            baseline = (f"{base_seconds:.0f} s wall implied (estimate: cluster start + "
                        f"{math.ceil(n / 2)} points per worker x {per_point_ref:.1f} s, from "
                        f"{m} points measured in {ref_wall:.1f} s)")
        print(f"baseline, engine = \"reference\": {baseline}; per point on a worker "
              f"{per_point_ref:.2f} s wall, {sum(r['cpu_seconds'] for r in ref) / m:.2f} s CPU; "
              f"{load_ref.text()}")
        axes = ("spring_constant", "motor_inertia")
        fast_at = {tuple(r[a] for a in axes): r for r in fast}
        worst = 0.0
        for r in ref:
            twin = fast_at[tuple(r[a] for a in axes)]
            for c in COMPARED:
                worst = max(worst, abs(twin[c] - r[c]) / abs(r[c]))
        print(f"fast vs reference on the {m} common points: largest relative difference in "
              f"{', '.join(COMPARED)}: {worst:.1e} ({'ok' if worst <= 1e-6 else 'ABOVE'} 1e-6)")
        verdict = "met" if wall < TARGET_SECONDS else "NOT met"
        print(f"target: the {n}-point study under {TARGET_SECONDS:.0f} s wall on 2 workers: "
              f"{wall:.1f} s, {verdict}; {base_seconds / wall:.0f}x faster than the baseline; "
              f"per point on a worker {per_point_ref / per_point_fast:.0f}x")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
