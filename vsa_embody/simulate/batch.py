"""Batched closed-loop simulation: many initial equilibria integrated together.

A brute-force scan over x3° needs the cost of hundreds of candidates.  Rather
than one :func:`solve_ivp` per candidate, all candidates are stacked into one
state vector of shape (7, n) and advanced by a single error-controlled
integrator; the right-hand side is the same vectorised numpy expression as the
reference (:func:`vsa_embody.simulate.reference.closed_loop_rhs`).  Candidates whose
stiffness reaches zero are found by one event (the smallest x4 of the batch),
recorded as infeasible with the time it happened, and dropped before the
integration resumes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import InfeasibleError
from ..model.problem import Problem, check_finite
from ..settings import get
from .reference import closed_loop_rhs

#: Default tolerances of the batched engine (checked against the reference in tests).
RTOL = get("batch.rtol")
ATOL = get("batch.atol")


@dataclass
class BatchResult:
    """Costs of a batch of candidates x3°.

    Attributes:
        x3_0, x4_0: candidates and their manifold stiffness (NaN where undefined).
        J: cost at the horizon for the problem's weights, +inf where infeasible.
        cost_terms: shape (3, n), the unweighted integrals of eq. 13 (NaN where infeasible).
        feasible: mask of candidates that stayed in x4 > 0.
        failure_time: time at which x4 reached zero (0 for an infeasible start, NaN if feasible).
        nfev: right-hand-side evaluations of the batch (each over all active candidates).
    """

    x3_0: np.ndarray
    x4_0: np.ndarray
    J: np.ndarray
    cost_terms: np.ndarray
    feasible: np.ndarray
    failure_time: np.ndarray
    nfev: int

    def cost(self, weights) -> np.ndarray:
        """J for other weights, +inf where infeasible."""
        J = np.asarray(weights) @ np.nan_to_num(self.cost_terms, nan=0.0)
        return np.where(self.feasible, J, np.inf)


def batch_costs(problem: Problem, x3_0, *, rtol: float | None = None,
                atol: float | None = None,
                method: str = "DOP853") -> BatchResult:
    """Cost J of every candidate in ``x3_0`` (x4° from the manifold), integrated together."""
    rtol = check_finite("rtol", get("batch.rtol", rtol), positive=True)
    atol = check_finite("atol", get("batch.atol", atol), positive=True)
    x3 = np.atleast_1d(np.asarray(x3_0, dtype=float))
    n = x3.size
    if n == 0 or not np.all(np.isfinite(x3)):
        raise InfeasibleError(f"candidates x3_0 must be finite and non-empty, got {x3}")
    x4 = problem.manifold_stiffnesses(x3)
    feasible = np.isfinite(x4) & (x4 > 0)
    failure = np.where(feasible, np.nan, 0.0)
    terms = np.full((3, n), np.nan)
    nfev = 0
    active = np.flatnonzero(feasible)
    y = np.zeros((7, active.size))
    y[0], y[1], y[2], y[3] = problem.x1_0, problem.x2_0, x3[active], x4[active]
    t0, T = 0.0, problem.horizon
    while active.size:
        k = active.size
        rhs = closed_loop_rhs(problem, x3[active], x4[active])

        def fun(t, yflat, rhs=rhs, k=k):
            return rhs(t, yflat.reshape(7, k)).reshape(-1)

        def lowest_stiffness(_t, yflat, k=k):
            return yflat[3 * k:4 * k].min()

        lowest_stiffness.terminal = True
        lowest_stiffness.direction = -1
        with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
            sol = solve_ivp(fun, (t0, T), y.reshape(-1), method=method, rtol=rtol,
                            atol=atol, events=lowest_stiffness)
        nfev += sol.nfev
        y = sol.y[:, -1].reshape(7, k)
        if sol.status == 1:  # some stiffness reached zero: drop that candidate, resume
            t0 = float(sol.t_events[0][0])
            y = sol.y_events[0][0].reshape(7, k)
            gone = y[3] <= y[3].min() + 1e-12 * max(1.0, np.abs(y[3]).max())
            failure[active[gone]] = t0
            feasible[active[gone]] = False
            active, y = active[~gone], y[:, ~gone]
            continue
        if not sol.success:
            failure[active] = sol.t[-1]
            feasible[active] = False
            break
        bad = ~np.all(np.isfinite(y), axis=0)
        feasible[active[bad]] = False
        failure[active[bad]] = T
        terms[:, active[~bad]] = y[4:7, ~bad]
        break
    J = np.where(feasible, np.asarray(problem.weights) @ np.nan_to_num(terms, nan=0.0), np.inf)
    return BatchResult(x3_0=x3, x4_0=x4, J=J, cost_terms=np.where(feasible, terms, np.nan),
                       feasible=feasible, failure_time=failure, nfev=nfev)
