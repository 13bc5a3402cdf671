"""The physical plant's equations, written once: standard library only, scalar arithmetic.

This module is the single source of the formulas of

- the antagonistic power-law springs (:mod:`vsa_embody.designs.antagonistic`): two motors
  q = (q1, q2) pull the output r through springs of elongation s1 = r - q1, s2 = q2 - r
  and tension f_i = a max(s_i, 0)^p (p > 1, a > 0);
- their change of coordinates S: q -> (r̄, k) in closed form (eq. 4-8), valid for
  q2 > q1:  r̄ = (q1 + q2)/2,  k = 2 p a d^(p-1),  d = (q2 - q1)/2;
- the motor servo (PD on q_d = S^-1(r̄_d, k_d) plus spring-load feed-forward) and the
  plant's right-hand side (output mass, motors M q'' = tau - dV/dq, demand integrators),
  for any design (:class:`vsa_embody.designs.physical.PhysicalPlant` calls these);
- the mechanical motor power and the two motor-work integrands;
- the fixed-step RK4 integrator of the ``PhysicalActuator`` FMUs (:func:`power_law_step`),
  whose sub-step count is :func:`vsa_embody.model.equations.substep_count`.

It imports nothing but :mod:`math` and that one rule of :mod:`vsa_embody.model.equations`
(standard library only too), so the pythonfmu ``PhysicalActuator`` packs both files as
resources and runs them without vsa_embody, numpy or scipy; the native FMU's C twin is
``fmu_src/native/vsa_physical.{h,c}`` (same functions, same order of operations, tested
against this module through ctypes).

Plant state y = (r, v, q1, q2, q1', q2', r̄_d, k_d); inputs u = (u1, u2) = (dr̄/dt, dk/dt),
the same two rates as the ``VsaActuator`` FMU.  Units: m, kg, N (a rotary reader: rad,
kg m^2, N m).
"""

from __future__ import annotations

import math

# the sub-step rule, once (MAX_SUBSTEPS too: the FMU glue names the limit when it refuses)
if __package__:  # in vsa_embody
    from ..model.equations import MAX_SUBSTEPS, substep_count  # noqa: F401
else:  # packed into a pythonfmu FMU: equations.py and the FMU glue are packed beside it
    import os

    # the glue's loader: equations.py under its private name, never a host's own module
    from vsa_fmu_common import load_resource_module

    _equations = load_resource_module("equations", os.path.dirname(os.path.abspath(__file__)))
    MAX_SUBSTEPS, substep_count = _equations.MAX_SUBSTEPS, _equations.substep_count

#: Status codes of :func:`power_law_step` (the same numbers in vsa_physical.h).
OK = 0
#: The demanded stiffness k_d reached <= 0: S^-1(r̄_d, k_d) is undefined.
DEMAND_STIFFNESS = 1
#: The motors reached q2 <= q1: no spring is elongated at the output, S(q) is undefined.
CONFIGURATION = 2
#: The state became non-finite.
NOT_FINITE = 3
#: :func:`substep_count` refuses h and max_step: nothing was integrated.
BAD_STEP = 4

#: Number of plant states, and of motor-work integrals carried along by the integrator.
N_STATES = 8
N_WORK = 2


class DomainError(ValueError):
    """A configuration or target outside the domain of S or S^-1; ``value`` is the culprit."""

    def __init__(self, message: str, value: float) -> None:
        super().__init__(message)
        self.value = value


# --- the springs ------------------------------------------------------------------------

def tension(a: float, p: float, s: float) -> float:
    """Tension of one spring of elongation s: a s^p if s > 0, else 0 (slack) [N]."""
    return a * s ** p if s > 0.0 else 0.0


def spring_tensions(a: float, p: float, q1: float, q2: float, r: float):
    """(f1, f2) of the springs s1 = r - q1, s2 = q2 - r (the kinematics lambda)."""
    return tension(a, p, r - q1), tension(a, p, q2 - r)


