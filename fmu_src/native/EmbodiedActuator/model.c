/*
 * model.c - EmbodiedActuator: the actuator of eq. 10 closed by the embodiment
 * law of eq. 14 in one FMU, with an external force on the load.
 *
 * The law is evaluated inside the integrator, at every Runge-Kutta stage, not
 * held over the communication step, so the result does not depend on the
 * communication step.  The integrator is the classical RK4 with a fixed
 * sub-step: do_step(t, h) takes ceil(h / max_step) equal sub-steps
 * (vsa_substep_count; a max_step that is not > 0 or needs more than
 * VSA_MAX_SUBSTEPS is an error) of the seven states (x1, x2, x3, x4, I_eq,
 * I_k, I_u), whose right-hand side is vsa_closed_loop_rhs, the C engine's with
 * the force added.  The cost integrals are states of the same integrator (as
 * in vsa_embody/simulate/reference.py).
 * The inputs disturbance_force and stabilisation are held over the step.  The law
 * carries the periodic null-space input v(t) of null_input_parameters.h (v = 0 by
 * default), evaluated at each stage's time: time is an eighth state of the sub-steps,
 * t' = 1, so the stages see t, t + dt/2, t + dt/2, t + dt.
 * Model Exchange: the seven states are the same, their derivatives the same right-hand
 * side at the instance's time; a state with x4 <= 0 is discarded.
 *
 *   m x1'' = x4 (x3 - x1) + disturbance_force,  u = law(x; lambda) + n(x) v(t)
 *
 * Every formula comes from vsa_equations.c; this file only composes them.
 */
#include <math.h>

#include "fmu.h"
#include "law_parameters.h"
#include "null_input_parameters.h"
#include "vsa_equations.h"

/* Relative tolerance of a given stiffness_start against the manifold value. */
#define MANIFOLD_RTOL 1e-9

static const char *const NAMES[N_VARIABLES] = VARIABLE_NAMES_INIT;

/* The initial stiffness: given, or on the manifold when stiffness_start = 0. */
static double initial_stiffness(const ModelData *d) {
    double buf[LAW_TABLE_SIZE];
    int rows;
    const double *c;
    if (d->stiffness_start != 0.0) return d->stiffness_start;
    if (d->equilibrium_start == d->position_start) return NAN;
    c = law_table(d, buf, &rows);
    return vsa_manifold_stiffness(d->mass, c, rows, N_PHI_POWERS,
                                  d->position_start, d->velocity_start, d->equilibrium_start);
}

/* The state at the start time, from the start parameters. */
static void initial_state(ModelData *d) {
    d->x4_0 = initial_stiffness(d);
    d->y[0] = d->position_start;
    d->y[1] = d->velocity_start;
    d->y[2] = d->equilibrium_start;
    d->y[3] = d->x4_0;
    d->y[4] = d->y[5] = d->y[6] = 0.0;
}

void model_set_start_values(ModelData *d) {
    law_parameters_start(d);
    null_input_start(d);
    d->position_start = START_position_start;
    d->velocity_start = START_velocity_start;
    d->equilibrium_start = START_equilibrium_start;
    d->stiffness_start = START_stiffness_start;
    d->max_step = START_max_step;
    d->disturbance_force = START_disturbance_force;
    d->stabilisation = START_stabilisation;
    initial_state(d);
}

/* Before the end of initialisation the state follows the start parameters. */
static void sync_initial_state(FmuInstance *inst) {
    if (!(inst->phase & (FmuInstantiated | FmuInitializationMode))) return;
    initial_state(&inst->data);
}

/* The law at the state y and time t (with the null-space input v(t)). */
static void law(const ModelData *d, const double *y, double t, double u[2]) {
    double buf[LAW_TABLE_SIZE];
    int rows;
    const double *c = law_table(d, buf, &rows);
    vsa_control_with_null_input(d->mass, c, rows, N_PHI_POWERS, d->W11, d->W12,
                                d->W22, d->stabilisation, 0, null_input_at(d, t), y[0], y[1],
                                y[2], y[3], u);
}

/* The instance and the table its law runs (law_table), built once for a step's or a
 * derivative's right-hand sides. */
typedef struct {
    const ModelData *d;
    const double *c;
    int rows;
    double buf[LAW_TABLE_SIZE];
} Loop;

static void loop_of(const ModelData *d, Loop *loop) {
    loop->d = d;
    loop->c = law_table(d, loop->buf, &loop->rows);
}

/* Right-hand side of the seven states and time y[7], the law evaluated at y and v at
 * y[7] (vsa_rk4_step's rhs, ctx a Loop). */
