"""The equations of the method, written once (docs/math.md states them and their signs).

Everything here is plain arithmetic on scalars using only ``+ - * /``, so each
function works unchanged on Python floats (inside the FMUs, which must not need
numpy) and on numpy arrays (in the reference simulator and batched scans).
No module in this project re-implements any of these formulas.

Notation (paper, eq. 10): state x = (x1, x2, x3, x4) = (r, r', r̄, k), output
inertia m > 0, inputs u = (u1, u2) = (dr̄/dt, dk/dt).  The desired motion is
x1'' = phi(x1, x2) with phi a polynomial ``phi = sum_ij c[i][j] x1**i x2**j``:
entry ``c[i]`` of the coefficients is either a number, the coefficient of x1**i
alone (so a flat sequence is a polynomial in x1, the paper's case), or a
sequence whose entry j is the coefficient of x1**i x2**j (velocity-dependent
motions such as a Van der Pol or Rayleigh oscillator).
The control metric W is symmetric positive definite, given by its entries
(w11, w12, w22).
"""

from __future__ import annotations

from collections.abc import Sequence

#: phi's coefficients: entry c[i] a number (of x1**i) or a row (c[i][j] of x1**i x2**j).
Coefficients = Sequence


# --- desired motion ---------------------------------------------------------

def harmonic_coefficients(omega: float = 1.0) -> tuple[float, ...]:
    """phi(x1) = -omega**2 x1: harmonic oscillator of angular frequency omega."""
    return (0.0, -omega * omega)


def duffing_coefficients(alpha: float, beta: float, gamma: float) -> tuple[float, ...]:
    """phi(x1) = gamma - beta x1 - alpha x1**3: the undamped Duffing oscillator, eq. 15."""
    return (gamma, -beta, 0.0, -alpha)


def vanderpol_coefficients(mu: float, omega: float) -> tuple[tuple[float, ...], ...]:
    """phi = mu (1 - x1**2) x2 - omega**2 x1: the Van der Pol oscillator, c[i][j] of x1^i x2^j."""
    return ((0.0, mu), (-omega * omega, 0.0), (0.0, -mu))


def rayleigh_coefficients(mu: float, omega: float) -> tuple[tuple[float, ...], ...]:
    """phi = mu (x2 - x2**3 / 3) - omega**2 x1: the Rayleigh oscillator, c[i][j] of x1^i x2^j."""
    return ((0.0, mu, 0.0, -mu / 3.0), (-omega * omega, 0.0, 0.0, 0.0))


def _row(ci, x2):
    """sum_j ci[j] x2**j for a coefficient row, or ci itself for a number (Horner's scheme)."""
    if isinstance(ci, (int, float)):
        return ci
    acc = 0.0 * x2
    for cij in reversed(ci):
        acc = acc * x2 + cij
    return acc


def _row_dx2(ci, x2):
    """d/dx2 of :func:`_row`: sum_j j ci[j] x2**(j-1); 0 for a number."""
    if isinstance(ci, (int, float)):
        return 0.0 * x2
    acc = 0.0 * x2
    for j in range(len(ci) - 1, 0, -1):
        acc = acc * x2 + j * ci[j]
    return acc


def phi(c: Coefficients, x1, x2):
    """Desired acceleration phi(x1, x2) = sum c[i][j] x1**i x2**j (Horner's scheme in x1
    over the rows, each row in x2)."""
    acc = 0.0 * x1
    for ci in reversed(c):
        acc = acc * x1 + _row(ci, x2)
    return acc


def dphi(c: Coefficients, x1, x2):
    """Partial derivative d phi / d x1 = sum i c[i][j] x1**(i-1) x2**j."""
    acc = 0.0 * x1
    for i in range(len(c) - 1, 0, -1):
        acc = acc * x1 + i * _row(c[i], x2)
    return acc


def dphi_dx2(c: Coefficients, x1, x2):
    """Partial derivative d phi / d x2 = sum j c[i][j] x1**i x2**(j-1); 0 for phi(x1)."""
    acc = 0.0 * x1
    for ci in reversed(c):
        acc = acc * x1 + _row_dx2(ci, x2)
    return acc


