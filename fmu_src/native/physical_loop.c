/*
 * physical_loop.c - the physical closed loop integrated by DOP853 (see physical_loop.h).
 *
 * The right-hand side is simulate_physical's (vsa_embody/simulate/physical.py), term by
 * term, from the C twins: vsa_physical.c for the plant, vsa_equations.c for the law and
 * the cost integrands.
 */
#include "physical_loop.h"

#include <math.h>
#include <string.h>

#include "vsa_equations.h"

/* the loop's 13 states, and a piece's target stiffness x4* (vsa_physical_piece) */
#define NY_MAX (VSA_PHYSICAL_N_STATES + 1)

#include "dop853.h"

#define NZ VSA_PHYSICAL_N_STATES

typedef struct {
    ode base;  /* first member: the integrator's view */
    const vsa_physical_problem *p;
    double x3_0, x4_0;
    const double *t_eval;
    long n_eval, next;   /* next: the first t_eval not yet sampled */
    double *samples;     /* n_eval rows of NZ values */
} physical_ctx;

/* d/dt of the 13 states: the plant under the law at (r, v, r-bar(q), k(q)), the two motor
 * work integrands and the three cost integrands.  Outside the plant's domain (q2 <= q1 or
 * k_d <= 0) it flags the evaluation (ode.domain) and returns NaN rates. */
static void physical_rhs(ode *s, const double *z, double *dz) {
    const physical_ctx *ctx = (const physical_ctx *)s;
    const vsa_loop_problem *lp = &ctx->p->loop;
    const VsaPlantParams *pp = &ctx->p->plant;
    double coords[2], u[2], tau[2];
    const double qdot[2] = {z[4], z[5]};
    int i, status = vsa_law_S(pp->law, pp->a, pp->p, z[2], z[3], coords);
    if (status == VSA_PLANT_OK) {
        vsa_control_law(lp->mass, lp->coefficients, lp->n_coefficients, lp->n_velocity_powers,
                        lp->w11, lp->w12, lp->w22, lp->lambda, lp->fixed_stiffness, z[0], z[1],
                        coords[0], coords[1], u);
        status = vsa_power_law_rhs(pp, z, u[0], u[1], dz, tau);
    }
    if (status != VSA_PLANT_OK) {
        s->domain = 1;
        for (i = 0; i < NZ; i++) dz[i] = NAN;
        return;
    }
    vsa_motor_work_rates(tau, qdot, dz + VSA_PLANT_N_STATES);
    vsa_cost_terms(lp->w11, lp->w12, lp->w22, ctx->x3_0, ctx->x4_0, coords[0], coords[1], u[0],
                   u[1], dz + VSA_PLANT_N_STATES + VSA_PLANT_N_WORK);
}

/* solve_ivp's t_eval: the points t_old < t <= t_new of this step (the first step also
 * takes t = 0) from the step's dense output. */
static int sample_step(ode *s, void *data, double t_old, double t_new, double h,
                       const double *y_old, const double *y_new, stages K) {
    physical_ctx *ctx = (physical_ctx *)s;
    dense_poly F;
    int i, have_dense = 0;
    (void)data;
    while (ctx->next < ctx->n_eval && ctx->t_eval[ctx->next] <= t_new) {
        double *row = ctx->samples + ctx->next * NZ;
        if (!have_dense) {
            dense_coefficients(s, NZ, physical_rhs, y_old, y_new, h, K, F);
            have_dense = 1;
        }
        for (i = 0; i < NZ; i++)
            row[i] = dense_value(F, y_old, (ctx->t_eval[ctx->next] - t_old) / h, i);
        ctx->next++;
    }
    return VSA_LOOP_OK;
}

static int plant_ok(const vsa_physical_problem *p) {
    const VsaPlantParams *pp = &p->plant;
    int i;
    if (!(pp->mass == p->loop.mass)) return 0;
    if (!(pp->a > 0.0) || !isfinite(pp->a) || !isfinite(pp->p)) return 0;
    if (pp->law == VSA_LAW_POWER ? !(pp->p > 1.0) : (pp->law != VSA_LAW_SINH || !(pp->p > 0.0)))
        return 0;
    for (i = 0; i < 2; i++) {
        if (!(pp->inertia[i] > 0.0) || !isfinite(pp->inertia[i])) return 0;
        if (!(pp->kp[i] > 0.0) || !isfinite(pp->kp[i])) return 0;
        if (!(pp->kd[i] >= 0.0) || !isfinite(pp->kd[i])) return 0;
    }
    return 1;
}

