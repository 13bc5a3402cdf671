"""Problem 1 in full: optimal start and null-space input, with mesh refinement.

:func:`solve_problem1` solves the collocation transcription
(:mod:`.collocation`) on meshes of doubling size, each warm-started from the
previous solution, until J changes by less than ``mesh_rtol`` relative, and
returns an :class:`OptimalResult` with the optimal trajectory and v(t).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import ProblemError
from ..model.problem import Problem, check_finite
from ..settings import default, get
from . import reduced
from .collocation import CollocationSolution, Mesh, evaluate, solve_on_mesh
from .motion import DesiredMotion, desired_motion_dense


@dataclass
class OptimalResult:
    """The solution of Problem 1 (eq. 13 over x° on the manifold and v).

    Attributes:
        J: optimal cost J* for the problem's weights.
        terms: unweighted integrals of (x3 - x3°)^2 [m² s], (x4 - x4°)^2 [N²/m² s],
            u^T W u.
        x3_0, x4_0: optimal start x3°* [m], x4°* [N/m].
        t: output times [s]; x3 [m], x4 [N/m]: equilibrium and stiffness;
            u: (u1, u2) = (x3', x4') [m/s, N/(m s)], shape (2, n); v: null-space input.
        x4_min: stiffness bound [N/m]; degree, intervals: the final mesh.
        history: (intervals, J) of every mesh solved.
        converged: whether the last refinement changed J by less than ``mesh_rtol``.
        message: how it ended; problem: the problem solved.
        start_run: the v = 0 simulation whose x4(t) was the first guess (None when a
            ``guess`` was given), for a caller that shows it beside the optimum.
    """

    J: float
    terms: tuple[float, float, float]
    x3_0: float
    x4_0: float
    t: np.ndarray
    x3: np.ndarray
    x4: np.ndarray
    u: np.ndarray
    v: np.ndarray
    x4_min: float
    degree: int
    intervals: int
    history: list[tuple[int, float]]
    converged: bool
    message: str
    problem: Problem
    motion: DesiredMotion = field(repr=False)
    solution: CollocationSolution = field(repr=False)
    start_run: object = field(default=None, repr=False)

    def stiffness(self, t) -> tuple[np.ndarray, np.ndarray]:
        """(x4(t), x4'(t)) of the optimal stiffness history at any t [s]."""
        return evaluate(self.solution.mesh, self.solution.x4_nodes, t)

    def null_input(self, t) -> np.ndarray:
        """v(t) of the optimum at any t in [0, T] (piecewise polynomial, exact)."""
        x1, x2 = self.motion(np.atleast_1d(t))
        x4, rate = self.stiffness(t)
        return reduced.null_input(self.problem, x1, x2, x4, rate)

    def to_dict(self) -> dict:
        """Scalars for JSON output."""
        return {"J": self.J, "terms": list(self.terms), "x3_0": self.x3_0, "x4_0": self.x4_0,
                "x4_min": self.x4_min, "degree": self.degree, "intervals": self.intervals,
                "history": [list(h) for h in self.history], "converged": self.converged,
                "message": self.message}


def _guess_from_simulation(problem: Problem, x3_0: float, mesh: Mesh):
    """Node values of x4 of the v = 0 loop from x3° (a feasible start for IPOPT), and that
    run (:class:`vsa_embody.simulate.reference.SimulationResult`)."""
    from ..simulate.reference import simulate
    run = simulate(problem, x3_0, n_out=max(default("n_out"), 8 * mesh.intervals + 1))
    return np.interp(mesh.node_times(), run.t, run.x[3]), run


def solve_problem1(problem: Problem, *, x4_min: float | None = None, degree: int = 3,
                   intervals: int | None = None, mesh_rtol: float | None = None,
                   mesh_atol: float | None = None,
                   max_refinements: int = 6, start: float | None = None,
                   guess: Callable | None = None, n_out: int = 4001,
                   motion: DesiredMotion | None = None,
                   progress: Callable[[int, float], None] | None = None,
                   verbose: bool = False) -> OptimalResult:
    """Minimise J of eq. 13 over the start x4° and the stiffness history x4(t) >= x4_min.

    The first mesh has ``intervals`` intervals (default 16 per period of the
    desired motion, or 16 per second if it has none); each refinement doubles
    it, until J changes by less than ``mesh_rtol`` relative (or ``mesh_atol``
    absolute, for J* = 0).  The initial guess is ``guess(t)`` (a stiffness history) if given, else
    the v = 0 loop from x3° = ``start`` (default the paper's initial guess, the
    mean of x1).  Raises ProblemError on bad settings, InfeasibleError when no
    history is found.  ``x4_min``, ``mesh_rtol``, ``mesh_atol`` None: the registry's
    defaults (``x4_min``, ``problem1.mesh_rtol``, ``problem1.mesh_atol``).
    """
    if problem.fixed_stiffness:
        raise ProblemError("Problem 1 with fixed stiffness has no null-space freedom "
                           "(u2 = 0 leaves no v)")
    x4_min = check_finite("x4_min", get("x4_min", x4_min), positive=True)
    mesh_rtol = check_finite("mesh_rtol", get("problem1.mesh_rtol", mesh_rtol), positive=True)
    mesh_atol = get("problem1.mesh_atol", mesh_atol)
    if int(degree) < 1:
        raise ProblemError(f"degree must be >= 1, got {degree}")
    if int(max_refinements) < 1:
        raise ProblemError(f"max_refinements must be >= 1, got {max_refinements}")
    motion = motion or desired_motion_dense(problem)
    if intervals is None:
        per = motion.period if motion.period else 1.0
        intervals = max(8, math.ceil(16 * problem.horizon / per))
    if int(intervals) < 1:
        raise ProblemError(f"intervals must be >= 1, got {intervals}")
    mesh = Mesh(int(intervals), int(degree), problem.horizon)
    start_run = None
    if guess is not None:
        nodes = np.asarray(guess(mesh.node_times()), dtype=float)
    else:
        from ..simulate.reference import desired_mean
        x3 = desired_mean(problem) if start is None else check_finite("start", start)
        nodes, start_run = _guess_from_simulation(problem, x3, mesh)
    history: list[tuple[int, float]] = []
    converged = False
    sol = None
    for level in range(int(max_refinements)):
        sol = solve_on_mesh(problem, motion, mesh, nodes, x4_min)
        history.append((mesh.intervals, sol.J))
        if verbose:
            print(f"problem 1: {mesh.intervals} intervals x {mesh.degree}: J = {sol.J:.10g} "
                  f"({sol.status}, {sol.iterations} iterations)", file=sys.stderr)
        if progress is not None:
            progress(mesh.intervals, sol.J)
        if level > 0:
            prev = history[-2][1]
            if abs(sol.J - prev) <= max(mesh_rtol * abs(sol.J), mesh_atol):
                converged = True
                break
        finer = Mesh(2 * mesh.intervals, mesh.degree, mesh.horizon)
        nodes = evaluate(mesh, sol.x4_nodes, finer.node_times())[0]
        mesh = finer
    assert sol is not None
    t = np.linspace(0.0, problem.horizon, int(n_out))
    x1, x2 = motion(t)
    x4, rate = evaluate(sol.mesh, sol.x4_nodes, t)
    x3, u1, u2 = reduced.trajectory(problem, x1, x2, x4, rate)
    v = reduced.null_input(problem, x1, x2, x4, rate)
    x4_0 = float(sol.x4_nodes[0])
    change = (abs(history[-1][1] - history[-2][1]) / max(abs(history[-1][1]), 1e-300)
              if len(history) > 1 else math.nan)
    message = (f"{sol.status} on {sol.mesh.intervals} intervals of degree {sol.mesh.degree}; "
               f"last refinement changed J by {change:.2e} relative"
               + ("" if converged else f" (not below {mesh_rtol:g})"))
    return OptimalResult(
        J=sol.J, terms=tuple(float(v_) for v_ in sol.terms), x3_0=float(
            reduced.equilibrium_start(problem, x4_0)), x4_0=x4_0, t=t, x3=x3, x4=x4,
        u=np.array([u1, u2]), v=v, x4_min=x4_min, degree=sol.mesh.degree,
        intervals=sol.mesh.intervals, history=history, converged=converged and sol.success,
        message=message, problem=problem, motion=motion, solution=sol, start_run=start_run)
