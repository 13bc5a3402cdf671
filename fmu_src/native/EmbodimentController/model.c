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
 * Before the first step the hold is hold_start (0 by default: the plain law there); a
 * master that sets its communication step there makes the first step second order too.
 * fmi2DoStep(t, h) advances the cost integrals by their exact integrals over the step
 * along the prediction from the estimate with u held (vsa_held_cost_integrals: x3 and x4
 * are linear in time then), which makes J second order in h.
 *
 * Tolerant inputs: any value may be set at any time.  A degenerate state
 * (non-finite, stiffness <= 0, x3 = x1, singular A W^-1 A^T) gives fmi2Discard
 * at fmi2DoStep with a message naming the value and the time, and finite
 * outputs (u = 0) meanwhile.  A degenerate state before the first step (a
 * master that sets every connector to 0) is replaced by the start values
 * (position_start, velocity_start, equilibrium_start, stiffness_start) with a
 * warning.
 *
 * The law carries the periodic null-space input v(t) of null_input_parameters.h (v = 0
 * by default): u = u0 + n v with v at the controller's time t, and with hold compensation
 * the law at the mid-step prediction takes v(t + h/2) (vsa_held_control_with_null_input).
 * With v_motion_phase (default) t is the motion's phase, t - lag: the lag of the estimate's
 * (x1, x2) behind the desired motion, which the controller integrates from (position_start,
 * velocity_start) with each step (vsa_desired_step, vsa_motion_lag).  In continuous time
 * the lag is 0; in a sampled loop the motion's period is off by O(h^2), and v at the clock
 * would drift out of phase with it (docs/problem1.md, "The two-FMU loop").
 *
 * Model Exchange: the states are the cost integrals, and their derivatives the cost
 * integrands (vsa_cost_terms) at the inputs under the plain law there (no hold: u is
 * evaluated wherever the host's integrator asks).  Together with a Model Exchange plant
 * the host integrates the continuous closed loop with its own solver.  A degenerate input
 * state after initialisation is discarded (fmi2Discard) and u reads 0 there; before it,
 * the start values stand in as in co-simulation.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>

#include "fmu.h"
#include "law_parameters.h"
#include "null_input_parameters.h"
#include "vsa_equations.h"

static const char *const NAMES[N_VARIABLES] = VARIABLE_NAMES_INIT;
static const char *const STATE_NAMES[4] = {"position", "velocity", "equilibrium", "stiffness"};

void model_set_start_values(ModelData *d) {
    int i;
    law_parameters_start(d);
    null_input_start(d);
    d->lambda = START_lambda;
    d->fixed_stiffness = START_fixed_stiffness;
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
    d->hold_start = START_hold_start;
    d->last_step = 0.0;
    d->v_motion_phase = START_v_motion_phase;
    d->phase_lock = 0;
    d->desired[0] = d->position_start;
    d->desired[1] = d->velocity_start;
}

/* The sub-steps of at most this many seconds in which the desired motion advances. */
#define DESIRED_MAX_STEP 1e-3

/* u of the configured law at the state xe and time t, for holding over the next step;
 * with phase_lock v is taken at the motion's phase t - lag (see the top). */
static void control_at(const ModelData *d, const double xe[4], double t, double u[2]) {
    double hold = d->hold_compensation ? d->last_step : 0.0, buf[LAW_TABLE_SIZE];
    int rows;
    const double *c = law_table(d, buf, &rows);
    /* v's phase follows the desired motion phi (d->c), not restore's shaped table */
    double lag = d->phase_lock ? vsa_motion_lag(d->c, N_COEFFICIENTS, N_PHI_POWERS, d->v_period,
                                                d->desired[0], d->desired[1], xe[0], xe[1])
                               : 0.0;
    vsa_held_control_with_null_input(d->mass, c, rows, N_PHI_POWERS, d->W11, d->W12, d->W22,
                                     d->lambda, d->fixed_stiffness, hold,
                                     null_input_at(d, t - lag),
                                     null_input_at(d, t + 0.5 * hold - lag), xe[0], xe[1],
                                     xe[2], xe[3], u);
}

/* Why the state xe admits no control (written into why), or 0 if it does, with the
 * control u there (the law is evaluated once, for the check and the output alike). */
static int degenerate(const ModelData *d, const double xe[4], double t, double u[2],
                      char *why, size_t n) {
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
    control_at(d, xe, t, u);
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
    double u[2];
    char why[160];
    int i;
    if (!d->fresh) {
        for (i = 0; i < 4; i++) xe[i] = d->estimate[i];
        return;
    }
    for (i = 0; i < 4; i++) xe[i] = d->x[i];
    if (!d->started && degenerate(d, xe, inst->time, u, why, sizeof why)) {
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
    if (degenerate(&inst->data, xe, inst->time, u, why, sizeof why)) u[0] = u[1] = 0.0;
}

fmi2Status model_exit_initialization_mode(FmuInstance *inst) {
    ModelData *d = &inst->data;
    if (law_parameters_check(inst) != fmi2OK) return fmi2Error;
    if (null_input_check(inst, NAMES, d->fixed_stiffness) != fmi2OK) return fmi2Error;
    if (!(d->hold_start >= 0.0) || !isfinite(d->hold_start))
        return fmu_model_error(inst, "hold_start = %g must be a finite number >= 0 [s]",
                               d->hold_start);
    if (!(d->stiffness_start > 0.0)) {
        return fmu_model_error(inst, "stiffness_start = %g must be > 0", d->stiffness_start);
    }
    if (d->equilibrium_start == d->position_start) {
        return fmu_model_error(inst, "equilibrium_start = position_start = %g at t = %.10g: "
                               "the manifold stiffness m phi(x1)/(x3 - x1) is undefined there",
                               d->position_start, inst->time);
    }
    d->fresh = 1;
    /* Model Exchange takes no steps: after initialisation the inputs are the plant state */
    d->started = inst->model_exchange;
    d->warned = 0;
    d->last_step = d->hold_start; /* the hold of the first step, as the master announced */
    /* the desired motion only serves v's phase: none to follow while v = 0 */
    d->phase_lock = d->v_motion_phase && !inst->model_exchange && null_input_active(d) >= 0;
    d->desired[0] = d->position_start;
    d->desired[1] = d->velocity_start;
    return fmi2OK;
}

double *model_state(ModelData *d, int k) { return &d->integral[k]; }

fmi2Status model_derivatives(FmuInstance *inst, double dx[N_STATES]) {
    ModelData *d = &inst->data;
    double xe[4], u[2];
    char why[160];
    current_state(inst, xe);
    if (degenerate(d, xe, inst->time, u, why, sizeof why)) {
        fmu_log(inst, fmi2Discard, FmuLogStatusWarning, "input state at t = %.10g: %s",
                inst->time, why);
        return fmi2Discard;
    }
    vsa_cost_terms(d->W11, d->W12, d->W22, d->equilibrium_start, d->stiffness_start, xe[2],
                   xe[3], u[0], u[1], dx);
    return fmi2OK;
}

fmi2Status model_do_step(FmuInstance *inst, double t, double h) {
    ModelData *d = &inst->data;
    double xe[4], u[2], terms[3];
    char why[160];
    int i;
    current_state(inst, xe);
    if (degenerate(d, xe, t, u, why, sizeof why)) {
        fmu_log(inst, fmi2Error, FmuLogStatusError, "%s state at t = %.10g: %s",
                d->fresh ? "input" : "predicted", t, why);
        return fmi2Discard;
    }
    /* the cost of the step along the prediction: exact for x3, x4 linear under u held */
    vsa_held_cost_integrals(d->W11, d->W12, d->W22, d->equilibrium_start, d->stiffness_start,
                            xe[2], xe[3], u[0], u[1], h, terms);
    for (i = 0; i < 3; i++) d->integral[i] += terms[i];
    /* the prediction to t + h: one RK4 step of eq. 10 with u held */
    vsa_actuator_step(d->mass, u[0], u[1], h, h, xe);
    for (i = 0; i < 4; i++) d->estimate[i] = xe[i];
    if (d->phase_lock) {
        long n = vsa_substep_count(h, DESIRED_MAX_STEP);
        vsa_desired_step(d->c, N_COEFFICIENTS, N_PHI_POWERS, h, n > 0 ? n : 1, d->desired);
    }
    d->fresh = 0;
    d->started = 1;
    d->last_step = h;
    return fmi2OK;
}

/* The slot of a fixed Real parameter that is not the law's, or NULL. */
static double *own_parameter(ModelData *d, fmi2ValueReference vr) {
    switch ((ValueReference)vr) {
        case vr_lambda: return &d->lambda;
        case vr_equilibrium_start: return &d->equilibrium_start;
        case vr_stiffness_start: return &d->stiffness_start;
        case vr_position_start: return &d->position_start;
        case vr_velocity_start: return &d->velocity_start;
        case vr_hold_start: return &d->hold_start;
        default: return NULL;
    }
}

fmi2Status model_get_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real *value) {
    ModelData *d = &inst->data;
    const double *slot = law_parameter(d, vr), *c;
    double u[2], xe[4], buf[LAW_TABLE_SIZE];
    int rows;
    if (!slot) slot = own_parameter(d, vr);
    if (!slot) slot = null_input_parameter(d, vr);
    if (slot) {
        *value = *slot;
        return fmi2OK;
    }
    switch ((ValueReference)vr) {
        case vr_position: case vr_velocity: case vr_equilibrium: case vr_stiffness:
            *value = d->x[vr - vr_position];
            return fmi2OK;
        case vr_equilibrium_rate: control(inst, u); *value = u[0]; return fmi2OK;
        case vr_stiffness_rate: control(inst, u); *value = u[1]; return fmi2OK;
        case vr_residual:
            current_state(inst, xe);
            c = law_table(d, buf, &rows);
            *value = vsa_manifold_residual(d->mass, c, rows, N_PHI_POWERS,
                                           xe[0], xe[1], xe[2], xe[3]);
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

fmi2Status model_set_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real v) {
    ModelData *d = &inst->data;
    double *slot = law_parameter(d, vr);
    if (slot) return fmu_set_parameter(inst, NAMES[vr], slot, v, law_is_nonnegative(vr));
    slot = own_parameter(d, vr);
    if (slot)
        return fmu_set_parameter(inst, NAMES[vr], slot, v, vr == vr_lambda || vr == vr_hold_start);
    slot = null_input_parameter(d, vr);
    if (slot) return fmu_set_parameter(inst, NAMES[vr], slot, v, vr == vr_v_period);
    switch ((ValueReference)vr) {
        case vr_position: case vr_velocity: case vr_equilibrium: case vr_stiffness:
            /* any value is accepted; a degenerate state is reported by fmi2DoStep */
            d->x[vr - vr_position] = v;
            d->fresh = 1;
            return fmi2OK;
        case vr_fixed_stiffness: case vr_hold_compensation: case vr_v_motion_phase:
            return fmu_usage_error(inst, "fmi2SetReal: value reference %u is a Boolean", vr);
        case vr_equilibrium_rate: case vr_stiffness_rate: case vr_residual: case vr_cost:
        case vr_cost_equilibrium: case vr_cost_stiffness: case vr_cost_control:
            return fmu_usage_error(inst, "fmi2SetReal: value reference %u is an output and "
                                   "cannot be set", vr);
        default: break;
    }
    return fmu_usage_error(inst, "fmi2SetReal: no Real variable with value reference %u", vr);
}

static const FmuBoolean BOOLEANS[] = {
    {vr_fixed_stiffness, "fixed_stiffness", offsetof(ModelData, fixed_stiffness)},
    {vr_hold_compensation, "hold_compensation", offsetof(ModelData, hold_compensation)},
    {vr_v_motion_phase, "v_motion_phase", offsetof(ModelData, v_motion_phase)}};

fmi2Status model_get_boolean(FmuInstance *inst, fmi2ValueReference vr, fmi2Boolean *value) {
    return fmu_get_boolean(inst, BOOLEANS, 3, vr, value);
}

fmi2Status model_set_boolean(FmuInstance *inst, fmi2ValueReference vr, fmi2Boolean value) {
    return fmu_set_boolean(inst, BOOLEANS, 3, vr, value);
}