static int rhs(const void *ctx, const double *y, double *dy) {
    const Loop *loop = (const Loop *)ctx;
    const ModelData *d = loop->d;
    vsa_closed_loop_rhs_with_null_input(d->mass, loop->c, loop->rows, N_PHI_POWERS, d->W11,
                                        d->W12, d->W22, d->stabilisation, 0,
                                        null_input_at(d, y[7]), d->equilibrium_start, d->x4_0,
                                        d->disturbance_force, y, dy);
    dy[7] = 1.0;
    return 0;
}

fmi2Status model_exit_initialization_mode(FmuInstance *inst) {
    ModelData *d = &inst->data;
    double manifold, buf[LAW_TABLE_SIZE];
    const double *c;
    int rows;
    sync_initial_state(inst);
    if (law_parameters_check(inst) != fmi2OK) return fmi2Error;
    if (null_input_check(inst, NAMES, 0) != fmi2OK) return fmi2Error;
    if (!(d->max_step > 0.0))
        return fmu_model_error(inst, "max_step = %g must be > 0", d->max_step);
    if (d->equilibrium_start == d->position_start) {
        return fmu_model_error(inst, "equilibrium_start = position_start = %g: the manifold "
                               "stiffness m phi(x1)/(x3 - x1) is undefined there",
                               d->position_start);
    }
    c = law_table(d, buf, &rows);
    manifold = vsa_manifold_stiffness(d->mass, c, rows, N_PHI_POWERS,
                                      d->position_start, d->velocity_start,
                                      d->equilibrium_start);
    if (d->stiffness_start != 0.0
        && !(fabs(d->stiffness_start - manifold) <= MANIFOLD_RTOL * fabs(manifold))) {
        return fmu_model_error(inst, "stiffness_start = %.10g is off the manifold value "
                               "m phi(x1°, x2°)/(x3° - x1°) = %.10g (set 0 to use it)",
                               d->stiffness_start, manifold);
    }
    if (!(d->x4_0 > 0.0)) {
        return fmu_model_error(inst, "initial stiffness x4° = %g must be > 0 (Remark 1): "
                               "choose equilibrium_start on the other side", d->x4_0);
    }
    return fmi2OK;
}

fmi2Status model_do_step(FmuInstance *inst, double t, double h) {
    ModelData *d = &inst->data;
    double y[8], work[5 * 8], dt;
    long i, n = vsa_substep_count(h, d->max_step);
    int j;
    Loop loop;
    if (fmu_check_finite(inst, "disturbance_force", d->disturbance_force) != fmi2OK
        || fmu_check_finite(inst, "stabilisation", d->stabilisation) != fmi2OK)
        return fmi2Error;
    if (!(d->stabilisation >= 0.0)) {
        return fmu_model_error(inst, "stabilisation = %g at t = %.10g must be >= 0",
                               d->stabilisation, t);
    }
    if (n < 0) {
        return fmu_substep_refusal(inst, t, h, d->max_step, VSA_MAX_SUBSTEPS);
    }
    dt = h / (double)n;
    loop_of(d, &loop);
    for (j = 0; j < 7; j++) y[j] = d->y[j];
    for (i = 0; i < n; i++) {
        y[7] = t + (double)i * dt;
        (void)vsa_rk4_step(8, y, dt, rhs, &loop, work, y);
        if (!(y[3] > 0.0) || !isfinite(y[0]) || !isfinite(y[1]) || !isfinite(y[2])
            || !isfinite(y[6])) {
            for (j = 0; j < 7; j++) d->y[j] = y[j];
            return fmu_model_error(inst, "stiffness x4 = %g at t = %.9g s (x1, x2, x3 = %g, "
                                   "%g, %g): the closed loop is valid only while x4 > 0",
                                   y[3], t + (double)(i + 1) * dt, y[0], y[1], y[2]);
        }
    }
    for (j = 0; j < 7; j++) d->y[j] = y[j];
    return fmi2OK;
}

double *model_state(ModelData *d, int k) { return &d->y[k]; }

fmi2Status model_derivatives(FmuInstance *inst, double dx[N_STATES]) {
    const ModelData *d = &inst->data;
    double y[8], dy[8];
    int j;
    Loop loop;
    if (!(d->y[3] > 0.0)) {
        fmu_log(inst, fmi2Discard, FmuLogStatusWarning, "stiffness x4 = %g <= 0 at t = %.10g: "
                "the closed loop is valid only while x4 > 0", d->y[3], inst->time);
        return fmi2Discard;
    }
    for (j = 0; j < 7; j++) y[j] = d->y[j];
    y[7] = inst->time;  /* v(t) at the instance's time */
    loop_of(d, &loop);
    if (rhs(&loop, y, dy) != 0) return fmi2Discard;
    for (j = 0; j < 7; j++) dx[j] = dy[j];
    return fmi2OK;
}

