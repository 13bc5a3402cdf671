/*
 * model.c - PhysicalActuator: output mass, antagonistic power-law springs and
 * two servo-driven motors as an FMI 2.0 co-simulation model.
 *
 * The equations are vsa_physical.c (the C twin of plant_equations.py).
 * fmi2DoStep(t, h) integrates the plant state and the motor work over
 * [t, t + h] with the inputs held, by ceil(h / max_step) equal RK4 sub-steps
 * (vsa_power_law_step; a max_step that is not > 0 or needs more than VSA_MAX_SUBSTEPS is
 * an error).
 * The motors start at S^-1(x3°, x4°) moving at the reference velocity of the
 * inputs held at the end of initialisation.  Leaving the plant's domain
 * (stiffness demand <= 0, motors crossing q2 <= q1, a non-finite state) is an
 * error, logged with the values and the time; the last valid state is kept.
 *
 * Model Exchange: the states are y and the motor work, their derivatives
 * vsa_power_law_rhs and vsa_motor_work_rates, the right-hand side the RK4
 * sub-steps integrate; a state outside the plant's domain is discarded.
 */
#include <math.h>

#include "fmu.h"
#include "vsa_equations.h" /* VSA_MAX_SUBSTEPS */
#include "vsa_physical.h"

static const char *const PARAMETER_NAMES[N_VARIABLES] = VARIABLE_NAMES_INIT;

static const double PARAMETER_STARTS[N_REAL_PARAMETERS] = {
    START_mass, START_position_start, START_velocity_start, START_equilibrium_start,
    START_stiffness_start, START_max_step, START_spring_exponent, START_spring_constant,
    START_motor1_inertia, START_motor2_inertia, START_bandwidth, START_damping};

#define P(d, name) ((d)->parameter[vr_##name])

static void plant_parameters(const ModelData *d, VsaPlantParams *params) {
    vsa_power_law_parameters(P(d, mass), P(d, spring_constant), P(d, spring_exponent),
                             P(d, motor1_inertia), P(d, motor2_inertia), P(d, bandwidth),
                             P(d, damping), d->spring_feedforward,
                             d->exponential_springs ? VSA_LAW_SINH : VSA_LAW_POWER, params);
}

/* Value reference of the first parameter that must be > 0 and is not, or -1. */
static int non_positive_parameter(const ModelData *d) {
    static const ValueReference positive[] = {vr_mass, vr_max_step, vr_spring_constant,
                                              vr_motor1_inertia, vr_motor2_inertia,
                                              vr_bandwidth, vr_damping};
    size_t i;
    for (i = 0; i < sizeof positive / sizeof positive[0]; i++) {
        if (!(d->parameter[positive[i]] > 0.0)) return (int)positive[i];
    }
    return -1;
}

/* The least stiffness of the spring law (0, or 2 a p for the sinh law). */
static double min_stiffness(const ModelData *d) {
    return vsa_law_min_stiffness(d->exponential_springs ? VSA_LAW_SINH : VSA_LAW_POWER,
                                 P(d, spring_constant), P(d, spring_exponent));
}

/* Whether spring_exponent suits the law: p > 1 for the power law, a rate > 0 for sinh. */
static int exponent_valid(const ModelData *d) {
    return d->exponential_springs ? P(d, spring_exponent) > 0.0 : P(d, spring_exponent) > 1.0;
}

static int parameters_valid(const ModelData *d) {
    return non_positive_parameter(d) < 0 && exponent_valid(d)
           && P(d, stiffness_start) > min_stiffness(d);
}

/* Before the end of initialisation the state follows the start values and the
 * inputs (NaN where they define none), so outputs read in initialization mode
 * show the initial state. */