/* Fill out from a finished integration: the plant state, motor work, cost terms and J of
 * z, the integrator's counts, and the status (a step that became too small after the
 * plant left its domain is the stiffness reaching zero); returns the status. */
static int finish(const vsa_loop_problem *lp, const ode *base, const ode_progress *pr,
                  const double *z, int status, vsa_physical_result *out) {
    int i;
    if (status == VSA_LOOP_STEP_TOO_SMALL && base->domain_seen)
        status = VSA_LOOP_STIFFNESS_ZERO;
    for (i = 0; i < VSA_PLANT_N_STATES; i++) out->y[i] = z[i];
    out->motor_work[0] = z[8];
    out->motor_work[1] = z[9];
    for (i = 0; i < 3; i++) out->cost_terms[i] = z[10 + i];
    out->J = lp->weights[0] * z[10] + lp->weights[1] * z[11] + lp->weights[2] * z[12];
    out->t_end = pr->t;
    out->nfev = base->nfev;
    out->nsteps = pr->nsteps;
    out->nrejected = pr->nrejected;
    out->status = status;
    return status;
}

int vsa_physical_abi(long *problem_size, long *result_size) {
    *problem_size = (long)sizeof(vsa_physical_problem);
    *result_size = (long)sizeof(vsa_physical_result);
    return VSA_PHYSICAL_ABI_VERSION;
}

int vsa_physical_loop(const vsa_physical_problem *p, double x3_0, double x4_0, long n_eval,
                      const double *t_eval, double *samples, vsa_physical_result *out) {
    const vsa_loop_problem *lp = &p->loop;
    double z[NY_MAX], u0[2];
    physical_ctx ctx;
    ode_progress pr;
    long i;
    int status;

    memset(out, 0, sizeof *out);
    out->status = VSA_LOOP_BAD_INPUT;
    if (!vsa_loop_problem_ok(lp) || !plant_ok(p) || !isfinite(x3_0) || !(x4_0 > 0.0) ||
        !isfinite(x4_0) || n_eval < 0 || (n_eval > 0 && (!t_eval || !samples)))
        return out->status;
    for (i = 0; i < n_eval; i++)
        if (!(t_eval[i] >= 0.0 && t_eval[i] <= lp->horizon) ||
            (i > 0 && !(t_eval[i] >= t_eval[i - 1])))
            return out->status;
    vsa_control_law(lp->mass, lp->coefficients, lp->n_coefficients, lp->n_velocity_powers,
                    lp->w11, lp->w12, lp->w22, lp->lambda, lp->fixed_stiffness, lp->x1_0,
                    lp->x2_0, x3_0, x4_0, u0);
    if (!isfinite(u0[0]) || !isfinite(u0[1]) ||
        vsa_power_law_initial_state(&p->plant, lp->x1_0, lp->x2_0, x3_0, x4_0, u0[0], u0[1], z)
            != VSA_PLANT_OK)
        return out->status;
    for (i = VSA_PLANT_N_STATES; i < NZ; i++) z[i] = 0.0;
    ctx.base.nfev = 0;
    ctx.p = p;
    ctx.x3_0 = x3_0;
    ctx.x4_0 = x4_0;
    ctx.t_eval = t_eval;
    ctx.n_eval = n_eval;
    ctx.next = 0;
    ctx.samples = samples;
    status = dop853_solve(&ctx.base, NZ, physical_rhs, z, lp->horizon, lp->rtol, lp->atol,
                          lp->max_steps, n_eval > 0 ? sample_step : NULL, NULL, &pr);
    out->n_samples = ctx.next;
    return finish(lp, &ctx.base, &pr, z, status, out);
}

long vsa_physical_loop_batch(long n, const vsa_physical_problem *p, const double *x3_0,
                             const double *x4_0, vsa_physical_result *out) {
    long i, ok = 0;
    for (i = 0; i < n; i++)
        if (vsa_physical_loop(&p[i], x3_0[i], x4_0[i], 0, NULL, NULL, &out[i]) == VSA_LOOP_OK)
            ok++;
    return ok;
}

