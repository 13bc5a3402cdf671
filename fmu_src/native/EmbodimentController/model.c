/*
 * model.c - EmbodimentController: the nominal control of eq. 14 and the
 * running cost of eq. 13 as an FMI 2.0 co-simulation model.
 *
 * Right under any master ordering (docs/math.md, "Any master ordering"): the
 * control is computed from the controller's estimate of the plant state at its
 * own time.  When the inputs were set since the latest fmi2DoStep (Gauss-Seidel:
 * set, read, step) the estimate is the inputs.  When they were not (Jacobi: the
 * outputs are read before the inputs of the same communication point are set),
 * the inputs are one step old and the estimate is the model's prediction from
 * the state of the latest step with the control held over it (one RK4 step of
 * eq. 10, vsa_actuator_step).  With hold_compensation (default) u is the law at
 * the estimate predicted half a communication step ahead (vsa_held_control).
 * fmi2DoStep(t, h) advances the cost integrals by the left rectangle rule at the
 * estimate, I += h term(x(t), u(t)).
 *
 * Tolerant inputs: any value may be set at any time.  A degenerate state
 * (non-finite, stiffness <= 0, x3 = x1, singular A W^-1 A^T) gives fmi2Discard
 * at fmi2DoStep with a message naming the value and the time, and finite
 * outputs (u = 0) meanwhile.  A degenerate state before the first step (a
 * master that sets every connector to 0) is replaced by the start values
 * (position_start, velocity_start, equilibrium_start, stiffness_start) with a
 * warning.
 */
#include <math.h>
#include <stdio.h>

#include "fmu.h"
#include "vsa_equations.h"

static const char *const NAMES[N_VARIABLES] = VARIABLE_NAMES_INIT;
static const char *const STATE_NAMES[4] = {"position", "velocity", "equilibrium", "stiffness"};

void model_set_start_values(ModelData *d) {
    static const double c_start[N_COEFFICIENTS] = {START_c0, START_c1, START_c2, START_c3,
                                                   START_c4, START_c5, START_c6, START_c7};
    int i;
    d->mass = START_mass;
    for (i = 0; i < N_COEFFICIENTS; i++) d->c[i] = c_start[i];
    d->W11 = START_W11;
    d->W12 = START_W12;
    d->W22 = START_W22;
    d->lambda = START_lambda;
    d->fixed_stiffness = START_fixed_stiffness;
    d->weights[0] = START_weight_equilibrium;
    d->weights[1] = START_weight_stiffness;
    d->weights[2] = START_weight_control;
    d->equilibrium_start = START_equilibrium_start;
    d->stiffness_start = START_stiffness_start;
    d->position_start = START_position_start;
    d->velocity_start = START_velocity_start;
    d->x[0] = START_position;
    d->x[1] = START_velocity;
    d->x[2] = START_equilibrium;
    d->x[3] = START_stiffness;
    for (i = 0; i < 4; i++) d->estimate[i] = d->x[i];
    d->fresh = 1;
    d->started = 0;
    d->warned = 0;
    for (i = 0; i < 3; i++) d->integral[i] = 0.0;
    d->hold_compensation = START_hold_compensation;
    d->last_step = 0.0;
}

/* u of the configured law at the state xe, for holding over the next step. */
static void control_at(const ModelData *d, const double xe[4], double u[2]) {
    vsa_held_control(d->mass, d->c, N_COEFFICIENTS, d->W11, d->W12, d->W22, d->lambda,
                     d->fixed_stiffness, d->hold_compensation ? d->last_step : 0.0, xe[0],
                     xe[1], xe[2], xe[3], u);
}

/* Why the state xe admits no control (written into why), or 0 if it does. */
static int degenerate(const ModelData *d, const double xe[4], char *why, size_t n) {
    double u[2];
    int i;
    for (i = 0; i < 4; i++) {
        if (!isfinite(xe[i])) {
            snprintf(why, n, "%s = %g is not finite", STATE_NAMES[i], xe[i]);
            return 1;
        }
    }
    if (!(xe[3] > 0.0)) {
        snprintf(why, n, "stiffness x4 = %g <= 0: the actuator model is valid only while "
                 "x4 > 0 (Remark 1)", xe[3]);
        return 1;
    }
    if (xe[2] == xe[0]) {
        snprintf(why, n, "equilibrium x3 = position x1 = %g: the spring exerts no force "
                 "whatever its stiffness", xe[0]);
        return 1;
    }
    control_at(d, xe, u);
    if (!(isfinite(u[0]) && isfinite(u[1]))) {
        snprintf(why, n, "A W^-1 A^T is singular at x = (%g, %g, %g, %g)", xe[0], xe[1],
                 xe[2], xe[3]);
        return 1;
    }
    return 0;
}

