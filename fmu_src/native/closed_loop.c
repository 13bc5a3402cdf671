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

#ifndef NY_MAX  /* joints_loop.c includes this file with a larger state */
#define NY_MAX 7                              /* largest state: x1..x4 and three integrals */
#endif
#define NY_LOOP 7                             /* the closed loop's state */
#define N_STAGES DOP853_N_STAGES              /* 12 */
#define N_STAGES_EXTENDED DOP853_N_STAGES_EXTENDED /* 16: + f_new + 3 dense-output stages */
#define SAFETY 0.9
#define MIN_FACTOR 0.2
#define MAX_FACTOR 10.0
#define ERROR_EXPONENT (-1.0 / 8.0)           /* -1 / (error estimator order 7 + 1) */

/* The integrator's functions take the system's dimension n <= NY_MAX and right-hand side f
 * as arguments and are inlined into each system's entry point, so the compiler sees both as
 * constants there: the closed loop runs as fast as a loop written for its 7 states alone. */
#if defined(__GNUC__)
#define ODE_INLINE static inline __attribute__((always_inline))
#elif defined(_MSC_VER)
#define ODE_INLINE static __forceinline
#else
#define ODE_INLINE static inline
#endif

/* An autonomous system y' = f(y): each system embeds it as its first member, so f
 * receives its own system; nfev counts the evaluations. */
typedef struct ode ode;
typedef void (*ode_fn)(ode *s, const double *y, double *dy);
struct ode {
    long nfev;
};

ODE_INLINE void ode_rhs(ode *s, ode_fn f, const double *y, double *dy) {
    f(s, y, dy);
    s->nfev++;
}

typedef double stages[N_STAGES_EXTENDED][NY_MAX];
typedef double dense_poly[DOP853_INTERPOLATOR_POWER][NY_MAX];

/* RMS norm of v / scale (scipy's common.norm). */
ODE_INLINE double rms_scaled(int n, const double *v, const double *scale) {
    double s = 0.0;
    int i;
    for (i = 0; i < n; i++) s += (v[i] / scale[i]) * (v[i] / scale[i]);
    return sqrt(s) / sqrt((double)n);
}

/* scipy.integrate._ivp.common.select_initial_step for order 7, max_step = inf. */
ODE_INLINE double initial_step(ode *s, int n, ode_fn f, const double *y0, const double *f0,
                              double t_bound, double rtol, double atol) {
    double scale[NY_MAX], y1[NY_MAX] = {0.0}, f1[NY_MAX], df[NY_MAX], d0, d1, d2, h0, h1;
    int i;
    double interval = fabs(t_bound);
    for (i = 0; i < n; i++) scale[i] = atol + fabs(y0[i]) * rtol;
    d0 = rms_scaled(n, y0, scale);
    d1 = rms_scaled(n, f0, scale);
    h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    if (h0 > interval) h0 = interval;
    for (i = 0; i < n; i++) y1[i] = y0[i] + h0 * f0[i];
    ode_rhs(s, f, y1, f1);
    for (i = 0; i < n; i++) df[i] = f1[i] - f0[i];
    d2 = rms_scaled(n, df, scale) / h0;
    if (d1 <= 1e-15 && d2 <= 1e-15) {
        h1 = fmax(1e-6, h0 * 1e-3);
    } else {
        h1 = pow(0.01 / fmax(d1, d2), 1.0 / 8.0);
    }
    return fmin(fmin(100.0 * h0, h1), interval);
}

/* out[i] = sum_{j<m} K[j][i] coef[j], in the order of j; the tableau's many zero
 * coefficients are skipped (they add exact zeros). */
ODE_INLINE void combine(int n, stages K, const double *coef, int m, double *out) {
    int i, j;
    for (i = 0; i < n; i++) out[i] = 0.0;
    for (j = 0; j < m; j++) {
        double a = coef[j];
        if (a == 0.0) continue;
        for (i = 0; i < n; i++) out[i] += K[j][i] * a;
    }
}

/* One DOP853 step of size h from y with K[0] = f(y): K[1..11] the stages,
 * y_new, and K[12] = f(y_new). */
