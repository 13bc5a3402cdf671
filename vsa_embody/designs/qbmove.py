"""The qbmove (qbrobotics, Natural Machine Motion Initiative): antagonistic exponential springs.

A rotary variable stiffness actuator: two motors q = (q1, q2) [rad] drive the output shaft
r [rad] through two equal nonlinear springs whose torque grows exponentially with the
deflection.  The torque model of the NMMI/VIACTORS Gazebo plugin (``qbmove_plugin``,
``tauElastic``) is, for the deflections qL - q_i,

    tau_i = -k sinh(a (qL - q_i)),   tau_L = tau_1 + tau_2,
    sigma_L = a k cosh(a (qL - q1)) + a k cosh(a (qL - q2))   (the link stiffness),

with the published parameters a = 8.9992 1/rad, k = 0.0019 N m and a motor inertia of
0.0233 kg m^2 (:data:`SPRING_RATE`, :data:`SPRING_CONSTANT`, :data:`MOTOR_INERTIA`).  In
this package's kinematics (s1 = r - q1, s2 = q2 - r, as the other antagonistic designs) the
spring torques are f(s_i) = k sinh(a s_i), no slack (the springs push as they pull):

- the equilibrium of two equal odd springs is the midpoint: r̄ = (q1 + q2)/2, exactly;
- the stiffness there is k(q) = 2 k a cosh(a d), d = (q2 - q1)/2, never below
  k_min = 2 k a = 0.0342 N m/rad (at d = 0, where dS/dq is singular): S is a
  diffeomorphism from q2 > q1 onto k > k_min, with S^-1: d = acosh(k / (2 k a)) / a;
- dS/dq = [[1/2, 1/2], [-c, c]], c = dk/d(q2 - q1) = k a^2 sinh(a d), depends on q:
  Assumption 1 fails, and more the stiffer the actuator is set (c grows as sinh);
- M~ (eq. 9) = [[m1 + m2, (m2 - m1)/(2c)], [(m2 - m1)/(2c), (m1 + m2)/(4c^2)]], as for every
  antagonistic design; equal inertias m give diag(2 m, m / (2 c^2));
- the torque on the output is -(k(q)/a) sinh(a (r - r̄)): linear in the deflection only for
  a |r - r̄| << 1.

Units are rotary throughout: rad, kg m^2, N m, N m/rad; the problem's "mass" is the output's
inertia.  The formulas are the sinh law of :mod:`vsa_embody.designs.plant_equations`
(``LAW_SINH``), which the compiled engine and the ``PhysicalActuator`` FMUs run too.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from ..errors import InfeasibleError, ProblemError
from ..model.problem import check_finite
from . import plant_equations as pe
from .base import AntagonisticPair, Matrix, Vector

#: a [1/rad] of tau = k sinh(a deflection) (NMMI/VIACTORS Gazebo plugin).
SPRING_RATE = 8.9992
#: k [N m] of tau = k sinh(a deflection).
SPRING_CONSTANT = 0.0019
#: Inertia of each motor [kg m^2].
MOTOR_INERTIA = 0.0233


class QbMove(AntagonisticPair):
    """The qbmove: two motors and two equal exponential springs f = k sinh(a s).

    Args:
        spring_constant: k > 0 [N m].
        spring_rate: a > 0 [1/rad].
        inertia: motor inertias (m1, m2) [kg m^2], > 0.
    """

    name = "qbmove"
    #: A rotary operating point (r̄ [rad], k [N m/rad]) for M~ and the reports: midway in
    #: the range of a moderately stiff setting (d = 0.34 rad).
    default_point: tuple[float, float] = (0.0, 0.4)
    #: Half-widths of the operating box of the reports: r̄ ± 0.5 rad, k ± 20 %.
    box_halfwidth: tuple[float, float] = (0.5, 0.2)
    #: The motor inertia the registry uses when none is given.
    default_inertia = MOTOR_INERTIA
    law = pe.LAW_SINH

    def __init__(self, spring_constant: float = SPRING_CONSTANT,
                 spring_rate: float = SPRING_RATE,
                 inertia: Sequence[float] = (MOTOR_INERTIA, MOTOR_INERTIA)) -> None:
        self.spring_constant = check_finite("spring_constant k", spring_constant,
                                            positive=True)
        self.spring_rate = check_finite("spring_rate a", spring_rate, positive=True)
        inertia = tuple(inertia)
        if len(inertia) != 2:
            raise ProblemError(f"the qbmove has 2 motor inertias, got {inertia!r}")
        self.inertia = tuple(check_finite(f"inertia_{i + 1}", m, positive=True)
                             for i, m in enumerate(inertia))

    def parameters(self) -> dict[str, float]:
        """spring_constant, spring_rate, inertia_1, inertia_2."""
        return {"spring_constant": self.spring_constant, "spring_rate": self.spring_rate,
                "inertia_1": self.inertia[0], "inertia_2": self.inertia[1]}

    @property
    def min_stiffness(self) -> float:
        """k_min = 2 k a [N m/rad]: the least stiffness, at q1 = q2."""
        return pe.law_min_stiffness(self.law, self.spring_constant, self.spring_rate)

    def _ka(self) -> tuple[int, float, float]:
        return self.law, self.spring_constant, self.spring_rate

    # --- energy H_s = (k/a) sum (cosh(a s_i) - 1) -------------------------------------
    def energy(self, s: Sequence[float]) -> float:
        """H_s = (k/a) sum (cosh(a s_i) - 1) [J]."""
        k, a = self.spring_constant, self.spring_rate
        return sum(k / a * (math.cosh(a * si) - 1.0) for si in s)

    def energy_gradient(self, s: Sequence[float]) -> Vector:
        """Spring torques k sinh(a s_i) [N m]."""
        k, a = self.spring_constant, self.spring_rate
        return tuple(k * math.sinh(a * si) for si in s)

    def energy_hessian(self, s: Sequence[float]) -> Matrix:
        """diag(k a cosh(a s_i)) [N m/rad]."""
        k, a = self.spring_constant, self.spring_rate
        return ((k * a * math.cosh(a * s[0]), 0.0), (0.0, k * a * math.cosh(a * s[1])))

    # --- the chain-rule quantities in closed form (plant_equations' sinh law) ---------
    def output_reaction(self, q: Sequence[float], r: float) -> float:
        """dV/dr = f(s1) - f(s2)."""
        f1, f2 = pe.law_tensions(*self._ka(), q[0], q[1], r)
        return f1 - f2

    def output_force(self, q: Sequence[float], r: float) -> float:
        """Torque of the springs on the output, -dV/dr = f(s2) - f(s1) [N m]."""
        f1, f2 = pe.law_tensions(*self._ka(), q[0], q[1], r)
        return f2 - f1

    def output_stiffness(self, q: Sequence[float], r: float) -> float:
        """d2V/dr2 = k a (cosh(a s1) + cosh(a s2)) [N m/rad]."""
        return pe.law_stiffness(*self._ka(), q[0], q[1], r)

    def motor_load(self, q: Sequence[float], r: float) -> Vector:
        """dV/dq = (-f(s1), f(s2)) [N m]."""
        f1, f2 = pe.law_tensions(*self._ka(), q[0], q[1], r)
        return (-f1, f2)

    # --- the change of coordinates -----------------------------------------------------
    def equilibrium_guess(self, q: Sequence[float]) -> float:
        """The midpoint (q1 + q2)/2."""
        return 0.5 * (q[0] + q[1])

    def configuration_guess(self, equilibrium: float, stiffness: float) -> Vector:
        """q = S^-1(r̄, k) in closed form."""
        return self.analytic_coordinates().inverse(equilibrium, stiffness)

    def analytic_coordinates(self) -> ExponentialCoordinates:
        """The closed-form S, dS/dq and S^-1 (exact: the equilibrium is the midpoint)."""
        return ExponentialCoordinates(self)


class ExponentialCoordinates:
    """Closed-form change of coordinates of the :class:`QbMove` (see the module docstring):
    S(q) = ((q1 + q2)/2, 2 k a cosh(a d)), dS/dq = [[1/2, 1/2], [-c, c]] with
    c = k a^2 sinh(a d), S^-1(r̄, k) = (r̄ - d, r̄ + d), d = acosh(k / (2 k a)) / a.
    ``exact``: closed form (no iteration)."""

    exact = True

    def __init__(self, design: QbMove) -> None:
        self.design = design
        self._law = (design.law, design.spring_constant, design.spring_rate)

    def S(self, q: Sequence[float]) -> tuple[float, float]:
        """(r̄, k) at configuration q (q2 > q1)."""
        try:
            return pe.law_S(*self._law, q[0], q[1])
        except pe.DomainError as exc:
            raise InfeasibleError(str(exc), None, exc.value) from None

    def jacobian(self, q: Sequence[float]) -> Matrix:
        """dS/dq at q."""
        return pe.law_S_jacobian(*self._law, q[0], q[1])

    def inverse(self, equilibrium: float, stiffness: float,
                guess: Sequence[float] | None = None) -> Vector:
        """q = S^-1(r̄, k); the guess is ignored (closed form)."""
        try:
            return pe.law_S_inverse(*self._law, equilibrium, stiffness)
        except pe.DomainError as exc:
            raise InfeasibleError(f"{exc} for design {self.design.name!r}", None,
                                  exc.value) from None


__all__ = ["MOTOR_INERTIA", "SPRING_CONSTANT", "SPRING_RATE", "ExponentialCoordinates",
           "QbMove"]
