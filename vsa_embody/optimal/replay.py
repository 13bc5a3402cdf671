"""Feed the optimal v(t) back through the reference simulator.

The closed loop u = u_nominal(x) + A⊥(x) v(t) (eq. 14) with the optimum's
v(t) must stay on the manifold and reproduce J*; this checks the reduction and
the transcription against an independent integration of eq. 10.
"""

from __future__ import annotations

from ..simulate.reference import SimulationResult, simulate
from .problem1 import OptimalResult


def replay(result: OptimalResult, *, rtol: float = 1e-10, atol: float = 1e-12,
           n_out: int = 2001) -> SimulationResult:
    """Simulate the loop from (x3°*, x4°*) with v(t) of ``result`` (open loop in v).

    The integrator's step is limited to one mesh interval, so it sees every
    interval of the piecewise-polynomial v.
    """
    return simulate(result.problem, result.x3_0, result.x4_0, rtol=rtol, atol=atol,
                    n_out=n_out, max_step=result.solution.mesh.h,
                    null_input=lambda t: result.null_input(t) if hasattr(t, "__len__")
                    else float(result.null_input(t)[0]))
