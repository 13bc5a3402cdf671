"""Benchmark: the Problem 1 controller inside the FMUs on the paper's Duffing case.

Solves Problem 1 (``reported``, 100 s), fits the periodic v(phase) with the FMUs' K
harmonics, writes the parameter set as ``vsa-embody bound --ssv/--params-json`` does and
runs it: the reference simulator's J of the loop (the target), fmpy's ``simulate_fmu`` of
EmbodiedActuator with the written values at every communication step from 1e-4 to 0.1 s
(target: the reference J to 1e-6 relative, FMI 2 scalars and FMI 3 array), and the
two-FMU loop (VsaActuator + EmbodimentController) at 1e-3 and 1e-2 s (within its step's
error, second order).  Wall times per run.  Needs ``vsa-embody build-fmus``.

    python benchmarks/bench_periodic_fmu.py [--horizon T] [--out FOLDER]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from fmpy import simulate_fmu

from vsa_embody.app.bound import fmu_parameter_set, v_coefficient_names, write_parameter_files
from vsa_embody.cosim.master import cosimulate
from vsa_embody.fmus import fmu_path
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.problem1 import solve_problem1
from vsa_embody.problem1.periodic import periodic_coefficients
from vsa_embody.search.methods import minimize
from vsa_embody.simulate.reference import simulate

STEPS = (1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 0.1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--horizon", type=float, default=100.0)
    ap.add_argument("--out", default="results", help="folder for problem1.ssv, problem1.json")
    args = ap.parse_args()
    p = Problem(Motion.duffing(), horizon=args.horizon, cost="reported")
    t0 = time.perf_counter()
    best = minimize(p)
    opt = solve_problem1(p, start=best.x3_0)
    k = (len(v_coefficient_names()) - 1) // 2
    periodic = periodic_coefficients(opt, k)
    study = SimpleNamespace(optimum=opt, cost="reported")
    values = fmu_parameter_set(study, periodic)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    files = write_parameter_files(values, "reported", str(out / "problem1.ssv"),
                                  str(out / "problem1.json"))
    values = json.loads((out / "problem1.json").read_text())  # what a user reads back
    ref = simulate(p, opt.x3_0, opt.x4_0, null_input=periodic)
    print(f"best v = 0: J = {best.J:.6f}; J* = {opt.J:.6f}; periodic v ({k} harmonics, "
          f"P = {periodic.period:.6f} s) in the reference simulator: J = {ref.J:.6f} "
          f"({time.perf_counter() - t0:.1f} s to here); wrote {', '.join(map(str, files))}")
    names = v_coefficient_names()
    start3 = {n: v for n, v in values.items() if n not in names}
    start3["v_coefficients"] = np.array([values[n] for n in names])
    print("| FMU | step [s] | J | J / J_ref - 1 | wall [s] |")
    print("|---|---:|---:|---:|---:|")
    worst = 0.0
    native = fmu_path("EmbodiedActuator", "native")
    for fmi, path, start in ((2, native, values),
                             (3, native.parents[1] / "native3" / native.name, start3)):
        for step in STEPS:
            t1 = time.perf_counter()
            r = simulate_fmu(str(path), stop_time=p.horizon,
                             step_size=step, output_interval=max(step, 0.1),
                             start_values=start, output=["cost"])
            J = float(r["cost"][-1])
            worst = max(worst, abs(J / ref.J - 1))
            print(f"| EmbodiedActuator FMI {fmi} | {step:g} | {J:.6f} | {J / ref.J - 1:+.2e} | "
                  f"{time.perf_counter() - t1:.1f} |")
    v_only = {n: v for n, v in values.items() if n.startswith("v_")}
    for step in (1e-3, 1e-2):
        t1 = time.perf_counter()
        r = cosimulate(p, opt.x3_0, opt.x4_0, step=step, controller_parameters=v_only)
        print(f"| VsaActuator + EmbodimentController | {step:g} | {r.J:.6f} | "
              f"{r.J / ref.J - 1:+.2e} | {time.perf_counter() - t1:.1f} |")
    print(f"EmbodiedActuator: largest |J / J_ref - 1| over the steps = {worst:.2e} "
          f"(target 1e-6: {'met' if worst <= 1e-6 else 'NOT met'})")


if __name__ == "__main__":
    main()
