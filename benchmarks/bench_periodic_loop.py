"""Benchmark: the order of the two-FMU loop with the periodic v on the paper's case.

Solves Problem 1 (``reported``, 100 s), fits the periodic v(phase) with the FMUs' K
harmonics and runs the loop VsaActuator + EmbodimentController through our master at
communication steps 1e-2 / 2^i, under both orderings, against the reference replay's J
(scipy DOP853 at rtol = atol = 1e-12), with v at the motion's phase (the controller's
default) and at the clock (``v_motion_phase`` false).  Beside it: the Python twin of the
scheme (``sampled_loop_with_v(phase="motion")``), the loop with v = 0 from the same start
(against its own reference J), and the observed order log2(e(2H) / e(H)).  Needs
``vsa-embody build-fmus``.

    python benchmarks/bench_periodic_loop.py [--horizon T] [--steps N] [--twin-steps N]
"""

from __future__ import annotations

import argparse
import math
import time

from vsa_embody.app.bound import fmu_parameter_set, v_coefficient_names
from vsa_embody.cosim.master import cosimulate
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.problem1 import solve_problem1
from vsa_embody.problem1.periodic import periodic_coefficients, sampled_loop_with_v
from vsa_embody.search.methods import minimize
from vsa_embody.simulate.reference import simulate


def _order(prev: float | None, e: float) -> str:
    if prev is None or e == 0.0 or prev / e <= 0.0:
        return ""
    return f"{math.log2(prev / e):.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--horizon", type=float, default=100.0)
    ap.add_argument("--steps", type=int, default=6, help="steps 1e-2 / 2^i, i < N")
    ap.add_argument("--twin-steps", type=int, default=3, help="the Python twin on the "
                    "first N steps (it is slow)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    p = Problem(Motion.duffing(), horizon=args.horizon, cost="reported")
    opt = solve_problem1(p, start=minimize(p).x3_0)
    periodic = periodic_coefficients(opt, (len(v_coefficient_names()) - 1) // 2)
    values = fmu_parameter_set(type("S", (), {"optimum": opt, "cost": "reported"}), periodic)
    v_only = {n: v for n, v in values.items() if n.startswith("v_")}
    x3, x4 = opt.x3_0, opt.x4_0
    ref = simulate(p, x3, x4, null_input=periodic, rtol=1e-12, atol=1e-12, n_out=2)
    ref0 = simulate(p, x3, x4, rtol=1e-12, atol=1e-12, n_out=2)
    print(f"reference replay J = {ref.J:.6f} (v = 0 from the same start: {ref0.J:.6f}); "
          f"{time.perf_counter() - t0:.1f} s to here")
    print("| step [s] | Gauss-Seidel | order | Jacobi | v at the clock "
          "(`v_motion_phase` false) | order | twin | v = 0 loop | order |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    prev: dict[str, float | None] = {"gs": None, "clock": None, "v0": None}
    for i in range(args.steps):
        h = 1e-2 / 2 ** i
        e = {}
        runs = (("gs", "gauss-seidel", True), ("ja", "jacobi", True),
                ("clock", "gauss-seidel", False))
        for key, order, motion_phase in runs:
            r = cosimulate(p, x3, x4, step=h, ordering=order,
                           controller_parameters={**v_only, "v_motion_phase": motion_phase})
            e[key] = r.J / ref.J - 1
        e["v0"] = cosimulate(p, x3, x4, step=h).J / ref0.J - 1
        twin = "–"
        if i < args.twin_steps:
            J = sampled_loop_with_v(p, x3, x4, periodic, step=h, phase="motion")[0]
            twin = f"{J / ref.J - 1:+.2e}"
        print(f"| {h:.6g} | {e['gs']:+.2e} | {_order(prev['gs'], e['gs'])} | {e['ja']:+.2e} "
              f"| {e['clock']:+.2e} | {_order(prev['clock'], e['clock'])} | {twin} "
              f"| {e['v0']:+.2e} | {_order(prev['v0'], e['v0'])} |", flush=True)
        prev = {k: e[k] for k in prev}
    print(f"wall time {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
