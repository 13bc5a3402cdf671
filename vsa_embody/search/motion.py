"""The desired motion as the optimisers need it: its range (the search interval) and its
time average (the line search's first guess).

Both come from x1'' = phi(x1, x2) integrated from (x1°, x2°) over the horizon at the reference
tolerances (``reference.rtol``, ``reference.atol``), by the compiled engine's DOP853
(:func:`vsa_embody.simulate.compiled.compiled_desired_motion`, well under a millisecond)
where it is built, else by the reference's solve_ivp
(:func:`vsa_embody.simulate.reference.desired_motion`, about half a second on the paper's
100 s case, more than the thirty compiled simulations of a ``minimize``).  Both integrators
take the same steps to round-off, so the two sources agree to about 1e-12 (the range to a
few ulp): the search interval, and the optimum found in it, do not depend on which one ran.

Each figure is memoised on the numbers it depends on (phi's coefficients, x1°, x2°, T,
the tolerances and which integrator ran), never on the Problem object: a problem that
differs in any of them is integrated afresh, and one that differs only elsewhere (mass,
W, cost, stiffness case) shares the entry, as its motion is the same.
"""

from __future__ import annotations

import functools

import numpy as np

from ..model.problem import Problem
from ..settings import get

#: Samples of the motion over the horizon whose extremes bound the search interval.
RANGE_SAMPLES = 4001


def motion_source() -> str:
    """``compiled`` where the compiled engine (of the default models folder) is built,
    else ``reference``: which integrator :func:`motion_range` and :func:`motion_mean` use."""
    from ..simulate.compiled import is_available
    return "compiled" if is_available() else "reference"


def _key(problem: Problem) -> tuple:
    return (problem.motion.coefficients, problem.x1_0, problem.x2_0, problem.horizon,
            float(get("reference.rtol")), float(get("reference.atol")))


def motion_range(problem: Problem, source: str | None = None) -> tuple[float, float]:
    """(min, max) of x1 over the desired motion, sampled at :data:`RANGE_SAMPLES` times
    equally spaced over [0, T] (solve_ivp's ``t_eval`` reading of the dense output).

    ``source``: ``compiled`` or ``reference`` (None: :func:`motion_source`).
    """
    return _range(*_key(problem), source or motion_source())


def motion_mean(problem: Problem, source: str | None = None) -> float:
    """Time average of x1 over the horizon (its integral as a third state), the paper's
    first guess x3°,1 of the line search.  ``source`` as for :func:`motion_range`."""
    return _mean(*_key(problem), source or motion_source())


def clear_cache() -> None:
    """Forget the memoised figures (for tests and benchmarks that time a cold start)."""
    _range.cache_clear()
    _mean.cache_clear()


def _problem(c, x1_0, x2_0, horizon) -> Problem:
    from ..model.problem import Motion
    return Problem(Motion.polynomial(c), x1_0=x1_0, x2_0=x2_0, horizon=horizon)


@functools.lru_cache(maxsize=64)
def _range(c: tuple, x1_0: float, x2_0: float, horizon: float, rtol: float,
           atol: float, source: str) -> tuple[float, float]:
    p = _problem(c, x1_0, x2_0, horizon)
    if source == "compiled":
        from ..simulate.compiled import compiled_desired_motion
        x1 = compiled_desired_motion(p, np.linspace(0.0, horizon, RANGE_SAMPLES),
                                     rtol=rtol, atol=atol).x1
    else:
        from ..simulate.reference import desired_motion
        _, x1, _ = desired_motion(p, rtol=rtol, atol=atol, n_out=RANGE_SAMPLES)
    return float(x1.min()), float(x1.max())


@functools.lru_cache(maxsize=64)
def _mean(c: tuple, x1_0: float, x2_0: float, horizon: float, rtol: float,
          atol: float, source: str) -> float:
    p = _problem(c, x1_0, x2_0, horizon)
    if source == "compiled":
        from ..simulate.compiled import compiled_desired_motion
        return float(compiled_desired_motion(p, with_mean=True, rtol=rtol, atol=atol).mean)
    from ..simulate.reference import desired_mean
    return desired_mean(p, rtol=rtol, atol=atol)
