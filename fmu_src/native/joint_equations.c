/*
 * joint_equations.c - the equations of n joints (see joint_equations.h).
 *
 * Each function mirrors the Python function of the same name in
 * vsa_embody/model/joint_equations.py statement by statement; keep them in step.
 */
#include "joint_equations.h"

#include "vsa_equations.h"

#define JMAX VSA_JOINTS_MAX

void vsa_joints_solve_spd(int n, const double *A, int stride, const double *b, double *x) {
    double a[JMAX * 2][JMAX * 2], r[JMAX * 2], f, s;
    int i, j, k;
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) a[i][j] = A[i * stride + j];
        r[i] = b[i];
    }
    for (k = 0; k < n - 1; k++)
        for (i = k + 1; i < n; i++) {
            f = a[i][k] / a[k][k];
            for (j = k + 1; j < n; j++) a[i][j] = a[i][j] - f * a[k][j];
            r[i] = r[i] - f * r[k];
        }
    for (i = n - 1; i >= 0; i--) {
        s = r[i];
        for (j = i + 1; j < n; j++) s = s - a[i][j] * x[j];
        x[i] = s / a[i][i];
    }
}

void vsa_joints_metric_inverse(vsa_joints_model *m) {
    int n2 = 2 * m->n, i, j;
    double e[2 * JMAX], col[2 * JMAX];
    if (n2 == 2) {
        m->Q[0][0] = m->W[1][1];
        m->Q[0][1] = -m->W[0][1];
        m->Q[1][0] = -m->W[1][0];
        m->Q[1][1] = m->W[0][0];
        return;
    }
    for (j = 0; j < n2; j++) {
        for (i = 0; i < n2; i++) e[i] = (i == j) ? 1.0 : 0.0;
        vsa_joints_solve_spd(n2, &m->W[0][0], 2 * JMAX, e, col);
        for (i = 0; i < n2; i++) m->Q[i][j] = col[i];
    }
}

void vsa_joints_phi(const vsa_joints_model *m, const double *x1, double *out) {
    int i, j;
    for (i = 0; i < m->n; i++) {
        double acc = vsa_phi(m->c[i], m->nc[i], 1, x1[i], 0.0);
        for (j = 0; j < m->n; j++)
            if (m->K[i][j] != 0.0) acc = acc + m->K[i][j] * x1[j];
        out[i] = acc;
    }
}

void vsa_joints_dphi(const vsa_joints_model *m, const double *x1, double *out) {
    int i, j;
    for (i = 0; i < m->n; i++)
        for (j = 0; j < m->n; j++) {
            double d = (i == j) ? vsa_dphi(m->c[i], m->nc[i], 1, x1[i], 0.0) : 0.0 * x1[j];
            if (m->K[i][j] != 0.0) d = d + m->K[i][j];
            out[i * m->n + j] = d;
        }
}

void vsa_joints_accelerations(const vsa_joints_model *m, const double *x1, const double *x3,
                              const double *x4, double *out) {
    double tau[JMAX];
    int i;
    for (i = 0; i < m->n; i++) tau[i] = vsa_spring_force(x1[i], x3[i], x4[i]);
    vsa_joints_solve_spd(m->n, &m->M[0][0], JMAX, tau, out);
}

void vsa_joints_manifold_residual(const vsa_joints_model *m, const double *x1,
                                  const double *x3, const double *x4, double *out) {
    double acc[JMAX], p[JMAX];
    int i;
    vsa_joints_accelerations(m, x1, x3, x4, acc);
    vsa_joints_phi(m, x1, p);
    for (i = 0; i < m->n; i++) out[i] = acc[i] - p[i];
}

void vsa_joints_input_map(const vsa_joints_model *m, const double *x1, const double *x3,
                          const double *x4, double *A) {
    int n = m->n, i, j, v;
    double rhs[JMAX], col[JMAX];
    for (j = 0; j < n; j++)
        for (v = 0; v < 2; v++) {
            double value = (v == 0) ? x4[j] : x3[j] - x1[j];
            for (i = 0; i < n; i++) rhs[i] = (i == j) ? value : 0.0 * x1[j];
            vsa_joints_solve_spd(n, &m->M[0][0], JMAX, rhs, col);
            for (i = 0; i < n; i++) A[i * 2 * n + 2 * j + v] = col[i];
        }
}