def restore_coefficients(c: Coefficients, kappa: float, energy: float):
    """The table of phĩ = phi(x1, x2) - kappa x2 (x2**2/2 - Phi(x1) - energy): the restore
    strategy's desired dynamics (energy shaping, docs/math.md "After a disturbance").

    Phi(x1) = sum_i c[i][0] x1**(i+1)/(i+1) is the potential of phi's x2-independent part
    (Phi' = phi(x1, 0)), E = x2**2/2 - Phi(x1) the energy per unit mass [J/kg] and
    ``energy`` the desired level E_d.  On h̃ = 0 the load follows x1'' = phĩ, so
    dE/dt = x2 (phi(x1, x2) - phi(x1, 0)) - kappa x2**2 (E - E_d); for phi(x1) the level
    E = E_d is the same orbit and attracting.  phĩ is again a polynomial, one row (x1
    power) longer and at least four columns (x2**0 ... x2**3) wide: row i column j is the
    coefficient of x1**i x2**j, so h, L_f h and the law take it like any phi.  The terms
    are added to c's in the order c[i+1][1] += kappa c[i][0]/(i+1) (i ascending), then
    c[0][1] += kappa energy, c[0][3] += -kappa/2 (the C twin, vsa_restore_coefficients,
    in the same order).
    """
    rows = [[float(ci)] if isinstance(ci, (int, float)) else [float(v) for v in ci]
            for ci in c]
    width = max(4, *(len(r) for r in rows))
    table = [r + [0.0] * (width - len(r)) for r in rows] + [[0.0] * width]
    for i in range(len(rows)):
        table[i + 1][1] += kappa * rows[i][0] / (i + 1)
    table[0][1] += kappa * energy
    table[0][3] += -0.5 * kappa
    return tuple(tuple(r) for r in table)


# --- actuator model, eq. 10 -------------------------------------------------

def spring_force(x1, x3, x4):
    """Force of the spring on the load, tau = x4 (x3 - x1)."""
    return x4 * (x3 - x1)


def actuator_rhs(m: float, x1, x2, x3, x4, u1, u2):
    """Right-hand side of eq. 10: (x1', x2', x3', x4')."""
    return x2, spring_force(x1, x3, x4) / m, u1, u2


#: Most RK4 sub-steps one step of a fixed-step plant integrator takes (VSA_MAX_SUBSTEPS in
#: C): the one limit of every Python stepper, through :func:`substep_count`.
MAX_SUBSTEPS = 1e8


def substep_count(h: float, max_step: float) -> int:
    """Number of equal RK4 sub-steps that advance a step h: ceil(h / max_step), at least 1.

    -1 means refused: ``max_step`` is not > 0, h is not >= 0 (NaN included), or h needs
    more than :data:`MAX_SUBSTEPS` sub-steps (a count no step can afford; in C the limit
    also keeps the conversion of h / max_step to ``long`` defined).  The rule of every
    fixed-step plant integrator here (:func:`actuator_step`,
    ``plant_equations.power_law_step``), as ``vsa_substep_count`` is in C
    (``fmu_src/native/vsa_equations.h``, the same operations in the same order).
    """
    if not (max_step > 0.0 and h >= 0.0 and h / max_step <= MAX_SUBSTEPS):
        return -1
    n = int(h / max_step)
    if n * max_step < h:
        n += 1
    return max(n, 1)


