/*
 * vsa_equations.h - the equations of the method in C, once, shared by both
 * native FMUs.  A one-file C twin of vsa_embody/model/equations.py: same functions
 * (prefixed vsa_), same formulas, same order of floating-point operations, so
 * the results agree with the Python ones to the last bit or so (tested by
 * tests/native/test_native_equations.py).  docs/math.md states the
 * equations and their signs.
 *
 * Notation (paper, eq. 10): state x = (x1, x2, x3, x4) = (r, r', r-bar, k),
 * output inertia m > 0, inputs u = (u1, u2) = (d r-bar/dt, dk/dt).  The desired
 * motion is x1'' = phi(x1, x2), phi = sum_{i<n, j<nv} c[i nv + j] x1^i x2^j: c is the
 * table of the coefficients of x1^i x2^j, n rows of nv entries (nv = 1: a polynomial
 * in x1 alone, c[i] of x1^i, the paper's case).  The control metric W is symmetric
 * positive definite, given by (w11, w12, w22).
 * Vector results are written to caller-provided arrays.
 */
#ifndef VSA_EQUATIONS_H
#define VSA_EQUATIONS_H

#include "vsa_api.h"

/* --- desired motion --- */

/* phi(x1) = -omega^2 x1: c = (0, -omega^2). */
VSA_API void vsa_harmonic_coefficients(double omega, double c[2]);
/* Undamped Duffing, eq. 15: phi = gamma - beta x1 - alpha x1^3, c = (gamma, -beta, 0, -alpha). */
VSA_API void vsa_duffing_coefficients(double alpha, double beta, double gamma, double c[4]);
/* Van der Pol: phi = mu (1 - x1^2) x2 - omega^2 x1, the 3 x 2 table c[i nv + j] (nv = 2). */
VSA_API void vsa_vanderpol_coefficients(double mu, double omega, double c[6]);
/* Rayleigh: phi = mu (x2 - x2^3 / 3) - omega^2 x1, the 2 x 4 table c[i nv + j] (nv = 4). */
VSA_API void vsa_rayleigh_coefficients(double mu, double omega, double c[8]);
/* Desired acceleration phi(x1, x2) = sum c[i nv + j] x1^i x2^j (Horner's scheme in x1 over
 * the rows, each row in x2). */
VSA_API double vsa_phi(const double *c, int n, int nv, double x1, double x2);
/* Partial derivative d phi / d x1 = sum i c[i nv + j] x1^(i-1) x2^j. */
VSA_API double vsa_dphi(const double *c, int n, int nv, double x1, double x2);
/* Partial derivative d phi / d x2 = sum j c[i nv + j] x1^i x2^(j-1) (0 for nv = 1). */
VSA_API double vsa_dphi_dx2(const double *c, int n, int nv, double x1, double x2);

/* The table of phi~ = phi(x1, x2) - kappa x2 (x2^2/2 - Phi(x1) - energy), Phi(x1) =
 * sum_i c[i nv] x1^(i+1)/(i+1) the potential of phi's x2-independent part: the restore
 * strategy's desired dynamics (energy shaping).  out has n + 1 rows of nv entries (nv >= 4:
 * the term -kappa/2 x2^3 needs the column x2^3); c's entries, then
 * out[(i+1) nv + 1] += kappa c[i nv]/(i+1) (i ascending), out[1] += kappa energy,
 * out[3] += -kappa/2, as the Python twin. */
VSA_API void vsa_restore_coefficients(const double *c, int n, int nv, double kappa,
                                      double energy, double *out);

/* --- actuator model, eq. 10 --- */

/* Force of the spring on the load, tau = x4 (x3 - x1). */
VSA_API double vsa_spring_force(double x1, double x3, double x4);
/* Right-hand side of eq. 10: dx = (x1', x2', x3', x4'). */
VSA_API void vsa_actuator_rhs(double m, double x1, double x2, double x3, double x4,
                              double u1, double u2, double dx[4]);

