"""Sampled-data closed loop in plain Python: the FMUs' scheme without FMUs.

A fixed communication step, the control held over it (optionally hold
compensated, :func:`vsa_embody.model.equations.held_control`), the plant advanced by
:func:`vsa_embody.model.equations.actuator_step` (``substep_count`` sub-steps of
``max_step`` per step), the cost by its exact integral over each step with u held
(:func:`vsa_embody.model.equations.held_cost_integrals`, second order in the step):
exactly what a fixed-step master does with the ``VsaActuator`` and
``EmbodimentController`` FMUs (fmu_src/INTERFACE.md).  It is the yardstick for the FMUs'
arithmetic and shows the co-simulation error apart from any FMU machinery.

``ordering="jacobi"`` is the scheme of a master that reads every output before it sets
any input (ecos, fmpy's simulate_ssp): the controller's inputs are then one step old when
its output is read, and the controller uses its prediction of the plant state, one RK4
step of eq. 10 from the stale inputs with the control it held (docs/math.md).
``predict=False`` drops that prediction, which is what a controller unaware of the
ordering computes.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InfeasibleError, ProblemError
from ..model import equations as eq
from ..model.problem import Problem, check_finite
from ..settings import get


@dataclass
class SampledResult:
    """End state and cost integrals of a sampled run."""

    x: tuple[float, float, float, float]
    cost_terms: tuple[float, float, float]
    J: float
    steps: int


def sampled_closed_loop(problem: Problem, x3_0: float, *, step: float | None = None,
                        stop_time: float | None = None, max_step: float | None = None,
                        hold_compensation: bool = True, ordering: str = "gauss-seidel",
                        predict: bool = True, hold_start: float | None = None
                        ) -> SampledResult:
    """Run the closed loop as a fixed-step co-simulation would, in pure Python.

    ``step`` and ``max_step`` None: the registry's ``step`` and ``max_step``.
    ``hold_start``: the hold the first step's law is compensated for (the controller's
    ``hold_start``; None: ``step``, which our master announces; 0: the plain law there).
    """
    if ordering not in ("gauss-seidel", "jacobi"):
        raise ProblemError(f"unknown ordering {ordering!r}; choose gauss-seidel or jacobi")
    step = check_finite("step", get("step", step), positive=True)
    max_step = check_finite("max_step", get("max_step", max_step), positive=True)
    if eq.substep_count(step, max_step) < 0:
        raise ProblemError(f"step = {step} needs {step / max_step:g} RK4 sub-steps of "
                           f"max_step = {max_step}, more than {eq.MAX_SUBSTEPS:g}")
    T = problem.horizon if stop_time is None else check_finite("stop_time", stop_time,
                                                                positive=True)
    n = round(T / step)
    if n < 1:
        raise ProblemError(f"stop_time = {T} is shorter than the step {step}")
    m, c, w = problem.mass, problem.motion.coefficients, problem.metric
    x = problem.initial_state(x3_0)
    x3o, x4o = x[2], x[3]
    integrals = [0.0, 0.0, 0.0]
    last = step if hold_start is None else check_finite("hold_start", hold_start,
                                                         nonnegative=True)
    lam, fixed = problem.stabilisation, problem.fixed_stiffness
    seen = list(x)          # Jacobi: the controller's estimate when its output is read
    for k in range(n):
        hold = last if hold_compensation else 0.0
        # the controller charges the cost with the control of its fresh inputs x(t_k)
        u_own = eq.held_control(m, c, *w, lam, fixed, hold, *x)
        step_cost = eq.held_cost_integrals(*w, x3o, x4o, x[2], x[3], *u_own, step)
        u = u_own
        if ordering == "jacobi":
            # the plant gets the control read before the inputs were set (from the estimate
            # seen), and the controller predicts x(t_k+1) with its own (the FMUs' do_step)
            u = eq.held_control(m, c, *w, lam, fixed, hold, *seen)
            seen = (list(eq.actuator_step(m, *x, *u_own, step, step)[:4]) if predict
                    else list(x))
        integrals = [i + di for i, di in zip(integrals, step_cost)]
        *x, elapsed = eq.actuator_step(m, *x, *u, step, max_step)
        last = step
        if not x[3] > 0.0:
            t = k * step + elapsed
            raise InfeasibleError(f"stiffness x4 reached zero at t = {t:.6g} s "
                                  f"(x4 = {x[3]:.3g})", t, x[3])
    J = sum(wt * i for wt, i in zip(problem.weights, integrals))
    return SampledResult(x=tuple(x), cost_terms=tuple(integrals), J=J, steps=n)
