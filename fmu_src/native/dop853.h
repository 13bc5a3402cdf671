/*
 * dop853.h - the engine's integrator: Dormand-Prince 8(5,3) with the step-size
 * control of scipy.integrate.solve_ivp(method="DOP853"), its dense output and
 * the root of a component on it (see closed_loop.h for what "the same" means).
 *
 * Header-only, static: each engine file (closed_loop.c, physical_loop.c) defines
 * NY_MAX, its largest state, before including it, and gets its own copy inlined
 * into its entry points, so every system is compiled as if written for its own
 * dimension.
 *
 * A right-hand side that is evaluated outside its system's domain (the physical
 * plant's coordinates undefined) sets ode.domain; the step is then rejected as if
 * its error were infinite, so the integrator approaches the domain's edge by
 * ever shorter steps and ends there with VSA_LOOP_STEP_TOO_SMALL and
 * ode.domain_seen set, at the last time inside the domain.
 */
#ifndef VSA_DOP853_H
#define VSA_DOP853_H

#ifndef NY_MAX
#error "define NY_MAX (the largest state of the file's systems) before including dop853.h"
#endif

#include <float.h>
#include <math.h>
#include <string.h>

#include "closed_loop.h"
#include "dop853_tableau.h"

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
    int domain;      /* set by f: this evaluation was outside the domain */
    int domain_seen; /* a step was rejected for that */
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

/* Time in [t_old, t_old + h] where the dense component k crosses level, by bisection to
 * 4 eps (the component is >= level at t_old and <= level at t_old + h): where a stiffness
 * reaches zero or its floor in the engines' event functions. */
static inline double dense_crossing(dense_poly F, const double *y_old, double t_old,
                                    double h, int k, double level) {
    double a = 0.0, b = 1.0;
    double ga = dense_value(F, y_old, a, k) - level;
    int it;
    for (it = 0; it < 200; it++) {
        double mid = 0.5 * (a + b), gm;
        if ((b - a) * fabs(h) <= 4.0 * DBL_EPSILON * fmax(fabs(t_old), fabs(h))) break;
        gm = dense_value(F, y_old, mid, k) - level;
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
    s->domain = s->domain_seen = 0;
    ode_rhs(s, f, y, K[0]);
    if (s->domain) return VSA_LOOP_BAD_INPUT;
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
            s->domain = 0;
            rk_step(s, n, f, y, h, K, y_new);
            if (s->domain) { /* outside the domain: reject as an infinite error */
                s->domain_seen = 1;
                h_abs *= MIN_FACTOR;
                rejected = 1;
                pr->nrejected++;
                continue;
            }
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

#endif /* VSA_DOP853_H */
