#!/usr/bin/env python3
"""Benchmark: what the master keeps of an FMU that logs 1 MB per step, and its peak memory.

The hostile plant of ``tests/fmus/hostile_plant.c`` built with ``HOSTILE_FLOOD`` (100
messages of 10 kB per ``fmi2DoStep``, over our native VsaActuator) is stepped ``--steps``
times at 1e-3 s from its start values, once in process (:class:`FmuInstance`, as our own
FMUs and every FMU under ``cosim.isolation = never`` run) and once in a child process
(:class:`IsolatedFmu`, as a third-party plant runs), each in a fresh Python process so its
peak resident size is its own.  Prints per mode the messages logged, the entries and bytes
kept (``limits.fmu_log_messages``, ``limits.fmu_log_bytes``), those dropped, the wall time
and the peak RSS.  Needs ``vsa-embody build-fmus`` and a C compiler.

    python benchmarks/bench_fmu_log.py [--steps N]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = """
import json, resource, sys, time
from ctypes import c_double, c_int, c_void_p
from vsa_embody.cosim.instance import FmuInstance
from vsa_embody.cosim.isolated import IsolatedFmu
fmu, mode, steps = sys.argv[1], sys.argv[2], int(sys.argv[3])
instance = (IsolatedFmu if mode == "child process" else FmuInstance)(fmu, "plant")
instance.start(steps * 1e-3)
instance.fmu.exitInitializationMode()
step = instance.raw("fmi2DoStep")
component = c_void_p(getattr(instance.fmu, "component", None))
started = time.perf_counter()
for k in range(steps):
    step(component, c_double(k * 1e-3), c_double(1e-3), c_int(1))
wall = time.perf_counter() - started
kept = list(instance.messages)
print(json.dumps({"logged": len(instance.messages), "entries": len(kept),
                  "bytes": sum(len(t.encode()) for _s, t in kept),
                  "dropped": instance.messages.dropped, "wall": wall,
                  "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
instance.close()
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=500)
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT / "tests"))
    from hostile_plant import build_hostile_plants

    from vsa_embody.fmus import fmu_path
    with tempfile.TemporaryDirectory(prefix="bench-fmu-log-") as tmp:
        cc = os.environ.get("CC", "cc")
        fmu = build_hostile_plants(fmu_path("VsaActuator"), Path(tmp), cc, ("flood",))["flood"]
        print(f"{args.steps} steps of a plant logging 100 x 10 kB per step "
              f"(load average {os.getloadavg()[0]:.1f})")
        for mode in ("in process", "child process"):
            out = subprocess.run([sys.executable, "-c", CHILD, str(fmu), mode,
                                  str(args.steps)], capture_output=True, text=True, check=True)
            r = json.loads(out.stdout)
            print(f"{mode:13s}: logged {r['logged']} messages, kept {r['entries']} entries "
                  f"of {r['bytes'] / 1e6:.2f} MB, dropped {r['dropped'][0]} "
                  f"({r['dropped'][1] / 1e6:.0f} MB as logged); {r['wall']:.2f} s, "
                  f"peak RSS {r['rss_mb']:.0f} MB")


if __name__ == "__main__":
    main()
