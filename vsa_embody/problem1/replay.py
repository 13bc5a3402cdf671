"""Feed the optimal v(t) back through the reference simulator.

The closed loop u = u_nominal(x) + A⊥(x) v(t) (eq. 14) with the optimum's
v(t) must stay on the manifold and reproduce J*; this checks the reduction and
the transcription against an independent integration of eq. 10.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from ..errors import ProblemError
from ..simulate.reference import SimulationResult, simulate
from .solve import OptimalResult


def null_input_function(result: OptimalResult, interpolation: str = "spline"):
    """v(t) of the optimum as a function for the simulator.

    ``spline``: a C2 cubic spline through v at every collocation node (v of the
    piecewise-polynomial optimum jumps slightly at interval ends, which makes an
    adaptive integrator crawl); ``exact``: the piecewise polynomial itself.
    """
    if interpolation == "exact":
        return lambda t: (result.null_input(t) if np.ndim(t)
                          else float(result.null_input(t)[0]))
    if interpolation != "spline":
        raise ProblemError(f"interpolation must be 'spline' or 'exact', got {interpolation!r}")
    t = result.solution.mesh.node_times()
    spline = CubicSpline(t, result.null_input(t))
    return lambda tt: spline(tt) if np.ndim(tt) else float(spline(tt))


def replay(result: OptimalResult, *, interpolation: str = "spline",
           rtol: float | None = None, atol: float | None = None,
           n_out: int | None = None) -> SimulationResult:
    """Simulate the loop from (x3°*, x4°*) with v(t) of ``result`` (open loop in v).

    With ``interpolation='exact'`` the integrator's step is limited to one mesh
    interval, so it sees every piece of v.  ``rtol``, ``atol``, ``n_out`` None: the
    reference engine's defaults (the registry's ``reference.rtol`` and so on).
    """
    v = null_input_function(result, interpolation)
    max_step = result.solution.mesh.h if interpolation == "exact" else np.inf
    return simulate(result.problem, result.x3_0, result.x4_0, rtol=rtol, atol=atol,
                    n_out=n_out, max_step=max_step, null_input=v)
