"""Pure-scipy reference simulator of the closed loop (eq. 10 with eq. 14).

The closed loop is integrated by :func:`scipy.integrate.solve_ivp` with the
three cost terms of eq. 13 as extra states, so one run yields J for any
weighting.  This is the yardstick every other engine (batched scans,
co-simulated FMUs) is checked against.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .. import defaults as D
from ..errors import InfeasibleError, ProblemError
from ..model import equations as eq
from ..model.problem import Problem, check_finite
from ..settings import get


@dataclass
class SimulationResult:
    """Result of one closed-loop run, in the spirit of scipy's ``OdeResult``.

    Attributes:
        t: output times, shape (n,).
        x: states (x1, x2, x3, x4) = (r, r', r̄, k), shape (4, n).
        u: control (u1, u2) = (dr̄/dt, dk/dt), shape (2, n).
        h: manifold residual h(x) (force error), shape (n,).
        cost_terms: running integrals of the three unweighted terms of eq. 13,
            shape (3, n): (x3 - x3°)^2, (x4 - x4°)^2, u^T W u.
        J: total cost at the horizon for the problem's weights.
        x3_0, x4_0: initial equilibrium and stiffness.
        problem: the problem that was simulated.
        nfev: right-hand-side evaluations; message: the integrator's message.
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    h: np.ndarray
    cost_terms: np.ndarray
    J: float
    x3_0: float
    x4_0: float
    problem: Problem
    nfev: int
    message: str

    def cost(self, weights) -> float:
        """J at the horizon for other weights (equilibrium, stiffness, control)."""
        return float(np.dot(weights, self.cost_terms[:, -1]))

    def columns(self) -> dict[str, np.ndarray]:
        """Named columns for CSV output, time first."""
        return {"time": self.t, "r": self.x[0], "v": self.x[1],
                "equilibrium": self.x[2], "stiffness": self.x[3],
                "u_equilibrium": self.u[0], "u_stiffness": self.u[1],
                "force": eq.spring_force(self.x[0], self.x[2], self.x[3]),
                "h": self.h, "J": self.cost_terms.T @ np.asarray(self.problem.weights)}

    def check_finite(self, where: str = "") -> None:
        """InfeasibleError naming the first non-finite column (see :func:`check_finite_columns`)."""
        check_finite_columns(self.columns(), where)


def check_finite_columns(columns: dict, where: str = "") -> None:
    """Every number of a run's output columns must be finite; else an InfeasibleError
    naming the column, its value and the first row (``where`` says which run)."""
    for name, values in columns.items():
        arr = np.asarray(values, dtype=float)
        bad = ~np.isfinite(arr)
        if bad.any():
            raise InfeasibleError(f"the run{where} gave a non-finite {name} = "
                                  f"{arr[bad][0]} (first at row {int(np.argmax(bad))})")


def loop_control(problem: Problem, t, x1, x2, x3, x4,
                 null_input: Callable | None = None):
    """Control of the loop at (t, x): the problem's law plus A⊥(x) v(t) (eq. 14).

    ``null_input`` is v(t) (None: v = 0, the paper's choice); A⊥ is the
    W-unit null direction of :func:`vsa_embody.model.equations.null_direction`.
    """
    u1, u2 = problem.control(x1, x2, x3, x4)
    if null_input is None:
        return u1, u2
    n1, n2 = eq.null_direction(*problem.metric, x1, x3, x4)
    v = null_input(t)
    return u1 + n1 * v, u2 + n2 * v


def closed_loop_rhs(problem: Problem, x3_0: float, x4_0: float,
                    null_input: Callable | None = None):
    """Right-hand side of (x1, x2, x3, x4, I_eq, I_k, I_u) for solve_ivp.

    Works on a state of shape (7,) or (7, n) (vectorised evaluation).
    ``null_input`` is an optional null-space input v(t) (see :func:`loop_control`).
    """
    m = problem.mass

    def rhs(t, y):
        if y.ndim == 1:
            y = y.tolist()  # Python floats: the scalar formulas run faster than on numpy's
        x1, x2, x3, x4 = y[0], y[1], y[2], y[3]
        u1, u2 = loop_control(problem, t, x1, x2, x3, x4, null_input)
        d = eq.actuator_rhs(m, x1, x2, x3, x4, u1, u2)
        c = eq.cost_terms(*problem.metric, x3_0, x4_0, x3, x4, u1, u2)
        return np.array([*d, *c])

    return rhs


#: A progress callback: (simulated time t [s], evaluations so far, wall seconds so far).
Progress = Callable[[float, int, float], None]


def _bounded(rhs: Callable, max_rhs: int, max_seconds: float,
             progress: Progress | None = None) -> Callable:
    """``rhs`` that raises ProblemError past ``max_rhs`` calls or ``max_seconds``, and
    calls ``progress`` every 256 evaluations (where the wall clock is read anyway)."""
    start = time.monotonic()
    deadline = start + max_seconds
    calls = [0]

    def bounded(t, y):
        calls[0] += 1
        if calls[0] > max_rhs:
            raise ProblemError(f"the reference integrator reached max_rhs = {max_rhs} "
                               f"evaluations at t = {t:.6g} s: the loop is too stiff for "
                               f"these settings (check rtol/atol, lambda, W, horizon)")
        if calls[0] % 256 == 0:
            now = time.monotonic()
            if now > deadline:
                raise ProblemError(f"the reference integrator reached max_seconds = "
                                   f"{max_seconds:g} s of wall time at t = {t:.6g} s (check "
                                   f"rtol/atol, lambda, W, horizon)")
            if progress is not None:
                progress(float(t), calls[0], now - start)
        return rhs(t, y)

    return bounded


def _stiffness_event(_t, y):
    return y[3]


_stiffness_event.terminal = True
_stiffness_event.direction = -1


def simulate(problem: Problem, x3_0: float, x4_0: float | None = None, *,
             rtol: float | None = None, atol: float | None = None, method: str = "DOP853",
             n_out: int | None = None, max_step: float = math.inf,
             null_input: Callable | None = None, max_rhs: int | None = None,
             max_seconds: float | None = None,
             progress: Progress | None = None) -> SimulationResult:
    """Simulate the closed loop from (x1°, x2°, x3°, x4°) over the horizon.

    ``x4_0`` defaults to the manifold value m phi(x1°, x2°)/(x3° - x1°).
    ``null_input``, a function v(t) accepting arrays, adds A⊥(x) v(t) to the
    law (eq. 14 with v ≠ 0); h stays zero for any v.  Raises
    :class:`InfeasibleError` when x4° <= 0 or when the stiffness reaches zero
    during the run (saying when), :class:`ProblemError` for bad tolerances.
    The run is bounded: more than ``max_rhs`` right-hand-side evaluations or
    ``max_seconds`` of wall time raise :class:`ProblemError` naming the cap (an
    ill-conditioned setting, e.g. tight tolerances, a stiff loop).  ``progress``, if
    given, is called as ``progress(t, evaluations, wall_seconds)`` every 256
    right-hand-side evaluations (the caller throttles what it shows).  None: the
    registry's default (``reference.rtol``, ``reference.atol``, ``n_out``,
    ``limits.reference_max_rhs``, ``limits.reference_max_seconds``).
    """
    rtol = check_finite("rtol", get("reference.rtol", rtol), positive=True)
    atol = check_finite("atol", get("reference.atol", atol), positive=True)
    n_out, max_rhs, max_seconds = _caps(n_out, max_rhs, max_seconds)
    if int(n_out) < 2:
        raise ProblemError(f"n_out must be >= 2, got {n_out}")
    if int(n_out) > D.MAX_N_OUT:
        raise ProblemError(f"n_out = {n_out} is above the limit {D.MAX_N_OUT}")
    y0 = problem.initial_state(x3_0, x4_0)
    x3_0, x4_0 = y0[2], y0[3]
    T = problem.horizon
    t_eval = np.linspace(0.0, T, int(n_out))
    with np.errstate(divide="raise", invalid="raise", over="raise", under="ignore"):
        try:
            rhs = _bounded(closed_loop_rhs(problem, x3_0, x4_0, null_input), int(max_rhs),
                           float(max_seconds), progress)
            sol = solve_ivp(rhs, (0.0, T),
                            [*y0, 0.0, 0.0, 0.0], method=method, rtol=rtol, atol=atol,
                            t_eval=t_eval, events=_stiffness_event, max_step=max_step)
        except FloatingPointError as exc:
            raise InfeasibleError(f"closed loop from x3_0 = {x3_0}, x4_0 = {x4_0:.6g} "
                                  f"hit a singular control ({exc})") from None
    if sol.status == 1:
        te = float(sol.t_events[0][0])
        raise InfeasibleError(
            f"stiffness x4 reached zero at t = {te:.6g} s (x4 = {sol.y_events[0][0][3]:.3g}) "
            f"from x3_0 = {x3_0}, x4_0 = {x4_0:.6g}", te, float(sol.y_events[0][0][3]))
    if not sol.success:
        raise InfeasibleError(f"integration failed from x3_0 = {x3_0}: {sol.message}")
    x = sol.y[:4]
    u = np.array(loop_control(problem, sol.t, *x, null_input))
    h = eq.manifold_residual(problem.mass, problem.motion.coefficients, x[0], x[1], x[2], x[3])
    terms = sol.y[4:7]
    J = float(np.dot(problem.weights, terms[:, -1]))
    return SimulationResult(t=sol.t, x=x, u=u, h=h, cost_terms=terms, J=J, x3_0=x3_0,
                            x4_0=x4_0, problem=problem, nfev=sol.nfev, message=sol.message)


def _caps(n_out, max_rhs, max_seconds) -> tuple:
    """n_out, max_rhs and max_seconds, None replaced by the registry's defaults."""
    return (get("n_out", n_out), get("limits.reference_max_rhs", max_rhs),
            get("limits.reference_max_seconds", max_seconds))


def desired_motion(problem: Problem, *, rtol: float | None = None,
                   atol: float | None = None, n_out: int | None = None,
                   max_rhs: int | None = None, max_seconds: float | None = None):
    """The desired motion alone, x1'' = phi(x1, x2) from (x1°, x2°): (t, x1, x2).

    Memoised on the numbers it depends on (phi, x1°, x2°, T, tolerances, n_out):
    every optimiser of a problem asks for it, and reproducing Section 6 runs
    twelve optimisations of the same motion.  The arrays returned are copies.
    Bounded as :func:`simulate` is (``max_rhs``, ``max_seconds``); None: the registry's
    defaults, as for :func:`simulate`.
    """
    rtol, atol = get("reference.rtol", rtol), get("reference.atol", atol)
    n_out, max_rhs, max_seconds = _caps(n_out, max_rhs, max_seconds)
    t, x1, x2 = _desired_motion(problem.motion.coefficients, problem.x1_0, problem.x2_0,
                                problem.horizon, float(rtol), float(atol), int(n_out),
                                int(max_rhs), float(max_seconds))
    return t.copy(), x1.copy(), x2.copy()


@functools.lru_cache(maxsize=64)
def _desired_motion(c: tuple, x1_0: float, x2_0: float, horizon: float,
                    rtol: float, atol: float, n_out: int, max_rhs: int, max_seconds: float):
    def rhs(_t, y):
        return [y[1], eq.phi(c, y[0], y[1])]

    t = np.linspace(0.0, horizon, n_out)
    sol = solve_ivp(_bounded(rhs, max_rhs, max_seconds), (0.0, horizon), [x1_0, x2_0],
                    method="DOP853", rtol=rtol, atol=atol, t_eval=t)
    return sol.t, sol.y[0], sol.y[1]


def desired_mean(problem: Problem, *, rtol: float | None = None, atol: float | None = None,
                 max_rhs: int | None = None, max_seconds: float | None = None) -> float:
    """Time average of x1 over the horizon for the desired motion alone.

    This is the paper's initial guess x3°,1 for the line search (Section 6.2).
    Memoised and bounded like :func:`desired_motion`.
    """
    rtol, atol = get("reference.rtol", rtol), get("reference.atol", atol)
    _, max_rhs, max_seconds = _caps(None, max_rhs, max_seconds)
    return _desired_mean(problem.motion.coefficients, problem.x1_0, problem.x2_0,
                         problem.horizon, float(rtol), float(atol), int(max_rhs),
                         float(max_seconds))


@functools.lru_cache(maxsize=64)
def _desired_mean(c: tuple, x1_0: float, x2_0: float, horizon: float,
                  rtol: float, atol: float, max_rhs: int, max_seconds: float) -> float:
    def rhs(_t, y):
        return [y[1], eq.phi(c, y[0], y[1]), y[0]]

    sol = solve_ivp(_bounded(rhs, max_rhs, max_seconds), (0.0, horizon), [x1_0, x2_0, 0.0],
                    method="DOP853", rtol=rtol, atol=atol)
    if not sol.success:
        raise InfeasibleError(f"desired motion could not be integrated: {sol.message}")
    return float(sol.y[2, -1] / horizon)
