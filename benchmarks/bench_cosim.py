"""Benchmark: one 100 s co-simulation of the paper's Duffing case against the reference.

    python benchmarks/bench_cosim.py [--step 1e-3] [--repeat 3] [--fmus python|native]

Prints the wall time of the reference simulator (scipy, DOP853, rtol 1e-10) and of the
co-simulated FMUs (best of ``--repeat``), their ratio, and the co-simulation's real-time
factor (simulated seconds per wall-clock second).  Uses the FMUs in the models folder
($VSA_EMBODY_MODELS or ./models), building the python ones into a temporary folder if
they are missing.
"""

from __future__ import annotations

import argparse
import tempfile
import time

from vsa_embody import Motion, Problem, simulate
from vsa_embody.cosim import CosimRunner
from vsa_embody.errors import ProblemError
from vsa_embody.fmus import PLANT, build_python_fmus, fmu_path, models_dir

X3_0 = -0.1167


def best_of(repeat: int, run) -> tuple[float, object]:
    """Smallest wall time of ``repeat`` calls of ``run`` and that call's result."""
    best, out = float("inf"), None
    for _ in range(max(1, repeat)):
        start = time.perf_counter()
        result = run()
        elapsed = time.perf_counter() - start
        if elapsed < best:
            best, out = elapsed, result
    return best, out


def main(argv: list[str] | None = None) -> None:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--step", type=float, default=1e-3, help="communication step [s]")
    parser.add_argument("--repeat", type=int, default=3, help="runs per engine (best counts)")
    parser.add_argument("--fmus", default="python", help="python or native")
    args = parser.parse_args(argv)

    problem = Problem(Motion.duffing(1.0, -2.0, 3.0))
    folder = models_dir()
    try:
        fmu_path(PLANT, args.fmus, folder)
    except ProblemError:
        if args.fmus != "python":
            raise
        folder = tempfile.mkdtemp(prefix="vsa_bench_models_")
        build_python_fmus(folder)

    t_ref, ref = best_of(args.repeat, lambda: simulate(problem, X3_0, n_out=2))
    with CosimRunner(problem, step=args.step, fmus=args.fmus, models_dir=folder) as runner:
        t_fmu, res = best_of(args.repeat, lambda: runner.run(X3_0, record=False))
    T = problem.horizon
    print(f"Duffing case, x3_0 = {X3_0}, T = {T:g} s, cost '{problem.cost_label}'")
    print(f"reference (scipy DOP853, rtol 1e-10): {t_ref:8.3f} s   J = {ref.J:.6f}")
    print(f"co-simulation ({args.fmus} FMUs, step {args.step:g} s, {res.steps} steps): "
          f"{t_fmu:8.3f} s   J = {res.J:.6f} ({(res.J - ref.J) / ref.J:+.3%})")
    print(f"  per communication step: {t_fmu / res.steps * 1e6:.1f} us, of which the "
          f"stepping loop {res.wall_time / t_fmu:.0%} (the rest: reset and initialisation)")
    print(f"ratio co-simulation / reference: {t_fmu / t_ref:.2f}")
    print(f"real-time factor of the co-simulation: {T / t_fmu:.1f} (simulated s per wall s)")


if __name__ == "__main__":
    main()
