#!/usr/bin/env python3
"""Benchmark: the cost of running a third-party plant FMU in a child process.

The paper's Duffing closed loop at a 1e-3 s step through our master, with our native
VsaActuator as the plant, twice: in process (as our own FMUs run) and in a child process
(``vsa_embody.cosim.isolated``, as a third-party plant runs; the controller stays in
process).  Prints per run the cost of opening the plant (unpacking, starting the child,
instantiating), and per communication step the wall and CPU time of the stepping loop,
unrecorded (an optimiser's cost evaluation) and recorded every step; medians of
``--repeat`` runs, with the load average, since the machine may be shared.

    python benchmarks/bench_isolation.py [--stop-time T] [--repeat N]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from vsa_embody import Motion, Problem
from vsa_embody.cosim.instance import FmuInstance
from vsa_embody.cosim.isolated import IsolatedFmu
from vsa_embody.cosim.master import CosimRunner
from vsa_embody.fmus import PLANT, fmu_path

X3_0 = -0.1167


def measure(isolated: bool, horizon: float, repeat: int) -> dict[str, float]:
    """Median open time [s] and per-step wall and CPU times [µs] of ``repeat`` runs."""
    import vsa_embody.cosim.master as master
    opener = master.open_fmu
    problem = Problem(Motion.duffing(), horizon=horizon)
    plant = fmu_path(PLANT)

    def open_plant(path, label, **_kw):
        if label == "plant":
            return IsolatedFmu(path, label) if isolated else FmuInstance(path, label)
        return FmuInstance(path, label)

    master.open_fmu = open_plant
    try:
        opens, walls, cpus, recorded, J = [], [], [], [], 0.0
        for _ in range(repeat):
            t0 = time.perf_counter()
            with CosimRunner(problem, step=1e-3, plant=plant) as runner:
                opens.append(time.perf_counter() - t0)
                w, c = time.perf_counter(), time.process_time()
                res = runner.run(X3_0, record=False)
                walls.append((time.perf_counter() - w) / res.steps * 1e6)
                cpus.append((time.process_time() - c) / res.steps * 1e6)
                w = time.perf_counter()
                runner.run(X3_0, record=True)
                recorded.append((time.perf_counter() - w) / res.steps * 1e6)
                J = res.J
    finally:
        master.open_fmu = opener
    return {"open": statistics.median(opens), "wall": statistics.median(walls),
            "cpu": statistics.median(cpus), "recorded": statistics.median(recorded), "J": J}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop-time", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f}; T = {a.stop_time:g} s, step 1e-3 s, "
          f"medians of {a.repeat}")
    rows = {name: measure(iso, a.stop_time, a.repeat)
            for name, iso in (("in process", False), ("child process", True))}
    print("| plant | open (per run) | wall / step | CPU / step (parent) | wall / step, "
          "recorded | J |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, r in rows.items():
        print(f"| {name} | {r['open'] * 1e3:.0f} ms | {r['wall']:.1f} µs | {r['cpu']:.1f} µs "
              f"| {r['recorded']:.1f} µs | {r['J']:.12g} |")
    a_, b = rows["in process"], rows["child process"]
    print(f"child process: +{(b['open'] - a_['open']) * 1e3:.0f} ms per run, "
          f"+{b['wall'] - a_['wall']:.1f} µs per step ({b['wall'] / a_['wall']:.1f}x), "
          f"same J: {a_['J'] == b['J']}")


if __name__ == "__main__":
    main()
