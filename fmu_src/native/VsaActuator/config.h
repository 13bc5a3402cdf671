/*
 * config.h - identity, value references and data of the VsaActuator FMU:
 * the variable stiffness actuator of eq. 10 (see fmu_src/INTERFACE.md).
 */
#ifndef VSA_ACTUATOR_CONFIG_H
#define VSA_ACTUATOR_CONFIG_H

#define MODEL_IDENTIFIER_STRING "VsaActuator"
#define MODEL_GUID "{cc9f0ba2-251a-4102-af44-3c55042e6767}"

/* DefaultExperiment of modelDescription.xml. */
#define DEFAULT_STOP_TIME 100.0
#define DEFAULT_STEP_SIZE 1e-3

/* Value references, in the order of the INTERFACE.md table. */
typedef enum {
    vr_mass = 0,
    vr_position_start,
    vr_velocity_start,
    vr_equilibrium_start,
    vr_stiffness_start,
    vr_max_step,
    vr_equilibrium_rate,
    vr_stiffness_rate,
    vr_position,
    vr_velocity,
    vr_equilibrium,
    vr_stiffness,
    vr_force
} ValueReference;

/* Everything the FMU remembers; an FMU state is a copy of it. */
typedef struct {
    /* parameters */
    double mass;              /* m, output inertia [kg] */
    double position_start;    /* x1 at t0 [m] */
    double velocity_start;    /* x2 at t0 [m/s] */
    double equilibrium_start; /* x3 at t0 [m] */
    double stiffness_start;   /* x4 at t0 [N/m] */
    double max_step;          /* largest RK4 sub-step [s] */
    /* inputs, held over a communication step */
    double equilibrium_rate;  /* u1 = d x3/dt [m/s] */
    double stiffness_rate;    /* u2 = d x4/dt [N/(m s)] */
    /* state x = (x1, x2, x3, x4) = (r, r', r-bar, k) */
    double x[4];
} ModelData;

#endif /* VSA_ACTUATOR_CONFIG_H */
