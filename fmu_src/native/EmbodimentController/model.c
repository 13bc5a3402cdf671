/*
 * model.c - EmbodimentController: the nominal control of eq. 14 and the
 * running cost of eq. 13 as an FMI 2.0 co-simulation model.
 *
 * The outputs u = (u1, u2) and h are functions of the current inputs x
 * (direct feedthrough): the master sets x(t), reads u(t), hands it to the
 * plant, then steps both.  fmi2DoStep(t, h) advances the cost integrals by
 * the left rectangle rule, I += h term(x(t), u(t)), consistent with the
 * zero-order hold of u.  With hold_compensation (default) u is the law at the
 * state predicted half a communication step ahead (vsa_held_control), the
 * step being the size of the latest fmi2DoStep (none before the first).
 */
#include <math.h>

#include "fmu.h"
#include "vsa_equations.h"

static const char *const NAMES[N_VARIABLES] = VARIABLE_NAMES_INIT;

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
    d->x[0] = START_position;
    d->x[1] = START_velocity;
    d->x[2] = START_equilibrium;
    d->x[3] = START_stiffness;
    for (i = 0; i < 3; i++) d->integral[i] = 0.0;
    d->hold_compensation = START_hold_compensation;
    d->last_step = 0.0;
}

/* u of the configured law at the current inputs, for holding over the next step. */
static void control(const ModelData *d, double u[2]) {
    vsa_held_control(d->mass, d->c, N_COEFFICIENTS, d->W11, d->W12, d->W22, d->lambda,
                     d->fixed_stiffness, d->hold_compensation ? d->last_step : 0.0, d->x[0],
                     d->x[1], d->x[2], d->x[3], u);
}

fmi2Status model_exit_initialization_mode(FmuInstance *inst) {
    const ModelData *d = &inst->data;
    if (!(d->mass > 0.0)) return fmu_model_error(inst, "mass = %g must be > 0", d->mass);
    if (!(d->W11 > 0.0 && d->W22 > 0.0 && d->W11 * d->W22 - d->W12 * d->W12 > 0.0)) {
        return fmu_model_error(inst, "W = [[%g, %g], [%g, %g]] must be positive definite",
                               d->W11, d->W12, d->W12, d->W22);
    }
    if (!(d->x[3] > 0.0)) {
        return fmu_model_error(inst, "stiffness input = %g at t = %.10g must be > 0",
                               d->x[3], inst->time);
    }
    if (d->equilibrium_start == d->x[0]) {
        return fmu_model_error(inst, "equilibrium_start = position = %g at t = %.10g: the "
                               "manifold stiffness m phi(x1)/(x3 - x1) is undefined there",
                               d->x[0], inst->time);
    }
    return fmi2OK;
}

fmi2Status model_do_step(FmuInstance *inst, double t, double h) {
    ModelData *d = &inst->data;
    double u[2], terms[3];
    int i;
    (void)t;
    if (!(d->x[3] > 0.0)) {
        return fmu_model_error(inst, "stiffness input = %g at t = %.10g must be > 0",
                               d->x[3], inst->time);
    }
    control(d, u);
    vsa_cost_terms(d->W11, d->W12, d->W22, d->equilibrium_start, d->stiffness_start, d->x[2],
                   d->x[3], u[0], u[1], terms);
    for (i = 0; i < 3; i++) d->integral[i] += h * terms[i];
    d->last_step = h;
    return fmi2OK;
}

fmi2Status model_get_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real *value) {
    const ModelData *d = &inst->data;
    double u[2];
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
        case vr_position: case vr_velocity: case vr_equilibrium: case vr_stiffness:
            *value = d->x[vr - vr_position];
            return fmi2OK;
        case vr_equilibrium_rate: control(d, u); *value = u[0]; return fmi2OK;
        case vr_stiffness_rate: control(d, u); *value = u[1]; return fmi2OK;
        case vr_residual:
            *value = vsa_manifold_residual(d->mass, d->c, N_COEFFICIENTS, d->x[0], d->x[2],
                                           d->x[3]);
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
        case vr_position: case vr_velocity: case vr_equilibrium: case vr_stiffness: {
            const char *name = NAMES[vr];
            if (fmu_check_finite(inst, name, v) != fmi2OK) return fmi2Error;
            if (vr == vr_stiffness && !(v > 0.0)) {
                return fmu_model_error(inst, "stiffness input = %g at t = %.10g must be > 0 "
                                       "(Remark 1)", v, inst->time);
            }
            d->x[vr - vr_position] = v;
            return fmi2OK;
        }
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