def actuator_step(m: float, x1, x2, x3, x4, u1, u2, h: float, max_step: float):
    """Advance eq. 10 by h with u held: :func:`substep_count` equal classical RK4 sub-steps.

    Returns (x1, x2, x3, x4, elapsed).  The integration stops early after the
    first sub-step that leaves the valid set x4 > 0 (Remark 1), so ``elapsed``
    is h on success and otherwise the time at which the stiffness was found
    <= 0.  This is the integrator inside the ``VsaActuator`` FMUs' ``do_step``.
    A step :func:`substep_count` refuses (``max_step`` not > 0, or more than
    :data:`MAX_SUBSTEPS` sub-steps) returns the state untouched with ``elapsed = -1``.
    """
    n = substep_count(h, max_step)
    if n < 0:
        return x1, x2, x3, x4, -1.0  # as the C twin: refused, state untouched
    dt = h / n
    for k in range(n):
        a1, a2, a3, a4 = actuator_rhs(m, x1, x2, x3, x4, u1, u2)
        b1, b2, b3, b4 = actuator_rhs(m, x1 + 0.5 * dt * a1, x2 + 0.5 * dt * a2,
                                      x3 + 0.5 * dt * a3, x4 + 0.5 * dt * a4, u1, u2)
        c1, c2, c3, c4 = actuator_rhs(m, x1 + 0.5 * dt * b1, x2 + 0.5 * dt * b2,
                                      x3 + 0.5 * dt * b3, x4 + 0.5 * dt * b4, u1, u2)
        d1, d2, d3, d4 = actuator_rhs(m, x1 + dt * c1, x2 + dt * c2, x3 + dt * c3,
                                      x4 + dt * c4, u1, u2)
        x1 = x1 + dt / 6.0 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
        x2 = x2 + dt / 6.0 * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
        x3 = x3 + dt / 6.0 * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
        x4 = x4 + dt / 6.0 * (a4 + 2.0 * b4 + 2.0 * c4 + d4)
        if not x4 > 0.0:
            return x1, x2, x3, x4, (k + 1) * dt
    return x1, x2, x3, x4, h


# --- manifold and nominal control, Section 4 --------------------------------

def manifold_residual(m: float, c: Coefficients, x1, x2, x3, x4):
    """Force error h(x) = x4 (x3 - x1)/m - phi(x1, x2); zero on the manifold (eq. 12)."""
    return spring_force(x1, x3, x4) / m - phi(c, x1, x2)


def drift_derivative(m: float, c: Coefficients, x1, x2, x3, x4):
    """Lie derivative of h along the drift,
    L_f h = (-x4/m - d phi/d x1) x2 - d phi/d x2 x4 (x3 - x1)/m.

    The second term is the velocity's own rate x2' = x4 (x3 - x1)/m through phi's
    dependence on x2; it vanishes for a motion x1'' = phi(x1).
    """
    return ((-x4 / m - dphi(c, x1, x2)) * x2
            - dphi_dx2(c, x1, x2) * spring_force(x1, x3, x4) / m)


def input_map(m: float, x1, x3, x4):
    """Row vector A(x) = [x4/m, (x3 - x1)/m] with dh/dt = L_f h + A u."""
    return x4 / m, (x3 - x1) / m


def nominal_control(m: float, c: Coefficients, w11: float, w12: float, w22: float,
                    lam: float, x1, x2, x3, x4):
    """Minimum-norm control in metric W keeping dh/dt = -lam h (eq. 14, v = 0).

    u = -W^-1 A^T (A W^-1 A^T)^-1 (L_f h + lam h).  With lam = 0 this is the
    paper's law.  Written out for a 2x2 W, the determinant cancels:
    W^-1 A^T ∝ (w22 a1 - w12 a2, w11 a2 - w12 a1).
    """
    a1, a2 = input_map(m, x1, x3, x4)
    drive = (drift_derivative(m, c, x1, x2, x3, x4)
             + lam * manifold_residual(m, c, x1, x2, x3, x4))
    p1 = w22 * a1 - w12 * a2
    p2 = w11 * a2 - w12 * a1
    gain = drive / (a1 * p1 + a2 * p2)
    return -p1 * gain, -p2 * gain


def fixed_stiffness_control(m: float, c: Coefficients, lam: float, x1, x2, x3, x4):
    """The comparison law with u2 = 0: u1 = -m (L_f h + lam h) / x4."""
    drive = (drift_derivative(m, c, x1, x2, x3, x4)
             + lam * manifold_residual(m, c, x1, x2, x3, x4))
    return -m * drive / x4, 0.0 * drive


