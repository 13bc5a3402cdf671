"""The physical plant: a concrete design, its motors and their servo loop.

This is the model the abstract actuator of eq. 10 stands for.  Its state is

    y = (r, v, q_1 .. q_n, q'_1 .. q'_n, r̄_d, k_d)

- the output mass m on the spring mechanism:  m r'' = F(q, r) = -dV/dr
  (V = H_s o lambda; for an exact design F = k(q) (r̄(q) - r));
- the motors (eq. 2-3):  M q'' = tau - dV/dq  (spring load A^T dH_s/ds);
- the demand integrators r̄_d' = u1, k_d' = u2, driven by the same two rate
  inputs as the ``VsaActuator`` FMU (``equilibrium_rate``, ``stiffness_rate``);
- a servo per motor tracking q_d = S^-1(r̄_d, k_d) with the reference velocity
  q'_d = (dS/dq(q_d))^-1 u (eq. 8 inverted):

      tau = tau_ff + K_p (q_d - q) + K_d (q'_d - q'),
      tau_ff = dV/dq (q_d, r)    (the spring load at the demanded configuration,
                                  ``spring_feedforward``; no acceleration term).

  The unmodelled motor acceleration M q''_d is what the PD must supply, so the
  tracking error, and with it the departure from the ideal model, falls as
  the gains rise (about as 1/K_p).

Outputs (``VsaActuator`` names first): position r, velocity v, equilibrium
r̄(q) and stiffness k(q) *of the actual motor positions*, force F(q, r) on the
load; then motor positions, velocities, torques and the mechanical motor power
tau . q'.  The torques (and power) depend on the inputs u through q'_d: direct
feed-through.

**One source.**  The servo law, the right-hand side, the motor power and the
servo gains are the functions of :mod:`vsa_embody.designs.plant_equations`
(standard library only); this class only routes a :class:`Design` and its
change of coordinates through them.  The ``PhysicalActuator`` FMUs run the same
functions for the antagonistic power-law designs with their closed-form S
(``plant_equations.power_law_rhs``; for those designs it is bit-identical to
:meth:`PhysicalPlant.derivatives` with :meth:`closed_form_coordinates
<vsa_embody.designs.antagonistic.AntagonisticPowerLaw.closed_form_coordinates>`,
which the tests check).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..errors import ProblemError
from ..model.problem import check_finite
from . import plant_equations as pe
from .base import Design, Vector
from .coordinates import coordinates_for

#: Names of the plant's outputs, in the order of :meth:`PhysicalPlant.outputs`.
ACTUATOR_OUTPUTS = ("position", "velocity", "equilibrium", "stiffness", "force")


@dataclass(frozen=True)
class Servo:
    """Motor servo gains: PD on q_d, q'_d plus spring-load feed-forward.

    Attributes:
        kp: proportional gains K_p per motor [N/m].
        kd: derivative gains K_d per motor [N s/m].
        spring_feedforward: add tau_ff = dV/dq (q_d, r).
    """

    kp: tuple[float, ...]
    kd: tuple[float, ...]
    spring_feedforward: bool = True

    def __post_init__(self) -> None:
        kp = tuple(check_finite(f"kp[{i}]", v, positive=True) for i, v in enumerate(self.kp))
        kd = tuple(check_finite(f"kd[{i}]", v, nonnegative=True)
                   for i, v in enumerate(self.kd))
        if len(kp) != len(kd):
            raise ProblemError(f"kp and kd need one gain per motor, got {len(kp)} and {len(kd)}")
        object.__setattr__(self, "kp", kp)
        object.__setattr__(self, "kd", kd)

    @classmethod
    def from_bandwidth(cls, design: Design, bandwidth: float, damping: float = 1.0,
                       spring_feedforward: bool = True) -> Servo:
        """Gains placing each motor's error dynamics at ``bandwidth`` [rad/s].

        K_p,i = m_i omega^2, K_d,i = 2 zeta m_i omega (the spring adds stiffness on top).
        """
        w = check_finite("servo bandwidth", bandwidth, positive=True)
        z = check_finite("servo damping", damping, positive=True)
        kp, kd = pe.servo_gains(design.inertia, w, z)
        return cls(kp, kd, spring_feedforward)


class PhysicalPlant:
    """Output mass + spring mechanism + servo-driven motors of one design.

    Args:
        design: the actuator design (2 motors).
        servo: the motor servo gains.
        mass: output inertia m [kg].
        coordinates: ``"auto"`` (closed-form S if the design has one),
            ``"numeric"``, ``"analytic"``, or a coordinates object.
    """

    def __init__(self, design: Design, servo: Servo, mass: float = 1.0,
                 coordinates="auto") -> None:
        if design.n_motors != 2:
            raise ProblemError(f"the physical plant needs a 2-motor design, "
                               f"{design.name!r} has {design.n_motors}")
        if len(servo.kp) != design.n_motors:
            raise ProblemError(f"servo has {len(servo.kp)} gains for "
                               f"{design.n_motors} motors")
        self.design = design
        self.servo = servo
        self.mass = check_finite("mass m", mass, positive=True)
        self.coordinates = coordinates_for(design, coordinates)
        self._q_demand: Vector | None = None  # warm start of a numeric S^-1

    # --- state layout ------------------------------------------------------------
    n_states = 8

    @staticmethod
    def unpack(y: Sequence[float]):
        """(r, v, q, q', r̄_d, k_d) from the state vector."""
        return y[0], y[1], (y[2], y[3]), (y[4], y[5]), y[6], y[7]

    def initial_state(self, position: float, velocity: float, equilibrium: float,
                      stiffness: float, equilibrium_rate: float = 0.0,
                      stiffness_rate: float = 0.0) -> Vector:
        """Start with the motors at q_d = S^-1(r̄°, k°) moving at q'_d (no servo error)."""
        q, qd = self.demand(equilibrium, stiffness, equilibrium_rate, stiffness_rate)
        return (position, velocity, q[0], q[1], qd[0], qd[1], equilibrium, stiffness)

    # --- the equations -------------------------------------------------------------
    def demand(self, equilibrium: float, stiffness: float, u1: float,
               u2: float) -> tuple[Vector, Vector]:
        """Servo reference q_d = S^-1(r̄_d, k_d) and q'_d = (dS/dq)^-1 (u1, u2)."""
        q = self.coordinates.inverse(equilibrium, stiffness, self._q_demand)
        if not self.coordinates.exact:
            self._q_demand = q
        return q, pe.solve2(self.coordinates.jacobian(q), u1, u2)

    def torques(self, y: Sequence[float], u1: float, u2: float) -> Vector:
        """Motor torques tau of the servo at state y and inputs u."""
        r, _v, q, qdot, rb_d, k_d = self.unpack(y)
        q_d, qdot_d = self.demand(rb_d, k_d, u1, u2)
        s = self.servo
        ff = self.design.motor_load(q_d, r) if s.spring_feedforward else (0.0, 0.0)
        return pe.servo_torques(s.kp, s.kd, ff, q_d, qdot_d, q, qdot)

    def derivatives(self, y: Sequence[float], u1: float, u2: float,
                    tau: Sequence[float] | None = None) -> Vector:
        """dy/dt: output mass, motors (M q'' = tau - dV/dq), demand integrators."""
        r, v, q, qdot, _rb_d, _k_d = self.unpack(y)
        if tau is None:
            tau = self.torques(y, u1, u2)
        return pe.plant_derivatives(self.mass, self.design.inertia, v, qdot,
                                    self.design.output_force(q, r),
                                    self.design.motor_load(q, r), tau, u1, u2)

    def actual_coordinates(self, y: Sequence[float]) -> tuple[float, float]:
        """(r̄(q), k(q)) of the actual motor positions: what the controller sees."""
        return self.coordinates.S((y[2], y[3]))

    def outputs(self, y: Sequence[float], u1: float, u2: float) -> dict[str, float]:
        """All outputs at state y with inputs u (see module docstring)."""
        r, v, q, qdot, rb_d, k_d = self.unpack(y)
        rb, k = self.actual_coordinates(y)
        tau = self.torques(y, u1, u2)
        out = {"position": r, "velocity": v, "equilibrium": rb, "stiffness": k,
               "force": self.design.output_force(q, r),
               "equilibrium_demand": rb_d, "stiffness_demand": k_d}
        for i in range(2):
            out[f"motor_position_{i + 1}"] = q[i]
            out[f"motor_velocity_{i + 1}"] = qdot[i]
            out[f"motor_torque_{i + 1}"] = tau[i]
        out["motor_power"] = pe.motor_power(tau, qdot)
        return out

