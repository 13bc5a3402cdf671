/*
 * config.h - identity, value references and data of the PhysicalActuator FMU:
 * output mass, antagonistic springs (power law or the qbmove's sinh law) and two
 * servo-driven motors
 * (variables: fmu_src/contract/PhysicalActuator.toml).
 */
#ifndef PHYSICAL_ACTUATOR_CONFIG_H
#define PHYSICAL_ACTUATOR_CONFIG_H

/* Identity, GUID, DefaultExperiment, value references (vr_<name>), start values
 * (START_<name>) and names: generated from fmu_src/contract/PhysicalActuator.toml. */
#include "contract.h"

/* Real outputs the glue's finiteness probe after each step skips (designated initialisers,
 * by value reference): the derived outputs, which model_do_step evaluates once and checks
 * itself (model.c, check_derived_outputs).  A restored state is still probed for them. */
#define PROBE_SKIP_INIT {[vr_equilibrium] = 1, [vr_stiffness] = 1, [vr_force] = 1, \
                         [vr_motor1_torque] = 1, [vr_motor2_torque] = 1, [vr_motor_power] = 1}

/* Number of Real parameters (value references 0 .. N_REAL_PARAMETERS - 1). */
#define N_REAL_PARAMETERS 12

/* Everything the FMU remembers; an FMU state is a copy of it. */
typedef struct {
    /* Real parameters in value-reference order: mass, position_start,
     * velocity_start, equilibrium_start, stiffness_start, max_step,
     * spring_exponent, spring_constant, motor1_inertia, motor2_inertia,
     * bandwidth, damping */
    double parameter[N_REAL_PARAMETERS];
    int spring_feedforward;   /* fmi2Boolean */
    int exponential_springs;  /* fmi2Boolean: the sinh law (VSA_LAW_SINH) */
    /* inputs, held over a communication step */
    double equilibrium_rate;  /* u1 [m/s] */
    double stiffness_rate;    /* u2 [N/(m s)] */
    /* plant state y = (r, v, q1, q2, q1', q2', r-bar_d, k_d) and motor work (E_abs, E_sum) */
    double y[8];
    double work[2];
} ModelData;

#endif /* PHYSICAL_ACTUATOR_CONFIG_H */
