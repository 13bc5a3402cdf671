"""Everything on the manifold follows from the stiffness history x4(t).

Given x4(t) > 0 and its rate x4'(t) on the known desired motion x1(t):
x3 = x1 + m phi(x1, x2)/x4, u = (x3', x4') (:func:`equations.manifold_rates`), the
null-space input v = n^T W u, and the three integrands of eq. 13.  These
functions work on numpy arrays and on CasADi expressions alike, because the
equations use only ``+ - * /`` and ``** 0.5``.
"""

from __future__ import annotations

from ..model import equations as eq
from ..model.problem import Problem
from ..settings import default


def equilibrium_start(problem: Problem, x4_0):
    """x3° on the manifold for a start stiffness x4°: x1° + m phi(x1°, x2°)/x4°."""
    return eq.manifold_equilibrium(problem.mass, problem.motion.coefficients,
                                   problem.x1_0, problem.x2_0, x4_0)


def trajectory(problem: Problem, x1, x2, x4, x4_dot):
    """(x3, u1, u2) on the manifold for stiffness x4 and stiffness rate x4'."""
    m, c = problem.mass, problem.motion.coefficients
    x3 = eq.manifold_equilibrium(m, c, x1, x2, x4)
    u1, u2 = eq.manifold_rates(m, c, x1, x2, x4, x4_dot)
    return x3, u1, u2


def integrands(problem: Problem, x1, x2, x4, x4_dot, x4_0):
    """The three unweighted integrands of eq. 13 ((x3-x3°)^2, (x4-x4°)^2, u^T W u)."""
    x3, u1, u2 = trajectory(problem, x1, x2, x4, x4_dot)
    return eq.cost_terms(*problem.metric, equilibrium_start(problem, x4_0), x4_0,
                         x3, x4, u1, u2)


def null_input(problem: Problem, x1, x2, x4, x4_dot):
    """The null-space input v(t) = n^T W u of the stiffness history (eq. 14)."""
    x3, u1, u2 = trajectory(problem, x1, x2, x4, x4_dot)
    return eq.null_input(*problem.metric, x1, x3, x4, u1, u2)


#: Default lower bound x4_min [N/m] on the stiffness in Problem 1 (x4 > 0, Remark 1):
#: the registry's ``x4_min``.
X4_MIN = default("x4_min")