def output_reaction(a: float, p: float, q1: float, q2: float, r: float) -> float:
    """dV/dr = f1 - f2 (V = H_s o lambda, the elastic energy)."""
    f1, f2 = spring_tensions(a, p, q1, q2, r)
    return f1 - f2


def output_force(a: float, p: float, q1: float, q2: float, r: float) -> float:
    """Force of the springs on the load, -dV/dr = f2 - f1 [N]."""
    f1, f2 = spring_tensions(a, p, q1, q2, r)
    return f2 - f1


def output_stiffness(a: float, p: float, q1: float, q2: float, r: float) -> float:
    """d2V/dr2 = a p (s1^(p-1) + s2^(p-1)) over the elongated springs [N/m]."""
    s1 = r - q1
    s2 = q2 - r
    return a * p * ((s1 ** (p - 1.0) if s1 > 0.0 else 0.0)
                    + (s2 ** (p - 1.0) if s2 > 0.0 else 0.0))


def motor_load(a: float, p: float, q1: float, q2: float, r: float):
    """dV/dq = (-f1, f2): the spring torques loading the motors (eq. 3, A^T dH_s/ds)."""
    f1, f2 = spring_tensions(a, p, q1, q2, r)
    return -f1, f2


# --- the change of coordinates S (closed form of the symmetric power law) ------------------

def half_span(a: float, p: float, k: float) -> float:
    """d = (q2 - q1)/2 at which the stiffness is k = 2 p a d^(p-1); k must be > 0."""
    if not k > 0.0:
        raise DomainError(f"stiffness k = {k} must be > 0", k)
    return (k / (2.0 * p * a)) ** (1.0 / (p - 1.0))


def S(a: float, p: float, q1: float, q2: float):
    """(r̄, k) = ((q1 + q2)/2, 2 p a ((q2 - q1)/2)^(p-1)); q2 > q1 required."""
    if not q2 > q1:
        raise DomainError(f"configuration q = ({q1:.6g}, {q2:.6g}) has q2 <= q1: no spring "
                          "is elongated at the output, no stable equilibrium", q2 - q1)
    return 0.5 * (q1 + q2), 2.0 * p * a * (0.5 * (q2 - q1)) ** (p - 1.0)


def S_inverse(a: float, p: float, equilibrium: float, stiffness: float):
    """q = S^-1(r̄, k) = (r̄ - d, r̄ + d), d = :func:`half_span`; k must be > 0."""
    d = half_span(a, p, stiffness)
    return equilibrium - d, equilibrium + d


def S_jacobian(a: float, p: float, q1: float, q2: float):
    """dS/dq = [[1/2, 1/2], [-c, c]], c = dk/d(q2 - q1) = p (p-1) a d^(p-2) (rows r̄, k)."""
    c = p * (p - 1.0) * a * (0.5 * (q2 - q1)) ** (p - 2.0)
    return (0.5, 0.5), (-c, c)


def solve2(J, b1: float, b2: float):
    """x with J x = (b1, b2) for a 2x2 J (Cramer's rule)."""
    det = J[0][0] * J[1][1] - J[0][1] * J[1][0]
    return (J[1][1] * b1 - J[0][1] * b2) / det, (J[0][0] * b2 - J[1][0] * b1) / det


# --- the spring laws of the antagonistic plant -------------------------------------------
#
# Two laws share the kinematics s1 = r - q1, s2 = q2 - r and the two numbers (a, p):
# LAW_POWER, the tension a max(s, 0)^p above; LAW_SINH, the tension a sinh(p s) of the
# qbmove's exponential springs (a = k [N m], p = the rate [1/rad]; no slack, the springs
# push as they pull).  Either has its equilibrium at the midpoint of equal springs; with
# d = (q2 - q1)/2 > 0 the sinh law's stiffness is k = 2 a p cosh(p d) >= 2 a p, its
# minimum, where dS/dq is singular: S^-1 needs k > 2 a p.

