/*
 * closed_loop.c - the closed loop integrated by DOP853 (see closed_loop.h).
 *
 * The step loop mirrors scipy.integrate._ivp.rk.RungeKutta._step_impl and
 * DOP853._estimate_error_norm statement by statement; the event location
 * mirrors solve_ivp's terminal event (sign change of x4 from >= 0 to <= 0 over
 * an accepted step, root of the dense output on that step).
 */
#include "closed_loop.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "dop853_tableau.h"
#include "vsa_equations.h"

#define NY 7                                  /* x1..x4 and the three cost integrals */
#define N_STAGES DOP853_N_STAGES              /* 12 */
#define N_STAGES_EXTENDED DOP853_N_STAGES_EXTENDED /* 16: + f_new + 3 dense-output stages */
#define SAFETY 0.9
#define MIN_FACTOR 0.2
#define MAX_FACTOR 10.0
#define ERROR_EXPONENT (-1.0 / 8.0)           /* -1 / (error estimator order 7 + 1) */

typedef struct {
    const vsa_loop_problem *p;
    double x3_0, x4_0;
    long nfev;
} loop_ctx;

/* d/dt of (x1, x2, x3, x4, I_eq, I_k, I_u): eq. 10 under the law, and the cost terms
 * (vsa_closed_loop_rhs, no external force); counted in nfev. */
static void loop_rhs(loop_ctx *ctx, const double y[NY], double dy[NY]) {
    const vsa_loop_problem *p = ctx->p;
    vsa_closed_loop_rhs(p->mass, p->coefficients, p->n_coefficients, p->w11, p->w12, p->w22,
                        p->lambda, p->fixed_stiffness, ctx->x3_0, ctx->x4_0, 0.0, y, dy);
    ctx->nfev++;
}

/* RMS norm of v / scale (scipy's common.norm). */
static double rms_scaled(const double v[NY], const double scale[NY]) {
    double s = 0.0;
    int i;
    for (i = 0; i < NY; i++) s += (v[i] / scale[i]) * (v[i] / scale[i]);
    return sqrt(s) / sqrt((double)NY);
}

/* scipy.integrate._ivp.common.select_initial_step for order 7, max_step = inf. */
static double initial_step(loop_ctx *ctx, const double y0[NY], const double f0[NY],
                           double t_bound, double rtol, double atol) {
    double scale[NY], y1[NY], f1[NY], df[NY], d0, d1, d2, h0, h1;
    int i;
    double interval = fabs(t_bound);
    for (i = 0; i < NY; i++) scale[i] = atol + fabs(y0[i]) * rtol;
    d0 = rms_scaled(y0, scale);
    d1 = rms_scaled(f0, scale);
    h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    if (h0 > interval) h0 = interval;
    for (i = 0; i < NY; i++) y1[i] = y0[i] + h0 * f0[i];
    loop_rhs(ctx, y1, f1);
    for (i = 0; i < NY; i++) df[i] = f1[i] - f0[i];
    d2 = rms_scaled(df, scale) / h0;
    if (d1 <= 1e-15 && d2 <= 1e-15) {
        h1 = fmax(1e-6, h0 * 1e-3);
    } else {
        h1 = pow(0.01 / fmax(d1, d2), 1.0 / 8.0);
    }
    return fmin(fmin(100.0 * h0, h1), interval);
}

/* out[i] = sum_{j<n} K[j][i] coef[j], in the order of j; the tableau's many zero
 * coefficients are skipped (they add exact zeros). */
static void combine(double K[N_STAGES_EXTENDED][NY], const double *coef, int n, double out[NY]) {
    int i, j;
    for (i = 0; i < NY; i++) out[i] = 0.0;
    for (j = 0; j < n; j++) {
        double a = coef[j];
        if (a == 0.0) continue;
        for (i = 0; i < NY; i++) out[i] += K[j][i] * a;
    }
}

/* One DOP853 step of size h from (t, y) with K[0] = f(y): K[1..11] the stages,
 * y_new, and K[12] = f(y_new). */
static void rk_step(loop_ctx *ctx, const double y[NY], double h,
                    double K[N_STAGES_EXTENDED][NY], double y_new[NY]) {
    double ys[NY], dy[NY];
    int s, i;
    for (s = 1; s < N_STAGES; s++) {
        combine(K, DOP853_A[s], s, dy);
        for (i = 0; i < NY; i++) ys[i] = y[i] + dy[i] * h;
        loop_rhs(ctx, ys, K[s]);
    }
    combine(K, DOP853_B, N_STAGES, dy);
    for (i = 0; i < NY; i++) y_new[i] = y[i] + h * dy[i];
    loop_rhs(ctx, y_new, K[N_STAGES]);
}

