/*
 * vsa_equations.c - the equations of the method (see vsa_equations.h).
 *
 * Each function mirrors the Python function of the same name in
 * vsa_embody/model/equations.py statement by statement; keep them in step.  Three have no
 * Python twin: vsa_substep_count and vsa_rk4_step (inline in the header), and
 * vsa_closed_loop_rhs, the
 * right-hand side of the C engine and EmbodiedActuator (the Python reference composes
 * the same functions in vsa_embody/simulate/reference.py).
 */
#include "vsa_equations.h"

#include <math.h>

void vsa_harmonic_coefficients(double omega, double c[2]) {
    c[0] = 0.0;
    c[1] = -omega * omega;
}

void vsa_duffing_coefficients(double alpha, double beta, double gamma, double c[4]) {
    c[0] = gamma;
    c[1] = -beta;
    c[2] = 0.0;
    c[3] = -alpha;
}

void vsa_vanderpol_coefficients(double mu, double omega, double c[6]) {
    c[0] = 0.0;
    c[1] = mu;
    c[2] = -omega * omega;
    c[3] = 0.0;
    c[4] = 0.0;
    c[5] = -mu;
}

void vsa_rayleigh_coefficients(double mu, double omega, double c[8]) {
    c[0] = 0.0;
    c[1] = mu;
    c[2] = 0.0;
    c[3] = -mu / 3.0;
    c[4] = -omega * omega;
    c[5] = 0.0;
    c[6] = 0.0;
    c[7] = 0.0;
}

/* Row i of the table, sum_j c[i nv + j] x2^j (Horner's scheme); c[i] itself for nv = 1,
 * as the Python twin's number entry. */
static double phi_row(const double *ci, int nv, double x2) {
    double acc;
    int j;
    if (nv == 1) return ci[0];
    acc = 0.0 * x2;
    for (j = nv - 1; j >= 0; j--) acc = acc * x2 + ci[j];
    return acc;
}

/* d/dx2 of phi_row: sum_j j c[i nv + j] x2^(j-1). */
static double phi_row_dx2(const double *ci, int nv, double x2) {
    double acc = 0.0 * x2;
    int j;
    for (j = nv - 1; j > 0; j--) acc = acc * x2 + (double)j * ci[j];
    return acc;
}

double vsa_phi(const double *c, int n, int nv, double x1, double x2) {
    double acc = 0.0 * x1;
    int i;
    for (i = n - 1; i >= 0; i--) acc = acc * x1 + phi_row(c + i * nv, nv, x2);
    return acc;
}

double vsa_dphi(const double *c, int n, int nv, double x1, double x2) {
    double acc = 0.0 * x1;
    int i;
    for (i = n - 1; i > 0; i--) acc = acc * x1 + (double)i * phi_row(c + i * nv, nv, x2);
    return acc;
}

double vsa_dphi_dx2(const double *c, int n, int nv, double x1, double x2) {
    double acc = 0.0 * x1;
    int i;
    for (i = n - 1; i >= 0; i--) acc = acc * x1 + phi_row_dx2(c + i * nv, nv, x2);
    return acc;
}

void vsa_restore_coefficients(const double *c, int n, int nv, double kappa, double energy,
                              double *out) {
    int i;
    for (i = 0; i < n * nv; i++) out[i] = c[i];
    for (i = n * nv; i < (n + 1) * nv; i++) out[i] = 0.0;
    for (i = 0; i < n; i++) out[(i + 1) * nv + 1] += kappa * c[i * nv] / (double)(i + 1);
    out[1] += kappa * energy;
    out[3] += -0.5 * kappa;
}

double vsa_spring_force(double x1, double x3, double x4) {
    return x4 * (x3 - x1);
}

void vsa_actuator_rhs(double m, double x1, double x2, double x3, double x4, double u1, double u2,
                      double dx[4]) {
    dx[0] = x2;
    dx[1] = vsa_spring_force(x1, x3, x4) / m;
    dx[2] = u1;
    dx[3] = u2;
}

/* The mass and the inputs that eq. 10 holds over a step (vsa_rk4_step's context). */
typedef struct {
    double m, u1, u2;
} ActuatorHeld;

