"""Reference simulator of n joints, each a VSA, under the minimum-norm law (scipy).

The closed loop of :mod:`vsa_embody.model.joint_equations` with the three cost terms of
eq. 13 (sums over the joints) as extra states: 4n + 3 states, integrated by
:func:`scipy.integrate.solve_ivp` (DOP853) at the reference's tolerances, a terminal
event on each stiffness.  For n = 1 the right-hand side gives the bits of
:func:`vsa_embody.simulate.reference.closed_loop_rhs`, so a one-joint problem gives the
one-joint reference's run bit for bit (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import InfeasibleError, ProblemError
from ..model import joint_equations as jeq
from ..model.joints import JointsProblem, stiffness_floors
from ..model.problem import check_finite
from ..settings import get
from .reference import _bounded, _caps


@dataclass
class JointsResult:
    """One closed-loop run of n joints.

    Attributes:
        t: output times, shape (N,).
        x1, x2, x3, x4: per joint, shape (n, N) each.
        u: inputs per joint (r̄_1', k_1', ...), shape (2n, N).
        h: manifold residual, shape (n, N).
        cost_terms: running integrals of the three terms, shape (3, N).
        J: the problem's weighted cost at the horizon.
        x3_0, x4_0: the start (tuples of n).
        nfev: right-hand-side evaluations.
    """

    t: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    x3: np.ndarray
    x4: np.ndarray
    u: np.ndarray
    h: np.ndarray
    cost_terms: np.ndarray
    J: float
    x3_0: tuple
    x4_0: tuple
    problem: JointsProblem
    nfev: int

    def cost(self, weights) -> float:
        return float(np.dot(weights, self.cost_terms[:, -1]))

    def columns(self) -> dict[str, np.ndarray]:
        """Named columns for CSV output, time first (joint i's columns end in ``_i``)."""
        cols = {"time": self.t}
        for i in range(self.problem.n):
            cols.update({f"r_{i}": self.x1[i], f"v_{i}": self.x2[i],
                         f"equilibrium_{i}": self.x3[i], f"stiffness_{i}": self.x4[i],
                         f"u_equilibrium_{i}": self.u[2 * i], f"u_stiffness_{i}": self.u[2 * i + 1],
                         f"h_{i}": self.h[i]})
        cols["J"] = self.cost_terms.T @ np.asarray(self.problem.weights)
        return cols


def closed_loop_rhs(problem: JointsProblem, x3_0, x4_0):
    """Right-hand side of the 4n + 3 states for solve_ivp."""
    M, c, K = problem.mass_matrix, problem.motion.coefficients, problem.motion.coupling
    Q, W, lam = problem.metric_inverse, problem.metric, problem.stabilisation
    x3_0, x4_0 = list(x3_0), list(x4_0)

    def rhs(_t, y):
        return np.array(jeq.closed_loop_rhs(M, c, K, Q, W, lam, x3_0, x4_0, y.tolist()))

    return rhs


def _stiffness_events(n: int, floors):
    events = []
    for i in range(n):
        def event(_t, y, k=3 * n + i, level=floors[i]):
            return y[k] - level
        event.terminal = True
        event.direction = -1
        events.append(event)
    return events


def simulate_joints(problem: JointsProblem, x3_0, *, rtol: float | None = None,
                    atol: float | None = None, n_out: int | None = None,
                    max_rhs: int | None = None, max_seconds: float | None = None,
                    stiffness_floor=None) -> JointsResult:
    """Simulate the n-joint closed loop from x3° (x4° on the manifold) over the horizon.

    Raises :class:`InfeasibleError` for an infeasible start or when a stiffness reaches
    zero, or its ``stiffness_floor`` (one value or one per joint, e.g. a qbmove's least
    stiffness 2 k a), naming the joint and the time; the crossing is located by solve_ivp's
    event on the dense output, so a dip between output samples is caught too.  Bounded like
    the one-joint reference.
    """
    rtol = check_finite("rtol", get("reference.rtol", rtol), positive=True)
    atol = check_finite("atol", get("reference.atol", atol), positive=True)
    n_out, max_rhs, max_seconds = _caps(n_out, max_rhs, max_seconds)
    if int(n_out) < 2:
        raise ProblemError(f"n_out must be >= 2, got {n_out}")
    n = problem.n
    y0 = problem.initial_state(x3_0)
    x3s, x4s = tuple(y0[2 * n:3 * n]), tuple(y0[3 * n:])
    floors = stiffness_floors(problem, stiffness_floor)
    for i, (k, level) in enumerate(zip(x4s, floors, strict=True)):
        if not k > level:
            raise InfeasibleError(f"x3_0 = {list(x3s)} starts joint {i} at stiffness {k:.6g}, "
                                  f"not above its floor {level:.6g}", 0.0, k)
    T = problem.horizon
    with np.errstate(divide="raise", invalid="raise", over="raise", under="ignore"):
        try:
            rhs = _bounded(closed_loop_rhs(problem, x3s, x4s), int(max_rhs), float(max_seconds))
            sol = solve_ivp(rhs, (0.0, T), [*y0, 0.0, 0.0, 0.0], method="DOP853", rtol=rtol,
                            atol=atol, t_eval=np.linspace(0.0, T, int(n_out)),
                            events=_stiffness_events(n, floors))
        except FloatingPointError as exc:
            raise InfeasibleError(f"closed loop from x3_0 = {list(x3s)} hit a singular "
                                  f"control ({exc})") from None
    if sol.status == 1:
        i = next(k for k, te in enumerate(sol.t_events) if len(te))
        te = float(sol.t_events[i][0])
        what = "zero" if floors[i] == 0.0 else f"its floor {floors[i]:.6g}"
        raise InfeasibleError(f"stiffness x4[{i}] reached {what} at t = {te:.6g} s from "
                              f"x3_0 = {list(x3s)}, x4_0 = {[round(v, 6) for v in x4s]}", te,
                              floors[i])
    if not sol.success:
        raise InfeasibleError(f"integration failed from x3_0 = {list(x3s)}: {sol.message}")
    y = sol.y
    x1, x2, x3, x4 = (y[k * n:(k + 1) * n] for k in range(4))
    L = [list(a) for a in (x1, x2, x3, x4)]
    u = np.array(problem.control(*L))
    h = np.array(jeq.manifold_residual(problem.mass_matrix, problem.motion.coefficients,
                                       problem.motion.coupling, L[0], L[2], L[3]))
    terms = y[4 * n:4 * n + 3]
    J = float(np.dot(problem.weights, terms[:, -1]))
    if not math.isfinite(J):
        raise InfeasibleError(f"the run from x3_0 = {list(x3s)} gave J = {J}")
    return JointsResult(t=sol.t, x1=x1, x2=x2, x3=x3, x4=x4, u=u, h=h, cost_terms=terms, J=J,
                        x3_0=x3s, x4_0=x4s, problem=problem, nfev=int(sol.nfev))


def desired_joint_motion(problem: JointsProblem, t_eval, *, rtol: float = 1e-12,
                         atol: float = 1e-12):
    """The desired motion alone, x1'' = phi(x1) in R^n from (x1°, x2°): (x1, x2) at t_eval,
    shapes (n, N)."""
    n = problem.n
    c, K = problem.motion.coefficients, problem.motion.coupling

    def rhs(_t, y):
        yl = y.tolist()
        return [*yl[n:], *jeq.phi(c, K, yl[:n])]

    sol = solve_ivp(rhs, (0.0, problem.horizon), [*problem.x1_0, *problem.x2_0],
                    method="DOP853", rtol=rtol, atol=atol, t_eval=np.asarray(t_eval, float))
    if not sol.success:
        raise InfeasibleError(f"desired motion could not be integrated: {sol.message}")
    return sol.y[:n], sol.y[n:]


@dataclass
class JointsMotorWork:
    """Motor work of an n-joint run on a concrete design per joint [J].

    ``per_joint[i]`` is E_abs of joint i, ∫ |tau_m . q'| dt over its two motors, with
    tau_m = I_m q'' + dV/dq the torque a motor of inertia I_m gives to follow
    q(t) = S^-1(x3_i(t), x4_i(t)) against its springs (q' = (dS/dq)^-1 u_i); ``total`` is
    their sum.  ``designs`` names the design of each joint.
    """

    per_joint: list
    total: float
    designs: list


def joint_designs(problem: JointsProblem) -> list:
    """Per joint the antagonistic quadratic design whose pseudo mass matrix M~ (eq. 9) is
    the joint's 2 x 2 block of W (:meth:`AntagonisticQuadratic.from_metric`)."""
    from ..designs.antagonistic import AntagonisticQuadratic
    W = problem.metric
    return [AntagonisticQuadratic.from_metric(W[2 * i][2 * i], W[2 * i + 1][2 * i + 1],
                                              W[2 * i][2 * i + 1]) for i in range(problem.n)]


def motor_work(run: JointsResult, designs=None) -> JointsMotorWork:
    """E_abs per joint along ``run`` (dense output advised: n_out of a few thousand), each
    joint on its design (default :func:`joint_designs`), by the trapezoidal rule."""
    from ..designs.coordinates import coordinates_for
    designs = joint_designs(run.problem) if designs is None else list(designs)
    if len(designs) != run.problem.n:
        raise ProblemError(f"motor_work needs {run.problem.n} designs, got {len(designs)}")
    per = []
    for i, design in enumerate(designs):
        coords = coordinates_for(design)
        q = np.array([coords.inverse(a, k) for a, k in zip(run.x3[i], run.x4[i], strict=True)])
        ui = run.u[2 * i:2 * i + 2].T
        qdot = np.array([np.linalg.solve(np.array(coords.jacobian(qq)), uu)
                         for qq, uu in zip(q, ui, strict=True)])
        qddot = np.gradient(qdot, run.t, axis=0)
        load = np.array([design.motor_load(qq, r) for qq, r in zip(q, run.x1[i], strict=True)])
        inertia = np.array([design.parameters()["inertia_1"], design.parameters()["inertia_2"]])
        power = np.sum((inertia * qddot + load) * qdot, axis=1)
        p = np.abs(power)
        per.append(float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(run.t))))
    return JointsMotorWork(per, float(sum(per)), [repr(d) for d in designs])