/* DOP853._estimate_error_norm: the 5th-order estimate damped by the 3rd-order one. */
static double error_norm(double K[N_STAGES_EXTENDED][NY], double h, const double scale[NY]) {
    double e5[NY], e3[NY], e5n = 0.0, e3n = 0.0;
    int i;
    combine(K, DOP853_E5, N_STAGES + 1, e5);
    combine(K, DOP853_E3, N_STAGES + 1, e3);
    for (i = 0; i < NY; i++) {
        double a = e5[i] / scale[i], b = e3[i] / scale[i];
        e5n += a * a;
        e3n += b * b;
    }
    if (e5n == 0.0 && e3n == 0.0) return 0.0;
    return fabs(h) * e5n / sqrt((e5n + 0.01 * e3n) * (double)NY);
}

/* Dense output of the accepted step (t_old, y_old) -> (t_old + h, y): F[0..6]
 * (DOP853._dense_output_impl), three more stages into K[13..15]. */
static void dense_coefficients(loop_ctx *ctx, const double y_old[NY], const double y[NY],
                               double h, double K[N_STAGES_EXTENDED][NY],
                               double F[DOP853_INTERPOLATOR_POWER][NY]) {
    double ys[NY], dy[NY];
    int s, i, r;
    for (s = N_STAGES + 1; s < N_STAGES_EXTENDED; s++) {
        combine(K, DOP853_A[s], s, dy);
        for (i = 0; i < NY; i++) ys[i] = y_old[i] + dy[i] * h;
        loop_rhs(ctx, ys, K[s]);
    }
    for (i = 0; i < NY; i++) {
        double delta = y[i] - y_old[i];
        F[0][i] = delta;
        F[1][i] = h * K[0][i] - delta;
        F[2][i] = 2.0 * delta - h * (K[N_STAGES][i] + K[0][i]);
    }
    for (r = 0; r < 4; r++) {
        combine(K, DOP853_D[r], N_STAGES_EXTENDED, dy);
        for (i = 0; i < NY; i++) F[3 + r][i] = h * dy[i];
    }
}

/* Dop853DenseOutput._call_impl at x = (t - t_old) / h, component i. */
static double dense_value(double F[DOP853_INTERPOLATOR_POWER][NY], const double y_old[NY],
                          double x, int i) {
    double v = 0.0;
    int k;
    for (k = 0; k < DOP853_INTERPOLATOR_POWER; k++) {
        v += F[DOP853_INTERPOLATOR_POWER - 1 - k][i];
        v *= (k % 2 == 0) ? x : 1.0 - x;
    }
    return v + y_old[i];
}

/* Time in [t_old, t_old + h] where the dense x4 crosses 0 (bisection to 4 eps). */
static double stiffness_root(double F[DOP853_INTERPOLATOR_POWER][NY], const double y_old[NY],
                             double t_old, double h) {
    double a = 0.0, b = 1.0;
    double ga = dense_value(F, y_old, a, 3);
    int it;
    for (it = 0; it < 200; it++) {
        double mid = 0.5 * (a + b), gm;
        if ((b - a) * fabs(h) <= 4.0 * DBL_EPSILON * fmax(fabs(t_old), fabs(h))) break;
        gm = dense_value(F, y_old, mid, 3);
        if ((ga > 0.0) == (gm > 0.0)) {
            a = mid;
            ga = gm;
        } else {
            b = mid;
        }
    }
    return t_old + b * h;
}