#: The spring laws (the PhysicalActuator's ``spring_law``; VSA_LAW_* in vsa_physical.h).
LAW_POWER = 0
LAW_SINH = 1


def law_tensions(law: int, a: float, p: float, q1: float, q2: float, r: float):
    """(f1, f2) of the law's springs s1 = r - q1, s2 = q2 - r."""
    if law == LAW_POWER:
        return spring_tensions(a, p, q1, q2, r)
    return a * math.sinh(p * (r - q1)), a * math.sinh(p * (q2 - r))


def law_stiffness(law: int, a: float, p: float, q1: float, q2: float, r: float) -> float:
    """d2V/dr2 = f'(s1) + f'(s2) of the law's springs at (q, r) [N/m or N m/rad]."""
    if law == LAW_POWER:
        return output_stiffness(a, p, q1, q2, r)
    return a * p * (math.cosh(p * (r - q1)) + math.cosh(p * (q2 - r)))


def law_min_stiffness(law: int, a: float, p: float) -> float:
    """The least stiffness of the law's S: 0 (power law), 2 a p (sinh law, at d = 0)."""
    return 0.0 if law == LAW_POWER else 2.0 * a * p


def law_S(law: int, a: float, p: float, q1: float, q2: float):
    """(r̄, k) = S(q) of the law; q2 > q1 required."""
    if law == LAW_POWER:
        return S(a, p, q1, q2)
    if not q2 > q1:
        raise DomainError(f"configuration q = ({q1:.6g}, {q2:.6g}) has q2 <= q1: S is not "
                          "one to one there", q2 - q1)
    return 0.5 * (q1 + q2), 2.0 * a * p * math.cosh(p * (0.5 * (q2 - q1)))


def law_S_inverse(law: int, a: float, p: float, equilibrium: float, stiffness: float):
    """q = S^-1(r̄, k) = (r̄ - d, r̄ + d) of the law; k must exceed its minimum."""
    if law == LAW_POWER:
        return S_inverse(a, p, equilibrium, stiffness)
    kmin = 2.0 * a * p
    if not stiffness > kmin:
        raise DomainError(f"stiffness k = {stiffness} must be > {kmin:.6g}, the least "
                          "stiffness of the exponential springs", stiffness)
    d = math.acosh(stiffness / kmin) / p
    return equilibrium - d, equilibrium + d


def law_S_jacobian(law: int, a: float, p: float, q1: float, q2: float):
    """dS/dq = [[1/2, 1/2], [-c, c]] of the law, c = dk/d(q2 - q1) (a p^2 sinh(p d) for
    the sinh law)."""
    if law == LAW_POWER:
        return S_jacobian(a, p, q1, q2)
    c = a * p * p * math.sinh(p * (0.5 * (q2 - q1)))
    return (0.5, 0.5), (-c, c)


# --- servo, plant, power (any 2-motor design) ----------------------------------------------

def servo_gains(inertia, bandwidth: float, damping: float):
    """(K_p, K_d) per motor placing its error dynamics at ``bandwidth`` [rad/s]:
    K_p,i = m_i omega^2, K_d,i = 2 zeta m_i omega."""
    kp = tuple(m * bandwidth * bandwidth for m in inertia)
    kd = tuple(2.0 * damping * m * bandwidth for m in inertia)
    return kp, kd


def servo_torques(kp, kd, feedforward, q_d, qdot_d, q, qdot):
    """tau_i = tau_ff,i + K_p,i (q_d,i - q_i) + K_d,i (q'_d,i - q'_i), for both motors."""
    return (feedforward[0] + kp[0] * (q_d[0] - q[0]) + kd[0] * (qdot_d[0] - qdot[0]),
            feedforward[1] + kp[1] * (q_d[1] - q[1]) + kd[1] * (qdot_d[1] - qdot[1]))


