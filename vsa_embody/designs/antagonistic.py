"""Antagonistic designs: two motors pulling the output through two springs.

Motor positions q = (q1, q2) [m] sit on either side of the output r [m]; the
springs' elongations are (the kinematics lambda of eq. 1)

    s1 = r - q1,   s2 = q2 - r,   so   A = dlambda/dq = [[-1, 0], [0, 1]],
                                        B = dlambda/dr = (1, -1).

Each spring pulls with a power force law f_i = a s_i^p for s_i > 0 and goes
slack (f_i = 0) for s_i <= 0, i.e. energy H_s = a/(p+1) (s1^(p+1) + s2^(p+1))
on elongated springs.  With q2 > q1 both springs are elongated at the
equilibrium, which by symmetry is the midpoint; there (d = (q2 - q1)/2)

    r̄ = (q1 + q2)/2,    k = d2V/dr2 = 2 p a d^(p-1).

- p = 2 (:class:`AntagonisticQuadratic`, energy ∝ s^3): the output force
  a (s2^2 - s1^2) = 2a (q2 - q1)(r̄ - r) = k (r̄ - r) is *exactly linear* in r,
  k = 2a (q2 - q1), and dS/dq = [[1/2, 1/2], [-2a, 2a]] is constant:
  Assumption 1 holds exactly, and S^-1 is closed form.
- p = 3 (:class:`AntagonisticCubic`, energy ∝ s^4): the force is
  k (r̄ - r) - 2a (r - r̄)^3, not linear in r, and k = 3/2 a (q2 - q1)^2 makes
  dS/dq = [[1/2, 1/2], [-3a(q2 - q1), 3a(q2 - q1)]] depend on q: Assumption 1
  fails.  S^-1 is closed form all the same (the equilibrium is the midpoint).

Pseudo mass matrix (eq. 9) of either, with dS/dq = [[1/2, 1/2], [-c, c]]
(c = dk/d(q2 - q1): 2a for p = 2, sqrt(6 a k) for p = 3) and
M = diag(m1, m2):  (dS/dq)^-1 = [[1, -1/(2c)], [1, 1/(2c)]], so

    M~ = [[m1 + m2,         (m2 - m1)/(2c)],
          [(m2 - m1)/(2c),  (m1 + m2)/(4c^2)]].

Equal inertias m_mot give M~ = diag(2 m_mot, m_mot/(2 c^2)); the paper's
W = diag(1, 4) needs m_mot = 1/2 kg and c = 1/4 N/m^2, i.e. a = 1/8 N/m^2 for
the quadratic law (:meth:`AntagonisticQuadratic.from_metric` inverts the
formula for any SPD W; the tests check it against the numeric M~).

The formulas themselves (tensions, dV/dr, d2V/dr2, dV/dq, the closed-form S, dS/dq and
S^-1) are written once in :mod:`vsa_embody.designs.plant_equations`, which the
``PhysicalActuator`` FMUs pack; the classes here call them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from .. import defaults as D
from ..contract import fmu_starts
from ..errors import InfeasibleError, ProblemError
from ..model.problem import check_finite, check_metric
from . import plant_equations as pe
from .base import AntagonisticPair, Matrix, Vector

#: The operating point (r̄, k) of the FMU defaults: the paper's Duffing case near its optimum.
DEFAULT_POINT: tuple[float, float] = (D.FMU_EQUILIBRIUM_START, float(fmu_starts()["x4_0"]))


class AntagonisticPowerLaw(AntagonisticPair):
    """Two antagonistic springs of force law f = a s^p between motors and output.

    Args:
        exponent: p > 1 of the force law (p = 1 would give a constant stiffness).
        spring_constant: a > 0 [N/m^p].
        inertia: motor inertias (m1, m2) [kg], > 0.
    """

    name = "antagonistic-power"

    def __init__(self, exponent: float, spring_constant: float,
                 inertia: Sequence[float] = (D.MOTOR_INERTIA, D.MOTOR_INERTIA)) -> None:
        self.exponent = check_finite("exponent p", exponent)
        if not self.exponent > 1.0:
            raise ProblemError(f"exponent p must be > 1 (p = 1 has a constant stiffness), "
                               f"got {self.exponent}")
        self.spring_constant = check_finite("spring_constant a", spring_constant,
                                            positive=True)
        inertia = tuple(inertia)
        if len(inertia) != 2:
            raise ProblemError(f"an antagonistic design has 2 motor inertias, got {inertia!r}")
        self.inertia = tuple(check_finite(f"inertia_{i + 1}", m, positive=True)
                             for i, m in enumerate(inertia))

    def parameters(self) -> dict[str, float]:
        """exponent, spring_constant, inertia_1, inertia_2."""
        return {"exponent": self.exponent, "spring_constant": self.spring_constant,
                "inertia_1": self.inertia[0], "inertia_2": self.inertia[1]}

    # --- energy: a/(p+1) s^(p+1) per elongated spring, 0 when slack ------------
    def energy(self, s: Sequence[float]) -> float:
        """H_s = a/(p+1) sum max(s_i, 0)^(p+1)."""
        p, a = self.exponent, self.spring_constant
        return sum(a / (p + 1.0) * si ** (p + 1.0) for si in s if si > 0.0)

    def energy_gradient(self, s: Sequence[float]) -> Vector:
        """Spring forces a max(s_i, 0)^p."""
        return tuple(pe.tension(self.spring_constant, self.exponent, si) for si in s)

    def energy_hessian(self, s: Sequence[float]) -> Matrix:
        """diag(a p max(s_i, 0)^(p-1)): the springs are independent."""
        p, a = self.exponent, self.spring_constant
        d = [a * p * si ** (p - 1.0) if si > 0.0 else 0.0 for si in s]
        return ((d[0], 0.0), (0.0, d[1]))

    # --- the chain-rule quantities in closed form (faster; tested against base) --
    def output_reaction(self, q: Sequence[float], r: float) -> float:
        """dV/dr = a (s1^p - s2^p) over elongated springs."""
        return pe.output_reaction(self.spring_constant, self.exponent, q[0], q[1], r)

    def output_force(self, q: Sequence[float], r: float) -> float:
        """-dV/dr = a (s2^p - s1^p) over elongated springs [N]."""
        return pe.output_force(self.spring_constant, self.exponent, q[0], q[1], r)

    def output_stiffness(self, q: Sequence[float], r: float) -> float:
        """d2V/dr2 = a p (s1^(p-1) + s2^(p-1)) over elongated springs."""
        return pe.output_stiffness(self.spring_constant, self.exponent, q[0], q[1], r)

    def motor_load(self, q: Sequence[float], r: float) -> Vector:
        """dV/dq = (-a s1^p, a s2^p): each spring pulls its motor towards the output."""
        return pe.motor_load(self.spring_constant, self.exponent, q[0], q[1], r)

    # --- guesses for the numeric change of coordinates ------------------------
    def equilibrium_guess(self, q: Sequence[float]) -> float:
        """The midpoint (q1 + q2)/2."""
        return 0.5 * (q[0] + q[1])

    def configuration_guess(self, equilibrium: float, stiffness: float) -> Vector:
        """q from the closed form of the symmetric power law (see module docstring)."""
        d = self.half_span(stiffness)
        return (equilibrium - d, equilibrium + d)

    def half_span(self, stiffness: float) -> float:
        """d = (q2 - q1)/2 giving stiffness k = 2 p a d^(p-1)."""
        try:
            return pe.half_span(self.spring_constant, self.exponent, stiffness)
        except pe.DomainError as exc:
            raise InfeasibleError(f"{exc} for design {self.name!r}", None, exc.value) from None

    def closed_form_coordinates(self) -> PowerLawCoordinates:
        """The closed-form S of the symmetric power law (what the PhysicalActuator FMUs use).

        Exact for every p: the equilibrium is the midpoint, k = 2 p a d^(p-1).  The
        quadratic and the cubic design offer it as their ``analytic_coordinates``; the
        generic numeric S agrees with it to about 1e-12.
        """
        return PowerLawCoordinates(self)


def _motor_inertias(w11: float, w12: float, c: float) -> tuple[float, float]:
    """(m1, m2) with M~_11 = m1 + m2 = w11 and M~_12 = (m2 - m1)/(2c) = w12 (eq. 9)."""
    return ((w11 - 2.0 * c * w12) / 2.0, (w11 + 2.0 * c * w12) / 2.0)


class _FixedExponentLaw(AntagonisticPowerLaw):
    """A power law whose class fixes the exponent p: its parameters leave p out."""

    def parameters(self) -> dict[str, float]:
        """spring_constant, inertia_1, inertia_2."""
        d = super().parameters()
        del d["exponent"]
        return d


class AntagonisticQuadratic(_FixedExponentLaw):
    """Quadratic force law (energy ∝ s^3): Assumption 1 holds exactly.

    Args:
        spring_constant: a > 0 [N/m^2]; the stiffness is k = 2a (q2 - q1).
        inertia: (m1, m2) [kg].  Defaults give W = diag(1, 4) (Table 1).
    """

    name = "antagonistic-quadratic"

    def __init__(self, spring_constant: float = D.SPRING_CONSTANT,
                 inertia: Sequence[float] = (D.MOTOR_INERTIA, D.MOTOR_INERTIA)) -> None:
        super().__init__(2.0, spring_constant, inertia)

    @classmethod
    def from_metric(cls, w11: float = 1.0, w22: float = 4.0,
                    w12: float = 0.0) -> AntagonisticQuadratic:
        """The design whose pseudo mass matrix M~ (eq. 9) is W = [[w11, w12], [w12, w22]].

        Inverting M~ = [[m1 + m2, (m2 - m1)/(2c)], [., (m1 + m2)/(4c^2)]] with c = 2a:
        c = sqrt(w11/(4 w22)), m1 = (w11 - 2c w12)/2, m2 = (w11 + 2c w12)/2, which are
        positive exactly when W is positive definite.  W = diag(1, 4) gives
        a = 1/8 N/m^2, m1 = m2 = 1/2 kg.
        """
        w11, w12, w22 = check_metric(w11, w12, w22)
        c = math.sqrt(w11 / (4.0 * w22))
        return cls(c / 2.0, _motor_inertias(w11, w12, c))

    def analytic_coordinates(self) -> QuadraticCoordinates:
        """The closed-form S, dS/dq and S^-1 of this design."""
        return QuadraticCoordinates(self)


class AntagonisticCubic(_FixedExponentLaw):
    """Cubic force law (energy ∝ s^4): Assumption 1 fails; k = 3/2 a (q2 - q1)^2.

    Its change of coordinates is the closed form of the module docstring, which is
    exact (the equilibrium of the two equal springs is the midpoint) and what the
    compiled engine and the ``PhysicalActuator`` FMUs use too; the generic numeric one
    (``coordinates="numeric"``, :class:`vsa_embody.designs.coordinates.NumericCoordinates`)
    agrees with it to about 1e-12 in S and 1e-9 in dS/dq, its central differences' error.

    Args:
        spring_constant: a > 0 [N/m^3].
        inertia: (m1, m2) [kg].  Defaults give W = diag(1, 4) at the stiffness
            of :data:`DEFAULT_POINT` (see :meth:`from_metric`).
    """

    name = "antagonistic-cubic"

    def __init__(self, spring_constant: float | None = None,
                 inertia: Sequence[float] = (D.MOTOR_INERTIA, D.MOTOR_INERTIA)) -> None:
        if spring_constant is None:
            spring_constant = 1.0 / (24.0 * 4.0 * DEFAULT_POINT[1])
        super().__init__(3.0, spring_constant, inertia)

    @classmethod
    def from_metric(cls, w11: float = 1.0, w22: float = 4.0, w12: float = 0.0,
                    stiffness: float = DEFAULT_POINT[1]) -> AntagonisticCubic:
        """The design whose M~ equals W at the stiffness ``stiffness`` (k°).

        Here c = dk/d(q2 - q1) = sqrt(6 a k), so M~_22 = (m1 + m2)/(24 a k):
        a = w11/(24 w22 k), and m1, m2 as for the quadratic law.  Away from k° the
        metric differs (M~_22 ∝ 1/k): that is Assumption 1 failing.
        """
        w11, w12, w22 = check_metric(w11, w12, w22)
        k = check_finite("stiffness", stiffness, positive=True)
        a = w11 / (24.0 * w22 * k)
        c = math.sqrt(6.0 * a * k)
        return cls(a, _motor_inertias(w11, w12, c))

    def analytic_coordinates(self) -> PowerLawCoordinates:
        """The closed-form S, dS/dq and S^-1: exact, since the equilibrium of the two equal
        springs is the midpoint; dS/dq depends on q (Assumption 1 fails all the same)."""
        return self.closed_form_coordinates()


class PowerLawCoordinates:
    """Closed-form change of coordinates S of an :class:`AntagonisticPowerLaw` design.

    S(q) = ((q1 + q2)/2, 2 p a d^(p-1)) with d = (q2 - q1)/2, valid for q2 > q1 (both
    springs elongated at the equilibrium); dS/dq = [[1/2, 1/2], [-c, c]] with
    c = p (p-1) a d^(p-2); S^-1(r̄, k) = (r̄ - d, r̄ + d), d = (k / (2 p a))^(1/(p-1)).
    The formulas are :mod:`vsa_embody.designs.plant_equations`.  ``exact``: the
    coordinates are closed form (no iteration).
    """

    exact = True

    def __init__(self, design: AntagonisticPowerLaw) -> None:
        self.design = design
        self._a, self._p = design.spring_constant, design.exponent

    def S(self, q: Sequence[float]) -> tuple[float, float]:
        """(r̄, k) at configuration q."""
        try:
            return pe.S(self._a, self._p, q[0], q[1])
        except pe.DomainError as exc:
            raise InfeasibleError(str(exc), None, exc.value) from None

    def jacobian(self, q: Sequence[float]) -> Matrix:
        """dS/dq at q (constant for p = 2)."""
        return pe.S_jacobian(self._a, self._p, q[0], q[1])

    def inverse(self, equilibrium: float, stiffness: float,
                guess: Sequence[float] | None = None) -> Vector:
        """q = S^-1(r̄, k); the guess is ignored (closed form)."""
        try:
            return pe.S_inverse(self._a, self._p, equilibrium, stiffness)
        except pe.DomainError as exc:
            raise InfeasibleError(str(exc), None, exc.value) from None


class QuadraticCoordinates(PowerLawCoordinates):
    """Closed-form S of :class:`AntagonisticQuadratic` (p = 2): S(q) = ((q1 + q2)/2,
    2a (q2 - q1)); dS/dq = [[1/2, 1/2], [-2a, 2a]] is constant (Assumption 1 holds);
    S^-1(r̄, k) = (r̄ - k/(4a), r̄ + k/(4a)).  ``c`` = 2a."""

    def __init__(self, design: AntagonisticQuadratic) -> None:
        super().__init__(design)
        self.c = 2.0 * design.spring_constant
