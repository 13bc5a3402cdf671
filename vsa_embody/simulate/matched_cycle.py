"""A limit cycle with the period and amplitude of a conservative desired motion.

The ``limitcycle`` strategy (:mod:`.strategies`) embodies, instead of the paper's Duffing
orbit, an attracting limit cycle that moves the load as far and as often: a shifted and
scaled Van der Pol oscillator

    phi(x1, x2) = mu (1 − (x1 − x0)²/a²) x2 − omega² (x1 − x0),

centred on the orbit's midpoint x0 = (x_min + x_max)/2.  Its three numbers are found by
root-finding (``scipy.optimize.root``) on one period of the cycle from the orbit's turning
point (x_min, 0):

- the return map on x2 = 0 fixes x_min (the point is on the cycle, so x1° = x_min starts
  on it and the amplitude is the orbit's);
- the return time is the orbit's period P;
- the cycle's Floquet exponent ∮ ∂phi/∂x2 dt = ∮ mu (1 − (x1 − x0)²/a²) dt (the
  divergence of a planar field) is −``rate``: a perturbation of the cycle falls by e^rate
  per period, the rate at which ``restore`` brings the energy back (docs/math.md).

:func:`cycle_energy` measures how far a state is from the cycle in the units of the
energy: E_d (r/r_c(θ))², r the radius about (x0, 0) in the scaled plane
((x1 − x0)/A, x2/(omega A)) and r_c(θ) the cycle's radius at the same angle, so it reads
E_d on the cycle and changes by 2 % per 1 % of radius.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import InfeasibleError, ProblemError
from ..model import equations as eq
from ..model.problem import Motion, Problem

_TOL = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-12}


def orbit_extent(problem: Problem) -> tuple[float, float, float]:
    """(x_min, x_max, P) of the desired motion's orbit through (x1°, x2°): its turning
    points (x2 = 0) and its period, from the first three turning points after the start."""
    c = problem.motion.coefficients

    def f(_t, y):
        return [y[1], eq.phi(c, y[0], y[1])]

    def turn(t, y):
        return y[1] if t > 1e-9 else 1.0
    turn.terminal = 3                 # the third turning point ends the run
    sol = solve_ivp(f, (0.0, 1e4), [problem.x1_0, problem.x2_0], events=turn, **_TOL)
    turns, states = sol.t_events[0], sol.y_events[0]
    if turns.size < 3:
        raise ProblemError("the desired motion has no orbit with two turning points")
    x_turn = states[:2, 0]
    return float(np.min(x_turn)), float(np.max(x_turn)), float(turns[2] - turns[0])


@dataclass(frozen=True)
class MatchedCycle:
    """A Van der Pol cycle matched to an orbit: its motion and the fitted numbers."""

    motion: Motion
    mu: float
    omega: float
    a: float
    x0: float
    amplitude: float       # A = (x_max − x_min)/2 of the orbit
    period: float          # the orbit's P, the cycle's by the fit
    rate: float            # −(Floquet exponent) per period
    residual: float        # largest |equation| of the fit at the root

    def energy(self, E_d: float, x1, x2):
        """:func:`cycle_energy` of this cycle."""
        return cycle_energy(self, E_d, x1, x2)


def vanderpol_table(mu: float, omega: float, a: float, x0: float) -> tuple[tuple[float, ...], ...]:
    """c[i][j] of x1^i x2^j of mu (1 − (x1 − x0)²/a²) x2 − omega² (x1 − x0)."""
    k = mu / (a * a)
    return ((omega * omega * x0, mu - k * x0 * x0),
            (-omega * omega, 2.0 * k * x0),
            (0.0, -k))


def _one_period(mu: float, omega: float, a: float, x0: float, x_start: float):
    """From (x_start, 0) to the next crossing of x2 = 0 upwards: (t, x1, ∮ ∂phi/∂x2 dt)."""
    c = vanderpol_table(mu, omega, a, x0)

    def f(_t, y):
        return [y[1], eq.phi(c, y[0], y[1]), eq.dphi_dx2(c, y[0], y[1])]

    def back(t, y):
        return y[1] if t > 1e-6 else 1.0  # leaving (x_start, 0) upwards is no return
    back.terminal, back.direction = True, 1.0
    sol = solve_ivp(f, (0.0, 1e3), [x_start, 0.0, 0.0], events=back, **_TOL)
    if not sol.t_events[0].size:
        raise InfeasibleError(f"the cycle mu = {mu:g}, omega = {omega:g}, a = {a:g} does not "
                              "return to x2 = 0")
    y = sol.y_events[0][0]
    return float(sol.t_events[0][0]), float(y[0]), float(y[2])


def matched_vanderpol(problem: Problem, rate: float = 1.0) -> MatchedCycle:
    """The Van der Pol cycle with the period and amplitude of ``problem``'s orbit whose
    perturbations fall by e^``rate`` per period (see the module's docstring)."""
    from scipy.optimize import root
    if problem.motion.velocity_dependent:
        raise ProblemError("matched_vanderpol matches a conservative orbit, x1'' = phi(x1)")
    if not rate > 0:
        raise ProblemError(f"the cycle's rate must be > 0, got {rate!r}")
    x_min, x_max, P = orbit_extent(problem)
    x0, A = 0.5 * (x_min + x_max), 0.5 * (x_max - x_min)

    def equations(q):
        mu, omega, a = math.exp(q[0]), math.exp(q[1]), math.exp(q[2])
        t, x_back, floquet = _one_period(mu, omega, a, x0, x_min)
        return [(x_back - x_min) / A, t / P - 1.0, floquet + rate]

    # small mu: z = (x1 − x0)/a ≈ 2 cos(omega t), ∮ mu (1 − z²) dt ≈ −mu P
    guess = [math.log(rate / P), math.log(2.0 * math.pi / P), math.log(A / 2.0)]
    sol = root(equations, guess, method="hybr", options={"xtol": 1e-13})
    res = float(np.max(np.abs(equations(sol.x))))
    if not res < 1e-8:
        raise InfeasibleError(f"no Van der Pol cycle matches the orbit (residual {res:.3g}: "
                              f"{sol.message})")
    mu, omega, a = (math.exp(v) for v in sol.x)
    motion = Motion.polynomial(vanderpol_table(mu, omega, a, x0))
    return MatchedCycle(motion, mu, omega, a, x0, A, P, rate, res)


def cycle_energy(cycle: MatchedCycle, E_d: float, x1, x2, *, n: int = 4001):
    """E_d (r/r_c(θ))²: the state's squared radius about (x0, 0) relative to the cycle's at
    the same angle, in the plane ((x1 − x0)/A, x2/(omega A)); E_d on the cycle."""
    c = cycle.motion.coefficients
    A, w = cycle.amplitude, cycle.omega

    def f(_t, y):
        return [y[1], eq.phi(c, y[0], y[1])]

    t = np.linspace(0.0, cycle.period, n)
    ring = solve_ivp(f, (0.0, cycle.period), [cycle.x0 - A, 0.0], t_eval=t, **_TOL).y
    th_c = np.arctan2(ring[1] / (w * A), (ring[0] - cycle.x0) / A)
    r_c = np.hypot(ring[1] / (w * A), (ring[0] - cycle.x0) / A)
    order = np.argsort(th_c)
    th_c, r_c = th_c[order], r_c[order]
    xi, eta = (np.asarray(x1) - cycle.x0) / A, np.asarray(x2) / (w * A)
    r = np.hypot(eta, xi)
    r_at = np.interp(np.arctan2(eta, xi), th_c, r_c, period=2.0 * math.pi)
    return E_d * (r / r_at) ** 2


__all__ = ["MatchedCycle", "cycle_energy", "matched_vanderpol", "orbit_extent",
           "vanderpol_table"]
