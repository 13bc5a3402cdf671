/*
 * config.h - identity, value references and data of the PhysicalActuator FMU:
 * output mass, antagonistic power-law springs and two servo-driven motors
 * (see fmu_src/INTERFACE.md).
 */
#ifndef PHYSICAL_ACTUATOR_CONFIG_H
#define PHYSICAL_ACTUATOR_CONFIG_H

#define MODEL_IDENTIFIER_STRING "PhysicalActuator"
#define MODEL_GUID "{92478ef5-55e4-4fea-a34a-7744681ef58d}"

/* DefaultExperiment of modelDescription.xml. */
#define DEFAULT_STOP_TIME 100.0
#define DEFAULT_STEP_SIZE 1e-3

/* Value references, in the order of the INTERFACE.md table (one numbering
 * across Real and Boolean variables). */
typedef enum {
    vr_mass = 0,
    vr_position_start,
    vr_velocity_start,
    vr_equilibrium_start,
    vr_stiffness_start,
    vr_max_step,
    vr_spring_exponent,
    vr_spring_constant,
    vr_motor1_inertia,
    vr_motor2_inertia,
    vr_bandwidth,
    vr_damping,
    vr_spring_feedforward, /* Boolean */
    vr_equilibrium_rate,
    vr_stiffness_rate,
    vr_position,
    vr_velocity,
    vr_equilibrium,
    vr_stiffness,
    vr_force,
    vr_motor1_position,
    vr_motor2_position,
    vr_motor1_velocity,
    vr_motor2_velocity,
    vr_motor1_torque,
    vr_motor2_torque,
    vr_motor_power,
    vr_motor_work,
    vr_motor_work_per_motor,
    vr_equilibrium_demand,
    vr_stiffness_demand
} ValueReference;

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
    /* inputs, held over a communication step */
    double equilibrium_rate;  /* u1 [m/s] */
    double stiffness_rate;    /* u2 [N/(m s)] */
    /* plant state y = (r, v, q1, q2, q1', q2', r-bar_d, k_d) and motor work (E_abs, E_sum) */
    double y[8];
    double work[2];
} ModelData;

#endif /* PHYSICAL_ACTUATOR_CONFIG_H */
