"""From a concrete actuator design to the embodiment and its motor work.

For each design of the library (paper Section 2):

1. describe it: S at the operating point, dS/dq, the pseudo mass matrix M~ (eq. 9),
   which becomes the controller's metric W, and the Assumption 1 measure over the
   (r̄, k) box the ideal optimal run of the paper's Duffing case traverses;
2. close the loop on its physical plant (motors + servo) and show the departure
   from the ideal model falling as the servo stiffens;
3. compare the motor work (J) of the optimal embodiment with the line search's
   first guess and with fixed stiffness (scipy reference of the plant);
4. the same three embodiments co-simulated on the PhysicalActuator FMU with the
   unchanged EmbodimentController FMU (:func:`vsa_embody.app.workflow.physical_workflow`):
   the user's actuator description (motor inertias, spring constant) -> W -> optimal
   x3° -> physical plant FMU -> motor work saved.

Run:  .venv/bin/python examples/design_workflow.py [--horizon T] [--bandwidth W] [--quick]
                                                  [--fmus native|python] [--models DIR]
Defaults: T = 100 s for the exact (quadratic) design and 20 s for the inexact (cubic)
one, whose numeric change of coordinates makes its plant about 5x slower; --quick: T =
10 s (unless --horizon is given) and fewer servo gains.  The FMUs are
taken from DIR (default $VSA_EMBODY_MODELS or ./models) and built into a temporary
folder when missing there.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from vsa_embody import Motion, Problem, minimize
from vsa_embody.app.workflow import (
    format_gain_table,
    format_work_table,
    format_workflow_table,
    gain_sweep,
    motor_work_comparison,
    physical_workflow,
)
from vsa_embody.designs import assumption1_measure, describe_design, format_design, get_design
from vsa_embody.fmubuild.native import build_native_fmus
from vsa_embody.fmubuild.python_fmus import build_python_fmus
from vsa_embody.fmus import CONTROLLER, PHYSICAL_PLANT, models_dir
from vsa_embody.simulate import simulate
from vsa_embody.simulate.physical import operating_box, problem_for_design

CASES = [("antagonistic-quadratic", "auto", 100.0), ("antagonistic-cubic", "numeric", 20.0)]
#: The actuator a user describes in step 4: motor inertias [kg], spring constant [N/m^2].
USER_ACTUATOR = {"inertia_1": 0.5, "inertia_2": 0.5, "spring_constant": 0.125}


def fmu_folder(kind: str, folder: str | None, tmp: str) -> Path:
    """A models folder holding the PhysicalActuator and controller FMUs of ``kind``."""
    root = models_dir(folder)
    if all((root / kind / f"{m}.fmu").is_file() for m in (PHYSICAL_PLANT, CONTROLLER)):
        return root
    root = Path(tmp)
    print(f"(building the {kind} FMUs into {root})")
    if kind == "native":
        build_native_fmus(root)
    else:
        build_python_fmus(root)
    return root


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--horizon", type=float, help="horizon T [s] for every design")
    ap.add_argument("--bandwidth", type=float, default=300.0,
                    help="servo bandwidth [rad/s] of the motor-work comparison (300)")
    ap.add_argument("--quick", action="store_true",
                    help="T = 10 s unless --horizon is given, fewer gain levels")
    ap.add_argument("--fmus", choices=("native", "python"), default="native",
                    help="which PhysicalActuator/EmbodimentController FMUs step 4 runs")
    ap.add_argument("--models", default=None, help="models folder with <kind>/<model>.fmu")
    args = ap.parse_args()
    for name, coords, T in CASES:
        T = args.horizon or (10.0 if args.quick else T)
        t0 = time.perf_counter()
        design = get_design(name)
        problem = problem_for_design(Problem(Motion.duffing(), horizon=T), design)
        print(f"=== {name}, Duffing (Table 1), T = {T:g} s " + "=" * 30)
        print(format_design(describe_design(design, coordinates=coords)))
        opt = minimize(problem)
        box = operating_box(simulate(problem, opt.x3_0))
        a1 = assumption1_measure(design, box, coordinates=coords)
        print(f"Assumption 1 over the optimal run's box r̄ in [{box[0][0]:.3f}, {box[0][1]:.3f}], "
              f"k in [{box[1][0]:.3f}, {box[1][1]:.3f}]: dS/dq varies by {a1.measure:.3g}, "
              f"M~ by {a1.metric_variation:.3g}")
        gains = (30.0, 100.0) if args.quick else (30.0, 100.0, 300.0)
        sweep_problem = problem.with_(horizon=min(T, 20.0))
        print(f"\nservo gain sweep at x3_0 = {opt.x3_0:.4f} "
              f"(T = {sweep_problem.horizon:g} s, K_p = m_i w^2, K_d = 2 m_i w):")
        print(format_gain_table(gain_sweep(sweep_problem, design, opt.x3_0, gains,
                                           coordinates=coords)))
        print(f"\nmotor work, servo {args.bandwidth:g} rad/s (J ideal: the "
              f"'{problem.cost_label}' cost of the ideal model):")
        rows = motor_work_comparison(problem, design, bandwidth=args.bandwidth,
                                     coordinates=coords, x3_optimal=opt.x3_0)
        print(format_work_table(rows))
        print(f"({time.perf_counter() - t0:.0f} s)\n")
    T = args.horizon or (10.0 if args.quick else 100.0)
    t0 = time.perf_counter()
    print(f"=== the user's actuator {USER_ACTUATOR} on the PhysicalActuator FMU, T = {T:g} s "
          + "=" * 10)
    with tempfile.TemporaryDirectory(prefix="vsa-models-") as tmp:
        result = physical_workflow("antagonistic-quadratic", USER_ACTUATOR,
                                   Problem(Motion.duffing(), horizon=T),
                                   bandwidth=args.bandwidth, fmus=args.fmus,
                                   models_dir=fmu_folder(args.fmus, args.models, tmp),
                                   engine="batch")
        print(format_workflow_table(result))
    print(f"({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
