"""Closed-loop reference simulation of the physical plant (scipy).

The embodiment controller (eq. 14, :meth:`vsa_embody.model.problem.Problem.control`,
i.e. :func:`vsa_embody.model.equations.nominal_control` with the problem's metric W)
sees what an FMU master would hand it: the plant's actual output r, r' and the
equilibrium r̄(q) and stiffness k(q) of the actual motor positions.  Its rates
u drive the plant's demand integrators; the servo tracks S^-1 of the demand.

Besides the motion, a run integrates the motor work

    E_abs = ∫ |tau . q'| dt        (the mechanical power of both motors together)
    E_sum = ∫ sum_i |tau_i q'_i| dt (each motor on its own, no exchange between them)

in joules, and the three cost terms of eq. 13 evaluated on the actual
(r̄(q), k(q)).  The studies built on it (servo-gain sweeps, the motor-work comparison)
are in :mod:`vsa_embody.app.workflow`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..designs import plant_equations as pe
from ..designs.antagonistic import DEFAULT_POINT
from ..designs.base import Design
from ..designs.coordinates import metric_at
from ..designs.physical import PhysicalPlant, Servo
from ..errors import InfeasibleError, ProblemError
from ..model import equations as eq
from ..model.problem import Problem, check_finite
from ..settings import get
from . import compiled_physical as cp
from .compiled import OK

RTOL = get("physical.rtol")
ATOL = get("physical.atol")


@dataclass
class PhysicalResult:
    """One closed-loop run of the physical plant.

    Attributes:
        t: output times, shape (n,).
        outputs: the plant's outputs by name (see :mod:`.physical`), arrays of shape (n,).
        u: controller rates (u1, u2), shape (2, n).
        h: manifold residual on the actual (r, r̄(q), k(q)), shape (n,).
        spring_state: s = lambda(q, r), shape (n_s, n) (elongations for antagonistic designs).
        motor_work: E_abs = ∫ |tau . q'| dt [J].
        motor_work_per_motor: E_sum = ∫ sum |tau_i q'_i| dt [J].
        cost_terms: the three integrals of eq. 13 on the actual coordinates at the horizon.
        J: their weighted sum for the problem's cost weights.
        x3_0, x4_0: initial equilibrium and stiffness.
        problem, design, servo: what was simulated.
        nfev, message: the integrator's counters.
    """

    t: np.ndarray
    outputs: dict[str, np.ndarray]
    u: np.ndarray
    h: np.ndarray
    spring_state: np.ndarray
    motor_work: float
    motor_work_per_motor: float
    cost_terms: np.ndarray
    J: float
    x3_0: float
    x4_0: float
    problem: Problem
    design: Design
    servo: Servo
    nfev: int
    message: str

    def columns(self) -> dict[str, np.ndarray]:
        """Named columns for CSV output, time first."""
        return {"time": self.t, **self.outputs, "u_equilibrium": self.u[0],
                "u_stiffness": self.u[1], "h": self.h}

    def deviation(self, t, x1, x2=None) -> dict[str, float]:
        """Largest |r - x1| (and |r' - x2|) against another motion sampled at t."""
        r = np.interp(t, self.t, self.outputs["position"])
        d = {"position": float(np.max(np.abs(r - x1)))}
        if x2 is not None:
            v = np.interp(t, self.t, self.outputs["velocity"])
            d["velocity"] = float(np.max(np.abs(v - x2)))
        return d


def problem_for_design(problem: Problem, design: Design,
                       point: tuple[float, float] | None = None, coordinates=None) -> Problem:
    """``problem`` with its metric W set to the design's M~ at ``point`` (r̄, k).

    For an exact design M~ is the same everywhere; otherwise it is taken at
    ``point`` (default: the design's ``default_point``, else :data:`DEFAULT_POINT`).
    """
    point = getattr(design, "default_point", DEFAULT_POINT) if point is None else point
    return problem.with_(metric=metric_at(design, *point, coordinates))


def operating_box(result) -> tuple[tuple[float, float], tuple[float, float]]:
    """The (r̄, k) box a run traverses: ((min r̄, max r̄), (min k, max k)).

    ``result`` is a :class:`vsa_embody.simulate.reference.SimulationResult` (x3, x4) or a
    :class:`PhysicalResult` (actual equilibrium and stiffness).  Feed it to
    :func:`vsa_embody.designs.coordinates.assumption1_measure`.
    """
    if isinstance(result, PhysicalResult):
        rb, k = result.outputs["equilibrium"], result.outputs["stiffness"]
    else:
        rb, k = result.x[2], result.x[3]
    return (float(np.min(rb)), float(np.max(rb))), (float(np.min(k)), float(np.max(k)))


def simulate_physical(problem: Problem, design: Design, x3_0: float,
                      x4_0: float | None = None, *, servo: Servo | None = None,
                      bandwidth: float | None = None, damping: float | None = None,
                      coordinates="auto", rtol: float | None = None, atol: float | None = None,
                      method: str = "DOP853", n_out: int | None = None,
                      max_step: float = math.inf, engine: str | None = None) -> PhysicalResult:
    """Simulate the physical plant of ``design`` under the embodiment controller.

    The plant starts at (x1°, x2°) with the motors at S^-1(x3°, x4°) (x4° from
    the manifold by default).  None: the registry's default.  ``servo`` defaults to
    :meth:`Servo.from_bandwidth(design, bandwidth, damping) <Servo.from_bandwidth>`.
    The controller uses ``problem``'s metric: build it with
    :func:`problem_for_design` to use the design's M~.

    ``engine``: ``"reference"`` (scipy's ``solve_ivp`` over the Python right-hand side),
    ``"compiled"`` (the same system in the compiled engine,
    :mod:`vsa_embody.simulate.compiled_physical`: same DOP853 step control, same
    ``rtol``/``atol``, the trajectories from its dense output at the same times), or None:
    the compiled engine where it is built and knows the design, the coordinates, the
    method and the step limit asked for, else the reference.  Both return the same
    :class:`PhysicalResult`; both raise :class:`InfeasibleError` when the plant leaves its
    valid range (the compiled one names the time).
    """
    rtol = check_finite("rtol", get("physical.rtol", rtol), positive=True)
    atol = check_finite("atol", get("physical.atol", atol), positive=True)
    n_out = get("n_out", n_out)
    if int(n_out) < 2:
        raise ProblemError(f"n_out must be >= 2, got {n_out}")
    if servo is None:
        servo = Servo.from_bandwidth(design, get("bandwidth", bandwidth), get("damping", damping))
    x1, x2, x3_0, x4_0 = problem.initial_state(x3_0, x4_0)
    if _use_compiled(engine, problem, design, coordinates, method, max_step):
        return _simulate_compiled(problem, design, servo, x3_0, x4_0, rtol, atol, int(n_out))
    plant = PhysicalPlant(design, servo, problem.mass, coordinates)
    u0 = problem.control(x1, x2, x3_0, x4_0)
    y0 = plant.initial_state(x1, x2, x3_0, x4_0, *u0)
    metric = problem.metric

    def rhs(_t, y):
        y = y.tolist()  # Python floats: the scalar formulas run several times faster
        rb, k = plant.actual_coordinates(y)
        u1, u2 = problem.control(y[0], y[1], rb, k)
        tau = plant.torques(y, u1, u2)
        d = plant.derivatives(y, u1, u2, tau)
        c = eq.cost_terms(*metric, x3_0, x4_0, rb, k, u1, u2)
        return [*d, *pe.motor_work_rates(tau, (y[4], y[5])), *c]

    T = problem.horizon
    t_eval = np.linspace(0.0, T, int(n_out))
    try:
        sol = solve_ivp(rhs, (0.0, T), [*y0, 0.0, 0.0, 0.0, 0.0, 0.0], method=method,
                        rtol=rtol, atol=atol, t_eval=t_eval, max_step=max_step)
    except (InfeasibleError, ZeroDivisionError, OverflowError) as exc:
        raise InfeasibleError(f"physical plant of {design.name!r} from x3_0 = {x3_0}, "
                              f"x4_0 = {x4_0:.6g} left its valid range: {exc}") from None
    if not sol.success:
        raise InfeasibleError(f"physical plant integration failed from x3_0 = {x3_0}: "
                              f"{sol.message}")
    return _result(problem, design, servo, plant, sol.t, sol.y[:8], float(sol.y[8, -1]),
                   float(sol.y[9, -1]), sol.y[10:13, -1], x3_0, x4_0, sol.nfev, sol.message)


def _result(problem: Problem, design: Design, servo: Servo, plant: PhysicalPlant, t, y,
            motor_work: float, motor_work_per_motor: float, terms, x3_0: float, x4_0: float,
            nfev: int, message: str) -> PhysicalResult:
    """The :class:`PhysicalResult` of plant states ``y`` (8 x n) sampled at ``t``."""
    rows, us, ss = [], [], []
    for j in range(t.size):
        yj = y[:, j]
        rb, k = plant.actual_coordinates(yj)
        u = problem.control(yj[0], yj[1], rb, k)
        rows.append(plant.outputs(yj, *u))
        us.append(u)
        ss.append(design.kinematics((yj[2], yj[3]), yj[0]))
    outputs = {name: np.array([row[name] for row in rows]) for name in rows[0]}
    u = np.array(us, dtype=float).T
    h = eq.manifold_residual(problem.mass, problem.motion.coefficients, outputs["position"],
                             outputs["velocity"], outputs["equilibrium"], outputs["stiffness"])
    terms = np.asarray(terms, dtype=float)
    return PhysicalResult(
        t=t, outputs=outputs, u=u, h=h, spring_state=np.array(ss, dtype=float).T,
        motor_work=motor_work, motor_work_per_motor=motor_work_per_motor,
        cost_terms=terms, J=float(np.dot(problem.weights, terms)), x3_0=x3_0, x4_0=x4_0,
        problem=problem, design=design, servo=servo, nfev=nfev, message=message)


#: The values of ``simulate_physical(engine=...)``.
ENGINES = ("reference", "compiled")


def _use_compiled(engine, problem: Problem, design: Design, coordinates, method: str,
                  max_step: float) -> bool:
    """Whether ``simulate_physical`` runs the compiled engine (see its ``engine``)."""
    if engine is not None and engine not in ENGINES:
        raise ProblemError(f"unknown engine {engine!r} for the physical plant; choose "
                           f"{' or '.join(ENGINES)} (or leave it out: the fastest built)")
    if engine == "reference":
        return False
    reason = cp.unsupported_reason(problem, design, coordinates=coordinates, method=method,
                                   max_step=max_step)
    if engine == "compiled":
        if reason is not None:
            raise ProblemError(f"engine='compiled' cannot run this physical plant: {reason}; "
                               f"use engine='reference'")
        cp.load()  # CompiledEngineUnavailable (a ProblemError) saying why
        return True
    return reason is None and cp.availability()[0]


def _simulate_compiled(problem: Problem, design: Design, servo: Servo, x3_0: float,
                       x4_0: float, rtol: float, atol: float, n_out: int) -> PhysicalResult:
    """``simulate_physical`` on the compiled engine (checked inputs)."""
    T = problem.horizon
    run = cp.compiled_physical_run(problem, design, x3_0, x4_0, np.linspace(0.0, T, n_out),
                                   servo=servo, rtol=rtol, atol=atol)
    rec = run.record
    if run.status != OK:
        raise InfeasibleError(f"physical plant of {design.name!r} from x3_0 = {x3_0}, "
                              f"x4_0 = {x4_0:.6g} left its valid range: {run.message}",
                              float(rec["t_end"]), float(rec["y"][7]))
    plant = PhysicalPlant(design, servo, problem.mass, "auto")
    return _result(problem, design, servo, plant, run.t, run.samples[:8],
                   float(rec["motor_work"][0]), float(rec["motor_work"][1]),
                   rec["cost_terms"], x3_0, x4_0, int(rec["nfev"]),
                   "The solver successfully reached the end of the integration interval.")


__all__ = ["ATOL", "ENGINES", "RTOL", "PhysicalResult", "operating_box", "problem_for_design",
           "simulate_physical"]