static int actuator_rhs(const void *ctx, const double *x, double *dx) {
    const ActuatorHeld *held = (const ActuatorHeld *)ctx;
    vsa_actuator_rhs(held->m, x[0], x[1], x[2], x[3], held->u1, held->u2, dx);
    return 0;
}

double vsa_actuator_step(double m, double u1, double u2, double h, double max_step,
                         double x[4]) {
    ActuatorHeld held;
    double work[5 * 4], dt;
    long n = vsa_substep_count(h, max_step), s;
    if (n < 0) return -1.0; /* refused, x untouched */
    held.m = m;
    held.u1 = u1;
    held.u2 = u2;
    dt = h / (double)n;
    for (s = 0; s < n; s++) {
        (void)vsa_rk4_step(4, x, dt, actuator_rhs, &held, work, x);
        if (!(x[3] > 0.0)) return (double)(s + 1) * dt;
    }
    return h;
}

double vsa_manifold_residual(double m, const double *c, int n, int nv, double x1, double x2,
                             double x3, double x4) {
    return vsa_spring_force(x1, x3, x4) / m - vsa_phi(c, n, nv, x1, x2);
}

double vsa_drift_derivative(double m, const double *c, int n, int nv, double x1, double x2,
                            double x3, double x4) {
    return (-x4 / m - vsa_dphi(c, n, nv, x1, x2)) * x2
           - vsa_dphi_dx2(c, n, nv, x1, x2) * vsa_spring_force(x1, x3, x4) / m;
}

void vsa_input_map(double m, double x1, double x3, double x4, double a[2]) {
    a[0] = x4 / m;
    a[1] = (x3 - x1) / m;
}

void vsa_nominal_control(double m, const double *c, int n, int nv, double w11, double w12,
                         double w22, double lam, double x1, double x2, double x3, double x4,
                         double u[2]) {
    /* Written out for a 2x2 W the determinant cancels:
     * W^-1 A^T is proportional to (w22 a1 - w12 a2, w11 a2 - w12 a1). */
    double a[2], drive, p1, p2, gain;
    vsa_input_map(m, x1, x3, x4, a);
    drive = vsa_drift_derivative(m, c, n, nv, x1, x2, x3, x4)
            + lam * vsa_manifold_residual(m, c, n, nv, x1, x2, x3, x4);
    p1 = w22 * a[0] - w12 * a[1];
    p2 = w11 * a[1] - w12 * a[0];
    gain = drive / (a[0] * p1 + a[1] * p2);
    u[0] = -p1 * gain;
    u[1] = -p2 * gain;
}

void vsa_fixed_stiffness_control(double m, const double *c, int n, int nv, double lam, double x1,
                                 double x2, double x3, double x4, double u[2]) {
    double drive = vsa_drift_derivative(m, c, n, nv, x1, x2, x3, x4)
                   + lam * vsa_manifold_residual(m, c, n, nv, x1, x2, x3, x4);
    u[0] = -m * drive / x4;
    u[1] = 0.0 * drive;
}

void vsa_control_law(double m, const double *c, int n, int nv, double w11, double w12, double w22,
                     double lam, int fixed_stiffness, double x1, double x2, double x3, double x4,
                     double u[2]) {
    if (fixed_stiffness) {
        vsa_fixed_stiffness_control(m, c, n, nv, lam, x1, x2, x3, x4, u);
    } else {
        vsa_nominal_control(m, c, n, nv, w11, w12, w22, lam, x1, x2, x3, x4, u);
    }
}

void vsa_held_control(double m, const double *c, int n, int nv, double w11, double w12, double w22,
                      double lam, int fixed_stiffness, double hold, double x1, double x2,
                      double x3, double x4, double u[2]) {
    double dx[4], half;
    vsa_control_law(m, c, n, nv, w11, w12, w22, lam, fixed_stiffness, x1, x2, x3, x4, u);
    if (hold == 0.0) return;
    vsa_actuator_rhs(m, x1, x2, x3, x4, u[0], u[1], dx);
    half = 0.5 * hold;
    vsa_control_law(m, c, n, nv, w11, w12, w22, lam, fixed_stiffness, x1 + half * dx[0],
                    x2 + half * dx[1], x3 + half * dx[2], x4 + half * dx[3], u);
}

