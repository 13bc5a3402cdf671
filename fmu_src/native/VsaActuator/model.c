/*
 * model.c - VsaActuator: the plant of eq. 10 as an FMI 2.0 co-simulation model.
 *
 * fmi2DoStep(t, h) integrates x' = f(x, u) over [t, t + h] with u held, by
 * ceil(h / max_step) equal classical Runge-Kutta (RK4) sub-steps (vsa_actuator_step;
 * a max_step that is not > 0 or needs more than VSA_MAX_SUBSTEPS is an error).  The state
 * must keep a positive stiffness x4 (Remark 1 of the paper); reaching x4 <= 0
 * is an error, logged with the value and the time.
 *
 * Model Exchange: the states are x, their derivatives f(x, u) (vsa_actuator_rhs, the
 * right-hand side the RK4 sub-steps integrate); a state with x4 <= 0 is discarded.
 */
#include <math.h>

#include "fmu.h"
#include "vsa_equations.h"

void model_set_start_values(ModelData *d) {
    d->mass = START_mass;
    d->position_start = START_position_start;
    d->velocity_start = START_velocity_start;
    d->equilibrium_start = START_equilibrium_start;
    d->stiffness_start = START_stiffness_start;
    d->max_step = START_max_step;
    d->equilibrium_rate = START_equilibrium_rate;
    d->stiffness_rate = START_stiffness_rate;
    d->x[0] = d->position_start;
    d->x[1] = d->velocity_start;
    d->x[2] = d->equilibrium_start;
    d->x[3] = d->stiffness_start;
}

/* Before the end of initialisation the state follows the start parameters,
 * so outputs read in initialization mode show the initial state. */
static void sync_initial_state(FmuInstance *inst) {
    ModelData *d = &inst->data;
    if (!(inst->phase & (FmuInstantiated | FmuInitializationMode))) return;
    d->x[0] = d->position_start;
    d->x[1] = d->velocity_start;
    d->x[2] = d->equilibrium_start;
    d->x[3] = d->stiffness_start;
}

fmi2Status model_exit_initialization_mode(FmuInstance *inst) {
    ModelData *d = &inst->data;
    sync_initial_state(inst);
    if (!(d->mass > 0.0)) return fmu_model_error(inst, "mass = %g must be > 0", d->mass);
    if (!(d->max_step > 0.0))
        return fmu_model_error(inst, "max_step = %g must be > 0", d->max_step);
    if (!(d->stiffness_start > 0.0)) {
        return fmu_model_error(inst, "stiffness_start = %g at t = %.10g must be > 0 (Remark 1)",
                               d->stiffness_start, inst->time);
    }
    return fmi2OK;
}

fmi2Status model_do_step(FmuInstance *inst, double t, double h) {
    ModelData *d = &inst->data;
    double x[4], elapsed;
    int i;
    if (fmu_check_finite(inst, "equilibrium_rate", d->equilibrium_rate) != fmi2OK
        || fmu_check_finite(inst, "stiffness_rate", d->stiffness_rate) != fmi2OK)
        return fmi2Error;
    for (i = 0; i < 4; i++) x[i] = d->x[i];
    elapsed = vsa_actuator_step(d->mass, d->equilibrium_rate, d->stiffness_rate, h,
                                d->max_step, x);
    if (elapsed < 0.0) { /* vsa_substep_count refused; x untouched */
        return fmu_substep_refusal(inst, t, h, d->max_step, VSA_MAX_SUBSTEPS);
    }
    if (!(x[3] > 0.0) || !isfinite(x[0]) || !isfinite(x[1]) || !isfinite(x[2])) {
        /* the outputs show the offending state, as the pythonfmu actuator does */
        for (i = 0; i < 4; i++) d->x[i] = x[i];
        return fmu_model_error(inst, "stiffness x4 = %g <= 0 at t = %.9g s (x1, x2, x3 = "
                               "%g, %g, %g): the actuator model (eq. 10) is valid only while "
                               "x4 > 0", x[3], t + elapsed, x[0], x[1], x[2]);
    }
    for (i = 0; i < 4; i++) d->x[i] = x[i];
    return fmi2OK;
}

double *model_state(ModelData *d, int k) { return &d->x[k]; }

