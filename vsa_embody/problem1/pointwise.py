"""The exact infimum of Problem 1 without control term (the ``reported`` cost).

With w_u = 0 the integrand w_eq (x3 - x3°)^2 + w_k (x4 - x4°)^2, x3 = x1 + b/x4,
b = m phi(x1, x2), contains no derivative of x4, so for a fixed start x4° the
infimum over stiffness histories is the integral of the pointwise minimum over
x4 >= x4_min at each t (a history can follow the pointwise minimiser as closely
as wanted; its value at t = 0 alone does not change the integral).  At an
interior minimum dg/dx4 = 0, i.e. the quartic

    w_k x4^4 - w_k x4° x4^3 - w_eq a b x4 - w_eq b^2 = 0,   a = x1 - x3°,

so the minimum is found exactly among its real roots and x4_min, for every t
at once (eigenvalues of stacked companion matrices).  The time integral is
Simpson's rule on a fine grid (its error estimated against half the points),
and the start x4° (equivalently x3°) by a grid and bounded Brent.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np
from scipy.integrate import simpson
from scipy.optimize import minimize_scalar

from ..errors import InfeasibleError, ProblemError
from ..model import equations as eq
from ..model.problem import Problem, check_finite
from ..settings import default, get
from .motion import DesiredMotion, desired_motion_dense


@dataclass
class PointwiseBound:
    """The pointwise infimum of Problem 1 with w_u = 0.

    Attributes:
        J: the infimum of J over x4° and stiffness histories x4(t) >= x4_min.
        x3_0, x4_0: the optimal start (x3° on the manifold of x4°).
        t, x3, x4: the pointwise minimiser on the quadrature grid [s, m, N/m].
        terms: the unweighted integrals of (x3 - x3°)^2 and (x4 - x4°)^2.
        quadrature_error: |J(n points) - J(n/2 points)| at the optimum.
        jumps: times [s] where the pointwise minimiser jumps between branches
            (there an optimal x4(t) would need an infinite rate).
        x4_min: the stiffness bound used; evaluations: J(x4°) evaluations.
    """

    J: float
    x3_0: float
    x4_0: float
    t: np.ndarray
    x3: np.ndarray
    x4: np.ndarray
    terms: tuple[float, float]
    quadrature_error: float
    jumps: np.ndarray
    x4_min: float
    evaluations: int


def pointwise_minimiser(w_eq: float, w_k: float, x1, b, x3_0: float, x4_0: float,
                        x4_min: float) -> tuple[np.ndarray, np.ndarray]:
    """(x4*, g*) minimising g = w_eq (x1 + b/x4 - x3°)^2 + w_k (x4 - x4°)^2 over x4 >= x4_min.

    Vectorised over the samples x1, b = m phi(x1, x2).  Needs w_k > 0 (otherwise
    the infimum can lie at x4 -> inf and is not attained).
    """
    x1 = np.asarray(x1, dtype=float)
    b = np.asarray(b, dtype=float)
    a = x1 - x3_0
    n = x1.size
    comp = np.zeros((n, 4, 4))
    comp[:, 1, 0] = comp[:, 2, 1] = comp[:, 3, 2] = 1.0
    # monic x^4 + p3 x^3 + p2 x^2 + p1 x + p0: last column -(p0, p1, p2, p3)
    comp[:, 0, 3] = w_eq * b * b / w_k
    comp[:, 1, 3] = w_eq * a * b / w_k
    comp[:, 3, 3] = x4_0
    roots = np.linalg.eigvals(comp).real
    cand = np.concatenate([np.maximum(roots, x4_min), np.full((n, 1), x4_min)], axis=1)
    g = w_eq * (a[:, None] + b[:, None] / cand) ** 2 + w_k * (cand - x4_0) ** 2
    k = np.argmin(g, axis=1)
    rows = np.arange(n)
    return cand[rows, k], g[rows, k]


class _BoundEvaluator:
    """J_bound(x3°) on a fixed time grid, counted."""

    def __init__(self, problem: Problem, motion: DesiredMotion, points: int, x4_min: float):
        self.problem = problem
        self.t = np.linspace(0.0, problem.horizon, points)
        self.x1, self.x2 = motion(self.t)
        self.b = problem.mass * eq.phi(problem.motion.coefficients, self.x1, self.x2)
        self.w_eq, self.w_k, _ = problem.weights
        self.x4_min = x4_min
        self.evaluations = 0

    def profile(self, x3_0: float, stride: int = 1):
        x4_0 = self.problem.stiffness_on_manifold(x3_0)
        x4, g = pointwise_minimiser(self.w_eq, self.w_k, self.x1[::stride], self.b[::stride],
                                    x3_0, x4_0, self.x4_min)
        return x4_0, x4, g

    def __call__(self, x3_0: float) -> float:
        self.evaluations += 1
        try:
            x4_0, _, g = self.profile(x3_0)
        except InfeasibleError:
            return math.inf
        if x4_0 < self.x4_min:
            return math.inf
        return float(simpson(g, x=self.t))


def _default_x3_bounds(problem: Problem) -> tuple[float, float]:
    from ..search.methods import default_bounds
    return default_bounds(problem)


def bound_settings(horizon: float, x4_min, points, grid_points, xatol
                   ) -> tuple[float, int, int, float]:
    """(x4_min, points, grid_points, xatol) of a pointwise bound, None: the registry's
    ``x4_min``, ``grid_points``, ``problem1.xatol`` and 100 time points per second (at
    least ``n_out``); ``points`` must be odd (Simpson's rule) and >= 5."""
    x4_min = check_finite("x4_min", get("x4_min", x4_min), positive=True)
    grid_points, xatol = get("grid_points", grid_points), get("problem1.xatol", xatol)
    if points is None:
        points = max(default("n_out"), 2 * math.ceil(50 * horizon) + 1)
    if int(points) < 5 or int(points) % 2 == 0:
        raise ProblemError(f"points must be odd and >= 5, got {points}")
    return x4_min, int(points), int(grid_points), xatol


def grid_then_brent(f, lo: float, hi: float, grid_points: int, xatol: float,
                    infeasible: str) -> float:
    """The x3° in [lo, hi] that minimises ``f``: the best of ``grid_points`` equally spaced
    points, refined by bounded Brent between its two neighbours (infinite costs capped at
    1e300) and kept only where it does not do worse.  Raises InfeasibleError(``infeasible``)
    when ``f`` is infinite on the whole grid."""
    grid = np.linspace(lo, hi, int(grid_points))
    J = np.array([f(x) for x in grid])
    i = int(np.argmin(J))
    if not math.isfinite(J[i]):
        raise InfeasibleError(infeasible)
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    res = minimize_scalar(lambda x: min(f(x), 1e300), bounds=(a, b), method="bounded",
                          options={"xatol": xatol})
    return float(res.x) if f(float(res.x)) <= J[i] else float(grid[i])


def pointwise_bound(problem: Problem, *, x4_min: float | None = None,
                    points: int | None = None, grid_points: int | None = None,
                    xatol: float | None = None,
                    bounds: tuple[float, float] | None = None,
                    motion: DesiredMotion | None = None, verbose: bool = False
                    ) -> PointwiseBound:
    """The exact infimum of J over (x4°, x4(t) >= x4_min) for a cost without control term.

    ``points`` is the size of the time grid (odd; default 100 per second, at
    least the registry's ``n_out``); ``x4_min``, ``grid_points`` and ``xatol`` None: the
    registry's ``x4_min``, ``grid_points`` and ``problem1.xatol``.  Raises ProblemError if
    the problem's control weight is not zero, its stiffness weight is zero, or it has
    fixed stiffness.
    """
    w_eq, w_k, w_u = problem.weights
    if w_u != 0.0:
        raise ProblemError(f"the pointwise bound needs control weight 0, got {w_u} "
                           f"(use solve_problem1)")
    if w_k <= 0.0:
        raise ProblemError(f"the pointwise bound needs a stiffness weight > 0, got {w_k}")
    if problem.fixed_stiffness:
        raise ProblemError("Problem 1 with fixed stiffness has no null-space freedom")
    x4_min, points, grid_points, xatol = bound_settings(problem.horizon, x4_min, points,
                                                        grid_points, xatol)
    motion = motion or desired_motion_dense(problem)
    ev = _BoundEvaluator(problem, motion, points, x4_min)
    lo, hi = bounds if bounds is not None else _default_x3_bounds(problem)
    x3_0 = grid_then_brent(ev, lo, hi, grid_points, xatol,
                           f"no x3_0 in [{lo}, {hi}] gives x4_0 >= x4_min = {x4_min}")
    x4_0, x4, g = ev.profile(x3_0)
    J_best = float(simpson(g, x=ev.t))
    _, _, g_half = ev.profile(x3_0, stride=2)
    err = abs(J_best - float(simpson(g_half, x=ev.t[::2])))
    x3 = eq.manifold_equilibrium(problem.mass, problem.motion.coefficients, ev.x1, ev.x2, x4)
    t3 = float(simpson((x3 - x3_0) ** 2, x=ev.t))
    t4 = float(simpson((x4 - x4_0) ** 2, x=ev.t))
    jump = np.abs(np.diff(x4)) > 50.0 * max(np.median(np.abs(np.diff(x4))), 1e-12)
    if verbose:
        print(f"pointwise bound: J = {J_best:.8g} at x3_0 = {x3_0:.6f} "
              f"({ev.evaluations} evaluations)", file=sys.stderr)
    return PointwiseBound(J=J_best, x3_0=x3_0, x4_0=float(x4_0), t=ev.t, x3=x3, x4=x4,
                          terms=(t3, t4), quadrature_error=err, jumps=ev.t[1:][jump],
                          x4_min=x4_min, evaluations=ev.evaluations)
