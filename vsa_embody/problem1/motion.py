"""The desired motion x1'' = phi(x1, x2) as a dense, accurate function of time.

The reduced Problem 1 is posed on the known x1(t); every transcription point
needs x1 and x2 = x1' there.  One DOP853 run at tight tolerance with dense
output (7th order) provides them anywhere on [0, T].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from ..errors import InfeasibleError
from ..model import equations as eq
from ..model.problem import Problem
from ..settings import get


@dataclass
class DesiredMotion:
    """x1(t), x2(t) of the desired motion on [0, horizon].

    ``period`` [s]: the time of the first return to (x1°, x2°) when the motion is periodic
    from its start; for a phi(x1, x2) whose motion does not return (it approaches an
    attracting limit cycle) the period of that orbit, measured at the end of the horizon,
    with ``periodic`` False (None where neither exists).
    """

    problem: Problem
    solution: object
    period: float | None
    periodic: bool = True

    def __call__(self, t) -> tuple[np.ndarray, np.ndarray]:
        """(x1, x2) at times t [s] (array)."""
        y = self.solution.sol(np.asarray(t, dtype=float))
        return y[0], y[1]


def _period(sol, problem: Problem) -> float | None:
    """Time between the first two returns to (x1°, x2°), from the x2 sign changes."""
    t = np.linspace(0.0, problem.horizon, 200001)
    x1, x2 = sol.sol(t)[:2]
    d = np.hypot(x1 - problem.x1_0, x2 - problem.x2_0)
    scale = max(float(np.ptp(x1)), 1e-12)
    # local minima of the distance to the start, near zero
    i = np.where((d[1:-1] <= d[:-2]) & (d[1:-1] <= d[2:]) & (d[1:-1] < 1e-2 * scale))[0] + 1
    i = i[t[i] > 1e-6 * problem.horizon]
    if not i.size:
        return None
    step = t[1] - t[0]

    def dist2(tau: float) -> float:
        y1, y2 = sol.sol(tau)[:2]
        return (y1 - problem.x1_0) ** 2 + (y2 - problem.x2_0) ** 2

    lo, hi = float(t[i[0]] - step), float(min(t[i[0]] + step, problem.horizon))
    res = minimize_scalar(dist2, bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-12})
    return float(res.x)


#: How many integrated motions :func:`desired_motion_dense` remembers.
MEMO_SIZE = 8
_MEMO: dict[tuple, tuple[object, float | None, bool]] = {}


def _frozen(c) -> tuple:
    """phi's coefficients (a flat sequence or a table of rows) as a hashable key."""
    return tuple(_frozen(v) if isinstance(v, (list, tuple)) else float(v) for v in c)


def desired_motion_dense(problem: Problem, *, rtol: float | None = None,
                         atol: float | None = None) -> DesiredMotion:
    """Integrate the desired motion once with dense output (and find its period);
    ``rtol``, ``atol`` None: the registry's ``motion.rtol``, ``motion.atol``.

    The motion depends only on phi's coefficients, (x1°, x2°), T and the tolerances, so
    the last :data:`MEMO_SIZE` are remembered by those: ``vsa-embody bound`` asks for the
    same motion under every cost preset, and finding its period costs as much as
    integrating it.
    """
    rtol, atol = get("motion.rtol", rtol), get("motion.atol", atol)
    c = problem.motion.coefficients
    key = (_frozen(c), float(problem.x1_0), float(problem.x2_0),
           float(problem.horizon), float(rtol), float(atol))
    memo = _MEMO.get(key)
    if memo is not None:
        return DesiredMotion(problem, *memo)

    def rhs(_t, y):
        return [y[1], eq.phi(c, y[0], y[1])]

    sol = solve_ivp(rhs, (0.0, problem.horizon), [problem.x1_0, problem.x2_0],
                    method="DOP853", rtol=rtol, atol=atol, dense_output=True)
    if not sol.success:
        raise InfeasibleError(f"desired motion could not be integrated: {sol.message}")
    period = _period(sol, problem)
    periodic = True
    if period is None and problem.motion.velocity_dependent:
        period, periodic = orbit_period(sol, problem.horizon), False
    if len(_MEMO) >= MEMO_SIZE:
        del _MEMO[next(iter(_MEMO))]  # the oldest
    _MEMO[key] = (sol, period, periodic)
    return DesiredMotion(problem, sol, period, periodic)


def orbit_period(sol, horizon: float) -> float | None:
    """Period of the orbit a motion settles on: the time between its last two maxima of x1
    (x2 from + to -, located on the dense output) in the horizon; None with fewer."""
    t = np.linspace(0.0, horizon, 200001)
    x2 = sol.sol(t)[1]
    i = np.flatnonzero((x2[:-1] > 0.0) & (x2[1:] <= 0.0))
    if i.size < 2:
        return None
    from scipy.optimize import brentq
    tops = [brentq(lambda tau: float(sol.sol(tau)[1]), t[k], t[k + 1], xtol=1e-13)
            for k in i[-2:]]
    return float(tops[1] - tops[0])
