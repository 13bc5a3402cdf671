"""The exact infimum of Problem 1 without control term (``reported``) for n joints.

On the manifold the loads follow the desired motion x1(t) ∈ R^n whatever the input, and
h = 0 reads diag(x4)(x3 - x1) = b(t) = M phi(x1(t)), so x3_i = x1_i + b_i/x4_i joint by
joint.  With w_u = 0 the integrand sum_i w_eq (x3_i - x3_i°)^2 + w_k (x4_i - x4_i°)^2 has
no derivative of x4 and splits into one term per joint, each the one-joint integrand with
b = b_i(t) and x1 = x1_i(t) (docs/math.md).  So the infimum is the sum over the joints of
the one-joint pointwise infimum (:func:`vsa_embody.problem1.pointwise.pointwise_minimiser`),
each minimised over its own x3_i° (x4_i° = b_i(0)/(x3_i° - x1_i°)): M and phi couple the
joints only through b(t) and x1(t), W not at all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import simpson

from ..errors import ProblemError
from ..model.joints import JointsProblem
from ..settings import get
from .pointwise import bound_settings, grid_then_brent, pointwise_minimiser


@dataclass
class JointsPointwiseBound:
    """The pointwise infimum of n-joint Problem 1 with w_u = 0.

    Attributes:
        J: the infimum (sum of ``per_joint``); x3_0, x4_0: the optimal start (n each).
        per_joint: each joint's share of J; quadrature_error: |J(n) - J(n/2 points)|.
    """

    J: float
    x3_0: list
    x4_0: list
    per_joint: list
    quadrature_error: float
    x4_min: float


def pointwise_bound_joints(problem: JointsProblem, *, x4_min: float | None = None,
                           points: int | None = None, grid_points: int | None = None,
                           xatol: float | None = None, box=None) -> JointsPointwiseBound:
    """The exact infimum of J over (x4°, x4(t) >= x4_min) for n joints and w_u = 0.

    Defaults as :func:`vsa_embody.problem1.pointwise.pointwise_bound`; ``box`` (per joint
    an interval of x3_i°) defaults to :func:`vsa_embody.search.joints.default_box`.
    """
    from ..search.joints import default_box
    from ..simulate.joints import desired_joint_motion

    w_eq, w_k, w_u = problem.weights
    if w_u != 0.0:
        raise ProblemError(f"the pointwise bound needs control weight 0, got {w_u}")
    if w_k <= 0.0:
        raise ProblemError(f"the pointwise bound needs a stiffness weight > 0, got {w_k}")
    x4_min, points, grid_points, xatol = bound_settings(problem.horizon, x4_min, points,
                                                        grid_points, xatol)
    t = np.linspace(0.0, problem.horizon, points)
    x1, _ = desired_joint_motion(problem, t, rtol=get("motion.rtol"), atol=get("motion.atol"))
    b = np.array(problem.mass_matrix) @ np.array(problem.motion.phi(list(x1)))
    box = default_box(problem) if box is None else box
    x3s, x4s, shares, err = [], [], [], 0.0
    b0s = problem.manifold_load()
    for i in range(problem.n):
        b0, x10 = b0s[i], problem.x1_0[i]

        def J_i(x3_0, stride=1, i=i, b0=b0, x10=x10):
            if x3_0 == x10:
                return math.inf
            x4_0 = b0 / (x3_0 - x10)
            if not x4_0 >= x4_min:
                return math.inf
            _, g = pointwise_minimiser(w_eq, w_k, x1[i][::stride], b[i][::stride], x3_0, x4_0,
                                       x4_min)
            return float(simpson(g, x=t[::stride]))

        lo, hi = box[i]
        x3 = grid_then_brent(J_i, lo, hi, grid_points, xatol,
                             f"no x3_0[{i}] in [{lo}, {hi}] gives x4_0[{i}] >= x4_min")
        share = J_i(x3)
        x3s.append(x3)
        x4s.append(b0 / (x3 - x10))
        shares.append(share)
        err += abs(share - J_i(x3, stride=2))
    return JointsPointwiseBound(J=float(sum(shares)), x3_0=x3s, x4_0=x4s, per_joint=shares,
                                quadrature_error=err, x4_min=x4_min)
