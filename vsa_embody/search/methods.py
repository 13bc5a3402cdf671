"""Optimizers of the initial embodiment x3° (x4° always from the manifold).

Three methods, one result type (like scipy.optimize's ``OptimizeResult``):

- :func:`linesearch`: the paper's algorithm of Section 5, exactly as stated.
- :func:`scan`: brute force on a grid, refined by finer grids around the best.
- :func:`minimize`: a coarse grid to bracket the global minimum, then bounded
  Brent iterations, so it stays inside the feasible interval and reaches the
  true minimum where the line search's bounded travel cannot.

Each takes ``engine`` (see :mod:`vsa_embody.search.engines`); left at None it is
``compiled`` where the compiled engine is built, else ``reference`` (``batch`` for
:func:`scan`), with a one-time warning saying why.  Every option left at None takes
the registry's default (:mod:`vsa_embody.settings`: ``eps1``, ``delta``, ``max_iter``,
``points``, ``refine``, ``grid_points``, ``xatol``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import numpy as np

from ..errors import InfeasibleError, ProblemError
from ..model.problem import Problem, check_finite
from ..settings import get
from .engines import CostEvaluator, resolve_engine
from .motion import motion_mean, motion_range

METHODS = ("linesearch", "scan", "minimize")


@dataclass
class EmbodimentResult:
    """Outcome of an optimizer.

    Attributes:
        x3_0, x4_0: optimal initial equilibrium r̄° and stiffness k°.
        J: cost at the optimum (for ``cost``'s weights).
        method, engine: which optimizer and which simulation engine.
        cost: the cost reading ('eq13', 'reported' or 'custom'); weights: its weights.
        fixed_stiffness: whether u2 = 0 was imposed.
        evaluations: number of simulations run.
        path: the candidates (x3°, J) in the order they were evaluated.
        iterations: optimizer iterations (line-search steps, refinement levels, Brent steps).
        message, success: how it ended.
        extra: method-specific figures (e.g. the line search's travel and bound).
    """

    x3_0: float
    x4_0: float
    J: float
    method: str
    engine: str
    cost: str
    weights: tuple[float, float, float]
    fixed_stiffness: bool
    evaluations: int
    path: list[tuple[float, float]]
    iterations: int
    message: str
    success: bool = True
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready dictionary (infinite costs become None)."""
        d = asdict(self)
        d["path"] = [[x, _finite_or_none(J)] for x, J in self.path]
        d["J"] = _finite_or_none(self.J)
        d["weights"] = list(self.weights)
        return d


def _finite_or_none(v: float):
    return v if math.isfinite(v) else None


def _result(problem: Problem, ev: CostEvaluator, x3: float, J: float, method: str,
            iterations: int, message: str, success: bool = True, **extra) -> EmbodimentResult:
    return EmbodimentResult(
        x3_0=float(x3), x4_0=problem.stiffness_on_manifold(x3), J=float(J), method=method,
        engine=ev.engine, cost=problem.cost_label, weights=problem.weights,
        fixed_stiffness=problem.fixed_stiffness, evaluations=ev.evaluations,
        path=list(ev.path), iterations=iterations, message=message, success=success,
        extra=extra)


def default_bounds(problem: Problem, margin: float = 1e-3) -> tuple[float, float]:
    """Search interval for x3°: the range the desired motion sweeps, kept feasible.

    The equilibrium of a spring that reproduces the motion lies within the
    range of x1 in practice; the interval is clipped to the feasible side of
    x1° (positive manifold stiffness) with a margin of ``margin`` times its width.
    The range is :func:`vsa_embody.search.motion.motion_range` (the compiled engine's
    integration where it is built, memoised per motion).
    """
    x1_min, x1_max = motion_range(problem)
    lo, hi = x1_min, x1_max
    flo, fhi = problem.feasible_interval()
    width = max(hi - lo, 1e-6)
    lo = max(lo, flo + margin * width) if math.isfinite(flo) else lo
    hi = min(hi, fhi - margin * width) if math.isfinite(fhi) else hi
    if not lo < hi:
        raise InfeasibleError(f"no feasible x3_0 in the range of the desired motion "
                              f"[{x1_min:.6g}, {x1_max:.6g}]")
    return lo, hi


def _check_bounds(problem: Problem, bounds) -> tuple[float, float]:
    if bounds is None:
        return default_bounds(problem)
    lo = check_finite("lower bound", bounds[0])
    hi = check_finite("upper bound", bounds[1])
    if not lo < hi:
        raise ProblemError(f"bounds must satisfy lower < upper, got ({lo}, {hi})")
    problem.check_start_scale("lower bound", lo)
    problem.check_start_scale("upper bound", hi)
    return lo, hi


def linesearch(problem: Problem, x3_init: float | None = None, *,
               eps1: float | None = None, delta: float | None = None,
               max_iter: int | None = None, engine: str | None = None,
               progress: Callable[[float, float], None] | None = None,
               **engine_options) -> EmbodimentResult:
    """The line search of Section 5, exactly as the paper states it.

    Step 0: x3°,1 = ``x3_init`` (default: the time average of the desired
    motion, :func:`vsa_embody.search.motion.motion_mean`), step eps1.  Step k:
    J_k at x3°,k, J± at x3°,k ± eps_k, J_{k+1} = min(J+, J-); stop when
    J_k - J_{k+1} < delta, else move to the better neighbour and halve the step.
    The total travel is bounded by 2 eps1, which ``extra['travel']`` and
    ``extra['travel_bound']`` report.

    Where the paper's first guess has no finite cost (the stiffness reaches zero from it,
    as the mean of a velocity-dependent motion's transient often does) and ``x3_init`` is
    not given, x3°,1 is the feasible set's minimum instead: the bracketing grid of
    :func:`minimize` on :func:`default_bounds` (``grid_points``) refined by bounded Brent
    (``xatol``), and the line search runs from there; ``extra['first_guess']`` says which.
    """
    eps1, max_iter = get("eps1", eps1), get("max_iter", max_iter)
    eps = check_finite("eps1", eps1, positive=True)
    delta = check_finite("delta", get("delta", delta), positive=True)
    if int(max_iter) < 1:
        raise ProblemError(f"max_iter must be >= 1, got {max_iter}")
    engine = resolve_engine(engine, "reference", engine_options)
    problem.check_start_scale("eps1", eps, distance=True)
    x = motion_mean(problem) if x3_init is None else check_finite("x3_init", x3_init)
    problem.check_start_scale("x3_init", x)
    if x3_init is not None:  # an infeasible start given is an error, not a cost
        problem.stiffness_on_manifold(x)
    first_guess = "motion mean" if x3_init is None else "given"
    with CostEvaluator(problem, engine, progress=progress, **engine_options) as ev:
        Jk = ev(x)
        if not math.isfinite(Jk) and x3_init is None:
            # the paper's first guess is infeasible (a velocity-dependent motion's mean
            # often is): start from the best of the feasible set instead
            mean, why = x, ev.last_error or f"the {engine} engine gave J = {Jk}"
            lo, hi = default_bounds(problem)
            points = int(get("grid_points", None))
            try:
                x, Jk, _, _ = _feasible_minimum(ev, lo, hi, points,
                                                check_finite("xatol", get("xatol", None),
                                                             positive=True))
            except InfeasibleError:
                raise InfeasibleError(f"the initial guess x3_0 = {mean} has no finite cost: "
                                      f"{why}; nor has any of {points} candidates in "
                                      f"[{lo:.6g}, {hi:.6g}]", 0.0, mean) from None
            first_guess = (f"the feasible-set minimum x3_0 = {x:.6g} (bracketing grid and "
                           f"Brent), since the motion mean x3_0 = {mean:.6g} has no finite "
                           f"cost: {why}")
        if not math.isfinite(Jk):
            why = ev.last_error or f"the {engine} engine gave J = {Jk}"
            raise InfeasibleError(f"the initial guess x3_0 = {x} has no finite cost: {why}",
                                  0.0, x)
        x_start, steps = x, []
        for k in range(1, int(max_iter) + 1):
            Jp, Jm = ev.many([x + eps, x - eps])
            x_next, J_next = (x + eps, Jp) if Jp <= Jm else (x - eps, Jm)
            steps.append({"k": k, "x3_0": x, "J": Jk, "eps": eps, "J_plus": Jp,
                          "J_minus": Jm})
            if not Jk - J_next >= delta:  # also stops on inf - inf
                return _result(problem, ev, x, Jk, "linesearch", k,
                               f"J_k - J_k+1 = {Jk - J_next:.6g} < delta = {delta}"
                               + ("" if first_guess in ("motion mean", "given")
                                  else f"; first guess: {first_guess}"),
                               travel=abs(x - x_start), travel_bound=2 * eps1,
                               x3_init=x_start, first_guess=first_guess, steps=steps)
            x, Jk, eps = x_next, J_next, eps / 2
        return _result(problem, ev, x, Jk, "linesearch", int(max_iter),
                       f"max_iter = {max_iter} reached", success=False,
                       travel=abs(x - x_start), travel_bound=2 * eps1,
                       x3_init=x_start, first_guess=first_guess, steps=steps)


def _feasible_minimum(ev: CostEvaluator, lo: float, hi: float, grid_points: int,
                      xatol: float):
    """The global minimum of J on [lo, hi]: a grid of ``grid_points`` brackets it among
    the finite costs, bounded Brent refines it to ``xatol`` in the two cells around the
    best grid point.  Returns (x3°, J, scipy's result, the bracket (a, b))."""
    from scipy.optimize import minimize_scalar  # here: importing it costs about 0.5 s

    grid = np.linspace(lo, hi, grid_points)
    J = ev.many(grid)
    i = int(np.argmin(J))
    if not math.isfinite(J[i]):
        raise InfeasibleError(f"every candidate in [{lo}, {hi}] is infeasible")
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    finite_max = float(np.max(J[np.isfinite(J)]))

    def objective(x: float) -> float:
        v = ev(x)  # Brent cannot compare with inf reliably: cap it
        return v if math.isfinite(v) else 10.0 * abs(finite_max) + 1.0

    res = minimize_scalar(objective, bounds=(a, b), method="bounded",
                          options={"xatol": xatol})
    x_best, J_best = (float(res.x), ev(float(res.x)))
    if J_best > J[i]:  # never return worse than the bracketing grid point
        x_best, J_best = float(grid[i]), float(J[i])
    return x_best, J_best, res, (float(a), float(b))


def scan(problem: Problem, bounds: tuple[float, float] | None = None, *,
         points: int | None = None, refine: int | None = None, engine: str | None = None,
         progress: Callable[[float, float], None] | None = None,
         **engine_options) -> EmbodimentResult:
    """Brute force: J on ``points`` equally spaced x3° in ``bounds``, then
    ``refine`` times a grid of the same size between the best point's neighbours.

    Infeasible candidates cost +inf.  ``extra`` holds the first grid and its costs.
    """
    engine = resolve_engine(engine, "batch", engine_options)
    lo, hi = _check_bounds(problem, bounds)
    points, refine = get("points", points), get("refine", refine)
    if int(points) < 3:
        raise ProblemError(f"points must be >= 3, got {points}")
    if int(refine) < 0:
        raise ProblemError(f"refine must be >= 0, got {refine}")
    with CostEvaluator(problem, engine, progress=progress, **engine_options) as ev:
        grid = np.linspace(lo, hi, int(points))
        J = ev.many(grid)
        first = {"grid": grid.tolist(), "J": [_finite_or_none(v) for v in J]}
        for _level in range(int(refine)):
            i = int(np.argmin(J))
            if not math.isfinite(J[i]):
                break
            a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
            grid = np.linspace(a, b, int(points))
            J = ev.many(grid)
        i = int(np.argmin(J))
        if not math.isfinite(J[i]):
            raise InfeasibleError(f"every candidate in [{lo}, {hi}] is infeasible")
        spacing = float(grid[1] - grid[0])
        return _result(problem, ev, grid[i], J[i], "scan", int(refine) + 1,
                       f"best of {ev.evaluations} candidates, final spacing {spacing:.3g}",
                       bounds=[lo, hi], resolution=spacing, first_grid=first)


def minimize(problem: Problem, bounds: tuple[float, float] | None = None, *,
             grid_points: int | None = None, xatol: float | None = None,
             engine: str | None = None,
             progress: Callable[[float, float], None] | None = None,
             **engine_options) -> EmbodimentResult:
    """Bounded scalar minimisation of J(x3°).

    A coarse grid of ``grid_points`` brackets the global minimum (the cost is
    not convex in general and infeasible regions are +inf), then bounded Brent
    (``scipy.optimize.minimize_scalar(method='bounded')``) refines within the
    two neighbouring grid cells to ``xatol``.
    """
    engine = resolve_engine(engine, "reference", engine_options)
    lo, hi = _check_bounds(problem, bounds)
    xatol = check_finite("xatol", get("xatol", xatol), positive=True)
    grid_points = get("grid_points", grid_points)
    if int(grid_points) < 3:
        raise ProblemError(f"grid_points must be >= 3, got {grid_points}")
    with CostEvaluator(problem, engine, progress=progress, **engine_options) as ev:
        x_best, J_best, res, (a, b) = _feasible_minimum(ev, lo, hi, int(grid_points), xatol)
        return _result(problem, ev, x_best, J_best, "minimize", int(res.nit),
                       f"bounded Brent in [{a:.6g}, {b:.6g}]: {res.message}",
                       success=bool(res.success), bounds=[lo, hi], bracket=[a, b])


def optimize(problem: Problem, method: str = "linesearch", **options) -> EmbodimentResult:
    """Dispatch to one of :data:`METHODS` by name."""
    methods = {"linesearch": linesearch, "scan": scan, "minimize": minimize}
    if method not in methods:
        raise ProblemError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
    return methods[method](problem, **options)