def plant_derivatives(mass: float, inertia, v: float, qdot, force: float, load, tau,
                      u1: float, u2: float):
    """dy/dt = (v, F/m, q1', q2', (tau_1 - load_1)/m_1, (tau_2 - load_2)/m_2, u1, u2)."""
    return (v, force / mass, qdot[0], qdot[1], (tau[0] - load[0]) / inertia[0],
            (tau[1] - load[1]) / inertia[1], u1, u2)


def motor_power(tau, qdot) -> float:
    """Mechanical motor power tau . q' = tau_1 q1' + tau_2 q2' [W]."""
    return tau[0] * qdot[0] + tau[1] * qdot[1]


def motor_work_rates(tau, qdot):
    """The motor-work integrands (|tau . q'|, |tau_1 q1'| + |tau_2 q2'|) [W].

    Their integrals are E_abs (both motors together: one may feed the other) and E_sum
    (each motor on its own), ``motor_work`` and ``motor_work_per_motor``.
    """
    p1 = tau[0] * qdot[0]
    p2 = tau[1] * qdot[1]
    return abs(p1 + p2), abs(p1) + abs(p2)


# --- the antagonistic power-law plant, as the PhysicalActuator FMUs integrate it ----------

def power_law_parameters(mass: float, spring_constant: float, spring_exponent: float,
                         inertia, bandwidth: float, damping: float,
                         spring_feedforward: bool = True, law: int = LAW_POWER) -> tuple:
    """The parameter tuple of :func:`power_law_rhs`: (m, a, p, (m1, m2), K_p, K_d, ff, law).

    ``law`` is the springs' (:data:`LAW_POWER`: f = a s^p; :data:`LAW_SINH`: f = a sinh(p s)).
    """
    kp, kd = servo_gains(inertia, bandwidth, damping)
    return (mass, spring_constant, spring_exponent, (inertia[0], inertia[1]), kp, kd,
            bool(spring_feedforward), int(law))


def power_law_demand(params: tuple, equilibrium: float, stiffness: float, u1: float,
                     u2: float):
    """(q_d, q'_d): q_d = S^-1(r̄_d, k_d), q'_d = (dS/dq(q_d))^-1 u (eq. 8 inverted)."""
    a, p, law = params[1], params[2], params[7]
    q_d = law_S_inverse(law, a, p, equilibrium, stiffness)
    return q_d, solve2(law_S_jacobian(law, a, p, q_d[0], q_d[1]), u1, u2)


def power_law_torques(params: tuple, y, u1: float, u2: float):
    """Motor torques of the servo at state y with inputs u (they feed through u via q'_d)."""
    a, p, kp, kd, ff, law = params[1], params[2], params[4], params[5], params[6], params[7]
    q_d, qdot_d = power_law_demand(params, y[6], y[7], u1, u2)
    if ff:
        f1, f2 = law_tensions(law, a, p, q_d[0], q_d[1], y[0])
        tau_ff = (-f1, f2)  # motor_load: dV/dq at q_d
    else:
        tau_ff = (0.0, 0.0)
    return servo_torques(kp, kd, tau_ff, q_d, qdot_d, (y[2], y[3]), (y[4], y[5]))


def power_law_rhs(params: tuple, y, u1: float, u2: float):
    """(dy/dt, tau) of the plant with the power-law springs at state y, inputs u."""
    mass, a, p, inertia, law = params[0], params[1], params[2], params[3], params[7]
    tau = power_law_torques(params, y, u1, u2)
    f1, f2 = law_tensions(law, a, p, y[2], y[3], y[0])
    load = (-f1, f2)  # motor_load
    force = f2 - f1   # output_force
    return plant_derivatives(mass, inertia, y[1], (y[4], y[5]), force, load, tau, u1, u2), tau


