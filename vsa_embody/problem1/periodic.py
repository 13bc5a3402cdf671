"""From bound to controller: a periodic null-space input v(phase) run in the loop.

The optimal v(t) of Problem 1 is open loop over one horizon.  A controller
needs a rule: here v as a truncated Fourier series of the phase
theta = 2 pi t / P of the desired motion (P its period), fitted by least
squares to the optimal v(t) away from the horizon's ends, and run from the
optimum's start (x3°*, x4°*) in two loops:

- the reference simulator (:func:`vsa_embody.simulate.reference.simulate` with
  ``null_input``), continuous time;
- a sampled loop exactly as a fixed-step co-simulation of the FMUs runs it
  (zero-order hold at a communication step, the hold compensated by evaluating
  the law at the predicted mid-step state, the plant by the FMUs' RK4
  :func:`equations.actuator_step`, the cost by the left rectangle rule), since
  the existing EmbodimentController FMU has no v input.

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


def sampled_loop_with_v(problem: Problem, x3_0: float, x4_0: float, v, *,
                        step: float | None = None, max_step: float | None = None
                        ) -> tuple[float, tuple[float, ...], float]:
    """The fixed-step scheme of the FMUs with u = u0(x) + n(x) v(t): (J, terms, max |h|).

    The law is evaluated at the state predicted half a step ahead (the FMUs'
    hold compensation), v at the step's midpoint.  ``step``, ``max_step`` None: the
    registry's ``step`` and ``max_step``.
    """
    step = check_finite("step", get("step", step), positive=True)
    max_step = get("max_step", max_step)
    T = problem.horizon
    n = max(1, round(T / step))
    m, c, w = problem.mass, problem.motion.coefficients, problem.metric
    x = list(problem.initial_state(x3_0, x4_0))
    v_mid = np.asarray(v((np.arange(n) + 0.5) * step), dtype=float)
    v_start = np.asarray(v(np.arange(n) * step), dtype=float)
    integrals = [0.0, 0.0, 0.0]
    hmax = 0.0

    def law(s, vv):
        u1, u2 = eq.nominal_control(m, c, *w, problem.stabilisation, *s)
        n1, n2 = eq.null_direction(*w, s[0], s[2], s[3])
        return u1 + n1 * vv, u2 + n2 * vv

    for k in range(n):
        ua = law(x, float(v_start[k]))
        d = eq.actuator_rhs(m, *x, *ua)
        mid = [xi + 0.5 * step * di for xi, di in zip(x, d)]
        u = law(mid, float(v_mid[k]))
        terms = eq.cost_terms(*w, x3_0, x4_0, x[2], x[3], *u)
        integrals = [i + step * t for i, t in zip(integrals, terms)]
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