/* The controller's estimate of the plant state at its own time (see the top). */
static void current_state(FmuInstance *inst, double xe[4]) {
    ModelData *d = &inst->data;
    char why[160];
    int i;
    if (!d->fresh) {
        for (i = 0; i < 4; i++) xe[i] = d->estimate[i];
        return;
    }
    for (i = 0; i < 4; i++) xe[i] = d->x[i];
    if (!d->started && degenerate(d, xe, why, sizeof why)) {
        xe[0] = d->position_start;
        xe[1] = d->velocity_start;
        xe[2] = d->equilibrium_start;
        xe[3] = d->stiffness_start;
        if (!d->warned) {
            d->warned = 1;
            fmu_log(inst, fmi2Warning, FmuLogStatusWarning, "inputs at the start time t = "
                    "%.10g: %s; starting from the start values (%g, %g, %g, %g) instead",
                    inst->time, why, xe[0], xe[1], xe[2], xe[3]);
        }
    }
}

/* The control output: u at the current state, 0 where that state is degenerate. */
static void control(FmuInstance *inst, double u[2]) {
    double xe[4];
    char why[160];
    current_state(inst, xe);
    if (degenerate(&inst->data, xe, why, sizeof why)) {
        u[0] = u[1] = 0.0;
        return;
    }
    control_at(&inst->data, xe, u);
}

fmi2Status model_exit_initialization_mode(FmuInstance *inst) {
    ModelData *d = &inst->data;
    if (!(d->mass > 0.0)) return fmu_model_error(inst, "mass = %g must be > 0", d->mass);
    if (!(d->W11 > 0.0 && d->W22 > 0.0 && d->W11 * d->W22 - d->W12 * d->W12 > 0.0)) {
        return fmu_model_error(inst, "W = [[%g, %g], [%g, %g]] must be positive definite",
                               d->W11, d->W12, d->W12, d->W22);
    }
    if (!(d->stiffness_start > 0.0)) {
        return fmu_model_error(inst, "stiffness_start = %g must be > 0", d->stiffness_start);
    }
    if (d->equilibrium_start == d->position_start) {
        return fmu_model_error(inst, "equilibrium_start = position_start = %g at t = %.10g: "
                               "the manifold stiffness m phi(x1)/(x3 - x1) is undefined there",
                               d->position_start, inst->time);
    }
    d->fresh = 1;
    d->started = 0;
    d->warned = 0;
    return fmi2OK;
}

fmi2Status model_do_step(FmuInstance *inst, double t, double h) {
    ModelData *d = &inst->data;
    double xe[4], u[2], terms[3];
    char why[160];
    int i;
    current_state(inst, xe);
    if (degenerate(d, xe, why, sizeof why)) {
        fmu_log(inst, fmi2Error, FmuLogStatusError, "%s state at t = %.10g: %s",
                d->fresh ? "input" : "predicted", t, why);
        return fmi2Discard;
    }
    control_at(d, xe, u);
    vsa_cost_terms(d->W11, d->W12, d->W22, d->equilibrium_start, d->stiffness_start, xe[2],
                   xe[3], u[0], u[1], terms);
    for (i = 0; i < 3; i++) d->integral[i] += h * terms[i];
    /* the prediction to t + h: one RK4 step of eq. 10 with u held */
    vsa_actuator_step(d->mass, u[0], u[1], h, h, xe);
    for (i = 0; i < 4; i++) d->estimate[i] = xe[i];
    d->fresh = 0;
    d->started = 1;
    d->last_step = h;
    return fmi2OK;
}

fmi2Status model_get_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real *value) {
    const ModelData *d = &inst->data;
    double u[2], xe[4];
    if (vr >= vr_c0 && vr <= vr_c7) {
        *value = d->c[vr - vr_c0];
        return fmi2OK;
    }
    switch ((ValueReference)vr) {
        case vr_mass: *value = d->mass; return fmi2OK;
        case vr_W11: *value = d->W11; return fmi2OK;
        case vr_W12: *value = d->W12; return fmi2OK;
        case vr_W22: *value = d->W22; return fmi2OK;
        case vr_lambda: *value = d->lambda; return fmi2OK;
        case vr_weight_equilibrium: *value = d->weights[0]; return fmi2OK;
        case vr_weight_stiffness: *value = d->weights[1]; return fmi2OK;
        case vr_weight_control: *value = d->weights[2]; return fmi2OK;
        case vr_equilibrium_start: *value = d->equilibrium_start; return fmi2OK;
        case vr_stiffness_start: *value = d->stiffness_start; return fmi2OK;
        case vr_position_start: *value = d->position_start; return fmi2OK;
        case vr_velocity_start: *value = d->velocity_start; return fmi2OK;
        case vr_position: case vr_velocity: case vr_equilibrium: case vr_stiffness:
            *value = d->x[vr - vr_position];
            return fmi2OK;
        case vr_equilibrium_rate: control(inst, u); *value = u[0]; return fmi2OK;
        case vr_stiffness_rate: control(inst, u); *value = u[1]; return fmi2OK;
        case vr_residual:
            current_state(inst, xe);
            *value = vsa_manifold_residual(d->mass, d->c, N_COEFFICIENTS, xe[0], xe[2], xe[3]);
            if (!isfinite(*value)) *value = 0.0;
            return fmi2OK;
        case vr_cost:
            *value = d->weights[0] * d->integral[0] + d->weights[1] * d->integral[1]
                     + d->weights[2] * d->integral[2];
            return fmi2OK;
        case vr_cost_equilibrium: *value = d->integral[0]; return fmi2OK;
        case vr_cost_stiffness: *value = d->integral[1]; return fmi2OK;
        case vr_cost_control: *value = d->integral[2]; return fmi2OK;
        default: break;
    }
    return fmu_usage_error(inst, "fmi2GetReal: no Real variable with value reference %u", vr);
}