/* --- fixed-step RK4 of the plants --- */

/* Most RK4 sub-steps one step of h may take (VsaActuator, EmbodiedActuator, the
 * PhysicalActuator's vsa_power_law_step): more is taken for a mistaken max_step rather
 * than waited for. */
#define VSA_MAX_SUBSTEPS 1.0e8

/* Number n >= 1 of equal RK4 sub-steps of at most max_step covering h, ceil(h / max_step)
 * as n = (long)(h / max_step), plus 1 if n max_step < h; or -1 when max_step is not a
 * number > 0, h not a number >= 0, or h / max_step > VSA_MAX_SUBSTEPS (so h = inf too).
 * A NaN, negative or tiny max_step (e.g. from a restored state) would otherwise make the
 * cast undefined or the loop endless.  Inline so that vsa_physical.c, built without this
 * file's .c, uses it too. */
static inline long vsa_substep_count(double h, double max_step) {
    long n;
    if (!(max_step > 0.0) || !(h >= 0.0) || !(h / max_step <= VSA_MAX_SUBSTEPS)) return -1;
    n = (long)(h / max_step);
    if ((double)n * max_step < h) n += 1;
    return n < 1 ? 1 : n;
}

/* Right-hand side dy = f(y) of an ODE for vsa_rk4_step, with the caller's context (the
 * parameters, the inputs held over the step); 0, or a nonzero status that stops the step. */
typedef int (*VsaRhs)(const void *ctx, const double *y, double *dy);

/* One classical RK4 step of the n states y by dt into out (which may be y), the stages in
 * work (5 n doubles):
 *   k1 = f(y), k2 = f(y + 0.5 dt k1), k3 = f(y + 0.5 dt k2), k4 = f(y + dt k3),
 *   out = y + dt / 6 (k1 + 2 k2 + 2 k3 + k4),
 * each element in exactly this order of operations, the plants' one integrator (VsaActuator,
 * PhysicalActuator, EmbodiedActuator) and the controller's for its desired motion.  Returns 0, or the first nonzero status of rhs with
 * out untouched.  Inline, as vsa_substep_count, so that vsa_physical.c uses it too and the
 * compiler can inline rhs into the stages. */
static inline int vsa_rk4_step(int n, const double *y, double dt, VsaRhs rhs, const void *ctx,
                               double *work, double *out) {
    double *k1 = work, *k2 = work + n, *k3 = work + 2 * n, *k4 = work + 3 * n;
    double *s = work + 4 * n;
    int i, status;
    if ((status = rhs(ctx, y, k1)) != 0) return status;
    for (i = 0; i < n; i++) s[i] = y[i] + 0.5 * dt * k1[i];
    if ((status = rhs(ctx, s, k2)) != 0) return status;
    for (i = 0; i < n; i++) s[i] = y[i] + 0.5 * dt * k2[i];
    if ((status = rhs(ctx, s, k3)) != 0) return status;
    for (i = 0; i < n; i++) s[i] = y[i] + dt * k3[i];
    if ((status = rhs(ctx, s, k4)) != 0) return status;
    for (i = 0; i < n; i++)
        out[i] = y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    return 0;
}

/* Advance eq. 10 by h with u held: vsa_substep_count(h, max_step) equal RK4 sub-steps,
 * x in place.  Stops after the first sub-step with x4 <= 0 (Remark 1); returns the time
 * advanced (h on success), or -1 with x untouched when vsa_substep_count refuses. */
VSA_API double vsa_actuator_step(double m, double u1, double u2, double h, double max_step,
                                 double x[4]);

/* --- manifold and nominal control, Section 4 --- */

/* Force error h(x) = x4 (x3 - x1)/m - phi(x1, x2); zero on the manifold (eq. 12). */
VSA_API double vsa_manifold_residual(double m, const double *c, int n, int nv, double x1,
                                     double x2, double x3, double x4);
