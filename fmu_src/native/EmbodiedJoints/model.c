/*
 * model.c - EmbodiedJoints: n joints, each a VSA, closed by the n-joint minimum-norm
 * embodiment law in one FMU (docs/math.md, "n joints").
 *
 *   M x1'' = diag(x4)(x3 - x1),  u = (r-bar_1', k_1', ...) = law(x; lambda)
 *
 * The desired motion is the coupled Duffing chain phi_i = gamma_i - beta_i x_i
 * - alpha_i x_i^3 + kappa (x_{i-1} - x_i) + kappa (x_{i+1} - x_i) (free ends), as
 * JointsMotion.coupled_duffing builds it.  The law is evaluated inside the integrator at
 * every RK4 stage: do_step(t, h) takes ceil(h / max_step) equal sub-steps of the 4n + 3
 * states (x1, x2, x3, x4 per joint, I_eq, I_k, I_u), whose right-hand side is
 * vsa_joints_closed_loop_rhs, the compiled engine's.  Every formula comes from
 * joint_equations.c; this file only composes them and keeps the variables.
 *
 * n is the FMI 3 structural parameter "joints" (1..VSA_JOINTS_MAX, set in Instantiated
 * or Configuration Mode); setting it puts every array at its start for n: joint 1's
 * start values for each joint, M and W block-diagonal.  The FMI 2 build keeps n at its
 * start (2) and names each element as a scalar (fmu.h, FMU_ELEMENT_STRIDE).
 */
#include <math.h>

#include "fmu.h"
#include "vsa_equations.h"

static const char *const NAMES[N_VARIABLES] = VARIABLE_NAMES_INIT;

/* Every array at its start for n joints (joint 1's starts repeated, M and W block
 * diagonal): for n = START_joints these are the contract's starts, which repeat one
 * joint. */
static void array_starts(ModelData *d, int n) {
    static const double M0[] = START_mass_matrix_INIT, W0[] = START_metric_INIT;
    static const double a0[] = START_alpha_INIT, b0[] = START_beta_INIT;
    static const double g0[] = START_gamma_INIT, p0[] = START_position_start_INIT;
    static const double v0[] = START_velocity_start_INIT, e0[] = START_equilibrium_start_INIT;
    const int w = 2 * START_joints;  /* row length of W0 */
    int i, j, a, b;
    d->law.n = n;
    for (i = 0; i < VSA_JOINTS_MAX; i++) {
        for (j = 0; j < VSA_JOINTS_MAX; j++) d->law.M[i][j] = (i == j && i < n) ? M0[0] : 0.0;
        d->alpha[i] = a0[0];
        d->beta[i] = b0[0];
        d->gamma[i] = g0[0];
        d->position_start[i] = p0[0];
        d->velocity_start[i] = v0[0];
        d->equilibrium_start[i] = e0[0];
    }
    for (i = 0; i < 2 * VSA_JOINTS_MAX; i++)
        for (j = 0; j < 2 * VSA_JOINTS_MAX; j++) d->law.W[i][j] = 0.0;
    for (i = 0; i < n; i++)
        for (a = 0; a < 2; a++)
            for (b = 0; b < 2; b++) d->law.W[2 * i + a][2 * i + b] = W0[a * w + b];
}

void model_set_start_values(ModelData *d) {
    int i;
    array_starts(d, START_joints);
    d->coupling = START_coupling;
    d->weights[0] = START_weight_equilibrium;
    d->weights[1] = START_weight_stiffness;
    d->weights[2] = START_weight_control;
    d->max_step = START_max_step;
    d->stabilisation = START_stabilisation;
    for (i = 0; i < JOINT_STATES(VSA_JOINTS_MAX); i++) d->y[i] = 0.0;
    for (i = 0; i < VSA_JOINTS_MAX; i++) d->x4_0[i] = 0.0;
}

/* The derived part of the law: Duffing coefficients, the chain's coupling K, Q ~ W^-1
 * and lambda, as JointsMotion.coupled_duffing and JointsProblem build them. */