static void sync_initial_state(FmuInstance *inst) {
    ModelData *d = &inst->data;
    VsaPlantParams params;
    int i;
    if (!(inst->phase & (FmuInstantiated | FmuInitializationMode))) return;
    d->work[0] = d->work[1] = 0.0;
    plant_parameters(d, &params);
    if (!parameters_valid(d)
        || vsa_power_law_initial_state(&params, P(d, position_start), P(d, velocity_start),
                                       P(d, equilibrium_start), P(d, stiffness_start),
                                       d->equilibrium_rate, d->stiffness_rate, d->y)
               != VSA_PLANT_OK) {
        for (i = 0; i < VSA_PLANT_N_STATES; i++) d->y[i] = NAN;
    }
}

void model_set_start_values(ModelData *d) {
    VsaPlantParams params;
    int i;
    for (i = 0; i < N_REAL_PARAMETERS; i++) d->parameter[i] = PARAMETER_STARTS[i];
    d->spring_feedforward = START_spring_feedforward;
    d->exponential_springs = START_exponential_springs;
    d->equilibrium_rate = START_equilibrium_rate;
    d->stiffness_rate = START_stiffness_rate;
    d->work[0] = d->work[1] = 0.0;
    plant_parameters(d, &params);
    if (vsa_power_law_initial_state(&params, P(d, position_start), P(d, velocity_start),
                                    P(d, equilibrium_start), P(d, stiffness_start), 0.0, 0.0,
                                    d->y) != VSA_PLANT_OK) {
        for (i = 0; i < VSA_PLANT_N_STATES; i++) d->y[i] = NAN;
    }
}

fmi2Status model_exit_initialization_mode(FmuInstance *inst) {
    ModelData *d = &inst->data;
    int bad = non_positive_parameter(d);
    sync_initial_state(inst);
    if (bad >= 0) {
        return fmu_model_error(inst, "%s = %g must be > 0", PARAMETER_NAMES[bad],
                               d->parameter[bad]);
    }
    if (!exponent_valid(d)) {
        return d->exponential_springs
                   ? fmu_model_error(inst, "spring_exponent = %g must be > 0 (the rate of the "
                                     "exponential springs)", P(d, spring_exponent))
                   : fmu_model_error(inst, "spring_exponent = %g must be > 1 (p = 1 has a "
                                     "constant stiffness)", P(d, spring_exponent));
    }
    if (!(P(d, stiffness_start) > min_stiffness(d))) {
        return d->exponential_springs
                   ? fmu_model_error(inst, "stiffness_start = %g at t = %.10g must be > %g, "
                                     "the least stiffness of the exponential springs",
                                     P(d, stiffness_start), inst->time, min_stiffness(d))
                   : fmu_model_error(inst, "stiffness_start = %g at t = %.10g must be > 0 "
                                     "(Remark 1)", P(d, stiffness_start), inst->time);
    }
    return fmi2OK;
}

/* The outputs that are not states: (r-bar(q), k(q), F, tau1, tau2, power), NaN where
 * the state defines none. */
static void derived_outputs(const ModelData *d, double out[6]) {
    VsaPlantParams params;
    int i;
    plant_parameters(d, &params);
    if (vsa_power_law_outputs(&params, d->y, d->equilibrium_rate, d->stiffness_rate, out)
        != VSA_PLANT_OK) {
        for (i = 0; i < 6; i++) out[i] = NAN;
    }
}

/* Value references of the outputs of derived_outputs, in its order. */
static const ValueReference DERIVED_VR[6] = {vr_equilibrium, vr_stiffness, vr_force,
                                             vr_motor1_torque, vr_motor2_torque,
                                             vr_motor_power};

/* The derived outputs after a step, evaluated once: an error naming the first that is not
 * finite.  The glue's after-step probe skips them (PROBE_SKIP_INIT in config.h), which
 * would otherwise evaluate them once per output; the states and the work it still reads. */
static fmi2Status check_derived_outputs(FmuInstance *inst, double t, double h) {
    double out[6];
    int i;
    derived_outputs(&inst->data, out);
    for (i = 0; i < 6; i++) {
        if (!isfinite(out[i])) {
            return fmu_model_error(inst, "%s = %g is not finite after the step from "
                                   "t = %.10g by h = %g (inputs or parameters too extreme)",
                                   PARAMETER_NAMES[DERIVED_VR[i]], out[i], t, h);
        }
    }
    return fmi2OK;
}

