#!/usr/bin/env python3
"""Benchmark: EmbodiedActuator through Model Exchange, fmpy's CVode against the scipy reference.

The FMU's DefaultExperiment (the paper's Duffing case, 100 s), run by
``fmpy.simulate_fmu(fmi_type="ModelExchange", solver="CVode")`` at several relative
tolerances, FMI 2 and FMI 3, and as co-simulation (the FMU's own RK4 sub-steps).  Prints J,
its error against the scipy reference (DOP853, rtol 1e-12) and the wall times.  fmpy's
CVode is BDF with absolute tolerance rtol * nominal (nominals 1); the error is CVode's own
global error, which falls with its tolerance towards the reference.

    python benchmarks/bench_model_exchange.py [--stop-time T]
"""

from __future__ import annotations

import argparse
import time

from fmpy import simulate_fmu

from vsa_embody.contract import contract, fmu_starts
from vsa_embody.fmubuild import build_fmus
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.simulate.reference import simulate

RTOLS = (1e-8, 1e-9, 1e-10, 1e-11, 1e-12)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop-time", type=float, default=None,
                        help="horizon [s] (default: the FMU's DefaultExperiment)")
    args = parser.parse_args()
    stop = args.stop_time or contract("EmbodiedActuator").stop_time
    root = build_fmus(kinds=("native",))["native"][0].parents[1]
    s = fmu_starts()
    problem = Problem(Motion.duffing(), cost=(s["w_eq"], s["w_k"], s["w_u"]), horizon=stop)
    t = time.perf_counter()
    J = simulate(problem, s["x3_0"], rtol=1e-12, atol=1e-14).J
    print(f"EmbodiedActuator, paper case over {stop:g} s")
    print(f"{'run':<28} {'J':>20} {'J - J_ref':>11} {'wall [s]':>9}")
    print(f"{'scipy reference rtol 1e-12':<28} {J:20.12f} {0.0:11.1e} "
          f"{time.perf_counter() - t:9.2f}")
    for folder, fmi in (("native", "FMI 2"), ("native3", "FMI 3")):
        fmu = str(root / folder / "EmbodiedActuator.fmu")
        runs = [(f"{fmi} ME CVode rtol {r:.0e}",
                 dict(fmi_type="ModelExchange", solver="CVode", relative_tolerance=r))
                for r in RTOLS] + [(f"{fmi} CS (RK4 sub-steps)", dict(fmi_type="CoSimulation"))]
        for label, kw in runs:
            t = time.perf_counter()
            cost = simulate_fmu(fmu, stop_time=stop, output=["cost"], **kw)["cost"][-1]
            print(f"{label:<28} {cost:20.12f} {cost - J:11.1e} {time.perf_counter() - t:9.2f}")


if __name__ == "__main__":
    main()
