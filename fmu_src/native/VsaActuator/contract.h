/*
 * contract.h - the VsaActuator contract for the native C FMU.
 * Generated from fmu_src/contract/VsaActuator.toml by `vsa-embody build-fmus`;
 * do not edit.
 */
#ifndef VSA_ACTUATOR_CONTRACT_H
#define VSA_ACTUATOR_CONTRACT_H

#define MODEL_IDENTIFIER_STRING "VsaActuator"
#define MODEL_GUID "{bd122b63-a67c-55b8-aaf6-322f8a1ef993}"

/* DefaultExperiment of modelDescription.xml. */
#define DEFAULT_START_TIME 0.0
#define DEFAULT_STOP_TIME 100.0
#define DEFAULT_STEP_SIZE 0.001

/* Value references (one numbering across all types). */
typedef enum {
    vr_mass = 0, /* parameter Real [kg]: output inertia m */
    vr_position_start = 1, /* parameter Real [m]: initial output position x1° (r) */
    vr_velocity_start = 2, /* parameter Real [m/s]: initial output velocity x2° */
    vr_equilibrium_start = 3, /* parameter Real [m]: initial spring equilibrium x3° (r̄) */
    vr_stiffness_start = 4, /* parameter Real [N/m]: initial stiffness x4° (k), must be > 0 */
    vr_max_step = 5, /* parameter Real [s]: largest internal RK4 sub-step inside one communication step */
    vr_equilibrium_rate = 6, /* input Real [m/s]: u1 = dr̄/dt, held over the communication step */
    vr_stiffness_rate = 7, /* input Real [N/(m.s)]: u2 = dk/dt, held over the communication step */
    vr_position = 8, /* output Real [m]: output position x1 = r */
    vr_velocity = 9, /* output Real [m/s]: output velocity x2 = ṙ */
    vr_equilibrium = 10, /* output Real [m]: spring equilibrium x3 = r̄ */
    vr_stiffness = 11, /* output Real [N/m]: apparent stiffness x4 = k */
    vr_force = 12 /* output Real [N]: spring force on the load tau = x4 (x3 - x1) */
} ValueReference;

#define N_VARIABLES 13

/* Start values. */
#define START_mass 1.0
#define START_position_start -2.0
#define START_velocity_start 0.0
#define START_equilibrium_start -0.1
#define START_stiffness_start 3.68421052631579
#define START_max_step 0.001
#define START_equilibrium_rate 0.0
#define START_stiffness_rate 0.0

/* Model Exchange: the continuous states in state-vector order, and
 * the value references of their derivatives der(<state>):
 * DERIVATIVE_VR0 + k for state k (after the contract's variables and
 * FMI 3's time at N_VARIABLES). */
#define N_STATES 4
#define STATE_VR_INIT {vr_position, vr_velocity, vr_equilibrium, vr_stiffness}
#define DERIVATIVE_VR0 14

/* Variable names by value reference, as an array initialiser. */
#define VARIABLE_NAMES_INIT {"mass", "position_start", "velocity_start", "equilibrium_start", "stiffness_start", "max_step", "equilibrium_rate", "stiffness_rate", "position", "velocity", "equilibrium", "stiffness", "force"}
/* 1 where the variable is an input (the master's value), by value reference. */
#define VARIABLE_IS_INPUT_INIT {0, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0}
/* 1 where the variable is a parameter, by value reference. */
#define VARIABLE_IS_PARAMETER_INIT {1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0}
/* FMI 3: number of values of the variable with this value reference (1 a
 * scalar, n an array of n elements, whose further elements are 0: they are
 * FMI 2's scalars only), by value reference. */
#define VARIABLE_FMI3_SIZE_INIT {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}

#endif /* VSA_ACTUATOR_CONTRACT_H */