def control_law(m: float, c: Coefficients, w11: float, w12: float, w22: float, lam: float,
                fixed_stiffness: bool, x1, x2, x3, x4):
    """The embodiment control at x: :func:`nominal_control`, or with ``fixed_stiffness``
    :func:`fixed_stiffness_control`."""
    if fixed_stiffness:
        return fixed_stiffness_control(m, c, lam, x1, x2, x3, x4)
    return nominal_control(m, c, w11, w12, w22, lam, x1, x2, x3, x4)


def held_control(m: float, c: Coefficients, w11: float, w12: float, w22: float, lam: float,
                 fixed_stiffness: bool, hold: float, x1, x2, x3, x4):
    """Control to hold constant for ``hold`` seconds (sampled, zero-order-hold use).

    The law is evaluated at the state predicted half a hold ahead,
    x + hold/2 f(x, u(x)) (one explicit Euler predictor on eq. 10).  Holding
    the law's value at the interval's midpoint makes the hold second-order
    accurate, where holding u(x(t)) is first-order: over the paper's 100 s
    Duffing run at a 1e-3 s hold it brings the cost error from about 1.5 % to
    about 4e-6 (docs/math.md).  ``hold = 0`` gives the plain law u(x).
    """
    u1, u2 = control_law(m, c, w11, w12, w22, lam, fixed_stiffness, x1, x2, x3, x4)
    if hold == 0:
        return u1, u2
    d1, d2, d3, d4 = actuator_rhs(m, x1, x2, x3, x4, u1, u2)
    half = 0.5 * hold
    return control_law(m, c, w11, w12, w22, lam, fixed_stiffness, x1 + half * d1,
                       x2 + half * d2, x3 + half * d3, x4 + half * d4)


def control_norm2(w11: float, w12: float, w22: float, u1, u2):
    """u^T W u, the squared control norm in metric W."""
    return w11 * u1 * u1 + 2.0 * w12 * u1 * u2 + w22 * u2 * u2


def manifold_stiffness(m: float, c: Coefficients, x1, x2, x3):
    """Stiffness that puts x on the manifold: x4° = m phi(x1°, x2°)/(x3° - x1°).

    Division by zero for x3 = x1 is left to the caller, which must reject that
    choice (see :func:`vsa_embody.model.problem.initial_state`).
    """
    return m * phi(c, x1, x2) / (x3 - x1)


def cost_terms(w11: float, w12: float, w22: float, x3_0, x4_0, x3, x4, u1, u2):
    """The three unweighted terms of the integrand of eq. 13.

    ((x3 - x3°)^2, (x4 - x4°)^2, u^T W u): deviation of the equilibrium, of the
    stiffness, and the squared control norm.
    """
    d3 = x3 - x3_0
    d4 = x4 - x4_0
    return d3 * d3, d4 * d4, control_norm2(w11, w12, w22, u1, u2)


def held_cost_integrals(w11: float, w12: float, w22: float, x3_0, x4_0, x3, x4, u1, u2,
                        step: float):
    """The integrals of :func:`cost_terms` over ``step`` seconds from (x3, x4) with u held.

    Under eq. 10 with u held, x3 and x4 are linear in time (x3 + s u1, x4 + s u2), so the
    integrals are exact: int_0^H (d + s u)^2 ds = H (d^2 + H u (d + H u / 3)) for each
    deviation and H u^T W u for the control.  This is the cost of one communication step
    along the controller's prediction of the plant (whose x3 and x4 are these lines),
    second-order accurate against the continuous cost where the left rectangle
    H term(x(t)) is first order.
    """
    d3 = x3 - x3_0
    d4 = x4 - x4_0
    a3 = step * u1
    a4 = step * u2
    return (step * (d3 * d3 + a3 * (d3 + a3 / 3.0)),
            step * (d4 * d4 + a4 * (d4 + a4 / 3.0)),
            step * control_norm2(w11, w12, w22, u1, u2))