fmi2Status model_do_step(FmuInstance *inst, double t, double h) {
    ModelData *d = &inst->data;
    VsaPlantParams params;
    double elapsed = 0.0, u1 = d->equilibrium_rate, u2 = d->stiffness_rate;
    int status;
    if (fmu_check_finite(inst, "equilibrium_rate", u1) != fmi2OK
        || fmu_check_finite(inst, "stiffness_rate", u2) != fmi2OK)
        return fmi2Error;
    plant_parameters(d, &params);
    status = vsa_power_law_step(&params, d->y, d->work, u1, u2, h, P(d, max_step), &elapsed);
    switch (status) {
        case VSA_PLANT_OK: return check_derived_outputs(inst, t, h);
        case VSA_PLANT_BAD_STEP: /* vsa_substep_count refused; the state untouched */
            return fmu_substep_refusal(inst, t, h, P(d, max_step), VSA_MAX_SUBSTEPS);
        case VSA_PLANT_DEMAND_STIFFNESS:
            return fmu_model_error(inst, "stiffness demand k_d = %g at t = %.10g reaches <= 0 "
                                   "within the next RK4 sub-step (stiffness_rate = %g): "
                                   "S^-1(r-bar_d, k_d) is undefined, the stiffness must stay "
                                   "> 0 (Remark 1)", d->y[7], t + elapsed, u2);
        case VSA_PLANT_CONFIGURATION:
            return fmu_model_error(inst, "motor positions q1 = %g, q2 = %g at t = %.10g reach "
                                   "q2 <= q1 within the next RK4 sub-step: no spring is "
                                   "elongated at the output, the stiffness k(q) falls to <= 0 "
                                   "(Remark 1)", d->y[2], d->y[3], t + elapsed);
        default:
            return fmu_model_error(inst, "the plant state becomes non-finite in the RK4 "
                                   "sub-step after t = %.10g (last state y = %g, %g, %g, %g, "
                                   "%g, %g, %g, %g)", t + elapsed, d->y[0], d->y[1], d->y[2],
                                   d->y[3], d->y[4], d->y[5], d->y[6], d->y[7]);
    }
}

double *model_state(ModelData *d, int k) {
    return k < VSA_PLANT_N_STATES ? &d->y[k] : &d->work[k - VSA_PLANT_N_STATES];
}

fmi2Status model_derivatives(FmuInstance *inst, double dx[N_STATES]) {
    const ModelData *d = &inst->data;
    VsaPlantParams params;
    double tau[2];
    const double qdot[2] = {d->y[4], d->y[5]};
    int status = vsa_check_state(d->y, VSA_PLANT_N_STATES);
    plant_parameters(d, &params);
    if (status == VSA_PLANT_OK)
        status = vsa_power_law_rhs(&params, d->y, d->equilibrium_rate, d->stiffness_rate, dx,
                                   tau);
    if (status != VSA_PLANT_OK) {
        fmu_log(inst, fmi2Discard, FmuLogStatusWarning, "the state at t = %.10g is outside the "
                "plant's domain (%s): y = %g, %g, %g, %g, %g, %g, %g, %g", inst->time,
                status == VSA_PLANT_DEMAND_STIFFNESS ? "stiffness demand k_d <= 0"
                : status == VSA_PLANT_CONFIGURATION ? "motors at q2 <= q1"
                : "not finite", d->y[0], d->y[1], d->y[2], d->y[3], d->y[4], d->y[5], d->y[6],
                d->y[7]);
        return fmi2Discard;
    }
    vsa_motor_work_rates(tau, qdot, dx + VSA_PLANT_N_STATES);
    return fmi2OK;
}

