"""From an actuator description to the embodiment running on the physical plant FMU.

The design workflow: a user describes an antagonistic actuator by its motor inertias
and spring constant (a design of :mod:`vsa_embody.designs.registry`), gets the
controller's metric W = M~ (eq. 9) from it, finds the optimal embodiment x3° with that W,
and runs it on the ``PhysicalActuator`` FMU (motors, servo, springs) under the unchanged
``EmbodimentController`` FMU, reading the motor work in joules:

    >>> result = physical_workflow("antagonistic-quadratic",
    ...                          {"motor_inertia": 0.5, "spring_constant": 0.125},
    ...                          Problem(Motion.duffing(), horizon=20.0))  # doctest: +SKIP
    >>> print(format_workflow_table(result))                               # doctest: +SKIP

:func:`physical_fmu_parameters` gives the FMU start values of a design;
:func:`cosimulate_physical` is one co-simulation on the physical plant FMU.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..cosim.master import CosimResult, cosimulate
from ..designs.antagonistic import AntagonisticPowerLaw
from ..designs.base import Design
from ..designs.qbmove import QbMove
from ..designs.registry import get_design
from ..errors import ProblemError
from ..fmus import PHYSICAL_PLANT, fmu_path
from ..model.problem import Motion, Problem, check_finite
from ..search.engines import resolve_engine
from ..search.methods import minimize
from ..settings import canonical, get, setting
from ..simulate.physical import problem_for_design, simulate_physical
from ..simulate.reference import desired_mean, desired_motion, simulate

#: PhysicalActuator outputs every workflow co-simulation reports at the horizon.
MOTOR_OUTPUTS = ("motor_work", "motor_work_per_motor")
#: Optimisation engines of the workflow (the physical FMU is only used to evaluate).
ENGINES = tuple(e for e in setting("engine").choices if e != "fmu")


def physical_fmu_parameters(design: Design, *, bandwidth: float | None = None,
                            damping: float | None = None,
                            spring_feedforward: bool = True) -> dict[str, float]:
    """Start values of the ``PhysicalActuator`` FMU for ``design`` and a servo.

    The FMU models the antagonistic power-law designs (``spring_exponent`` p,
    ``spring_constant`` a, the two motor inertias) and the qbmove (``exponential_springs``,
    ``spring_constant`` k, ``spring_exponent`` the rate a); the servo gains are
    K_p,i = m_i omega^2, K_d,i = 2 zeta m_i omega (``bandwidth`` omega [rad/s],
    ``damping`` zeta), as :meth:`vsa_embody.designs.Servo.from_bandwidth`.
    """
    if isinstance(design, QbMove):
        law = {"exponential_springs": True, "spring_exponent": design.spring_rate}
    elif isinstance(design, AntagonisticPowerLaw):
        law = {"exponential_springs": False, "spring_exponent": design.exponent}
    else:
        raise ProblemError(f"the PhysicalActuator FMU models antagonistic power-law designs "
                           f"and the qbmove; {design!r} is neither")
    return {**law, "spring_constant": design.spring_constant,
            "motor1_inertia": design.inertia[0], "motor2_inertia": design.inertia[1],
            "bandwidth": check_finite("servo bandwidth", get("bandwidth", bandwidth),
                                      positive=True),
            "damping": check_finite("servo damping", get("damping", damping), positive=True),
            "spring_feedforward": bool(spring_feedforward)}


def physical_plant_options(design: Design, *, bandwidth: float | None = None,
                           damping: float | None = None,
                           spring_feedforward: bool = True, fmus: str | None = None,
                           models_dir: str | os.PathLike | None = None,
                           plant: str | os.PathLike | None = None) -> dict:
    """Options of :func:`vsa_embody.cosim.cosimulate` (and of ``engine="fmu"``) that drive
    ``design``'s physical plant FMU: ``plant`` (default our ``PhysicalActuator`` of kind
    ``fmus``), its ``plant_parameters`` and the recorded :data:`MOTOR_OUTPUTS`."""
    path = plant if plant is not None else fmu_path(PHYSICAL_PLANT, get("fmus", fmus),
                                                    models_dir)
    parameters = physical_fmu_parameters(design, bandwidth=bandwidth, damping=damping,
                                         spring_feedforward=spring_feedforward)
    return {"plant": path, "plant_parameters": parameters, "plant_outputs": MOTOR_OUTPUTS}


def cosimulate_physical(problem: Problem, design: Design, x3_0: float,
                        x4_0: float | None = None, *, bandwidth: float | None = None,
                        damping: float | None = None, spring_feedforward: bool = True,
                        fmus: str | None = None, models_dir: str | os.PathLike | None = None,
                        plant: str | os.PathLike | None = None, step: float | None = None,
                        **options) -> CosimResult:
    """Co-simulate ``design``'s physical plant FMU with the embodiment controller FMU.

    The plant is ``plant`` or our ``PhysicalActuator`` of kind ``fmus``; the controller
    uses ``problem``'s metric (build it with :func:`problem_for_design` for the design's
    M~).  The motor work E_abs and E_sum [J] are in ``result.plant_final``.  Further
    ``options`` go to :func:`vsa_embody.cosim.cosimulate`.
    """
    physical = physical_plant_options(design, bandwidth=bandwidth, damping=damping,
                                      spring_feedforward=spring_feedforward, fmus=fmus,
                                      models_dir=models_dir, plant=plant)
    physical["plant_parameters"].update(options.pop("plant_parameters", None) or {})
    physical["plant_outputs"] = tuple(dict.fromkeys(
        (*MOTOR_OUTPUTS, *options.pop("plant_outputs", ()))))
    return cosimulate(problem, x3_0, x4_0, step=get("step", step), fmus=get("fmus", fmus),
                      models_dir=models_dir,
                      **physical, **options)


@dataclass
class WorkflowResult:
    """What :func:`physical_workflow` found and measured.

    Attributes:
        design: the design; metric: W = M~ (w11, w12, w22) the controller used.
        problem: the problem with that metric (its ``fixed_stiffness`` is False).
        rows: one dict per case (``optimal``, ``first guess``, ``fixed stiffness``) with
            ``x3_0``, ``x4_0``, ``J_ideal`` (the reference cost of the ideal model),
            ``J_fmu`` (the controller FMU's cost on the physical plant), ``motor_work``
            (E_abs [J]), ``motor_work_per_motor`` (E_sum [J]) and ``deviation_desired``
            (max |r - x1_desired| on the physical plant).
        plant: the PhysicalActuator FMU that ran; bandwidth, damping, fmus (the controller's
            kind), step, engine: how it was run.
        optimizations: the optimizer results of the optimal and fixed-stiffness cases.
    """

    design: Design
    metric: tuple[float, float, float]
    problem: Problem
    rows: list[dict]
    plant: Path
    bandwidth: float
    damping: float
    fmus: str
    step: float
    engine: str
    optimizations: dict = field(default_factory=dict)

    def row(self, case: str) -> dict:
        """The row of one case."""
        for r in self.rows:
            if r["case"] == case:
                return r
        raise KeyError(case)

    def savings(self, against: str, key: str = "motor_work") -> tuple[float, float]:
        """(joules, fraction) the optimal embodiment saves against case ``against``."""
        base, best = self.row(against)[key], self.row("optimal")[key]
        return base - best, (base - best) / base


def physical_workflow(design: str | Design = "antagonistic-quadratic",
                      params: Mapping[str, float] | None = None,
                      problem: Problem | None = None, *, bandwidth: float | None = None,
                      damping: float | None = None, fmus: str | None = None,
                      models_dir: str | os.PathLike | None = None,
                      plant: str | os.PathLike | None = None, step: float | None = None,
                      engine: str | None = None, point: tuple[float, float] | None = None,
                      optimizer_options: Mapping | None = None,
                      x3_optimal: float | None = None,
                      x3_fixed: float | None = None) -> WorkflowResult:
    """Design -> W -> optimal x3° -> physical plant FMU -> motor work, for three cases.

    1. ``design`` (a registry name with ``params``, e.g. ``motor_inertia`` and
       ``spring_constant``, or a built design) gives W = M~ at ``point`` (exact designs:
       anywhere);
    2. x3° minimises the problem's cost with that W (:func:`vsa_embody.search.methods.minimize`
       on the ``engine``, one of :data:`ENGINES`; default the optimisers' own: ``compiled``
       where it is built, else ``reference``), and again with fixed stiffness;
    3. each case — ``optimal``, ``first guess`` (:func:`vsa_embody.simulate.reference.desired_mean`,
       the line search's start) and ``fixed stiffness`` (u2 = 0, its own optimum) — is
       co-simulated on the ``PhysicalActuator`` FMU (``plant``, default ours of kind
       ``fmus`` in ``models_dir``; servo ``bandwidth``, ``damping``) at communication step
       ``step`` with the ``EmbodimentController`` FMU of kind ``fmus``.

    ``problem`` defaults to the paper's Duffing case over 20 s (reported cost).
    ``x3_optimal`` / ``x3_fixed`` skip an optimisation when already known (they must
    come from the same problem and W).
    """
    step, fmus = get("step", step), get("fmus", fmus)
    bandwidth, damping = get("bandwidth", bandwidth), get("damping", damping)
    engine = None if engine is None else canonical("engine", engine)
    if engine is not None and engine not in ENGINES:
        raise ProblemError(f"unknown optimisation engine {engine!r} for the workflow; choose "
                           f"one of {', '.join(ENGINES)}")
    d = get_design(design, **dict(params or {}))
    problem = Problem(Motion.duffing()) if problem is None else problem
    if not isinstance(problem, Problem):
        raise ProblemError(f"problem must be a Problem, got {problem!r}")
    base = problem_for_design(problem.with_(fixed_stiffness=False), d, point)
    fixed = base.with_(fixed_stiffness=True)
    opts = dict(optimizer_options or {})
    engine = resolve_engine(opts.pop("engine", engine), "reference", opts)  # as minimize does
    opts["engine"] = engine
    optimizations = {}
    if x3_optimal is None:
        optimizations["optimal"] = minimize(base, **opts)
        x3_optimal = optimizations["optimal"].x3_0
    if x3_fixed is None:
        optimizations["fixed stiffness"] = minimize(fixed, **opts)
        x3_fixed = optimizations["fixed stiffness"].x3_0
    cases = [("optimal", base, float(x3_optimal)),
             ("first guess", base, float(desired_mean(base))),
             ("fixed stiffness", fixed, float(x3_fixed))]
    plant = Path(plant) if plant is not None else fmu_path(PHYSICAL_PLANT, fmus, models_dir)
    td, x1d, _ = desired_motion(base)
    rows = []
    for label, prob, x3 in cases:
        ideal = simulate(prob, x3, n_out=2)
        res = cosimulate_physical(prob, d, x3, bandwidth=bandwidth, damping=damping,
                                  fmus=fmus, models_dir=models_dir, plant=plant, step=step)
        r = res.result
        deviation = float(np.max(np.abs(np.interp(td, r["time"], r["position"]) - x1d)))
        rows.append({"case": label, "x3_0": x3, "x4_0": res.x4_0, "J_ideal": ideal.J,
                     "J_fmu": res.J, "cost": prob.cost_label,
                     "motor_work": res.plant_final["motor_work"],
                     "motor_work_per_motor": res.plant_final["motor_work_per_motor"],
                     "deviation_desired": deviation})
    return WorkflowResult(design=d, metric=tuple(base.metric), problem=base, rows=rows,
                          plant=plant,
                          bandwidth=float(bandwidth), damping=float(damping), fmus=fmus,
                          step=float(step), engine=engine, optimizations=optimizations)


def _shown(path: str | os.PathLike) -> str:
    """``path`` relative to the working directory when it lies below it (no machine paths
    in a printed table), else as it is."""
    path = Path(path)
    try:
        return path.resolve().relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return str(path)


def format_workflow_table(result: WorkflowResult) -> str:
    """Text report of :func:`physical_workflow`: the design, W, and the three cases."""
    d, (w11, w12, w22) = result.design, result.metric
    params = ", ".join(f"{k} = {v:.6g}" for k, v in d.parameters().items())
    p = result.problem
    lines = [
        f"design {d.name}: {params}",
        f"metric W = M~ (eq. 9): w11 = {w11:.6g}, w12 = {w12:.3g}, w22 = {w22:.6g}",
        f"physical plant FMU {_shown(result.plant)}, servo {result.bandwidth:g} rad/s "
        f"(damping {result.damping:g}); {result.fmus} EmbodimentController; communication "
        f"step {result.step:g} s, T = {p.horizon:g} s; x3° optimised by minimize "
        f"({result.engine} engine, ideal model, W = M~)",
    ]
    lines.append(_text_table(result.rows, (
        ("case", "case", "<16"), ("x3_0", "x3_0", "9.4f"), ("x4_0", "x4_0", "8.4f"),
        ("J ideal", "J_ideal", "10.4f"), ("J FMU", "J_fmu", "10.4f"),
        ("E_abs [J]", "motor_work", "11.3f"), ("E_sum [J]", "motor_work_per_motor", "11.3f"),
        ("max|r-x1d|", "deviation_desired", "11.3g"))))
    lines.append(f"(J: the '{result.rows[0]['cost']}' cost; E_abs = ∫ |tau . q'| dt, "
                 f"E_sum = ∫ sum |tau_i q_i'| dt)")
    for against in ("first guess", "fixed stiffness"):
        parts = []
        for key, name in (("motor_work", "E_abs"), ("motor_work_per_motor", "E_sum")):
            joules, frac = result.savings(against, key)
            verb = "saves" if joules >= 0 else "costs"
            parts.append(f"{name}: {verb} {abs(joules):.3f} J ({abs(frac):.1%})"
                         if math.isfinite(frac) else f"{name}: n/a")
        lines.append(f"optimal vs {against}: " + "; ".join(parts))
    return "\n".join(lines)


# --- studies on the scipy physical plant ---------------------------------------------

def gain_sweep(problem: Problem, design: Design, x3_0: float,
               bandwidths: Sequence[float] = (10.0, 30.0, 100.0, 300.0), *,
               damping: float | None = None, coordinates="auto", **options) -> list[dict]:
    """Departure of the physical motion from the ideal model as the servo stiffens.

    For each servo bandwidth: the largest |r - x1| against the ideal closed loop
    (:func:`vsa_embody.simulate.reference.simulate`, same problem and x3°) and against the
    desired motion alone, the largest servo errors in r̄ and k, and the motor work.
    """
    n_out = int(get("n_out", options.pop("n_out", None)))
    ideal = simulate(problem, x3_0, n_out=n_out)
    td, x1d, x2d = desired_motion(problem, n_out=n_out)
    rows = []
    for w in bandwidths:
        res = simulate_physical(problem, design, x3_0, bandwidth=w, damping=damping,
                                coordinates=coordinates, n_out=n_out, **options)
        o = res.outputs
        rows.append({
            "bandwidth": float(w), "kp": res.servo.kp[0], "kd": res.servo.kd[0],
            "deviation_ideal": res.deviation(ideal.t, ideal.x[0], ideal.x[1])["position"],
            "deviation_desired": res.deviation(td, x1d, x2d)["position"],
            "equilibrium_error": float(np.max(np.abs(o["equilibrium"]
                                                     - o["equilibrium_demand"]))),
            "stiffness_error": float(np.max(np.abs(o["stiffness"] - o["stiffness_demand"]))),
            "max_residual": float(np.max(np.abs(res.h))),
            "motor_work": res.motor_work, "nfev": res.nfev})
    return rows


def motor_work_comparison(problem: Problem, design: Design, *, bandwidth: float | None = None,
                          damping: float | None = None, coordinates="auto", point=None,
                          optimizer_options: dict | None = None,
                          x3_optimal: float | None = None, x3_fixed: float | None = None,
                          engine: str | None = None, **options) -> list[dict]:
    """Motor work of three embodiments on the physical plant of ``design``.

    The controller's W is the design's M~ (:func:`problem_for_design`).  Cases:

    - ``optimal``: x3° from :func:`vsa_embody.search.methods.minimize` with that W;
    - ``first guess``: x3° = :func:`vsa_embody.simulate.reference.desired_mean`, the line
      search's starting point;
    - ``fixed stiffness``: u2 = 0, x3° from ``minimize`` of that problem.

    Each row gives x3°, x4°, the ideal-model cost J (the problem's cost preset),
    the physical run's motor work E_abs and E_sum [J] and its largest departure
    from the desired motion.  ``x3_optimal`` / ``x3_fixed`` skip the respective
    optimisation when already known (they must come from the same problem and W).
    ``engine`` is the physical plant's (:func:`simulate_physical`); unless it is
    ``"reference"``, the ideal runs and the desired motion come from the compiled engine too
    where it is built (the same numbers to about 1e-12).
    """
    from ..simulate import compiled
    opts = dict(optimizer_options or {})
    base = problem_for_design(problem.with_(fixed_stiffness=False), design, point, coordinates)
    fixed = base.with_(fixed_stiffness=True)
    if x3_optimal is None:
        x3_optimal = minimize(base, **opts).x3_0
    if x3_fixed is None:
        x3_fixed = minimize(fixed, **opts).x3_0
    cases = [("optimal", base, x3_optimal), ("first guess", base, desired_mean(base)),
             ("fixed stiffness", fixed, x3_fixed)]
    n_out = int(get("n_out", options.pop("n_out", None)))
    fast = engine != "reference" and compiled.is_available()
    if fast:
        td = np.linspace(0.0, base.horizon, n_out)
        x1d = compiled.compiled_desired_motion(base, td).x1
    else:
        td, x1d, _ = desired_motion(base, n_out=n_out)
    rows = []
    for label, prob, x3 in cases:
        J_ideal = (compiled.compiled_run(prob, x3).raise_for_status().J if fast
                   else simulate(prob, x3, n_out=2).J)
        res = simulate_physical(prob, design, x3, bandwidth=bandwidth, damping=damping,
                                coordinates=coordinates, n_out=n_out, engine=engine,
                                **options)
        rows.append({"case": label, "x3_0": float(x3), "x4_0": res.x4_0, "J_ideal": J_ideal,
                     "cost": prob.cost_label, "motor_work": res.motor_work,
                     "motor_work_per_motor": res.motor_work_per_motor,
                     "deviation_desired": res.deviation(td, x1d)["position"]})
    return rows


def _text_table(rows: Sequence[Mapping], columns: Sequence[tuple[str, str, str]]) -> str:
    """A text table: heading line, rule, one line per row.

    ``columns`` are (heading, row key, format spec); a spec starting with ``<`` is a
    left-aligned text column, any other a right-aligned number column of the spec's width
    (``"9.4f"``), and the heading is aligned and padded the same way.
    """
    heads = []
    for heading, _key, spec in columns:
        align = "<" if spec.startswith("<") else ">"
        heads.append(f"{heading:{align}{int(spec.lstrip('<').split('.')[0])}}")
    head = " ".join(heads)
    lines = [head, "-" * len(head)]
    lines += [" ".join(f"{r[key]:{spec}}" for _h, key, spec in columns) for r in rows]
    return "\n".join(lines)


def format_work_table(rows: list[dict]) -> str:
    """Text table of :func:`motor_work_comparison` rows."""
    return _text_table(rows, (
        ("case", "case", "<16"), ("x3_0", "x3_0", "9.4f"), ("x4_0", "x4_0", "8.4f"),
        ("J ideal", "J_ideal", "10.3f"), ("E_abs [J]", "motor_work", "10.3f"),
        ("E_sum [J]", "motor_work_per_motor", "10.3f"),
        ("max|r-x1d|", "deviation_desired", "11.3g")))


def format_gain_table(rows: list[dict]) -> str:
    """Text table of :func:`gain_sweep` rows."""
    return _text_table(rows, (
        ("bandwidth", "bandwidth", "9.0f"), ("Kp", "kp", "9.4g"),
        ("max|r-x1 ideal|", "deviation_ideal", "16.3e"),
        ("max|r-x1 desired|", "deviation_desired", "18.3e"),
        ("max|dr̄|", "equilibrium_error", "9.2e"), ("max|dk|", "stiffness_error", "9.2e"),
        ("E_abs [J]", "motor_work", "10.3f")))


__all__ = ["ENGINES", "MOTOR_OUTPUTS", "WorkflowResult", "cosimulate_physical",
           "format_gain_table", "format_work_table", "format_workflow_table", "gain_sweep",
           "motor_work_comparison", "physical_fmu_parameters", "physical_plant_options",
           "physical_workflow"]