/* A piece's context: the run's, and the force and the tracking rate of the stiffness. */
typedef struct {
    physical_ctx run;  /* first member */
    double force, track_rate;
} piece_ctx;

/* d/dt of a piece's 14 states: physical_rhs's 13 under the law (+ n v when tracking x4*),
 * the force on the load, and x4*'. */
static void piece_rhs(ode *s, const double *z, double *dz) {
    const piece_ctx *pc = (const piece_ctx *)s;
    const vsa_loop_problem *lp = &pc->run.p->loop;
    const VsaPlantParams *pp = &pc->run.p->plant;
    double coords[2], u[2], tau[2], star_rate = 0.0;
    const double qdot[2] = {z[4], z[5]};
    int i, status = vsa_S(pp->a, pp->p, z[2], z[3], coords);
    if (status == VSA_PLANT_OK) {
        vsa_control_law(lp->mass, lp->coefficients, lp->n_coefficients, lp->n_velocity_powers,
                        lp->w11, lp->w12, lp->w22, lp->lambda, lp->fixed_stiffness, z[0], z[1],
                        coords[0], coords[1], u);
        if (pc->track_rate > 0.0) {
            double x3s, us[2], nvec[2], v;
            x3s = vsa_manifold_equilibrium(lp->mass, lp->coefficients, lp->n_coefficients,
                                           lp->n_velocity_powers, z[0], z[1], z[13]);
            vsa_nominal_control(lp->mass, lp->coefficients, lp->n_coefficients,
                                lp->n_velocity_powers, lp->w11, lp->w12, lp->w22, 0.0, z[0],
                                z[1], x3s, z[13], us);
            star_rate = us[1];
            vsa_null_direction(lp->w11, lp->w12, lp->w22, z[0], coords[0], coords[1], nvec);
            v = (star_rate - u[1] - pc->track_rate * (coords[1] - z[13])) / nvec[1];
            u[0] = u[0] + nvec[0] * v;
            u[1] = u[1] + nvec[1] * v;
        }
        status = vsa_power_law_rhs(pp, z, u[0], u[1], dz, tau);
    }
    if (status != VSA_PLANT_OK) {
        s->domain = 1;
        for (i = 0; i <= NZ; i++) dz[i] = NAN;
        return;
    }
    dz[1] += pc->force / lp->mass;
    vsa_motor_work_rates(tau, qdot, dz + VSA_PLANT_N_STATES);
    vsa_cost_terms(lp->w11, lp->w12, lp->w22, pc->run.x3_0, pc->run.x4_0, coords[0], coords[1],
                   u[0], u[1], dz + VSA_PLANT_N_STATES + VSA_PLANT_N_WORK);
    dz[NZ] = star_rate;
}

int vsa_physical_piece(const vsa_physical_problem *p, double x3_ref, double x4_ref,
                       double force, double duration, double track_rate, double *z,
                       vsa_physical_result *out) {
    const vsa_loop_problem *lp = &p->loop;
    piece_ctx ctx;
    ode_progress pr;
    int status;

    memset(out, 0, sizeof *out);
    out->status = VSA_LOOP_BAD_INPUT;
    if (!vsa_loop_problem_ok(lp) || !plant_ok(p) || !isfinite(x3_ref) || !isfinite(x4_ref) ||
        !isfinite(force) || !(duration >= 0.0) || !isfinite(duration) ||
        !(track_rate >= 0.0) || !isfinite(track_rate) || !z || !all_finite(z, NZ + 1))
        return out->status;
    memset(&ctx, 0, sizeof ctx);
    memset(&pr, 0, sizeof pr);
    ctx.run.p = p;
    ctx.run.x3_0 = x3_ref;
    ctx.run.x4_0 = x4_ref;
    ctx.force = force;
    ctx.track_rate = track_rate;
    status = duration > 0.0
        ? dop853_solve(&ctx.run.base, NZ + 1, piece_rhs, z, duration, lp->rtol, lp->atol,
                       lp->max_steps, NULL, NULL, &pr)
        : VSA_LOOP_OK;
    return finish(lp, &ctx.run.base, &pr, z, status, out);
}