def running_cost(weights: Sequence[float], w11: float, w12: float, w22: float,
                 x3_0, x4_0, x3, x4, u1, u2):
    """Integrand of eq. 13 with a weight per term.

    weights = (w_eq, w_k, w_u) multiply the terms of :func:`cost_terms`;
    eq. 13 as printed is (1/2, 1/2, 1/2), the paper's reported numbers (1, 1, 0).
    """
    t3, t4, tu = cost_terms(w11, w12, w22, x3_0, x4_0, x3, x4, u1, u2)
    return weights[0] * t3 + weights[1] * t4 + weights[2] * tu


# --- the manifold parametrised by the stiffness (reduced Problem 1) ---------

def manifold_equilibrium(m: float, c: Coefficients, x1, x2, x4):
    """Equilibrium on the manifold for a given stiffness: x3 = x1 + m phi(x1, x2)/x4.

    Solving h = 0 for x3 instead of x4 holds also where phi = 0, so any
    stiffness history x4(t) > 0 defines a trajectory on the manifold.
    """
    return x1 + m * phi(c, x1, x2) / x4


def manifold_rates(m: float, c: Coefficients, x1, x2, x4, x4_dot):
    """Inputs (u1, u2) = (x3', x4') that keep x on the manifold for a stiffness rate x4'.

    Along the desired motion (x2' = phi):
    u1 = d/dt [x1 + m phi/x4] = x2 (1 + m phi_x1/x4) + m phi_x2 phi/x4 - m phi x4'/x4^2,
    u2 = x4', with phi_x1, phi_x2 the partial derivatives of phi(x1, x2).  They satisfy
    A u + L_f h = 0 identically on the manifold.
    """
    p = phi(c, x1, x2)
    u1 = (x2 * (1.0 + m * dphi(c, x1, x2) / x4) + m * dphi_dx2(c, x1, x2) * p / x4
          - m * p * x4_dot / (x4 * x4))
    return u1, x4_dot


def metric_inner(w11: float, w12: float, w22: float, a1, a2, b1, b2):
    """Inner product a^T W b in the control metric."""
    return w11 * a1 * b1 + w12 * (a1 * b2 + a2 * b1) + w22 * a2 * b2


def null_direction(w11: float, w12: float, w22: float, x1, x3, x4):
    """Unit vector A⊥ spanning the null space of A(x), normalised in W (n^T W n = 1).

    n ∝ (x1 - x3, x4) since A n = [x4 (x1 - x3) + (x3 - x1) x4]/m = 0.  The
    minimum-norm control is W-orthogonal to it, so with u = u_nominal + n v
    the control norm splits as u^T W u = u_nominal^T W u_nominal + v^2.
    """
    n1 = x1 - x3
    n2 = x4 + 0.0 * x1
    scale = metric_inner(w11, w12, w22, n1, n2, n1, n2) ** 0.5
    return n1 / scale, n2 / scale


def null_input(w11: float, w12: float, w22: float, x1, x3, x4, u1, u2):
    """The null-space input v of eq. 14 contained in u: v = n^T W u (n from :func:`null_direction`).

    Valid for any u with A u = -L_f h, because the nominal part is W-orthogonal to n.
    """
    n1, n2 = null_direction(w11, w12, w22, x1, x3, x4)
    return metric_inner(w11, w12, w22, n1, n2, u1, u2)


# --- a periodic null-space input v(t) (the Problem 1 controller) -------------


def fourier_series(period: float, coefficients: Coefficients, t: float) -> float:
    """v(t) = a0 + sum_k a_k cos(k theta) + b_k sin(k theta), theta = 2 pi t / period.

    ``coefficients`` = (a0, a1 ... aK, b1 ... bK), 2K + 1 numbers (the FMUs'
    ``v_a0`` ... ``v_aK``, ``v_b1`` ... ``v_bK``, or FMI 3's ``v_coefficients``).
    cos(k theta), sin(k theta) follow from cos theta, sin theta by the angle-
    addition recurrence, so one evaluation costs two trigonometric calls.  A
    ``period`` that is not > 0 gives v = 0 (no input).  Scalar ``t`` only (the
    one place here that needs ``math``: cos and sin are not arithmetic).
    """
    import math

    if not period > 0.0:
        return 0.0
    k = (len(coefficients) - 1) // 2
    theta = 2.0 * math.pi * t / period
    c1 = math.cos(theta)
    s1 = math.sin(theta)
    ck, sk = c1, s1
    acc = coefficients[0]
    for i in range(1, k + 1):
        acc += coefficients[i] * ck + coefficients[k + i] * sk
        ck, sk = ck * c1 - sk * s1, sk * c1 + ck * s1
    return acc