ODE_INLINE void rk_step(ode *s, int n, ode_fn f, const double *y, double h, stages K,
                       double *y_new) {
    double ys[NY_MAX], dy[NY_MAX];
    int st, i;
    for (st = 1; st < N_STAGES; st++) {
        combine(n, K, DOP853_A[st], st, dy);
        for (i = 0; i < n; i++) ys[i] = y[i] + dy[i] * h;
        ode_rhs(s, f, ys, K[st]);
    }
    combine(n, K, DOP853_B, N_STAGES, dy);
    for (i = 0; i < n; i++) y_new[i] = y[i] + h * dy[i];
    ode_rhs(s, f, y_new, K[N_STAGES]);
}

/* DOP853._estimate_error_norm: the 5th-order estimate damped by the 3rd-order one. */
ODE_INLINE double error_norm(int n, stages K, double h, const double *scale) {
    double e5[NY_MAX], e3[NY_MAX], e5n = 0.0, e3n = 0.0;
    int i;
    combine(n, K, DOP853_E5, N_STAGES + 1, e5);
    combine(n, K, DOP853_E3, N_STAGES + 1, e3);
    for (i = 0; i < n; i++) {
        double a = e5[i] / scale[i], b = e3[i] / scale[i];
        e5n += a * a;
        e3n += b * b;
    }
    if (e5n == 0.0 && e3n == 0.0) return 0.0;
    return fabs(h) * e5n / sqrt((e5n + 0.01 * e3n) * (double)n);
}

/* Dense output of the accepted step (t_old, y_old) -> (t_old + h, y): F[0..6]
 * (DOP853._dense_output_impl), three more stages into K[13..15]. */
static void dense_coefficients(ode *s, int n, ode_fn f, const double *y_old, const double *y,
                               double h, stages K, dense_poly F) {
    double ys[NY_MAX], dy[NY_MAX];
    int st, i, r;
    for (st = N_STAGES + 1; st < N_STAGES_EXTENDED; st++) {
        combine(n, K, DOP853_A[st], st, dy);
        for (i = 0; i < n; i++) ys[i] = y_old[i] + dy[i] * h;
        ode_rhs(s, f, ys, K[st]);
    }
    for (i = 0; i < n; i++) {
        double delta = y[i] - y_old[i];
        F[0][i] = delta;
        F[1][i] = h * K[0][i] - delta;
        F[2][i] = 2.0 * delta - h * (K[N_STAGES][i] + K[0][i]);
    }
    for (r = 0; r < 4; r++) {
        combine(n, K, DOP853_D[r], N_STAGES_EXTENDED, dy);
        for (i = 0; i < n; i++) F[3 + r][i] = h * dy[i];
    }
}

/* Dop853DenseOutput._call_impl at x = (t - t_old) / h, component i. */
static double dense_value(dense_poly F, const double *y_old, double x, int i) {
    double v = 0.0;
    int k;
    for (k = 0; k < DOP853_INTERPOLATOR_POWER; k++) {
        v += F[DOP853_INTERPOLATOR_POWER - 1 - k][i];
        v *= (k % 2 == 0) ? x : 1.0 - x;
    }
    return v + y_old[i];
}