static void refresh_law(ModelData *d) {
    vsa_joints_model *m = &d->law;
    int i, j, n = m->n;
    for (i = 0; i < VSA_JOINTS_MAX; i++) {
        m->nc[i] = JOINT_COEFFICIENTS;
        m->c[i][0] = d->gamma[i];
        m->c[i][1] = -d->beta[i];
        m->c[i][2] = 0.0;
        m->c[i][3] = -d->alpha[i];
        for (j = 0; j < VSA_JOINTS_MAX; j++) m->K[i][j] = 0.0;
    }
    for (i = 0; i < n; i++)
        for (j = i - 1; j <= i + 1; j += 2)
            if (j >= 0 && j < n) {
                m->K[i][j] = d->coupling;
                m->K[i][i] = m->K[i][i] - d->coupling;
            }
    vsa_joints_metric_inverse(m);
    m->lambda = d->stabilisation;
}

/* Before the end of initialisation the state follows the start parameters. */
static void sync_initial_state(FmuInstance *inst) {
    ModelData *d = &inst->data;
    int i, n = d->law.n;
    if (!(inst->phase & (FmuInstantiated | FmuInitializationMode | FmuConfigurationMode)))
        return;
    refresh_law(d);
    vsa_joints_manifold_stiffness(&d->law, d->position_start, d->equilibrium_start, d->x4_0);
    for (i = 0; i < n; i++) {
        d->y[i] = d->position_start[i];
        d->y[n + i] = d->velocity_start[i];
        d->y[2 * n + i] = d->equilibrium_start[i];
        d->y[3 * n + i] = d->x4_0[i];
    }
    d->y[4 * n] = d->y[4 * n + 1] = d->y[4 * n + 2] = 0.0;
}

/* 1 if the n x n block of A (row stride `stride`) is symmetric positive definite: every
 * pivot of the elimination without pivoting (vsa_joints_solve_spd's) is > 0. */
static int spd(int n, const double *A, int stride) {
    double a[2 * VSA_JOINTS_MAX][2 * VSA_JOINTS_MAX], f;
    int i, j, k;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            if (A[i * stride + j] != A[j * stride + i]) return 0;
            a[i][j] = A[i * stride + j];
        }
    for (k = 0; k < n; k++) {
        if (!(a[k][k] > 0.0)) return 0;
        for (i = k + 1; i < n; i++) {
            f = a[i][k] / a[k][k];
            for (j = k + 1; j < n; j++) a[i][j] = a[i][j] - f * a[k][j];
        }
    }
    return 1;
}

fmi2Status model_exit_initialization_mode(FmuInstance *inst) {
    ModelData *d = &inst->data;
    int i, n = d->law.n;
    sync_initial_state(inst);
    if (!spd(n, &d->law.M[0][0], VSA_JOINTS_MAX))
        return fmu_model_error(inst, "mass_matrix must be symmetric positive definite");
    if (!spd(2 * n, &d->law.W[0][0], 2 * VSA_JOINTS_MAX))
        return fmu_model_error(inst, "metric W must be symmetric positive definite");
    if (!(d->max_step > 0.0))
        return fmu_model_error(inst, "max_step = %g must be > 0", d->max_step);
    for (i = 0; i < n; i++) {
        if (d->equilibrium_start[i] == d->position_start[i]) {
            return fmu_model_error(inst, "equilibrium_start[%d] = position_start[%d] = %g: "
                                   "the manifold stiffness is undefined there", i + 1, i + 1,
                                   d->position_start[i]);
        }
        if (!(d->x4_0[i] > 0.0)) {
            return fmu_model_error(inst, "initial stiffness x4°[%d] = %g must be > 0 (on "
                                   "the manifold): choose equilibrium_start[%d] on the other "
                                   "side", i + 1, d->x4_0[i], i + 1);
        }
    }
    return fmi2OK;
}

/* Right-hand side of the 4n + 3 states (vsa_rk4_step's rhs, ctx the ModelData). */
static int rhs(const void *ctx, const double *y, double *dy) {
    const ModelData *d = (const ModelData *)ctx;
    vsa_joints_closed_loop_rhs(&d->law, d->equilibrium_start, d->x4_0, y, dy);
    return 0;
}