void vsa_closed_loop_rhs(double m, const double *c, int n, int nv, double w11, double w12,
                         double w22, double lam, int fixed_stiffness, double x3_0, double x4_0,
                         double force, const double y[7], double dy[7]) {
    double u[2];
    vsa_control_law(m, c, n, nv, w11, w12, w22, lam, fixed_stiffness, y[0], y[1], y[2], y[3], u);
    vsa_actuator_rhs(m, y[0], y[1], y[2], y[3], u[0], u[1], dy);
    dy[1] += force / m; /* force = 0 adds an exact 0 */
    vsa_cost_terms(w11, w12, w22, x3_0, x4_0, y[2], y[3], u[0], u[1], dy + 4);
}

double vsa_control_norm2(double w11, double w12, double w22, double u1, double u2) {
    return w11 * u1 * u1 + 2.0 * w12 * u1 * u2 + w22 * u2 * u2;
}

double vsa_manifold_stiffness(double m, const double *c, int n, int nv, double x1, double x2,
                              double x3) {
    return m * vsa_phi(c, n, nv, x1, x2) / (x3 - x1);
}

void vsa_cost_terms(double w11, double w12, double w22, double x3_0, double x4_0, double x3,
                    double x4, double u1, double u2, double terms[3]) {
    double d3 = x3 - x3_0;
    double d4 = x4 - x4_0;
    terms[0] = d3 * d3;
    terms[1] = d4 * d4;
    terms[2] = vsa_control_norm2(w11, w12, w22, u1, u2);
}

void vsa_held_cost_integrals(double w11, double w12, double w22, double x3_0, double x4_0,
                             double x3, double x4, double u1, double u2, double step,
                             double integrals[3]) {
    double d3 = x3 - x3_0;
    double d4 = x4 - x4_0;
    double a3 = step * u1;
    double a4 = step * u2;
    integrals[0] = step * (d3 * d3 + a3 * (d3 + a3 / 3.0));
    integrals[1] = step * (d4 * d4 + a4 * (d4 + a4 / 3.0));
    integrals[2] = step * vsa_control_norm2(w11, w12, w22, u1, u2);
}

double vsa_running_cost(const double weights[3], double w11, double w12, double w22,
                        double x3_0, double x4_0, double x3, double x4, double u1, double u2) {
    double t[3];
    vsa_cost_terms(w11, w12, w22, x3_0, x4_0, x3, x4, u1, u2, t);
    return weights[0] * t[0] + weights[1] * t[1] + weights[2] * t[2];
}

double vsa_manifold_equilibrium(double m, const double *c, int n, int nv, double x1, double x2,
                                double x4) {
    return x1 + m * vsa_phi(c, n, nv, x1, x2) / x4;
}

void vsa_manifold_rates(double m, const double *c, int n, int nv, double x1, double x2,
                        double x4, double x4_dot, double u[2]) {
    double p = vsa_phi(c, n, nv, x1, x2);
    u[0] = x2 * (1.0 + m * vsa_dphi(c, n, nv, x1, x2) / x4)
           + m * vsa_dphi_dx2(c, n, nv, x1, x2) * p / x4 - m * p * x4_dot / (x4 * x4);
    u[1] = x4_dot;
}

double vsa_metric_inner(double w11, double w12, double w22, double a1, double a2, double b1,
                        double b2) {
    return w11 * a1 * b1 + w12 * (a1 * b2 + a2 * b1) + w22 * a2 * b2;
}

void vsa_null_direction(double w11, double w12, double w22, double x1, double x3, double x4,
                        double nvec[2]) {
    double n1 = x1 - x3;
    double n2 = x4;
    double scale = sqrt(vsa_metric_inner(w11, w12, w22, n1, n2, n1, n2));
    nvec[0] = n1 / scale;
    nvec[1] = n2 / scale;
}

double vsa_null_input(double w11, double w12, double w22, double x1, double x3, double x4,
                      double u1, double u2) {
    double nvec[2];
    vsa_null_direction(w11, w12, w22, x1, x3, x4, nvec);
    return vsa_metric_inner(w11, w12, w22, nvec[0], nvec[1], u1, u2);
}

/* pi to the last bit of a double (C99 has no M_PI). */
#define VSA_PI 3.14159265358979323846