/* Time in [t_old, t_old + h] where the dense x4 crosses 0 (bisection to 4 eps). */
static double stiffness_root(dense_poly F, const double *y_old, double t_old, double h) {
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

/* Called after every accepted step t_old -> t_new = t_old + h (y_old -> y_new, stages K,
 * K[0] = f(y_old)); returns VSA_LOOP_OK to go on, or the status that ends the run. */
typedef int (*step_hook)(ode *s, void *data, double t_old, double t_new, double h,
                         const double *y_old, const double *y_new, stages K);

/* What the integrator reached: the time and state it stopped at, and its counters. */
typedef struct {
    double t;
    long nsteps, nrejected;
} ode_progress;

/* Integrates s from (0, y) to T (y becomes the state at pr->t) by DOP853 with the step
 * control of solve_ivp (RungeKutta._step_impl); after each accepted step ``hook`` may end
 * the run.  Returns VSA_LOOP_OK, a failure status, or the hook's status (y then holds the
 * state before that step). */
ODE_INLINE int dop853_solve(ode *s, int n, ode_fn f, double *y, double T, double rtol,
                            double atol, long max_steps, step_hook hook, void *data,
                            ode_progress *pr) {
    stages K;
    double y_new[NY_MAX], scale[NY_MAX], h_abs, h = 0.0, t_new = 0.0, err, factor;
    int i, accepted, rejected;

    pr->t = 0.0;
    pr->nsteps = pr->nrejected = 0;
    ode_rhs(s, f, y, K[0]);
    if (!all_finite(K[0], n)) return VSA_LOOP_NONFINITE;
    h_abs = initial_step(s, n, f, y, K[0], T, rtol, atol);

    while (pr->t < T) {
        double t = pr->t;
        double min_step = 10.0 * fabs(nextafter(t, INFINITY) - t);
        int status;
        if (pr->nsteps >= max_steps) return VSA_LOOP_STEP_CAP;
        if (h_abs < min_step) h_abs = min_step;
        accepted = rejected = 0;
        while (!accepted) {
            if (h_abs < min_step) return VSA_LOOP_STEP_TOO_SMALL;
            t_new = t + h_abs;
            if (t_new > T) t_new = T;
            h = t_new - t;
            h_abs = fabs(h);
            rk_step(s, n, f, y, h, K, y_new);
            if (!all_finite(y_new, n) || !all_finite(K[N_STAGES], n)) return VSA_LOOP_NONFINITE;
            for (i = 0; i < n; i++) scale[i] = atol + fmax(fabs(y[i]), fabs(y_new[i])) * rtol;
            err = error_norm(n, K, h, scale);
            if (err < 1.0) {
                factor = (err == 0.0) ? MAX_FACTOR
                                      : fmin(MAX_FACTOR, SAFETY * pow(err, ERROR_EXPONENT));
                if (rejected) factor = fmin(1.0, factor);
                h_abs *= factor;
                accepted = 1;
            } else {
                h_abs *= fmax(MIN_FACTOR, SAFETY * pow(err, ERROR_EXPONENT));
                rejected = 1;
                pr->nrejected++;
            }
        }
        pr->nsteps++;
        status = hook ? hook(s, data, t, t_new, h, y, y_new, K) : VSA_LOOP_OK;
        if (status != VSA_LOOP_OK) return status;
        pr->t = t_new;
        memcpy(y, y_new, (size_t)n * sizeof *y);
        memcpy(K[0], K[N_STAGES], sizeof K[0]);
    }
    return VSA_LOOP_OK;
}

/* ---- the closed loop ---------------------------------------------------------------- */

typedef struct {
    ode base;  /* first member: the integrator's view */
    const vsa_loop_problem *p;
    double x3_0, x4_0;
    double t_event, y_event[NY_LOOP];  /* where the stiffness reached zero */
} loop_ctx;

/* d/dt of (x1, x2, x3, x4, I_eq, I_k, I_u): eq. 10 under the law, and the cost terms
 * (vsa_closed_loop_rhs, no external force). */
static void loop_rhs(ode *s, const double *y, double *dy) {
    const loop_ctx *ctx = (const loop_ctx *)s;
    const vsa_loop_problem *p = ctx->p;
    vsa_closed_loop_rhs(p->mass, p->coefficients, p->n_coefficients, p->w11, p->w12, p->w22,
                        p->lambda, p->fixed_stiffness, ctx->x3_0, ctx->x4_0, 0.0, y, dy);
}

/* The terminal event of the reference: x4 from >= 0 to <= 0 over the step (direction -1),
 * located on the step's dense output. */
static int stiffness_event(ode *s, void *data, double t_old, double t_new, double h,
                           const double *y_old, const double *y_new, stages K) {
    loop_ctx *ctx = (loop_ctx *)s;
    dense_poly F;
    double x;
    int i;
    (void)data;
    (void)t_new;
    if (!(y_old[3] >= 0.0 && y_new[3] <= 0.0)) return VSA_LOOP_OK;
    dense_coefficients(s, NY_LOOP, loop_rhs, y_old, y_new, h, K, F);
    ctx->t_event = stiffness_root(F, y_old, t_old, h);
    x = (ctx->t_event - t_old) / h;
    for (i = 0; i < NY_LOOP; i++) ctx->y_event[i] = dense_value(F, y_old, x, i);
    return VSA_LOOP_STIFFNESS_ZERO;
}

static void finish(const vsa_loop_problem *p, const double y[NY_LOOP], double t, int status,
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

long vsa_motion_result_size(void) { return (long)sizeof(vsa_motion_result); }

int vsa_closed_loop(const vsa_loop_problem *p, double x3_0, double x4_0,
                    vsa_loop_result *out) {
    double y[NY_MAX];
    loop_ctx ctx;
    ode_progress pr;
    int status;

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
    ctx.base.nfev = 0;
    ctx.p = p;
    ctx.x3_0 = x3_0;
    ctx.x4_0 = x4_0;
    status = dop853_solve(&ctx.base, NY_LOOP, loop_rhs, y, p->horizon, p->rtol, p->atol, p->max_steps,
                          stiffness_event, NULL, &pr);
    if (status == VSA_LOOP_STIFFNESS_ZERO)
        finish(p, ctx.y_event, ctx.t_event, status, out);
    else
        finish(p, y, pr.t, status, out);
    out->nfev = ctx.base.nfev;
    out->nsteps = pr.nsteps;
    out->nrejected = pr.nrejected;
    return out->status;
}

long vsa_closed_loop_batch(const vsa_loop_problem *p, long n, const double *x3_0,
                           const double *x4_0, vsa_loop_result *out) {
    long i, ok = 0;
    for (i = 0; i < n; i++)
        if (vsa_closed_loop(p, x3_0[i], x4_0[i], &out[i]) == VSA_LOOP_OK) ok++;
    return ok;
}

/* ---- the desired motion alone -------------------------------------------------------- */

typedef struct {
    ode base;  /* first member: the integrator's view */
    const vsa_loop_problem *p;
    int n;               /* 2, or 3 with the integral of x1 */
    const double *t_eval;
    long n_eval, next;   /* next: the first t_eval not yet sampled */
    double *samples;     /* n_eval rows of n values */
} motion_ctx;

/* d/dt of (x1, x2[, I]): x1'' = phi(x1), and I' = x1 when the time integral is asked for. */
static void motion_rhs(ode *s, const double *y, double *dy) {
    const vsa_loop_problem *p = ((const motion_ctx *)s)->p;
    dy[0] = y[1];
    dy[1] = vsa_phi(p->coefficients, p->n_coefficients, y[0]);
    if (((const motion_ctx *)s)->n == 3) dy[2] = y[0];
}

/* solve_ivp's t_eval: the points t_old < t <= t_new of this step (the first step also
 * takes t = 0) from the step's dense output. */
static int sample_step(ode *s, void *data, double t_old, double t_new, double h,
                       const double *y_old, const double *y_new, stages K) {
    motion_ctx *ctx = (motion_ctx *)s;
    dense_poly F;
    int i, have_dense = 0;
    (void)data;
    while (ctx->next < ctx->n_eval && ctx->t_eval[ctx->next] <= t_new) {
        double *row = ctx->samples + ctx->next * ctx->n;
        if (!have_dense) {
            dense_coefficients(s, ctx->n, motion_rhs, y_old, y_new, h, K, F);
            have_dense = 1;
        }
        for (i = 0; i < ctx->n; i++)
            row[i] = dense_value(F, y_old, (ctx->t_eval[ctx->next] - t_old) / h, i);
        ctx->next++;
    }
    return VSA_LOOP_OK;
}

int vsa_desired_motion(const vsa_loop_problem *p, int with_integral, long n_eval,
                       const double *t_eval, double *samples, vsa_motion_result *out) {
    double y[NY_MAX];
    motion_ctx ctx;
    ode_progress pr;
    long i;
    int n = with_integral ? 3 : 2;

    memset(out, 0, sizeof *out);
    y[0] = p->x1_0;
    y[1] = p->x2_0;
    y[2] = 0.0;
    out->status = VSA_LOOP_BAD_INPUT;
    if (!problem_ok(p) || n_eval < 0 || (n_eval > 0 && (!t_eval || !samples))) return out->status;
    for (i = 0; i < n_eval; i++)
        if (!(t_eval[i] >= 0.0 && t_eval[i] <= p->horizon) ||
            (i > 0 && !(t_eval[i] >= t_eval[i - 1])))
            return out->status;
    ctx.n = n;
    ctx.base.nfev = 0;
    ctx.p = p;
    ctx.t_eval = t_eval;
    ctx.n_eval = n_eval;
    ctx.next = 0;
    ctx.samples = samples;
    out->status = dop853_solve(&ctx.base, n, motion_rhs, y, p->horizon, p->rtol, p->atol, p->max_steps,
                               n_eval > 0 ? sample_step : NULL, NULL, &pr);
    for (i = 0; i < n; i++) out->y_end[i] = y[i];
    out->t_end = pr.t;
    out->nfev = ctx.base.nfev;
    out->nsteps = pr.nsteps;
    out->nrejected = pr.nrejected;
    out->n_samples = ctx.next;
    return out->status;
}