fmi2Status model_do_step(FmuInstance *inst, double t, double h) {
    ModelData *d = &inst->data;
    const int n = d->law.n, ns = JOINT_STATES(n);
    double y[JOINT_STATES(VSA_JOINTS_MAX)], work[5 * JOINT_STATES(VSA_JOINTS_MAX)], dt;
    long i, steps = vsa_substep_count(h, d->max_step);
    int j;
    if (fmu_check_finite(inst, "stabilisation", d->stabilisation) != fmi2OK) return fmi2Error;
    if (!(d->stabilisation >= 0.0)) {
        return fmu_model_error(inst, "stabilisation = %g at t = %.10g must be >= 0",
                               d->stabilisation, t);
    }
    if (steps < 0) return fmu_substep_refusal(inst, t, h, d->max_step, VSA_MAX_SUBSTEPS);
    refresh_law(d);
    dt = h / (double)steps;
    for (j = 0; j < ns; j++) y[j] = d->y[j];
    for (i = 0; i < steps; i++) {
        int bad = 0;
        (void)vsa_rk4_step(ns, y, dt, rhs, d, work, y);
        for (j = 0; j < ns; j++) bad |= !isfinite(y[j]);
        for (j = 0; j < n; j++) bad |= !(y[3 * n + j] > 0.0);
        if (bad) {
            for (j = 0; j < ns; j++) d->y[j] = y[j];
            return fmu_model_error(inst, "a stiffness reached 0 or a state left the finite "
                                   "range at t = %.9g s: the closed loop is valid only while "
                                   "every x4_i > 0", t + (double)(i + 1) * dt);
        }
    }
    for (j = 0; j < ns; j++) d->y[j] = y[j];
    return fmi2OK;
}

size_t model_elements(const FmuInstance *inst, fmi2ValueReference vr) {
    const size_t n = (size_t)inst->data.law.n;
    switch (vr) {
        case vr_mass_matrix: return n * n;
        case vr_metric: return 4 * n * n;
        case vr_alpha: case vr_beta: case vr_gamma: case vr_position_start:
        case vr_velocity_start: case vr_equilibrium_start: case vr_position: case vr_velocity:
        case vr_equilibrium: case vr_stiffness: case vr_equilibrium_rate:
        case vr_stiffness_rate: case vr_residual:
            return n;
        default: return 1;
    }
}

/* The slot of element k of the parameter vr, or NULL if vr is no parameter. */
static double *parameter(ModelData *d, fmi2ValueReference vr, unsigned k) {
    const unsigned n = (unsigned)d->law.n;
    switch (vr) {
        case vr_mass_matrix: return &d->law.M[k / n][k % n];
        case vr_metric: return &d->law.W[k / (2 * n)][k % (2 * n)];
        case vr_alpha: return &d->alpha[k];
        case vr_beta: return &d->beta[k];
        case vr_gamma: return &d->gamma[k];
        case vr_coupling: return &d->coupling;
        case vr_weight_equilibrium: return &d->weights[0];
        case vr_weight_stiffness: return &d->weights[1];
        case vr_weight_control: return &d->weights[2];
        case vr_position_start: return &d->position_start[k];
        case vr_velocity_start: return &d->velocity_start[k];
        case vr_equilibrium_start: return &d->equilibrium_start[k];
        case vr_max_step: return &d->max_step;
        default: return NULL;
    }
}

/* Output element k of vr at the current state (the law's derived part refreshed only for
 * the outputs that evaluate it). */
static double output(ModelData *d, fmi2ValueReference vr, unsigned k) {
    const int n = d->law.n;
    double u[2 * VSA_JOINTS_MAX], h[VSA_JOINTS_MAX];
    const double *y = d->y;
    switch (vr) {
        case vr_position: return y[k];
        case vr_velocity: return y[n + k];
        case vr_equilibrium: return y[2 * n + k];
        case vr_stiffness: return y[3 * n + k];
        case vr_cost:
            return d->weights[0] * y[4 * n] + d->weights[1] * y[4 * n + 1]
                   + d->weights[2] * y[4 * n + 2];
        case vr_cost_equilibrium: return y[4 * n];
        case vr_cost_stiffness: return y[4 * n + 1];
        case vr_cost_control: return y[4 * n + 2];
        default: break;
    }
    refresh_law(d);
    if (vr == vr_residual) {
        vsa_joints_manifold_residual(&d->law, y, y + 2 * n, y + 3 * n, h);
        return h[k];
    }
    vsa_joints_nominal_control(&d->law, y, y + n, y + 2 * n, y + 3 * n, u);
    if (vr == vr_equilibrium_rate) return u[2 * k];
    if (vr == vr_stiffness_rate) return u[2 * k + 1];
    return vsa_joints_control_norm2(&d->law, u);  /* vr_control_power */
}