fmi2Status model_get_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real *value) {
    const ModelData *d = &inst->data;
    double out[6];
    if (vr < N_REAL_PARAMETERS) {
        *value = d->parameter[vr];
        return fmi2OK;
    }
    switch ((ValueReference)vr) {
        case vr_equilibrium_rate: *value = d->equilibrium_rate; return fmi2OK;
        case vr_stiffness_rate: *value = d->stiffness_rate; return fmi2OK;
        case vr_position: *value = d->y[0]; return fmi2OK;
        case vr_velocity: *value = d->y[1]; return fmi2OK;
        case vr_motor1_position: *value = d->y[2]; return fmi2OK;
        case vr_motor2_position: *value = d->y[3]; return fmi2OK;
        case vr_motor1_velocity: *value = d->y[4]; return fmi2OK;
        case vr_motor2_velocity: *value = d->y[5]; return fmi2OK;
        case vr_equilibrium_demand: *value = d->y[6]; return fmi2OK;
        case vr_stiffness_demand: *value = d->y[7]; return fmi2OK;
        case vr_motor_work: *value = d->work[0]; return fmi2OK;
        case vr_motor_work_per_motor: *value = d->work[1]; return fmi2OK;
        case vr_equilibrium: derived_outputs(d, out); *value = out[0]; return fmi2OK;
        case vr_stiffness: derived_outputs(d, out); *value = out[1]; return fmi2OK;
        case vr_force: derived_outputs(d, out); *value = out[2]; return fmi2OK;
        case vr_motor1_torque: derived_outputs(d, out); *value = out[3]; return fmi2OK;
        case vr_motor2_torque: derived_outputs(d, out); *value = out[4]; return fmi2OK;
        case vr_motor_power: derived_outputs(d, out); *value = out[5]; return fmi2OK;
        default: break;
    }
    return fmu_usage_error(inst, "fmi2GetReal: no Real variable with value reference %u", vr);
}

fmi2Status model_set_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real v) {
    ModelData *d = &inst->data;
    if (vr < N_REAL_PARAMETERS) {
        /* fixed parameters (fmu_set_parameter); the initial state follows them */
        if (fmu_set_parameter(inst, PARAMETER_NAMES[vr], &d->parameter[vr], v, 0) != fmi2OK)
            return fmi2Error;
        sync_initial_state(inst);
        return fmi2OK;
    }
    switch ((ValueReference)vr) {
        case vr_equilibrium_rate:
            if (fmu_check_finite(inst, "equilibrium_rate", v) != fmi2OK) return fmi2Error;
            d->equilibrium_rate = v;
            sync_initial_state(inst);
            return fmi2OK;
        case vr_stiffness_rate:
            if (fmu_check_finite(inst, "stiffness_rate", v) != fmi2OK) return fmi2Error;
            d->stiffness_rate = v;
            sync_initial_state(inst);
            return fmi2OK;
        case vr_spring_feedforward:
        case vr_exponential_springs:
            break;
        default:
            if (vr <= vr_stiffness_demand) {
                return fmu_usage_error(inst, "fmi2SetReal: value reference %u is an output and "
                                       "cannot be set", vr);
            }
    }
    return fmu_usage_error(inst, "fmi2SetReal: no Real variable with value reference %u", vr);
}

static const FmuBoolean BOOLEANS[] = {
    {vr_spring_feedforward, "spring_feedforward", offsetof(ModelData, spring_feedforward)},
    {vr_exponential_springs, "exponential_springs", offsetof(ModelData, exponential_springs)}};

#define N_BOOLEANS (sizeof BOOLEANS / sizeof BOOLEANS[0])

fmi2Status model_get_boolean(FmuInstance *inst, fmi2ValueReference vr, fmi2Boolean *value) {
    return fmu_get_boolean(inst, BOOLEANS, N_BOOLEANS, vr, value);
}

fmi2Status model_set_boolean(FmuInstance *inst, fmi2ValueReference vr, fmi2Boolean value) {
    fmi2Status status = fmu_set_boolean(inst, BOOLEANS, N_BOOLEANS, vr, value);
    if (status == fmi2OK) sync_initial_state(inst);
    return status;
}
