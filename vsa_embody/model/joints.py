"""The embodiment problem of n joints, each a VSA: validated, like :class:`Problem` for one.

A :class:`JointsProblem` holds the n x n mass matrix M, the desired n-vector field phi
(:class:`JointsMotion`), the 2n x 2n metric W, the initial loads and the cost; the maths
is in :mod:`vsa_embody.model.joint_equations` (docs/math.md, "n joints").  For n = 1 a
JointsProblem is a :class:`~vsa_embody.model.problem.Problem` (:meth:`JointsProblem.from_problem`),
and each joint of a larger one can be taken alone (:meth:`JointsProblem.joint_alone`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from .. import defaults as D
from ..errors import InfeasibleError, ProblemError
from . import joint_equations as jeq
from .problem import (
    CostReading,
    Motion,
    Problem,
    check_finite,
    check_horizon,
    check_stabilisation,
    cost_weights,
)

#: Most joints a problem may have (the compiled engine's VSA_JOINTS_MAX).
MAX_JOINTS = 8


def _vector(name: str, values, n: int | None = None) -> tuple[float, ...]:
    try:
        seq = list(values)
    except TypeError:
        raise ProblemError(f"{name} must be a list of numbers, got {values!r}") from None
    if n is not None and len(seq) != n:
        raise ProblemError(f"{name} needs {n} entries (one per joint), got {len(seq)}: {values!r}")
    return tuple(check_finite(f"{name}[{i}]", v) for i, v in enumerate(seq))


def _matrix(name: str, rows, n: int) -> tuple[tuple[float, ...], ...]:
    """An n x n symmetric positive definite matrix, or ProblemError naming it."""
    try:
        rows = [list(r) for r in rows]
    except TypeError:
        raise ProblemError(f"{name} must be a list of {n} rows of {n} numbers, got {rows!r}") \
            from None
    if len(rows) != n or any(len(r) != n for r in rows):
        raise ProblemError(f"{name} must be {n} x {n}, got {rows!r}")
    m = tuple(tuple(check_finite(f"{name}[{i}][{j}]", v) for j, v in enumerate(r))
              for i, r in enumerate(rows))
    a = np.array(m)
    if not np.array_equal(a, a.T):
        raise ProblemError(f"{name} must be symmetric, got {rows!r}")
    eig = np.linalg.eigvalsh(a)
    if not eig[0] > 0.0:
        raise ProblemError(f"{name} must be positive definite, got {rows!r} "
                           f"(smallest eigenvalue {eig[0]:.3g})")
    if eig[-1] / eig[0] > D.MAX_METRIC_CONDITION:
        raise ProblemError(f"{name} = {rows!r} is ill-conditioned (condition number "
                           f"{eig[-1] / eig[0]:.3g} > {D.MAX_METRIC_CONDITION:g})")
    return m


@dataclass(frozen=True)
class JointsMotion:
    """phi_i(x) = p_i(x_i) + sum_j K_ij x_j: per-joint polynomials and a linear coupling.

    Attributes:
        name: the preset ('coupled-duffing', 'polynomial').
        coefficients: c_i of p_i(x_i) = sum_k c_i[k] x_i^k per joint, lowest power first.
        coupling: K, n x n.
        parameters: the preset's parameters (for reports).
    """

    name: str
    coefficients: tuple[tuple[float, ...], ...]
    coupling: tuple[tuple[float, ...], ...]
    parameters: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        n = len(self.coefficients)
        if not 1 <= n <= MAX_JOINTS:
            raise ProblemError(f"joints must be 1..{MAX_JOINTS}, got {n}")
        motions = [Motion.polynomial(c) for c in self.coefficients]
        if any(m.velocity_dependent for m in motions):
            raise ProblemError("an n-joint motion phi(x1) depends on the positions only; a "
                               "velocity-dependent polynomial is a one-joint motion")
        coeffs = tuple(m.coefficients for m in motions)
        K = [list(r) for r in self.coupling]
        if len(K) != n or any(len(r) != n for r in K):
            raise ProblemError(f"coupling must be {n} x {n}, got {self.coupling!r}")
        K = tuple(tuple(check_finite(f"coupling[{i}][{j}]", v) for j, v in enumerate(r))
                  for i, r in enumerate(K))
        object.__setattr__(self, "coefficients", coeffs)
        object.__setattr__(self, "coupling", K)

    @property
    def n(self) -> int:
        return len(self.coefficients)

    @classmethod
    def coupled_duffing(cls, alpha: Sequence[float], beta: Sequence[float],
                        gamma: Sequence[float], coupling: float = 0.0) -> JointsMotion:
        """The coupled Duffing chain: phi_i = gamma_i - beta_i x_i - alpha_i x_i^3
        + kappa (x_{i-1} - x_i) + kappa (x_{i+1} - x_i), free ends."""
        a = _vector("alpha", alpha)
        n = len(a)
        b, g = _vector("beta", beta, n), _vector("gamma", gamma, n)
        kappa = check_finite("coupling", coupling)
        return cls("coupled-duffing",
                   tuple(Motion.duffing(*p).coefficients for p in zip(a, b, g, strict=True)),
                   tuple(tuple(r) for r in jeq.chain_coupling(n, kappa)),
                   {"alpha": list(a), "beta": list(b), "gamma": list(g), "coupling": kappa})

    def phi(self, x1):
        return jeq.phi(self.coefficients, self.coupling, list(x1))

    def joint_alone(self, i: int) -> Motion:
        """Joint i's own motion without its neighbours: x'' = p_i(x)."""
        if self.name == "coupled-duffing":
            p = self.parameters
            return Motion.duffing(p["alpha"][i], p["beta"][i], p["gamma"][i])
        return Motion.polynomial(self.coefficients[i])