/* Split a reference into the variable and the element (FMU_ELEMENT_STRIDE); 0 if the
 * element is out of the variable's range. */
static int element(const FmuInstance *inst, fmi2ValueReference ref, fmi2ValueReference *vr,
                   unsigned *k) {
    *vr = ref % FMU_ELEMENT_STRIDE;
    *k = ref / FMU_ELEMENT_STRIDE;
    return *vr < N_VARIABLES && *k < model_elements(inst, *vr);
}

fmi2Status model_get_real(FmuInstance *inst, fmi2ValueReference ref, fmi2Real *value) {
    ModelData *d = &inst->data;
    fmi2ValueReference vr;
    unsigned k;
    double *slot;
    if (element(inst, ref, &vr, &k) && vr != vr_joints) {
        slot = parameter(d, vr, k);
        if (slot) *value = *slot;
        else if (vr == vr_stabilisation) *value = d->stabilisation;
        else *value = output(d, vr, k);
        return fmi2OK;
    }
    return fmu_usage_error(inst, "GetReal/GetFloat64: no Real element with value reference "
                           "%u (variable %u, element %u)", ref, ref % FMU_ELEMENT_STRIDE,
                           ref / FMU_ELEMENT_STRIDE);
}

fmi2Status model_set_real(FmuInstance *inst, fmi2ValueReference ref, fmi2Real v) {
    ModelData *d = &inst->data;
    fmi2ValueReference vr;
    unsigned k;
    double *slot;
    fmi2Status status;
    if (!element(inst, ref, &vr, &k) || vr == vr_joints) {
        return fmu_usage_error(inst, "SetReal/SetFloat64: no Real element with value "
                               "reference %u", ref);
    }
    if (vr == vr_stabilisation) return fmu_set_nonnegative(inst, NAMES[vr], &d->stabilisation, v);
    slot = parameter(d, vr, k);
    if (!slot) {
        return fmu_usage_error(inst, "SetReal/SetFloat64: %s is an output and cannot be set",
                               NAMES[vr]);
    }
    status = fmu_set_parameter(inst, NAMES[vr], slot, v,
                               vr == vr_weight_equilibrium || vr == vr_weight_stiffness
                               || vr == vr_weight_control);
    if (status == fmi2OK) sync_initial_state(inst);
    return status;
}

fmi2Status model_get_uint64(FmuInstance *inst, fmi2ValueReference vr, uint64_t *value) {
    if (vr != vr_joints)
        return fmu_usage_error(inst, "fmi3GetUInt64: no UInt64 with value reference %u", vr);
    *value = (uint64_t)inst->data.law.n;
    return fmi2OK;
}

fmi2Status model_set_uint64(FmuInstance *inst, fmi2ValueReference vr, uint64_t value) {
    if (vr != vr_joints)
        return fmu_usage_error(inst, "fmi3SetUInt64: no UInt64 with value reference %u", vr);
    if (!(inst->phase & (FmuInstantiated | FmuConfigurationMode))) {
        return fmu_usage_error(inst, "structural parameter joints can be set only in "
                               "Instantiated or Configuration Mode");
    }
    if (value < 1 || value > VSA_JOINTS_MAX) {
        return fmu_usage_error(inst, "joints = %llu must be 1..%d (not set, it stays %d)",
                               (unsigned long long)value, VSA_JOINTS_MAX, inst->data.law.n);
    }
    array_starts(&inst->data, (int)value);
    sync_initial_state(inst);
    return fmi2OK;
}

fmi2Status model_get_boolean(FmuInstance *inst, fmi2ValueReference vr, fmi2Boolean *value) {
    return fmu_get_boolean(inst, NULL, 0, vr, value);
}

fmi2Status model_set_boolean(FmuInstance *inst, fmi2ValueReference vr, fmi2Boolean value) {
    return fmu_set_boolean(inst, NULL, 0, vr, value);
}