/* Lie derivative of h along the drift,
 * L_f h = (-x4/m - d phi/d x1) x2 - d phi/d x2 x4 (x3 - x1)/m. */
VSA_API double vsa_drift_derivative(double m, const double *c, int n, int nv, double x1,
                                    double x2, double x3, double x4);
/* Row vector A(x) = [x4/m, (x3 - x1)/m] with dh/dt = L_f h + A u. */
VSA_API void vsa_input_map(double m, double x1, double x3, double x4, double a[2]);
/* Minimum-norm control in metric W keeping dh/dt = -lam h (eq. 14, v = 0):
 * u = -W^-1 A^T (A W^-1 A^T)^-1 (L_f h + lam h). */
VSA_API void vsa_nominal_control(double m, const double *c, int n, int nv, double w11,
                                 double w12, double w22, double lam, double x1, double x2,
                                 double x3, double x4, double u[2]);
/* The comparison law with u2 = 0: u1 = -m (L_f h + lam h) / x4. */
VSA_API void vsa_fixed_stiffness_control(double m, const double *c, int n, int nv, double lam,
                                         double x1, double x2, double x3, double x4,
                                         double u[2]);
/* The embodiment control at x: nominal, or fixed-stiffness when fixed_stiffness != 0. */
VSA_API void vsa_control_law(double m, const double *c, int n, int nv, double w11, double w12,
                             double w22, double lam, int fixed_stiffness, double x1, double x2,
                             double x3, double x4, double u[2]);
/* Control to hold for `hold` seconds: the law at the state predicted hold/2 ahead,
 * x + hold/2 f(x, u(x)), which makes a zero-order hold second-order accurate;
 * hold = 0 gives the plain law. */
VSA_API void vsa_held_control(double m, const double *c, int n, int nv, double w11, double w12,
                              double w22, double lam, int fixed_stiffness, double hold,
                              double x1, double x2, double x3, double x4, double u[2]);
/* d/dt of the closed loop's seven states y = (x1, x2, x3, x4, I_eq, I_k, I_u): eq. 10
 * under vsa_control_law at y, with an external force on the load added to x2'
 * (m x1'' = x4 (x3 - x1) + force; 0 for the engine), and the three cost integrands
 * vsa_cost_terms about (x3_0, x4_0).  The engine (closed_loop.c) and EmbodiedActuator. */
VSA_API void vsa_closed_loop_rhs(double m, const double *c, int n, int nv, double w11,
                                 double w12, double w22, double lam, int fixed_stiffness,
                                 double x3_0, double x4_0, double force, const double y[7],
                                 double dy[7]);
/* u^T W u, the squared control norm in metric W. */
VSA_API double vsa_control_norm2(double w11, double w12, double w22, double u1, double u2);
/* Stiffness that puts x on the manifold: x4 = m phi(x1, x2)/(x3 - x1) (caller rejects
 * x3 = x1). */
VSA_API double vsa_manifold_stiffness(double m, const double *c, int n, int nv, double x1,
                                      double x2, double x3);

/* --- cost, eq. 13 --- */

/* The three unweighted integrand terms ((x3 - x3o)^2, (x4 - x4o)^2, u^T W u). */
VSA_API void vsa_cost_terms(double w11, double w12, double w22, double x3_0, double x4_0,
                            double x3, double x4, double u1, double u2, double terms[3]);
/* The integrals of vsa_cost_terms over `step` seconds from (x3, x4) with u held: exact,
 * since x3 and x4 are linear in time then, step (d^2 + step u (d + step u / 3)) for each
 * deviation d and step u^T W u for the control (the controller's cost of one step). */
VSA_API void vsa_held_cost_integrals(double w11, double w12, double w22, double x3_0,
                                     double x4_0, double x3, double x4, double u1, double u2,
                                     double step, double integrals[3]);
/* Integrand of eq. 13 with weights (w_eq, w_k, w_u) on the terms above. */
VSA_API double vsa_running_cost(const double weights[3], double w11, double w12, double w22,
                                double x3_0, double x4_0, double x3, double x4, double u1,
                                double u2);

