"""From bound to controller: a periodic null-space input v(phase) run in the loop.

The optimal v(t) of Problem 1 is open loop over one horizon.  A controller
needs a rule: here v as a truncated Fourier series of the phase
theta = 2 pi t / P of the desired motion (P its period), fitted by least
squares to the optimal v(t) away from the horizon's ends, and run from the
optimum's start (x3°*, x4°*) in two loops:

- the reference simulator (:func:`vsa_embody.simulate.reference.simulate` with
  ``null_input``), continuous time;
- a sampled loop exactly as our master runs VsaActuator and EmbodimentController
  (:func:`sampled_loop_with_v`: the control held over a communication step and
  compensated by evaluating the law at the predicted mid-step state, the plant by the
  FMUs' RK4 :func:`equations.actuator_step`, the cost by its exact integral along the
  held control).

:func:`periodic_coefficients` returns the series' coefficients, the numbers an
FMU parameter ``v`` feedforward would take.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InfeasibleError, ProblemError
from ..model import equations as eq
from ..model.problem import Problem, check_finite
from ..settings import get
from ..simulate.reference import simulate
from .solve import OptimalResult


@dataclass
class PeriodicInput:
    """v(t) = a0 + sum_k a_k cos(k theta) + b_k sin(k theta), theta = 2 pi t / period.

    Attributes:
        period: P [s] of the desired motion; a0, a, b: coefficients (a, b of length K).
        fit_rms: RMS of (v_opt - v_fit) over the fitted window; v_rms: RMS of v_opt there.
    """

    period: float
    a0: float
    a: np.ndarray
    b: np.ndarray
    fit_rms: float
    v_rms: float

    @property
    def harmonics(self) -> int:
        """K, the number of harmonics."""
        return int(self.a.size)

    def coefficients(self, harmonics: int | None = None) -> np.ndarray:
        """(a0, a1 ... aK, b1 ... bK), the layout of the FMUs' ``v_coefficients``; with
        ``harmonics`` >= K the series padded with zero harmonics to that many."""
        k = self.harmonics if harmonics is None else int(harmonics)
        if k < self.harmonics:
            raise ProblemError(f"the series has {self.harmonics} harmonics, more than the "
                               f"{k} asked for")
        pad = np.zeros(k - self.harmonics)
        return np.concatenate([[self.a0], self.a, pad, self.b, pad])

    def __call__(self, t):
        theta = 2.0 * np.pi * np.asarray(t, dtype=float) / self.period
        k = np.arange(1, self.a.size + 1)
        if np.ndim(theta) == 0:
            return float(self.a0 + self.a @ np.cos(k * theta) + self.b @ np.sin(k * theta))
        ang = np.multiply.outer(theta, k)
        return self.a0 + np.cos(ang) @ self.a + np.sin(ang) @ self.b


def periodic_coefficients(result: OptimalResult, harmonics: int = 20,
                          skip_periods: float = 1.0, samples_per_period: int = 400
                          ) -> PeriodicInput:
    """Fit v(theta) to the optimal v(t) on [skip P, T - skip P] by least squares.

    Skipping a period at each end leaves out the start and end transients of
    the finite-horizon optimum.
    """
    P = result.motion.period
    if not P:
        raise ProblemError("the desired motion has no period; a periodic v needs one")
    if not result.motion.periodic:
        p = result.problem
        raise ProblemError(
            f"the desired motion from (x1_0, x2_0) = ({p.x1_0:g}, {p.x2_0:g}) does not "
            f"return to its start: it approaches a limit cycle of period {P:.6g} s, and a "
            f"v periodic in t holds only on that orbit; start on it (e.g. at a maximum of "
            f"x1 on the orbit, with x2_0 = 0)")
    if int(harmonics) < 0:
        raise ProblemError(f"harmonics must be >= 0, got {harmonics}")
    skip = check_finite("skip_periods", skip_periods, nonnegative=True)
    T = result.problem.horizon
    lo, hi = skip * P, T - skip * P
    if hi - lo < P:
        lo, hi = 0.0, T
    if hi - lo < P:
        raise ProblemError(f"horizon {T} s is shorter than one period {P:.6g} s")
    n = max(int(samples_per_period * (hi - lo) / P), 4 * int(harmonics) + 4)
    t = np.linspace(lo, hi, n)
    v = result.null_input(t)
    k = np.arange(1, int(harmonics) + 1)
    ang = np.multiply.outer(2.0 * np.pi * t / P, k)
    basis = np.hstack([np.ones((n, 1)), np.cos(ang), np.sin(ang)])
    coef, *_ = np.linalg.lstsq(basis, v, rcond=None)
    resid = v - basis @ coef
    K = int(harmonics)
    return PeriodicInput(period=float(P), a0=float(coef[0]), a=coef[1:K + 1],
                         b=coef[K + 1:], fit_rms=float(np.sqrt(np.mean(resid ** 2))),
                         v_rms=float(np.sqrt(np.mean(v ** 2))))


PHASES = ("clock", "motion")


def sampled_loop_with_v(problem: Problem, x3_0: float, x4_0: float, v, *,
                        step: float | None = None, max_step: float | None = None,
                        phase: str = "clock") -> tuple[float, tuple[float, ...], float]:
    """The two-FMU loop's fixed-step scheme with u = u0(x) + n(x) v: (J, terms, max |h|).

    Exactly what our master computes with VsaActuator and EmbodimentController
    (Gauss-Seidel, the step announced as ``hold_start``): each step's control is the law
    at the state predicted half a step ahead with v there
    (:func:`equations.held_control_with_null_input`), held over the step; the plant is
    :func:`equations.actuator_step`; the cost is its exact integral along the held
    control (:func:`equations.held_cost_integrals`).  ``step``, ``max_step`` None: the
    registry's ``step`` and ``max_step``.

    ``phase`` says at which time v is evaluated: ``"clock"`` at the controller's time t
    (the FMUs); ``"motion"`` at the phase of the plant's motion, t - delta, where delta is
    the lag of (x1, x2) behind the desired motion (integrated alongside from (x1°, x2°)
    by RK4 sub-steps of at most ``max_step``), its projection on the orbit's tangent in
    the metric (x1, x2 / omega), omega = 2 pi / P with P the ``period`` of ``v`` (1 s if
    it has none).  In continuous time the two coincide
    (the law keeps x1 on the desired motion); in the sampled loop the motion's period
    is off by O(step^2), and a v(t) open loop in time then drifts out of phase with the
    motion (docs/problem1.md, "The two-FMU loop").
    """
    if phase not in PHASES:
        raise ProblemError(f"unknown phase {phase!r}; choose clock or motion")
    step = check_finite("step", get("step", step), positive=True)
    max_step = check_finite("max_step", get("max_step", max_step), positive=True)
    T = problem.horizon
    n = max(1, round(T / step))
    m, c, w = problem.mass, problem.motion.coefficients, problem.metric
    lam, fixed = problem.stabilisation, problem.fixed_stiffness
    x = list(problem.initial_state(x3_0, x4_0))
    desired = [x[0], x[1]]
    period = float(getattr(v, "period", 1.0) or 1.0)
    sub = max(1, eq.substep_count(step, max_step))
    integrals = [0.0, 0.0, 0.0]
    hmax = 0.0
    if phase == "clock":   # v at every step's start and middle, in one call each
        clock = np.arange(n) * step
        v_clock = (np.asarray(v(clock), dtype=float),
                   np.asarray(v(clock + 0.5 * step), dtype=float))
    for k in range(n):
        t = k * step
        if phase == "motion":
            lag = eq.motion_lag(c, period, *desired, x[0], x[1])
            desired = eq.desired_step(c, *desired, step, sub)
            v_now, v_mid = float(v(t - lag)), float(v(t + 0.5 * step - lag))
        else:
            v_now, v_mid = float(v_clock[0][k]), float(v_clock[1][k])
        u = eq.held_control_with_null_input(m, c, *w, lam, fixed, step, v_now, v_mid, *x)
        terms = eq.held_cost_integrals(*w, x3_0, x4_0, x[2], x[3], *u, step)
        integrals = [i + d for i, d in zip(integrals, terms)]
        *x, _elapsed = eq.actuator_step(m, *x, *u, step, max_step)
        if not x[3] > 0.0:
            raise InfeasibleError(f"stiffness x4 reached zero at t = {(k + 1) * step:.6g} s "
                                  f"(x4 = {x[3]:.3g})", (k + 1) * step, x[3])
        hmax = max(hmax, abs(eq.manifold_residual(m, c, *x)))
    J = sum(wt * i for wt, i in zip(problem.weights, integrals))
    return float(J), tuple(integrals), hmax


@dataclass
class PeriodicStudy:
    """How much of the gap J(v = 0) - J* a periodic v keeps in the loop.

    ``kept_*`` = (J_v0 - J_periodic) / (J_v0 - J*): 1 keeps the whole gap, 0 none,
    negative makes it worse than v = 0.
    """

    J_v0: float
    J_star: float
    J_reference: float
    J_sampled: float | None
    J_v0_sampled: float | None
    harmonics: int
    fit_rms: float
    v_rms: float
    step: float | None
    max_h_reference: float
    max_h_sampled: float | None

    @property
    def kept_reference(self) -> float:
        return _kept(self.J_v0, self.J_star, self.J_reference)

    @property
    def kept_sampled(self) -> float | None:
        if self.J_sampled is None or self.J_v0_sampled is None:
            return None
        return _kept(self.J_v0_sampled, self.J_star, self.J_sampled)


def _kept(J_v0: float, J_star: float, J: float) -> float:
    gap = J_v0 - J_star
    return (J_v0 - J) / gap if gap > 0 else math.nan


def periodic_study(result: OptimalResult, J_v0: float, x3_v0: float, *, harmonics: int = 20,
                   step: float | None = None, sampled: bool = True) -> PeriodicStudy:
    """Fit v(theta) to ``result`` and run it from (x3°*, x4°*) in both loops.

    ``J_v0``, ``x3_v0``: the best v = 0 embodiment to compare with (its sampled
    J is computed at the same ``step``, None: the registry's ``step``; ``sampled=False``
    skips the sampled loop).
    """
    vp = periodic_coefficients(result, harmonics)
    p = result.problem
    ref = simulate(p, result.x3_0, result.x4_0, null_input=vp)
    J_s = J_v0s = h_s = None
    step = get("step", step)
    if sampled:
        J_s, _, h_s = sampled_loop_with_v(p, result.x3_0, result.x4_0, vp, step=step)
        x4_v0 = p.stiffness_on_manifold(x3_v0)
        J_v0s, _, _ = sampled_loop_with_v(p, x3_v0, x4_v0, lambda t: 0.0 * np.asarray(t),
                                          step=step)
    return PeriodicStudy(J_v0=J_v0, J_star=result.J, J_reference=ref.J, J_sampled=J_s,
                         J_v0_sampled=J_v0s, harmonics=int(harmonics), fit_rms=vp.fit_rms,
                         v_rms=vp.v_rms, step=step,
                         max_h_reference=float(np.max(np.abs(ref.h))), max_h_sampled=h_s)