/* Set a fixed parameter: finite, and only before the end of initialisation. */
static fmi2Status set_parameter(FmuInstance *inst, const char *name, double *slot, double v) {
    if (fmu_check_parameter_settable(inst, name) != fmi2OK) return fmi2Error;
    if (fmu_check_finite(inst, name, v) != fmi2OK) return fmi2Error;
    *slot = v;
    return fmi2OK;
}

fmi2Status model_set_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real v) {
    ModelData *d = &inst->data;
    if (vr >= vr_c0 && vr <= vr_c7) {
        return set_parameter(inst, NAMES[vr], &d->c[vr - vr_c0], v);
    }
    switch ((ValueReference)vr) {
        case vr_mass: return set_parameter(inst, "mass", &d->mass, v);
        case vr_W11: return set_parameter(inst, "W11", &d->W11, v);
        case vr_W12: return set_parameter(inst, "W12", &d->W12, v);
        case vr_W22: return set_parameter(inst, "W22", &d->W22, v);
        case vr_lambda: return set_parameter(inst, "lambda", &d->lambda, v);
        case vr_weight_equilibrium:
            return set_parameter(inst, "weight_equilibrium", &d->weights[0], v);
        case vr_weight_stiffness:
            return set_parameter(inst, "weight_stiffness", &d->weights[1], v);
        case vr_weight_control:
            return set_parameter(inst, "weight_control", &d->weights[2], v);
        case vr_equilibrium_start:
            return set_parameter(inst, "equilibrium_start", &d->equilibrium_start, v);
        case vr_stiffness_start:
            return set_parameter(inst, "stiffness_start", &d->stiffness_start, v);
        case vr_position_start:
            return set_parameter(inst, "position_start", &d->position_start, v);
        case vr_velocity_start:
            return set_parameter(inst, "velocity_start", &d->velocity_start, v);
        case vr_position: case vr_velocity: case vr_equilibrium: case vr_stiffness:
            /* any value is accepted; a degenerate state is reported by fmi2DoStep */
            d->x[vr - vr_position] = v;
            d->fresh = 1;
            return fmi2OK;
        case vr_fixed_stiffness: case vr_hold_compensation:
            return fmu_usage_error(inst, "fmi2SetReal: value reference %u is a Boolean", vr);
        case vr_equilibrium_rate: case vr_stiffness_rate: case vr_residual: case vr_cost:
        case vr_cost_equilibrium: case vr_cost_stiffness: case vr_cost_control:
            return fmu_usage_error(inst, "fmi2SetReal: value reference %u is an output and "
                                   "cannot be set", vr);
        default: break;
    }
    return fmu_usage_error(inst, "fmi2SetReal: no Real variable with value reference %u", vr);
}

fmi2Status model_get_boolean(FmuInstance *inst, fmi2ValueReference vr, fmi2Boolean *value) {
    if (vr == vr_fixed_stiffness) {
        *value = inst->data.fixed_stiffness ? fmi2True : fmi2False;
        return fmi2OK;
    }
    if (vr == vr_hold_compensation) {
        *value = inst->data.hold_compensation ? fmi2True : fmi2False;
        return fmi2OK;
    }
    return fmu_usage_error(inst, "fmi2GetBoolean: no Boolean variable with value reference %u",
                           vr);
}

fmi2Status model_set_boolean(FmuInstance *inst, fmi2ValueReference vr, fmi2Boolean value) {
    if (vr == vr_fixed_stiffness) {
        if (fmu_check_parameter_settable(inst, "fixed_stiffness") != fmi2OK) return fmi2Error;
        inst->data.fixed_stiffness = value ? 1 : 0;
        return fmi2OK;
    }
    if (vr == vr_hold_compensation) {
        if (fmu_check_parameter_settable(inst, "hold_compensation") != fmi2OK) return fmi2Error;
        inst->data.hold_compensation = value ? 1 : 0;
        return fmi2OK;
    }
    return fmu_usage_error(inst, "fmi2SetBoolean: no Boolean variable with value "
                           "reference %u", vr);
}