def desired_step(c: Coefficients, x1: float, x2: float, step: float, substeps: int):
    """The desired motion x1'' = phi(x1, x2) advanced over ``step`` by ``substeps`` RK4
    sub-steps: (x1, x2) there."""
    dt = step / substeps
    half = 0.5 * dt
    for _ in range(substeps):
        a1 = phi(c, x1, x2)
        p2 = x2 + half * a1
        a2 = phi(c, x1 + half * x2, p2)
        p3 = x2 + half * a2
        a3 = phi(c, x1 + half * p2, p3)
        p4 = x2 + dt * a3
        a4 = phi(c, x1 + dt * p3, p4)
        x1 = x1 + dt / 6.0 * (x2 + 2.0 * p2 + 2.0 * p3 + p4)
        x2 = x2 + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    return x1, x2


def motion_lag(c: Coefficients, period: float, x1d: float, x2d: float, x1, x2):
    """How far (x1, x2) lags behind the desired motion's state (x1d, x2d) [s].

    The deviation projected on the orbit's tangent (x2d, phi(x1d, x2d)) in the metric
    (x1, x2 / omega), omega = 2 pi / ``period``, divided by the tangent's length: the time
    shift delta with x(t) = x_d(t - delta) to first order.  v at the motion's phase is
    v(t - delta).  0 where the tangent vanishes (at an equilibrium) or ``period`` is not
    > 0.
    """
    import math

    if not period > 0.0:
        return 0.0
    ad = phi(c, x1d, x2d)
    omega = 2.0 * math.pi / period
    omega2 = omega * omega
    norm2 = x2d * x2d + ad * ad / omega2
    if not norm2 > 0.0:
        return 0.0
    return -((x1 - x1d) * x2d + (x2 - x2d) * ad / omega2) / norm2


def control_with_null_input(m: float, c: Coefficients, w11: float, w12: float, w22: float,
                            lam: float, fixed_stiffness: bool, v: float, x1, x2, x3, x4):
    """The law of eq. 14 with a null-space input: u = u0(x) + n(x) v.

    u0 is :func:`control_law`, n the W-unit :func:`null_direction`.  With
    ``fixed_stiffness`` (u2 = 0) A u = -L_f h fixes u1, there is no null space
    and v is ignored; v = 0 gives :func:`control_law` exactly.
    """
    u1, u2 = control_law(m, c, w11, w12, w22, lam, fixed_stiffness, x1, x2, x3, x4)
    if fixed_stiffness or v == 0.0:
        return u1, u2
    n1, n2 = null_direction(w11, w12, w22, x1, x3, x4)
    return u1 + n1 * v, u2 + n2 * v


def held_control_with_null_input(m: float, c: Coefficients, w11: float, w12: float,
                                 w22: float, lam: float, fixed_stiffness: bool, hold: float,
                                 v_now: float, v_mid: float, x1, x2, x3, x4):
    """:func:`held_control` with a null-space input: the law u0 + n v at the state
    predicted half a hold ahead with v there (``v_mid`` = v(t + hold/2)), the predictor
    using ``v_now`` = v(t).  ``hold = 0`` gives :func:`control_with_null_input` at v_now.
    """
    u1, u2 = control_with_null_input(m, c, w11, w12, w22, lam, fixed_stiffness, v_now,
                                     x1, x2, x3, x4)
    if hold == 0:
        return u1, u2
    d1, d2, d3, d4 = actuator_rhs(m, x1, x2, x3, x4, u1, u2)
    half = 0.5 * hold
    return control_with_null_input(m, c, w11, w12, w22, lam, fixed_stiffness, v_mid,
                                   x1 + half * d1, x2 + half * d2, x3 + half * d3,
                                   x4 + half * d4)