void vsa_joints_nominal_control(const vsa_joints_model *m, const double *x1, const double *x2,
                                const double *x3, const double *x4, double *u) {
    int n = m->n, n2 = 2 * n, i, j, k;
    double A[JMAX * 2 * JMAX], D[JMAX * JMAX], h[JMAX], drive[JMAX] = {0.0}, g[JMAX];
    double P[2 * JMAX][JMAX], G[JMAX * JMAX] = {0.0};
    vsa_joints_input_map(m, x1, x3, x4, A);
    vsa_joints_dphi(m, x1, D);
    vsa_joints_manifold_residual(m, x1, x3, x4, h);
    for (i = 0; i < n; i++) {
        double lf = (-A[i * n2 + 0] - D[i * n + 0]) * x2[0];
        for (j = 1; j < n; j++) lf = lf + (-A[i * n2 + 2 * j] - D[i * n + j]) * x2[j];
        drive[i] = lf + m->lambda * h[i];
    }
    for (k = 0; k < n2; k++)
        for (i = 0; i < n; i++) {
            double s = m->Q[k][0] * A[i * n2 + 0];
            for (j = 1; j < n2; j++) s = s + m->Q[k][j] * A[i * n2 + j];
            P[k][i] = s;
        }
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            double s = A[i * n2 + 0] * P[0][j];
            for (k = 1; k < n2; k++) s = s + A[i * n2 + k] * P[k][j];
            G[i * n + j] = s;
        }
    vsa_joints_solve_spd(n, G, n, drive, g);
    for (k = 0; k < n2; k++) {
        double s = P[k][0] * g[0];
        for (j = 1; j < n; j++) s = s + P[k][j] * g[j];
        u[k] = -s;
    }
}

double vsa_joints_control_norm2(const vsa_joints_model *m, const double *u) {
    int n2 = 2 * m->n, k, l;
    double acc = 0.0;
    int first = 1;
    for (k = 0; k < n2; k++) {
        double t = m->W[k][k] * u[k] * u[k];
        acc = first ? t : acc + t;
        first = 0;
        for (l = k + 1; l < n2; l++) acc = acc + 2.0 * m->W[k][l] * u[k] * u[l];
    }
    return acc;
}

void vsa_joints_manifold_stiffness(const vsa_joints_model *m, const double *x1,
                                   const double *x3, double *x4) {
    double p[JMAX];
    int i, j;
    vsa_joints_phi(m, x1, p);
    for (i = 0; i < m->n; i++) {
        double s = m->M[i][0] * p[0];
        for (j = 1; j < m->n; j++) s = s + m->M[i][j] * p[j];
        x4[i] = s / (x3[i] - x1[i]);
    }
}

void vsa_joints_closed_loop_rhs(const vsa_joints_model *m, const double *x3_0,
                                const double *x4_0, const double *y, double *dy) {
    int n = m->n, i;
    const double *x1 = y, *x2 = y + n, *x3 = y + 2 * n, *x4 = y + 3 * n;
    double u[2 * JMAX], d3, d4, s3, s4;
    vsa_joints_nominal_control(m, x1, x2, x3, x4, u);
    for (i = 0; i < n; i++) dy[i] = x2[i];
    vsa_joints_accelerations(m, x1, x3, x4, dy + n);
    for (i = 0; i < n; i++) {
        dy[2 * n + i] = u[2 * i];
        dy[3 * n + i] = u[2 * i + 1];
    }
    d3 = x3[0] - x3_0[0];
    d4 = x4[0] - x4_0[0];
    s3 = d3 * d3;
    s4 = d4 * d4;
    for (i = 1; i < n; i++) {
        d3 = x3[i] - x3_0[i];
        d4 = x4[i] - x4_0[i];
        s3 = s3 + d3 * d3;
        s4 = s4 + d4 * d4;
    }
    dy[4 * n] = s3;
    dy[4 * n + 1] = s4;
    dy[4 * n + 2] = vsa_joints_control_norm2(m, u);
}
