/*
 * joints_loop.c - n joints integrated by the engine's DOP853 (see joints_loop.h).
 *
 * The integrator is closed_loop.c's, included here with a state of up to
 * 4 VSA_JOINTS_MAX + 3 components (its static functions take the dimension as an
 * argument), so both systems share one step control; this file is compiled into its own
 * library, libvsa_joints_loop, next to the one-joint engine.
 */
#include "joint_equations.h"

#define NY_MAX (4 * VSA_JOINTS_MAX + 3)
#include "closed_loop.c"

#include "joints_loop.h"

typedef struct {
    ode base;  /* first member: the integrator's view */
    vsa_joints_model model;
    double x3_0[VSA_JOINTS_MAX], x4_0[VSA_JOINTS_MAX];
    double floor[VSA_JOINTS_MAX];              /* the stiffness floors */
    int joint;                                 /* which stiffness reached its floor */
    double t_event, y_event[NY_MAX];
} joints_ctx;

static void joints_rhs(ode *s, const double *y, double *dy) {
    const joints_ctx *ctx = (const joints_ctx *)s;
    vsa_joints_closed_loop_rhs(&ctx->model, ctx->x3_0, ctx->x4_0, y, dy);
}

/* The reference's terminal events: some x4_i from >= its floor to <= it over the step;
 * the earliest root on the dense output ends the run. */
static int joints_event(ode *s, void *data, double t_old, double t_new, double h,
                        const double *y_old, const double *y_new, stages K) {
    joints_ctx *ctx = (joints_ctx *)s;
    int n = ctx->model.n, ny = 4 * n + 3, i, k, have = 0;
    dense_poly F;
    double best = t_new, x;
    (void)data;
    for (i = 0; i < n; i++) {
        k = 3 * n + i;
        double level = ctx->floor[i];
        if (!(y_old[k] >= level && y_new[k] <= level)) continue;
        if (!have) dense_coefficients(s, ny, joints_rhs, y_old, y_new, h, K, F);
        x = dense_crossing(F, y_old, t_old, h, k, level);
        if (!have || x < best) {
            best = x;
            ctx->joint = i;
        }
        have = 1;
    }
    if (!have) return VSA_LOOP_OK;
    ctx->t_event = best;
    x = (best - t_old) / h;
    for (i = 0; i < ny; i++) ctx->y_event[i] = dense_value(F, y_old, x, i);
    return VSA_LOOP_STIFFNESS_ZERO;
}

static int spd_ok(int n, const double *A, int stride) {
    /* Cholesky without storing: every pivot > 0 and every entry finite, A symmetric. */
    double L[2 * VSA_JOINTS_MAX][2 * VSA_JOINTS_MAX];
    int i, j, k;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++)
            if (!isfinite(A[i * stride + j]) || A[i * stride + j] != A[j * stride + i]) return 0;
    for (j = 0; j < n; j++) {
        double d = A[j * stride + j];
        for (k = 0; k < j; k++) d -= L[j][k] * L[j][k];
        if (!(d > 0.0)) return 0;
        L[j][j] = sqrt(d);
        for (i = j + 1; i < n; i++) {
            double v = A[i * stride + j];
            for (k = 0; k < j; k++) v -= L[i][k] * L[j][k];
            L[i][j] = v / L[j][j];
        }
    }
    return 1;
}

static int joints_problem_ok(const vsa_joints_problem *p) {
    const vsa_joints_model *m = &p->model;
    int i, j;
    if (m->n < 1 || m->n > VSA_JOINTS_MAX) return 0;
    for (i = 0; i < m->n; i++) {
        if (m->nc[i] < 1 || m->nc[i] > VSA_JOINTS_MAX_COEFFICIENTS) return 0;
        if (!all_finite(m->c[i], m->nc[i]) || !all_finite(m->K[i], m->n)) return 0;
        if (!isfinite(p->x1_0[i]) || !isfinite(p->x2_0[i])) return 0;
        if (!(p->stiffness_floor[i] >= 0.0) || !isfinite(p->stiffness_floor[i])) return 0;
    }
    if (!spd_ok(m->n, &m->M[0][0], VSA_JOINTS_MAX)) return 0;
    if (!spd_ok(2 * m->n, &m->W[0][0], 2 * VSA_JOINTS_MAX)) return 0;
    if (!(m->lambda >= 0.0) || !isfinite(m->lambda)) return 0;
    for (j = 0; j < 3; j++)
        if (!(p->weights[j] >= 0.0) || !isfinite(p->weights[j])) return 0;
    if (!(p->horizon > 0.0) || !isfinite(p->horizon)) return 0;
    if (!(p->rtol > 0.0) || !(p->atol > 0.0) || !isfinite(p->rtol) || !isfinite(p->atol))
        return 0;
    return p->max_steps > 0;
}

