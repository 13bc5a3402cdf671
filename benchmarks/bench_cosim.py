#!/usr/bin/env python3
"""Benchmark: one 100 s co-simulation of the FMUs against the scipy reference run.

The paper's Duffing closed loop (x3° = -0.1167, x4° on the manifold) at a 1e-3 s
communication step, in one run:
- the scipy reference (``vsa_embody.simulate.reference.simulate``, DOP853, rtol 1e-10),
- our master (``vsa_embody.cosim``, fmpy underneath) with the native C FMUs,
- the same master with the pythonfmu FMUs,
- the C host of tests/native/host.c driving the native FMUs (dlopen, no Python).
Prints J, wall times, real-time factors (simulated s per wall s) and ratios to the
reference.

    python benchmarks/bench_cosim.py [--stop-time T] [--step H]
"""

from __future__ import annotations

import argparse
import re
import subprocess
import tempfile
import time
import zipfile
from pathlib import Path

from vsa_embody import Motion, Problem
from vsa_embody.cosim.master import cosimulate
from vsa_embody.fmubuild import build_fmus
from vsa_embody.fmubuild.native import fmi_headers_dir
from vsa_embody.simulate.reference import simulate

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = Problem(Motion.duffing(1.0, -2.0, 3.0))
X3_0 = -0.1167


def unzip(fmu: Path, dest: Path) -> Path:
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(dest)
    return dest


def c_host(actuator_dir: Path, controller_dir: Path, work: Path, stop_time: float,
           step: float) -> tuple[float, float, float]:
    """(J, loop wall seconds, whole-process wall seconds) of the C host."""
    exe = work / "host"
    subprocess.run(["cc", "-std=c99", "-O2", f"-I{fmi_headers_dir()}",
                    str(ROOT / "tests" / "native" / "host.c"), "-o", str(exe), "-ldl", "-lm"],
                   check=True)
    t0 = time.perf_counter()
    proc = subprocess.run([str(exe), str(actuator_dir), str(controller_dir), str(X3_0),
                           str(stop_time), str(step)], capture_output=True, text=True,
                          check=True)
    process_wall = time.perf_counter() - t0
    out = dict(re.findall(r"^(\w+) = (\S+)$", proc.stdout, re.M))
    return float(out["J"]), float(out["wall_time"]), process_wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop-time", type=float, default=100.0)
    parser.add_argument("--step", type=float, default=1e-3)
    args = parser.parse_args()
    T, dt = args.stop_time, args.step
    problem = PROBLEM.with_(horizon=T)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        t0 = time.perf_counter()
        built = build_fmus(work)
        build_time = time.perf_counter() - t0
        rows = []  # (label, J, wall)
        t0 = time.perf_counter()
        ref = simulate(problem, X3_0)
        rows.append(("scipy reference (DOP853, rtol 1e-10)", ref.J, time.perf_counter() - t0))
        for kind in ("native", "python"):
            res = cosimulate(problem, X3_0, step=dt, fmus=kind, models_dir=work)
            rows.append((f"vsa_embody.cosim + {kind} FMUs", res.J, res.wall_time))
        native = {p.stem: unzip(p, work / "unzipped" / p.stem) for p in built["native"]}
        J, loop_wall, process_wall = c_host(native["VsaActuator"],
                                            native["EmbodimentController"], work, T, dt)
        rows.append(("C host + native C FMUs (loop)", J, loop_wall))
        rows.append(("C host + native C FMUs (whole process)", J, process_wall))
    print(f"Duffing closed loop, T = {T:g} s, communication step {dt:g} s "
          f"({round(T / dt)} steps), x3_0 = {X3_0}; FMUs built in {build_time:.2f} s")
    ref_wall = rows[0][2]
    print(f"{'run':42s} {'J':>14s} {'J/J_ref-1':>10s} {'wall [s]':>10s} "
          f"{'real-time x':>12s} {'wall/ref':>9s}")
    for label, J, wall in rows:
        print(f"{label:42s} {J:14.8f} {J / ref.J - 1:+10.1e} {wall:10.4f} {T / wall:12.1f} "
              f"{wall / ref_wall:9.3f}")


if __name__ == "__main__":
    main()