double vsa_fourier_series(double period, const double *coef, int k, double t) {
    double theta, c1, s1, ck, sk, next, acc;
    int i;
    if (!(period > 0.0)) return 0.0;
    theta = 2.0 * VSA_PI * t / period;
    c1 = cos(theta);
    s1 = sin(theta);
    ck = c1;
    sk = s1;
    acc = coef[0];
    for (i = 1; i <= k; i++) {
        acc += coef[i] * ck + coef[k + i] * sk;
        next = ck * c1 - sk * s1;
        sk = sk * c1 + ck * s1;
        ck = next;
    }
    return acc;
}

/* The desired motion x1'' = phi(x1, x2) (vsa_rk4_step's context: the coefficient table). */
typedef struct {
    const double *c;
    int n, nv;
} DesiredMotion;

static int desired_rhs(const void *ctx, const double *x, double *dx) {
    const DesiredMotion *motion = (const DesiredMotion *)ctx;
    dx[0] = x[1];
    dx[1] = vsa_phi(motion->c, motion->n, motion->nv, x[0], x[1]);
    return 0;
}

void vsa_desired_step(const double *c, int n, int nv, double step, long substeps,
                      double xd[2]) {
    DesiredMotion motion;
    double work[5 * 2], dt = step / (double)substeps;
    long i;
    motion.c = c;
    motion.n = n;
    motion.nv = nv;
    for (i = 0; i < substeps; i++) (void)vsa_rk4_step(2, xd, dt, desired_rhs, &motion, work, xd);
}

double vsa_motion_lag(const double *c, int n, int nv, double period, double x1d, double x2d,
                      double x1, double x2) {
    double ad, omega2, norm2;
    if (!(period > 0.0)) return 0.0;
    ad = vsa_phi(c, n, nv, x1d, x2d);
    omega2 = (2.0 * VSA_PI / period) * (2.0 * VSA_PI / period);
    norm2 = x2d * x2d + ad * ad / omega2;
    if (!(norm2 > 0.0)) return 0.0;
    return -((x1 - x1d) * x2d + (x2 - x2d) * ad / omega2) / norm2;
}

void vsa_control_with_null_input(double m, const double *c, int n, int nv, double w11, double w12,
                                 double w22, double lam, int fixed_stiffness, double v,
                                 double x1, double x2, double x3, double x4, double u[2]) {
    double nvec[2];
    vsa_control_law(m, c, n, nv, w11, w12, w22, lam, fixed_stiffness, x1, x2, x3, x4, u);
    if (fixed_stiffness || v == 0.0) return;
    vsa_null_direction(w11, w12, w22, x1, x3, x4, nvec);
    u[0] = u[0] + nvec[0] * v;
    u[1] = u[1] + nvec[1] * v;
}

void vsa_held_control_with_null_input(double m, const double *c, int n, int nv, double w11,
                                      double w12, double w22, double lam, int fixed_stiffness,
                                      double hold, double v_now, double v_mid, double x1,
                                      double x2, double x3, double x4, double u[2]) {
    double dx[4], half;
    vsa_control_with_null_input(m, c, n, nv, w11, w12, w22, lam, fixed_stiffness, v_now, x1, x2,
                                x3, x4, u);
    if (hold == 0.0) return;
    vsa_actuator_rhs(m, x1, x2, x3, x4, u[0], u[1], dx);
    half = 0.5 * hold;
    vsa_control_with_null_input(m, c, n, nv, w11, w12, w22, lam, fixed_stiffness, v_mid,
                                x1 + half * dx[0], x2 + half * dx[1], x3 + half * dx[2],
                                x4 + half * dx[3], u);
}

void vsa_closed_loop_rhs_with_null_input(double m, const double *c, int n, int nv, double w11,
                                         double w12, double w22, double lam,
                                         int fixed_stiffness, double v, double x3_0,
                                         double x4_0, double force, const double y[7],
                                         double dy[7]) {
    double u[2];
    vsa_control_with_null_input(m, c, n, nv, w11, w12, w22, lam, fixed_stiffness, v, y[0], y[1],
                                y[2], y[3], u);
    vsa_actuator_rhs(m, y[0], y[1], y[2], y[3], u[0], u[1], dy);
    dy[1] += force / m; /* force = 0 adds an exact 0 */
    vsa_cost_terms(w11, w12, w22, x3_0, x4_0, y[2], y[3], u[0], u[1], dy + 4);
}
