"""Problem 1 in full: the optimal null-space input v(t) of eq. 14.

On the manifold h = 0 the output x1(t) is the desired motion whatever v is, so
Problem 1 reduces to choosing one function, the stiffness x4(t) > 0 with a
free start x4°; the equilibrium x3 = x1 + m phi(x1, x2)/x4 and the inputs follow
(``docs/math.md``, "Problem 1 reduced to the stiffness").

Modules:
    :mod:`.motion`: the desired motion x1(t), x2(t) as a dense interpolant.
    :mod:`.reduced`: x3, u, v and the cost terms of a stiffness history.
    :mod:`.pointwise`: the exact bound without control term (``reported``).
    :mod:`.collocation`: the direct collocation transcription, solved by IPOPT.
    :mod:`.problem1`: mesh refinement and the :class:`OptimalResult`.
    :mod:`.replay`: the optimal v(t) fed back through the reference simulator.
    :mod:`.periodic`: a periodic v(phase) run in the loop (from bound to controller).
"""

from .pointwise import PointwiseBound, pointwise_bound
from .solve import OptimalResult, solve_problem1

__all__ = ["OptimalResult", "PointwiseBound", "pointwise_bound", "solve_problem1"]
