/*
 * closed_loop.c - the closed loop integrated by DOP853 (see closed_loop.h).
 *
 * The integrator is dop853.h, whose step loop mirrors
 * scipy.integrate._ivp.rk.RungeKutta._step_impl and DOP853._estimate_error_norm
 * statement by statement; the event location
 * mirrors solve_ivp's terminal event (sign change of x4 from >= 0 to <= 0 over
 * an accepted step, root of the dense output on that step).
 */
#include "closed_loop.h"

#include <math.h>
#include <string.h>

#include "vsa_equations.h"

#ifndef NY_MAX  /* joints_loop.c includes this file with a larger state */
#define NY_MAX 7                              /* largest state: x1..x4 and three integrals */
#endif
#define NY_LOOP 7                             /* the closed loop's state */

#include "dop853.h"

int vsa_loop_problem_ok(const vsa_loop_problem *p) {
    int i;
    if (!(p->mass > 0.0) || !isfinite(p->mass)) return 0;
    if (p->n_coefficients < 1 || p->n_velocity_powers < 1 ||
        p->n_coefficients > VSA_LOOP_MAX_COEFFICIENTS / p->n_velocity_powers)
        return 0;
    if (!all_finite(p->coefficients, p->n_coefficients * p->n_velocity_powers)) return 0;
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
    vsa_closed_loop_rhs(p->mass, p->coefficients, p->n_coefficients, p->n_velocity_powers, p->w11,
                        p->w12, p->w22, p->lambda, p->fixed_stiffness, ctx->x3_0, ctx->x4_0, 0.0, y, dy);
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
    ctx->t_event = dense_crossing(F, y_old, t_old, h, 3, 0.0);  /* x4 reaches 0 */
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
    if (!vsa_loop_problem_ok(p) || !isfinite(x3_0) || !isfinite(x4_0) || !(x4_0 > 0.0)) {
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

long vsa_closed_loop_multi(const vsa_loop_problem *problems, const long *problem_of, long n,
                           const double *x3_0, const double *x4_0, vsa_loop_result *out) {
    long i, ok = 0;
    for (i = 0; i < n; i++)
        if (vsa_closed_loop(&problems[problem_of[i]], x3_0[i], x4_0[i], &out[i]) == VSA_LOOP_OK)
            ok++;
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

/* d/dt of (x1, x2[, I]): x1'' = phi(x1, x2), and I' = x1 when the time integral is asked for. */
static void motion_rhs(ode *s, const double *y, double *dy) {
    const vsa_loop_problem *p = ((const motion_ctx *)s)->p;
    dy[0] = y[1];
    dy[1] = vsa_phi(p->coefficients, p->n_coefficients, p->n_velocity_powers, y[0], y[1]);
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
    if (!vsa_loop_problem_ok(p) || n_eval < 0 || (n_eval > 0 && (!t_eval || !samples))) return out->status;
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