/* --- the manifold parametrised by the stiffness (reduced Problem 1) --- */

/* Equilibrium on the manifold for a given stiffness: x3 = x1 + m phi(x1, x2)/x4. */
VSA_API double vsa_manifold_equilibrium(double m, const double *c, int n, int nv, double x1,
                                        double x2, double x4);
/* Inputs u = (x3', x4') keeping the manifold for a stiffness rate x4' (along x2' = phi). */
VSA_API void vsa_manifold_rates(double m, const double *c, int n, int nv, double x1, double x2,
                                double x4, double x4_dot, double u[2]);
/* Inner product a^T W b in the control metric. */
VSA_API double vsa_metric_inner(double w11, double w12, double w22, double a1, double a2,
                                double b1, double b2);
/* W-unit null direction of A(x): n proportional to (x1 - x3, x4), n^T W n = 1. */
VSA_API void vsa_null_direction(double w11, double w12, double w22, double x1, double x3,
                                double x4, double nvec[2]);
/* The null-space input v = n^T W u contained in u (eq. 14). */
VSA_API double vsa_null_input(double w11, double w12, double w22, double x1, double x3,
                              double x4, double u1, double u2);

/* --- a periodic null-space input v(t) (the Problem 1 controller) --- */

/* v(t) = a0 + sum_{k=1..K} a_k cos(k theta) + b_k sin(k theta), theta = 2 pi t / period,
 * coef = (a0, a1 ... aK, b1 ... bK) (2K + 1 numbers); cos(k theta), sin(k theta) by the
 * angle-addition recurrence from cos theta, sin theta.  0 when period is not > 0. */
VSA_API double vsa_fourier_series(double period, const double *coef, int k, double t);
/* The desired motion x1'' = phi(x1, x2) advanced over step by substeps RK4 sub-steps, in
 * place in xd = (x1, x2) (equations.desired_step). */
VSA_API void vsa_desired_step(const double *c, int n, int nv, double step, long substeps,
                              double xd[2]);
/* How far (x1, x2) lags behind the desired motion's state (x1d, x2d) [s]: the deviation
 * projected on the orbit's tangent (x2d, phi) in the metric (x1, x2 / omega), omega =
 * 2 pi / period, over the tangent's length; 0 at an equilibrium or for period <= 0
 * (equations.motion_lag).  v at the motion's phase is v(t - lag). */
VSA_API double vsa_motion_lag(const double *c, int n, int nv, double period, double x1d,
                              double x2d, double x1, double x2);
/* The law with a null-space input, u = vsa_control_law + n(x) v (n: vsa_null_direction);
 * with fixed_stiffness there is no null space and v is ignored; v = 0 is the law exactly. */
VSA_API void vsa_control_with_null_input(double m, const double *c, int n, int nv, double w11,
                                         double w12, double w22, double lam,
                                         int fixed_stiffness, double v, double x1, double x2,
                                         double x3, double x4, double u[2]);
/* vsa_held_control with a null-space input: the predictor uses v_now = v(t), the law at
 * the predicted mid-hold state v_mid = v(t + hold/2); hold = 0: the law at v_now. */
VSA_API void vsa_held_control_with_null_input(double m, const double *c, int n, int nv, double w11,
                                              double w12, double w22, double lam,
                                              int fixed_stiffness, double hold, double v_now,
                                              double v_mid, double x1, double x2, double x3,
                                              double x4, double u[2]);
/* vsa_closed_loop_rhs with the null-space input v added to the law (EmbodiedActuator). */
VSA_API void vsa_closed_loop_rhs_with_null_input(double m, const double *c, int n, int nv, double w11,
                                                 double w12, double w22, double lam,
                                                 int fixed_stiffness, double v, double x3_0,
                                                 double x4_0, double force, const double y[7],
                                                 double dy[7]);

#endif /* VSA_EQUATIONS_H */