static double output(const ModelData *d, ValueReference vr, double t) {
    double u[2], buf[LAW_TABLE_SIZE];
    int rows;
    const double *c;
    const double *y = d->y;
    switch (vr) {
        case vr_force: return vsa_spring_force(y[0], y[2], y[3]);
        case vr_equilibrium_rate: law(d, y, t, u); return u[0];
        case vr_stiffness_rate: law(d, y, t, u); return u[1];
        case vr_control_power:
            law(d, y, t, u);
            return vsa_control_norm2(d->W11, d->W12, d->W22, u[0], u[1]);
        case vr_residual:
            c = law_table(d, buf, &rows);
            return vsa_manifold_residual(d->mass, c, rows, N_PHI_POWERS, y[0],
                                         y[1], y[2], y[3]);
        case vr_cost:
            return d->weights[0] * y[4] + d->weights[1] * y[5] + d->weights[2] * y[6];
        default: return y[vr - vr_position];  /* the states and integrals, in order */
    }
}

/* The slot of a fixed Real parameter that is not the law's, or NULL. */
static double *own_parameter(ModelData *d, fmi2ValueReference vr) {
    switch ((ValueReference)vr) {
        case vr_position_start: return &d->position_start;
        case vr_velocity_start: return &d->velocity_start;
        case vr_equilibrium_start: return &d->equilibrium_start;
        case vr_stiffness_start: return &d->stiffness_start;
        case vr_max_step: return &d->max_step;
        default: return NULL;
    }
}

fmi2Status model_get_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real *value) {
    ModelData *d = &inst->data;
    const double *slot = law_parameter(d, vr);
    if (!slot) slot = own_parameter(d, vr);
    if (!slot) slot = null_input_parameter(d, vr);
    if (slot) {
        *value = *slot;
        return fmi2OK;
    }
    switch ((ValueReference)vr) {
        case vr_disturbance_force: *value = d->disturbance_force; return fmi2OK;
        case vr_stabilisation: *value = d->stabilisation; return fmi2OK;
        case vr_position: case vr_velocity: case vr_equilibrium: case vr_stiffness:
        case vr_force: case vr_equilibrium_rate: case vr_stiffness_rate: case vr_control_power:
        case vr_residual: case vr_cost:
            *value = output(d, (ValueReference)vr, inst->time);
            return fmi2OK;
        case vr_cost_equilibrium: *value = d->y[4]; return fmi2OK;
        case vr_cost_stiffness: *value = d->y[5]; return fmi2OK;
        case vr_cost_control: *value = d->y[6]; return fmi2OK;
        default: break;
    }
    return fmu_usage_error(inst, "fmi2GetReal: no Real variable with value reference %u", vr);
}

fmi2Status model_set_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real v) {
    ModelData *d = &inst->data;
    double *slot = law_parameter(d, vr);
    fmi2Status status;
    if (!slot) slot = own_parameter(d, vr);
    if (!slot) slot = null_input_parameter(d, vr);
    if (slot) { /* a fixed parameter: the initial state follows it */
        status = fmu_set_parameter(inst, NAMES[vr], slot, v,
                                   law_is_nonnegative(vr) || vr == vr_v_period);
        if (status == fmi2OK) sync_initial_state(inst);
        return status;
    }
    switch ((ValueReference)vr) { /* the held inputs */
        case vr_disturbance_force:
            if (fmu_check_finite(inst, NAMES[vr], v) != fmi2OK) return fmi2Error;
            d->disturbance_force = v;
            return fmi2OK;
        case vr_stabilisation: return fmu_set_nonnegative(inst, NAMES[vr], &d->stabilisation, v);
        default: break;
    }
    if (vr < N_VARIABLES) {
        return fmu_usage_error(inst, "fmi2SetReal: value reference %u (%s) is an output and "
                               "cannot be set", vr, NAMES[vr]);
    }
    return fmu_usage_error(inst, "fmi2SetReal: no Real variable with value reference %u", vr);
}

fmi2Status model_get_boolean(FmuInstance *inst, fmi2ValueReference vr, fmi2Boolean *value) {
    return fmu_get_boolean(inst, NULL, 0, vr, value);
}

fmi2Status model_set_boolean(FmuInstance *inst, fmi2ValueReference vr, fmi2Boolean value) {
    return fmu_set_boolean(inst, NULL, 0, vr, value);
}
