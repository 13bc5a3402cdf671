/*
 * joint_equations.h - the equations of n joints, each a VSA, in C: the twin of
 * vsa_embody/model/joint_equations.py (same functions prefixed vsa_joints_, same
 * formulas, same order of floating-point operations; tested against it by
 * tests/native/test_native_joint_equations.py).  docs/math.md, "n joints".
 *
 * Joint i has x1[i], x2[i], x3[i] = r-bar_i, x4[i] = k_i; M x1'' = diag(x4)(x3 - x1) with
 * the SPD n x n mass matrix M; phi_i(x) = p_i(x_i) + sum_j K_ij x_j; u = (r-bar_1', k_1',
 * r-bar_2', ...) with the 2n x 2n metric W.  Matrices are row-major n x n (M, K) or
 * 2n x 2n (W, Q) arrays of doubles; the polynomial of joint i is c + i * VSA_JOINTS_MAX_COEFFICIENTS
 * with nc[i] coefficients.
 */
#ifndef VSA_JOINT_EQUATIONS_H
#define VSA_JOINT_EQUATIONS_H

#include "vsa_api.h"

/* Most joints, and most polynomial coefficients per joint. */
#define VSA_JOINTS_MAX 8
#define VSA_JOINTS_MAX_COEFFICIENTS 16

/* The motion and the actuator: everything the law needs but the state. */
typedef struct {
    int n;                                                   /* joints, 1..VSA_JOINTS_MAX */
    int nc[VSA_JOINTS_MAX];                                  /* coefficients of p_i */
    double c[VSA_JOINTS_MAX][VSA_JOINTS_MAX_COEFFICIENTS];   /* p_i(x) = sum c[i][k] x^k */
    double K[VSA_JOINTS_MAX][VSA_JOINTS_MAX];                /* linear coupling of phi */
    double M[VSA_JOINTS_MAX][VSA_JOINTS_MAX];                /* mass matrix, SPD */
    double W[2 * VSA_JOINTS_MAX][2 * VSA_JOINTS_MAX];        /* metric, SPD */
    double Q[2 * VSA_JOINTS_MAX][2 * VSA_JOINTS_MAX];        /* a positive multiple of W^-1 */
    double lambda;                                           /* stabilisation [1/s], >= 0 */
} vsa_joints_model;

/* x with A x = b for an SPD n x n A (row stride `stride`), Gaussian elimination without
 * pivoting; A and b are copied, not changed. */
VSA_API void vsa_joints_solve_spd(int n, const double *A, int stride, const double *b,
                                  double *x);
/* Q: for a 2 x 2 W its adjugate, else W^-1 by solving for each column of the identity. */
VSA_API void vsa_joints_metric_inverse(vsa_joints_model *m);
/* phi(x1), n values. */
VSA_API void vsa_joints_phi(const vsa_joints_model *m, const double *x1, double *out);
/* dphi/dx1, n x n row-major. */
VSA_API void vsa_joints_dphi(const vsa_joints_model *m, const double *x1, double *out);
/* x1'' = M^-1 diag(x4)(x3 - x1). */
VSA_API void vsa_joints_accelerations(const vsa_joints_model *m, const double *x1,
                                      const double *x3, const double *x4, double *out);
/* h = M^-1 diag(x4)(x3 - x1) - phi(x1). */
VSA_API void vsa_joints_manifold_residual(const vsa_joints_model *m, const double *x1,
                                          const double *x3, const double *x4, double *out);
/* A = M^-1 B, n x 2n row-major (row stride 2n). */
VSA_API void vsa_joints_input_map(const vsa_joints_model *m, const double *x1,
                                  const double *x3, const double *x4, double *A);
/* Minimum-norm u (2n values): u = -Q A^T (A Q A^T)^-1 (L_f h + lambda h). */
VSA_API void vsa_joints_nominal_control(const vsa_joints_model *m, const double *x1,
                                        const double *x2, const double *x3, const double *x4,
                                        double *u);
/* u^T W u. */
VSA_API double vsa_joints_control_norm2(const vsa_joints_model *m, const double *u);
/* x4_i = (M phi(x1))_i / (x3_i - x1_i). */
VSA_API void vsa_joints_manifold_stiffness(const vsa_joints_model *m, const double *x1,
                                           const double *x3, double *x4);
/* d/dt of the 4n + 3 states (x1, x2, x3, x4, I_eq, I_k, I_u) under the law. */
VSA_API void vsa_joints_closed_loop_rhs(const vsa_joints_model *m, const double *x3_0,
                                        const double *x4_0, const double *y, double *dy);

#endif /* VSA_JOINT_EQUATIONS_H */
