"""The generic actuator design of the paper's Section 2.1 (eq. 1-3).

A design is described by

- its internal configuration q = (q_1 .. q_n), driven by n motors of constant
  inertia M = diag(m_1 .. m_n) (eq. 2);
- the kinematics lambda: (q, r) -> s mapping configuration and output position
  r to the state s of the elastic elements, with Jacobians A = dlambda/dq and
  B = dlambda/dr (eq. 1);
- the elastic energy H_s(s) with gradient dH_s/ds (the spring forces) and
  Hessian.

From these the base class derives, by the chain rule, everything the change of
coordinates and the physical plant need about the potential
V(q, r) = (H_s o lambda)(q, r):

- ``output_reaction``  dV/dr = B^T dH_s/ds, so the force of the springs on the
  load is ``output_force`` = -dV/dr (for the abstract model this is
  x4 (x3 - x1), :func:`vsa_embody.model.equations.spring_force`);
- ``output_stiffness`` d2V/dr2 = B^T (d2H_s/ds2) B + dH_s/ds . d2lambda/dr2;
- ``motor_load``       dV/dq = A^T dH_s/ds, the torques the springs load the
  motors with (eq. 3, second row: rho' = -A^T dH/ds + tau).

Everything is plain scalar arithmetic on tuples of floats (``math`` only), so
a pythonfmu FMU can carry a design without numpy.  Vectors are tuples, matrices
tuples of rows.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence

from ..errors import ProblemError

Vector = tuple[float, ...]
Matrix = tuple[Vector, ...]


class Design(ABC):
    """A variable stiffness actuator design (paper Section 2.1).

    Subclasses set :attr:`name`, :attr:`inertia` (the diagonal of M) and
    implement the kinematics and the elastic energy with their derivatives.
    Derivatives are analytic; the test-suite checks them against finite
    differences.
    """

    #: registry name, e.g. ``"antagonistic-quadratic"``
    name: str = "design"
    #: diagonal of the motor inertia matrix M = diag(m_1 .. m_n)
    inertia: Vector = ()

    @property
    def n_motors(self) -> int:
        """Number n of actuated internal degrees of freedom q."""
        return len(self.inertia)

    # --- the design: kinematics lambda(q, r) -> s and energy H_s(s) ---------
    @abstractmethod
    def kinematics(self, q: Sequence[float], r: float) -> Vector:
        """s = lambda(q, r): state of the elastic elements (e.g. elongations)."""

    @abstractmethod
    def jacobian_q(self, q: Sequence[float], r: float) -> Matrix:
        """A(q, r) = dlambda/dq, shape (n_s, n) as a tuple of rows."""

    @abstractmethod
    def jacobian_r(self, q: Sequence[float], r: float) -> Vector:
        """B(q, r) = dlambda/dr, shape (n_s,)."""

    def kinematics_rr(self, q: Sequence[float], r: float) -> Vector:
        """d2lambda/dr2, shape (n_s,); zero for kinematics linear in r (default)."""
        return (0.0,) * len(self.kinematics(q, r))

    @abstractmethod
    def energy(self, s: Sequence[float]) -> float:
        """Elastic energy H_s(s) [J]."""

    @abstractmethod
    def energy_gradient(self, s: Sequence[float]) -> Vector:
        """dH_s/ds: the generalised forces of the elastic elements."""

    @abstractmethod
    def energy_hessian(self, s: Sequence[float]) -> Matrix:
        """d2H_s/ds2, shape (n_s, n_s)."""

    @abstractmethod
    def parameters(self) -> dict[str, float]:
        """The design's parameter values by name (for reports and the CLI)."""

    # --- optional knowledge a design may offer --------------------------------
    def equilibrium_guess(self, q: Sequence[float]) -> float:
        """A starting point for the search of r̄(q) (default: mean of q)."""
        return sum(q) / len(q)

    def configuration_guess(self, equilibrium: float, stiffness: float) -> Vector:
        """A starting point for S^-1(r̄, k); subclasses should override."""
        raise ProblemError(f"design {self.name!r} gives no initial guess for S^-1; "
                           "pass one explicitly")

    def analytic_coordinates(self):
        """Closed-form change of coordinates S, or None (then it is numeric)."""
        return None

    # --- derived by the chain rule -------------------------------------------
    def potential(self, q: Sequence[float], r: float) -> float:
        """V(q, r) = (H_s o lambda)(q, r), the elastic energy at (q, r)."""
        return self.energy(self.kinematics(q, r))

    def output_reaction(self, q: Sequence[float], r: float) -> float:
        """dV/dr = B^T dH_s/ds (tau_r of eq. 3 up to its sign convention)."""
        s = self.kinematics(q, r)
        return _dot(self.jacobian_r(q, r), self.energy_gradient(s))

    def output_force(self, q: Sequence[float], r: float) -> float:
        """Force of the elastic elements on the load, -dV/dr [N]."""
        return -self.output_reaction(q, r)

    def output_stiffness(self, q: Sequence[float], r: float) -> float:
        """d2V/dr2 = B^T (d2H_s/ds2) B + dH_s/ds . d2lambda/dr2 at (q, r) [N/m]."""
        s = self.kinematics(q, r)
        b = self.jacobian_r(q, r)
        hess = self.energy_hessian(s)
        quad = sum(b[i] * hess[i][j] * b[j] for i in range(len(b)) for j in range(len(b)))
        return quad + _dot(self.energy_gradient(s), self.kinematics_rr(q, r))

    def motor_load(self, q: Sequence[float], r: float) -> Vector:
        """dV/dq = A^T dH_s/ds: the spring torques acting back on the motors."""
        s = self.kinematics(q, r)
        a = self.jacobian_q(q, r)
        g = self.energy_gradient(s)
        return tuple(sum(a[i][j] * g[i] for i in range(len(g))) for j in range(self.n_motors))

    def check_configuration(self, q: Sequence[float]) -> Vector:
        """q as a tuple of n finite floats, or ProblemError naming it."""
        try:
            qt = tuple(float(v) for v in q)
        except (TypeError, ValueError):
            raise ProblemError(f"configuration q must be {self.n_motors} numbers, "
                               f"got {q!r}") from None
        if len(qt) != self.n_motors or not all(math.isfinite(v) for v in qt):
            raise ProblemError(f"configuration q must be {self.n_motors} finite numbers, "
                               f"got {q!r}")
        return qt

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v:.6g}" for k, v in self.parameters().items())
        return f"{type(self).__name__}({params})"


class AntagonisticPair(Design):
    """A :class:`Design` with two motors and two springs between them and the output, each
    spring stretched by the output's distance from its motor: lambda(q, r) = (r - q1,
    q2 - r).  The designs differ only in their springs' energy."""

    def kinematics(self, q: Sequence[float], r: float) -> Vector:
        """Spring deflections (s1, s2) = (r - q1, q2 - r)."""
        return (r - q[0], q[1] - r)

    def jacobian_q(self, q: Sequence[float], r: float) -> Matrix:
        """A = dlambda/dq = [[-1, 0], [0, 1]]."""
        return ((-1.0, 0.0), (0.0, 1.0))

    def jacobian_r(self, q: Sequence[float], r: float) -> Vector:
        """B = dlambda/dr = (1, -1)."""
        return (1.0, -1.0)


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    return sum(x * y for x, y in zip(a, b, strict=True))