def power_law_initial_state(params: tuple, position: float, velocity: float,
                            equilibrium: float, stiffness: float, u1: float = 0.0,
                            u2: float = 0.0):
    """y0 with the motors at q_d = S^-1(r̄°, k°) moving at q'_d(u): no servo error."""
    q_d, qdot_d = power_law_demand(params, equilibrium, stiffness, u1, u2)
    return (position, velocity, q_d[0], q_d[1], qdot_d[0], qdot_d[1], equilibrium, stiffness)


def power_law_outputs(params: tuple, y, u1: float, u2: float):
    """(r̄(q), k(q), F(q, r), tau_1, tau_2, tau . q') at state y with inputs u."""
    a, p, law = params[1], params[2], params[7]
    rb, k = law_S(law, a, p, y[2], y[3])
    tau = power_law_torques(params, y, u1, u2)
    f1, f2 = law_tensions(law, a, p, y[2], y[3], y[0])
    return rb, k, f2 - f1, tau[0], tau[1], \
        motor_power(tau, (y[4], y[5]))


def _rates(params, y, u1, u2):
    """dy/dt and the two motor-work integrands (10 numbers)."""
    d, tau = power_law_rhs(params, y, u1, u2)
    return (*d, *motor_work_rates(tau, (y[4], y[5])))


def power_law_step(params: tuple, y, work, u1: float, u2: float, h: float, max_step: float):
    """Advance the plant by h with u held: :func:`substep_count` equal RK4 sub-steps.

    ``y`` are the 8 plant states, ``work`` the motor-work integrals (E_abs, E_sum), both
    carried through the same RK4 stages.  Returns (y, work, elapsed, status).  ``status`` is
    :data:`OK` (then ``elapsed`` = h), or the reason the next sub-step would leave the
    plant's domain: :data:`DEMAND_STIFFNESS` (k_d reaches <= 0 within it; k_d is linear in
    time, so its end value decides), :data:`CONFIGURATION` (it ends with q2 <= q1) or
    :data:`NOT_FINITE`.  Then (y, work) are the last valid values, those at the start of
    the failing sub-step, and ``elapsed`` is the time they were reached.  A step that
    :func:`substep_count` refuses is :data:`BAD_STEP`, with (y, work) untouched and
    ``elapsed`` = 0 (as the C twin).
    """
    n = substep_count(h, max_step)
    if n < 0:
        return tuple(y), tuple(work), 0.0, BAD_STEP
    dt = h / n
    z = (*y, *work)
    m = N_STATES + N_WORK
    kmin = law_min_stiffness(params[7], params[1], params[2])
    for step in range(n):
        if not z[7] + dt * u2 > kmin:
            return z[:N_STATES], z[N_STATES:], step * dt, DEMAND_STIFFNESS
        try:
            k1 = _rates(params, z, u1, u2)
            k2 = _rates(params, tuple(z[i] + 0.5 * dt * k1[i] for i in range(m)), u1, u2)
            k3 = _rates(params, tuple(z[i] + 0.5 * dt * k2[i] for i in range(m)), u1, u2)
            k4 = _rates(params, tuple(z[i] + dt * k3[i] for i in range(m)), u1, u2)
        except DomainError:  # rounding of a stage's k_d; cannot happen by the check above
            return z[:N_STATES], z[N_STATES:], step * dt, DEMAND_STIFFNESS
        new = tuple(z[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
                    for i in range(m))
        status = check_state(new)
        if status != OK:
            return z[:N_STATES], z[N_STATES:], step * dt, status
        z = new
    return z[:N_STATES], z[N_STATES:], h, OK


def check_state(y) -> int:
    """:data:`OK` if the state is finite with k_d > 0 and q2 > q1, else the failing status."""
    if not all(math.isfinite(v) for v in y):
        return NOT_FINITE
    if not y[7] > 0.0:
        return DEMAND_STIFFNESS
    if not y[3] > y[2]:
        return CONFIGURATION
    return OK
