/*
 * vsa_equations.c - the equations of the method (see vsa_equations.h).
 *
 * Each function mirrors the Python function of the same name in
 * vsa_embody/equations.py statement by statement; keep them in step.
 */
#include "vsa_equations.h"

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

double vsa_phi(const double *c, int n, double x1) {
    double acc = 0.0 * x1;
    int i;
    for (i = n - 1; i >= 0; i--) acc = acc * x1 + c[i];
    return acc;
}

double vsa_dphi(const double *c, int n, double x1) {
    double acc = 0.0 * x1;
    int i;
    for (i = n - 1; i > 0; i--) acc = acc * x1 + (double)i * c[i];
    return acc;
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

double vsa_manifold_residual(double m, const double *c, int n, double x1, double x3, double x4) {
    return vsa_spring_force(x1, x3, x4) / m - vsa_phi(c, n, x1);
}

double vsa_drift_derivative(double m, const double *c, int n, double x1, double x2, double x4) {
    return (-x4 / m - vsa_dphi(c, n, x1)) * x2;
}

void vsa_input_map(double m, double x1, double x3, double x4, double a[2]) {
    a[0] = x4 / m;
    a[1] = (x3 - x1) / m;
}

void vsa_nominal_control(double m, const double *c, int n, double w11, double w12, double w22,
                         double lam, double x1, double x2, double x3, double x4, double u[2]) {
    /* Written out for a 2x2 W the determinant cancels:
     * W^-1 A^T is proportional to (w22 a1 - w12 a2, w11 a2 - w12 a1). */
    double a[2], drive, p1, p2, gain;
    vsa_input_map(m, x1, x3, x4, a);
    drive = vsa_drift_derivative(m, c, n, x1, x2, x4)
            + lam * vsa_manifold_residual(m, c, n, x1, x3, x4);
    p1 = w22 * a[0] - w12 * a[1];
    p2 = w11 * a[1] - w12 * a[0];
    gain = drive / (a[0] * p1 + a[1] * p2);
    u[0] = -p1 * gain;
    u[1] = -p2 * gain;
}

void vsa_fixed_stiffness_control(double m, const double *c, int n, double lam, double x1,
                                 double x2, double x3, double x4, double u[2]) {
    double drive = vsa_drift_derivative(m, c, n, x1, x2, x4)
                   + lam * vsa_manifold_residual(m, c, n, x1, x3, x4);
    u[0] = -m * drive / x4;
    u[1] = 0.0 * drive;
}

double vsa_control_norm2(double w11, double w12, double w22, double u1, double u2) {
    return w11 * u1 * u1 + 2.0 * w12 * u1 * u2 + w22 * u2 * u2;
}

double vsa_manifold_stiffness(double m, const double *c, int n, double x1, double x3) {
    return m * vsa_phi(c, n, x1) / (x3 - x1);
}

void vsa_cost_terms(double w11, double w12, double w22, double x3_0, double x4_0, double x3,
                    double x4, double u1, double u2, double terms[3]) {
    double d3 = x3 - x3_0;
    double d4 = x4 - x4_0;
    terms[0] = d3 * d3;
    terms[1] = d4 * d4;
    terms[2] = vsa_control_norm2(w11, w12, w22, u1, u2);
}

double vsa_running_cost(const double weights[3], double w11, double w12, double w22,
                        double x3_0, double x4_0, double x3, double x4, double u1, double u2) {
    double t[3];
    vsa_cost_terms(w11, w12, w22, x3_0, x4_0, x3, x4, u1, u2, t);
    return weights[0] * t[0] + weights[1] * t[1] + weights[2] * t[2];
}