fmi2Status model_derivatives(FmuInstance *inst, double dx[N_STATES]) {
    const ModelData *d = &inst->data;
    if (!(d->x[3] > 0.0)) {
        fmu_log(inst, fmi2Discard, FmuLogStatusWarning, "stiffness x4 = %g <= 0 at t = %.10g: "
                "the actuator model (eq. 10) is valid only while x4 > 0", d->x[3], inst->time);
        return fmi2Discard;
    }
    vsa_actuator_rhs(d->mass, d->x[0], d->x[1], d->x[2], d->x[3], d->equilibrium_rate,
                     d->stiffness_rate, dx);
    return fmi2OK;
}

fmi2Status model_get_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real *value) {
    const ModelData *d = &inst->data;
    switch ((ValueReference)vr) {
        case vr_mass: *value = d->mass; return fmi2OK;
        case vr_position_start: *value = d->position_start; return fmi2OK;
        case vr_velocity_start: *value = d->velocity_start; return fmi2OK;
        case vr_equilibrium_start: *value = d->equilibrium_start; return fmi2OK;
        case vr_stiffness_start: *value = d->stiffness_start; return fmi2OK;
        case vr_max_step: *value = d->max_step; return fmi2OK;
        case vr_equilibrium_rate: *value = d->equilibrium_rate; return fmi2OK;
        case vr_stiffness_rate: *value = d->stiffness_rate; return fmi2OK;
        case vr_position: *value = d->x[0]; return fmi2OK;
        case vr_velocity: *value = d->x[1]; return fmi2OK;
        case vr_equilibrium: *value = d->x[2]; return fmi2OK;
        case vr_stiffness: *value = d->x[3]; return fmi2OK;
        case vr_force: *value = vsa_spring_force(d->x[0], d->x[2], d->x[3]); return fmi2OK;
    }
    return fmu_usage_error(inst, "fmi2GetReal: no Real variable with value reference %u", vr);
}

/* Set a fixed parameter (fmu_set_parameter); the initial state follows it. */
static fmi2Status set_parameter(FmuInstance *inst, const char *name, double *slot, double v) {
    if (fmu_set_parameter(inst, name, slot, v, 0) != fmi2OK) return fmi2Error;
    sync_initial_state(inst);
    return fmi2OK;
}

fmi2Status model_set_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real v) {
    ModelData *d = &inst->data;
    switch ((ValueReference)vr) {
        case vr_mass: return set_parameter(inst, "mass", &d->mass, v);
        case vr_position_start:
            return set_parameter(inst, "position_start", &d->position_start, v);
        case vr_velocity_start:
            return set_parameter(inst, "velocity_start", &d->velocity_start, v);
        case vr_equilibrium_start:
            return set_parameter(inst, "equilibrium_start", &d->equilibrium_start, v);
        case vr_stiffness_start:
            return set_parameter(inst, "stiffness_start", &d->stiffness_start, v);
        case vr_max_step: return set_parameter(inst, "max_step", &d->max_step, v);
        case vr_equilibrium_rate:
            if (fmu_check_finite(inst, "equilibrium_rate", v) != fmi2OK) return fmi2Error;
            d->equilibrium_rate = v;
            return fmi2OK;
        case vr_stiffness_rate:
            if (fmu_check_finite(inst, "stiffness_rate", v) != fmi2OK) return fmi2Error;
            d->stiffness_rate = v;
            return fmi2OK;
        case vr_position: case vr_velocity: case vr_equilibrium: case vr_stiffness:
        case vr_force:
            return fmu_usage_error(inst, "fmi2SetReal: value reference %u is an output and "
                                   "cannot be set", vr);
    }
    return fmu_usage_error(inst, "fmi2SetReal: no Real variable with value reference %u", vr);
}

fmi2Status model_get_boolean(FmuInstance *inst, fmi2ValueReference vr, fmi2Boolean *value) {
    return fmu_get_boolean(inst, NULL, 0, vr, value);
}

fmi2Status model_set_boolean(FmuInstance *inst, fmi2ValueReference vr, fmi2Boolean value) {
    return fmu_set_boolean(inst, NULL, 0, vr, value);
}
