#!/usr/bin/env python3
"""Benchmark: the native C FMUs driven from Python (fmpy) and from C, vs the scipy reference.

One 100 s Duffing closed loop (the paper's case, x3° = -0.1167, x4° on the
manifold) at a 1e-3 s communication step with a zero-order hold of u:
- fmpy + native FMUs (Python master loop, 100 000 steps, ~6 FMI calls each),
- fmpy + pythonfmu FMUs, if ``vsa_embody.fmus.build_python_fmus`` exists,
- the C host of tests/native/host.c (dlopen, no Python in the process),
- the scipy reference (``vsa_embody.reference.simulate``, DOP853, rtol 1e-10).
Prints J, wall times, real-time factors (simulated s per wall s) and ratios.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import re
import subprocess
import tempfile
import time
import zipfile
from pathlib import Path

from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave

from vsa_embody import Motion, Problem
from vsa_embody.native import build_native_fmus, fmi_headers_dir
from vsa_embody.reference import simulate

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = Problem(Motion.duffing(1.0, -2.0, 3.0))
X3_0 = -0.1167
STATES = ("position", "velocity", "equilibrium", "stiffness")
RATES = ("equilibrium_rate", "stiffness_rate")


def unzip(fmu: Path, dest: Path) -> Path:
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(dest)
    return dest


def fmpy_closed_loop(actuator: Path, controller: Path, work: Path, stop_time: float,
                     step: float) -> tuple[float, float]:
    """(J, wall seconds of the stepping loop) of the closed loop through fmpy."""
    slaves, vrs = [], []
    for fmu, name in ((actuator, "actuator"), (controller, "controller")):
        md = read_model_description(fmu)
        s = FMU2Slave(guid=md.guid, unzipDirectory=str(unzip(fmu, work / fmu.stem)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        slaves.append(s)
        vrs.append({v.name: v.valueReference for v in md.modelVariables})
    a, c = slaves
    va, vc = vrs
    x4_0 = PROBLEM.stiffness_on_manifold(X3_0)
    a.setReal([va["equilibrium_start"], va["stiffness_start"]], [X3_0, x4_0])
    c.setReal([vc["equilibrium_start"], vc["stiffness_start"], vc["equilibrium"],
               vc["stiffness"]], [X3_0, x4_0, X3_0, x4_0])
    a.exitInitializationMode()
    c.exitInitializationMode()
    a_out, c_in = [va[n] for n in STATES], [vc[n] for n in STATES]
    c_out, a_in = [vc[n] for n in RATES], [va[n] for n in RATES]
    n = round(stop_time / step)
    t0 = time.perf_counter()
    for k in range(n):
        t = k * step
        c.setReal(c_in, a.getReal(a_out))
        a.setReal(a_in, c.getReal(c_out))
        a.doStep(t, step)
        c.doStep(t, step)
    wall = time.perf_counter() - t0
    J = c.getReal([vc["cost"]])[0]
    for s in slaves:
        s.terminate()
        s.freeInstance()
    return J, wall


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


def python_fmus(out: Path) -> list[Path] | None:
    if importlib.util.find_spec("vsa_embody.fmus") is None:
        return None
    build = getattr(importlib.import_module("vsa_embody.fmus"), "build_python_fmus", None)
    return None if build is None else [Path(p) for p in build(out)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop-time", type=float, default=100.0)
    parser.add_argument("--step", type=float, default=1e-3)
    args = parser.parse_args()
    T, dt = args.stop_time, args.step
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        t0 = time.perf_counter()
        actuator, controller = build_native_fmus(work)
        build_time = time.perf_counter() - t0
        rows = []  # (label, J, wall)
        t0 = time.perf_counter()
        ref = simulate(PROBLEM.with_(horizon=T), X3_0)
        rows.append(("scipy reference (DOP853, rtol 1e-10)", ref.J, time.perf_counter() - t0))
        J, wall = fmpy_closed_loop(actuator, controller, work / "fmpy-native", T, dt)
        rows.append(("fmpy + native C FMUs", J, wall))
        py = python_fmus(work / "python")
        if py:
            by_name = {p.stem: p for p in py}
            J, wall = fmpy_closed_loop(by_name["VsaActuator"], by_name["EmbodimentController"],
                                       work / "fmpy-python", T, dt)
            rows.append(("fmpy + pythonfmu FMUs", J, wall))
        J, loop_wall, process_wall = c_host(work / "fmpy-native" / "VsaActuator",
                                            work / "fmpy-native" / "EmbodimentController",
                                            work, T, dt)
        rows.append(("C host + native C FMUs (loop)", J, loop_wall))
        rows.append(("C host + native C FMUs (whole process)", J, process_wall))
    print(f"Duffing closed loop, T = {T:g} s, communication step {dt:g} s "
          f"({round(T / dt)} steps), x3_0 = {X3_0}; native FMUs built in {build_time:.2f} s")
    if not py:
        print("(pythonfmu FMUs not available in this branch: vsa_embody.fmus.build_python_fmus "
              "missing)")
    ref_wall = rows[0][2]
    print(f"{'run':42s} {'J':>14s} {'J/J_ref-1':>10s} {'wall [s]':>10s} "
          f"{'real-time x':>12s} {'wall/ref':>9s}")
    for label, J, wall in rows:
        print(f"{label:42s} {J:14.8f} {J / ref.J - 1:+10.3%} {wall:10.4f} {T / wall:12.1f} "
              f"{wall / ref_wall:9.3f}")


if __name__ == "__main__":
    main()