@dataclass(frozen=True)
class JointsProblem(CostReading):
    """Problem 1 for n joints (docs/math.md, "n joints").

    Attributes:
        motion: the desired n-vector field.
        mass_matrix: M, n x n SPD [kg].
        x1_0, x2_0: initial positions and velocities, n each.
        metric: W, 2n x 2n SPD, inputs ordered per joint (r̄_1', k_1', r̄_2', ...).
        horizon, cost, stabilisation: as for :class:`Problem` (the cost terms are sums
            over the joints).
    """

    motion: JointsMotion
    mass_matrix: tuple
    x1_0: tuple
    x2_0: tuple
    metric: tuple
    horizon: float = D.HORIZON
    cost: str | tuple[float, float, float] = D.COST
    stabilisation: float = D.STABILISATION

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if not isinstance(self.motion, JointsMotion):
            raise ProblemError(f"motion must be a JointsMotion, got {self.motion!r}")
        n = self.motion.n
        set_(self, "mass_matrix", _matrix("mass_matrix", self.mass_matrix, n))
        set_(self, "x1_0", _vector("x1_0", self.x1_0, n))
        set_(self, "x2_0", _vector("x2_0", self.x2_0, n))
        set_(self, "metric", _matrix("metric", self.metric, 2 * n))
        set_(self, "horizon", check_horizon(self.horizon))
        set_(self, "stabilisation", check_stabilisation(self.stabilisation))
        label, weights = cost_weights(self.cost)
        set_(self, "cost", label if label != "custom" else weights)

    # -- derived --------------------------------------------------------------------------
    @property
    def n(self) -> int:
        return self.motion.n

    @property
    def metric_inverse(self):
        """Q ∝ W^-1 of the law (:func:`joint_equations.metric_inverse`)."""
        return jeq.metric_inverse(self.metric)

    def with_(self, **changes) -> JointsProblem:
        return replace(self, **changes)

    def control(self, x1, x2, x3, x4) -> list:
        """The minimum-norm law u (2n entries) at x."""
        return jeq.nominal_control(self.mass_matrix, self.motion.coefficients,
                                   self.motion.coupling, self.metric_inverse,
                                   self.stabilisation, list(x1), list(x2), list(x3), list(x4))

    def stiffness_on_manifold(self, x3_0: Sequence[float]) -> tuple[float, ...]:
        """x4_i° = (M phi(x1°))_i / (x3_i° - x1_i°), raising where undefined or <= 0."""
        x3 = _vector("x3_0", x3_0, self.n)
        for i in range(self.n):
            if x3[i] == self.x1_0[i]:
                raise InfeasibleError(f"x3_0[{i}] = x1_0[{i}] = {x3[i]}: the manifold "
                                      f"stiffness (M phi)_i/(x3_i - x1_i) is undefined there",
                                      0.0, x3[i])
        x4 = jeq.manifold_stiffness(self.mass_matrix, self.motion.coefficients,
                                    self.motion.coupling, list(self.x1_0), list(x3))
        for i, k in enumerate(x4):
            if not (k > 0.0 and math.isfinite(k)):
                raise InfeasibleError(f"x3_0 = {list(x3)} gives stiffness x4_0[{i}] = {k:.6g}, "
                                      f"not > 0, on the manifold; feasible x3_0[{i}] lie "
                                      f"{self.feasible_side(i)}", 0.0, k)
        return tuple(x4)

    def manifold_load(self) -> tuple[float, ...]:
        """b° = M phi(x1°): the spring forces the manifold start needs."""
        p = self.motion.phi(self.x1_0)
        return tuple(float(v) for v in np.array(self.mass_matrix) @ np.array(p))

    def feasible_side(self, i: int) -> str:
        b = self.manifold_load()[i]
        if b > 0:
            return f"above x1_0[{i}] = {self.x1_0[i]}"
        if b < 0:
            return f"below x1_0[{i}] = {self.x1_0[i]}"
        return f"nowhere: (M phi(x1_0))[{i}] = 0"

    def feasible_box(self) -> list[tuple[float, float]]:
        """Per joint the open half-line of x3_i° with a positive manifold stiffness."""
        out = []
        for i, b in enumerate(self.manifold_load()):
            if b == 0:
                raise InfeasibleError(f"(M phi(x1_0))[{i}] = 0: no x3_0[{i}] != x1_0[{i}] "
                                      "has a positive manifold stiffness", 0.0, self.x1_0[i])
            out.append((self.x1_0[i], math.inf) if b > 0 else (-math.inf, self.x1_0[i]))
        return out

    def initial_state(self, x3_0: Sequence[float]) -> list[float]:
        """(x1°, x2°, x3°, x4°) as one list of 4n numbers, x4° from the manifold."""
        x4 = self.stiffness_on_manifold(x3_0)
        return [*self.x1_0, *self.x2_0, *(float(v) for v in x3_0), *x4]

    # -- relations to the one-joint problem ------------------------------------------------
    @classmethod
    def from_problem(cls, problem: Problem) -> JointsProblem:
        """The one-joint :class:`Problem` as a JointsProblem with n = 1 (same numbers)."""
        if problem.fixed_stiffness:
            raise ProblemError("the n-joint model has no fixed-stiffness case")
        w11, w12, w22 = problem.metric
        motion = JointsMotion(problem.motion.name, (problem.motion.coefficients,), ((0.0,),))
        return cls(motion, ((problem.mass,),), (problem.x1_0,), (problem.x2_0,),
                   ((w11, w12), (w12, w22)), problem.horizon, problem.cost,
                   problem.stabilisation)

    def joint_alone(self, i: int) -> Problem:
        """Joint i as if it were alone: mass M_ii, W's 2 x 2 block of joint i, its own
        motion without neighbours, its own start; same horizon, cost and lambda."""
        W = self.metric
        return Problem(self.motion.joint_alone(i), mass=self.mass_matrix[i][i],
                       x1_0=self.x1_0[i], x2_0=self.x2_0[i],
                       metric=(W[2 * i][2 * i], W[2 * i][2 * i + 1], W[2 * i + 1][2 * i + 1]),
                       horizon=self.horizon, cost=self.cost, stabilisation=self.stabilisation)

    def is_decoupled(self) -> bool:
        """Whether M is diagonal, W block-diagonal per joint and phi has no coupling: then
        the n-joint problem is n one-joint problems and J is their sum."""
        n = self.n
        M, W, K = self.mass_matrix, self.metric, self.motion.coupling
        off = any(M[i][j] != 0.0 or K[i][j] != 0.0 for i in range(n) for j in range(n) if i != j)
        offW = any(W[a][b] != 0.0 for a in range(2 * n) for b in range(2 * n) if a // 2 != b // 2)
        diagK = any(K[i][i] != 0.0 for i in range(n))
        return not (off or offW or diagK)


def stiffness_floors(problem: JointsProblem, stiffness_floor) -> tuple[float, ...]:
    """Per joint the stiffness at which a run stops: zeros for None, one number for every
    joint, or n numbers (each finite and >= 0), else ProblemError naming the value."""
    n = problem.n
    if stiffness_floor is None:
        return (0.0,) * n
    values = ([stiffness_floor] * n if np.ndim(stiffness_floor) == 0
              else list(stiffness_floor))
    if len(values) != n:
        raise ProblemError(f"stiffness_floor needs {n} values (one per joint), got "
                           f"{stiffness_floor!r}")
    out = []
    for i, v in enumerate(values):
        try:
            v = float(v)
        except (TypeError, ValueError):
            raise ProblemError(f"stiffness_floor[{i}] must be a number, got {v!r}") from None
        if not (math.isfinite(v) and v >= 0.0):
            raise ProblemError(f"stiffness_floor[{i}] must be finite and >= 0, got {v!r}")
        out.append(v)
    return tuple(out)