static int all_finite(const double *v, int n) {
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

static int problem_ok(const vsa_loop_problem *p) {
    int i;
    if (!(p->mass > 0.0) || !isfinite(p->mass)) return 0;
    if (p->n_coefficients < 1 || p->n_coefficients > VSA_LOOP_MAX_COEFFICIENTS) return 0;
    if (!all_finite(p->coefficients, p->n_coefficients)) return 0;
    if (!(p->w11 > 0.0) || !(p->w22 > 0.0) || !(p->w11 * p->w22 - p->w12 * p->w12 > 0.0))
        return 0;
    if (!(p->lambda >= 0.0) || !isfinite(p->lambda)) return 0;
    for (i = 0; i < 3; i++)
        if (!(p->weights[i] >= 0.0) || !isfinite(p->weights[i])) return 0;
    if (!isfinite(p->x1_0) || !isfinite(p->x2_0)) return 0;
    if (!(p->horizon > 0.0) || !isfinite(p->horizon)) return 0;
    if (!(p->rtol > 0.0) || !(p->atol > 0.0) || !isfinite(p->rtol) || !isfinite(p->atol))
        return 0;
    return p->max_steps > 0;
}

static void finish(const vsa_loop_problem *p, const double y[NY], double t, int status,
                   vsa_loop_result *out) {
    int i;
    for (i = 0; i < 4; i++) out->x[i] = y[i];
    for (i = 0; i < 3; i++) out->cost_terms[i] = y[4 + i];
    out->J = p->weights[0] * y[4] + p->weights[1] * y[5] + p->weights[2] * y[6];
    out->t_end = t;
    out->status = status;
}

int vsa_loop_abi(long *problem_size, long *result_size) {
    *problem_size = (long)sizeof(vsa_loop_problem);
    *result_size = (long)sizeof(vsa_loop_result);
    return VSA_LOOP_ABI_VERSION;
}

int vsa_closed_loop(const vsa_loop_problem *p, double x3_0, double x4_0,
                    vsa_loop_result *out) {
    double K[N_STAGES_EXTENDED][NY], F[DOP853_INTERPOLATOR_POWER][NY];
    double y[NY], y_new[NY], scale[NY], t = 0.0, T, h_abs, h, t_new, err, factor;
    loop_ctx ctx;
    int i, accepted, rejected;

    memset(out, 0, sizeof *out);
    y[0] = p->x1_0;
    y[1] = p->x2_0;
    y[2] = x3_0;
    y[3] = x4_0;
    y[4] = y[5] = y[6] = 0.0;
    if (!problem_ok(p) || !isfinite(x3_0) || !isfinite(x4_0) || !(x4_0 > 0.0)) {
        finish(p, y, 0.0, VSA_LOOP_BAD_INPUT, out);
        return out->status;
    }
    ctx.p = p;
    ctx.x3_0 = x3_0;
    ctx.x4_0 = x4_0;
    ctx.nfev = 0;
    T = p->horizon;
    loop_rhs(&ctx, y, K[0]);
    if (!all_finite(K[0], NY)) {
        finish(p, y, 0.0, VSA_LOOP_NONFINITE, out);
        out->nfev = ctx.nfev;
        return out->status;
    }
    h_abs = initial_step(&ctx, y, K[0], T, p->rtol, p->atol);

    while (t < T) {
        double min_step = 10.0 * fabs(nextafter(t, INFINITY) - t);
        int status = VSA_LOOP_OK;
        if (out->nsteps >= p->max_steps) {
            status = VSA_LOOP_STEP_CAP;
        } else {
            if (h_abs < min_step) h_abs = min_step;
            accepted = rejected = 0;
            while (!accepted) {
                if (h_abs < min_step) {
                    status = VSA_LOOP_STEP_TOO_SMALL;
                    break;
                }
                t_new = t + h_abs;
                if (t_new > T) t_new = T;
                h = t_new - t;
                h_abs = fabs(h);
                rk_step(&ctx, y, h, K, y_new);
                if (!all_finite(y_new, NY) || !all_finite(K[N_STAGES], NY)) {
                    status = VSA_LOOP_NONFINITE;
                    break;
                }
                for (i = 0; i < NY; i++)
                    scale[i] = p->atol + fmax(fabs(y[i]), fabs(y_new[i])) * p->rtol;
                err = error_norm(K, h, scale);
                if (err < 1.0) {
                    factor = (err == 0.0) ? MAX_FACTOR
                                          : fmin(MAX_FACTOR, SAFETY * pow(err, ERROR_EXPONENT));
                    if (rejected) factor = fmin(1.0, factor);
                    h_abs *= factor;
                    accepted = 1;
                } else {
                    h_abs *= fmax(MIN_FACTOR, SAFETY * pow(err, ERROR_EXPONENT));
                    rejected = 1;
                    out->nrejected++;
                }
            }
        }
        if (status != VSA_LOOP_OK) {
            finish(p, y, t, status, out);
            out->nfev = ctx.nfev;
            return status;
        }
        out->nsteps++;
        if (y[3] >= 0.0 && y_new[3] <= 0.0) { /* terminal event, direction -1 */
            double te, x;
            dense_coefficients(&ctx, y, y_new, h, K, F);
            te = stiffness_root(F, y, t, h);
            x = (te - t) / h;
            for (i = 0; i < NY; i++) y_new[i] = dense_value(F, y, x, i);
            finish(p, y_new, te, VSA_LOOP_STIFFNESS_ZERO, out);
            out->nfev = ctx.nfev;
            return out->status;
        }
        t = t_new;
        memcpy(y, y_new, sizeof y);
        memcpy(K[0], K[N_STAGES], sizeof K[0]);
    }
    finish(p, y, t, VSA_LOOP_OK, out);
    out->nfev = ctx.nfev;
    return out->status;
}

long vsa_closed_loop_batch(const vsa_loop_problem *p, long n, const double *x3_0,
                           const double *x4_0, vsa_loop_result *out) {
    long i, ok = 0;
    for (i = 0; i < n; i++)
        if (vsa_closed_loop(p, x3_0[i], x4_0[i], &out[i]) == VSA_LOOP_OK) ok++;
    return ok;
}