static void joints_finish(const vsa_joints_problem *p, const double *y, double t, int status,
                          vsa_joints_result *out) {
    int n = p->model.n, i;
    for (i = 0; i < 4 * n; i++) out->x[i] = y[i];
    for (i = 0; i < 3; i++) out->cost_terms[i] = y[4 * n + i];
    out->J = p->weights[0] * y[4 * n] + p->weights[1] * y[4 * n + 1] +
             p->weights[2] * y[4 * n + 2];
    out->t_end = t;
    out->status = status;
}

int vsa_joints_abi(long *problem_size, long *result_size) {
    *problem_size = (long)sizeof(vsa_joints_problem);
    *result_size = (long)sizeof(vsa_joints_result);
    return VSA_JOINTS_ABI_VERSION;
}

static int joints_run(const vsa_joints_problem *p, joints_ctx *ctx, const double *x3_0,
                      const double *x4_0, vsa_joints_result *out) {
    double y[NY_MAX];
    ode_progress pr;
    int n = p->model.n, i, status;
    memset(out, 0, sizeof *out);
    out->joint = -1;
    for (i = 0; i < n; i++) {
        y[i] = p->x1_0[i];
        y[n + i] = p->x2_0[i];
        y[2 * n + i] = x3_0[i];
        y[3 * n + i] = x4_0[i];
        ctx->x3_0[i] = x3_0[i];
        ctx->x4_0[i] = x4_0[i];
    }
    y[4 * n] = y[4 * n + 1] = y[4 * n + 2] = 0.0;
    for (i = 0; i < n; i++)
        if (!isfinite(x3_0[i]) || !isfinite(x4_0[i]) || !(x4_0[i] > 0.0)) {
            joints_finish(p, y, 0.0, VSA_LOOP_BAD_INPUT, out);
            return out->status;
        }
    ctx->base.nfev = 0;
    ctx->joint = -1;
    for (i = 0; i < n; i++)
        if (!(x4_0[i] > p->stiffness_floor[i])) { /* starts at or below its floor */
            joints_finish(p, y, 0.0, VSA_LOOP_STIFFNESS_ZERO, out);
            out->joint = i;
            return out->status;
        }
    status = dop853_solve(&ctx->base, 4 * n + 3, joints_rhs, y, p->horizon, p->rtol, p->atol,
                          p->max_steps, joints_event, NULL, &pr);
    if (status == VSA_LOOP_STIFFNESS_ZERO) {
        joints_finish(p, ctx->y_event, ctx->t_event, status, out);
        out->joint = ctx->joint;
    } else {
        joints_finish(p, y, pr.t, status, out);
    }
    out->nfev = ctx->base.nfev;
    out->nsteps = pr.nsteps;
    out->nrejected = pr.nrejected;
    return out->status;
}

long vsa_joints_closed_loop_batch(const vsa_joints_problem *p, long count, const double *x3_0,
                                  const double *x4_0, vsa_joints_result *out) {
    joints_ctx ctx;
    long r, ok = 0;
    int n = p->model.n;
    if (!joints_problem_ok(p)) {
        for (r = 0; r < count; r++) {
            memset(&out[r], 0, sizeof out[r]);
            out[r].status = VSA_LOOP_BAD_INPUT;
            out[r].joint = -1;
        }
        return 0;
    }
    ctx.model = p->model;
    for (r = 0; r < n; r++) ctx.floor[r] = p->stiffness_floor[r];
    vsa_joints_metric_inverse(&ctx.model);
    for (r = 0; r < count; r++)
        if (joints_run(p, &ctx, x3_0 + r * n, x4_0 + r * n, &out[r]) == VSA_LOOP_OK) ok++;
    return ok;
}
