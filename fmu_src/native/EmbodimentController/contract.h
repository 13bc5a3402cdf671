/*
 * contract.h - the EmbodimentController contract for the native C FMU.
 * Generated from fmu_src/contract/EmbodimentController.toml by `vsa-embody build-fmus`;
 * do not edit.
 */
#ifndef EMBODIMENT_CONTROLLER_CONTRACT_H
#define EMBODIMENT_CONTROLLER_CONTRACT_H

#define MODEL_IDENTIFIER_STRING "EmbodimentController"
#define MODEL_GUID "{6e747f44-1c83-5684-97dc-d3551ac80420}"

/* DefaultExperiment of modelDescription.xml. */
#define DEFAULT_START_TIME 0.0
#define DEFAULT_STOP_TIME 100.0
#define DEFAULT_STEP_SIZE 0.001

/* Value references (one numbering across all types). */
typedef enum {
    vr_mass = 0, /* parameter Real [kg]: output inertia m */
    vr_c0 = 1, /* parameter Real [m/s2]: coefficient of x1^0 in phi(x1) = sum c_i x1^i */
    vr_c1 = 2, /* parameter Real [1/s2]: coefficient of x1^1 in phi(x1) = sum c_i x1^i */
    vr_c2 = 3, /* parameter Real [1/(m.s2)]: coefficient of x1^2 in phi(x1) = sum c_i x1^i */
    vr_c3 = 4, /* parameter Real [1/(m2.s2)]: coefficient of x1^3 in phi(x1) = sum c_i x1^i */
    vr_c4 = 5, /* parameter Real [1/(m3.s2)]: coefficient of x1^4 in phi(x1) = sum c_i x1^i */
    vr_c5 = 6, /* parameter Real [1/(m4.s2)]: coefficient of x1^5 in phi(x1) = sum c_i x1^i */
    vr_c6 = 7, /* parameter Real [1/(m5.s2)]: coefficient of x1^6 in phi(x1) = sum c_i x1^i */
    vr_c7 = 8, /* parameter Real [1/(m6.s2)]: coefficient of x1^7 in phi(x1) = sum c_i x1^i */
    vr_W11 = 9, /* parameter Real [kg]: control metric W (pseudo mass matrix M~, eq. 9), entry (1,1); W must be symmetric positive definite */
    vr_W12 = 10, /* parameter Real [m.s2]: control metric W, entry (1,2) = (2,1) */
    vr_W22 = 11, /* parameter Real [m2.s4/kg]: control metric W, entry (2,2) */
    vr_lambda = 12, /* parameter Real [1/s]: stabilisation gain: dh/dt = -lambda h (0 = the paper's law) */
    vr_fixed_stiffness = 13, /* parameter Boolean: comparison case u2 = 0 */
    vr_weight_equilibrium = 14, /* parameter Real [1/(m2.s)]: weight of (x3 - x3°)^2 in J (reported preset) */
    vr_weight_stiffness = 15, /* parameter Real [m2/(N2.s)]: weight of (x4 - x4°)^2 in J */
    vr_weight_control = 16, /* parameter Real [1/(J.s)]: weight of u^T W u in J */
    vr_equilibrium_start = 17, /* parameter Real [m]: x3° for the cost's deviation term */
    vr_stiffness_start = 18, /* parameter Real [N/m]: x4° for the cost's deviation term */
    vr_position = 19, /* input Real [m]: plant output x1 */
    vr_velocity = 20, /* input Real [m/s]: plant output x2 */
    vr_equilibrium = 21, /* input Real [m]: plant output x3 */
    vr_stiffness = 22, /* input Real [N/m]: plant output x4 */
    vr_equilibrium_rate = 23, /* output Real [m/s]: u1 = dr̄/dt */
    vr_stiffness_rate = 24, /* output Real [N/(m.s)]: u2 = dk/dt */
    vr_residual = 25, /* output Real [m/s2]: manifold residual h = x4 (x3 - x1)/m - phi(x1) */
    vr_cost = 26, /* output Real [1]: running cost J = w_eq I_eq + w_k I_k + w_u I_u */
    vr_cost_equilibrium = 27, /* output Real [m2.s]: I_eq = ∫ (x3 - x3°)^2 dt */
    vr_cost_stiffness = 28, /* output Real [N2.s/m2]: I_k = ∫ (x4 - x4°)^2 dt */
    vr_cost_control = 29, /* output Real [J.s]: I_u = ∫ u^T W u dt */
    vr_hold_compensation = 30, /* parameter Boolean: hold u from the law at the state predicted half a communication step ahead (second-order zero-order hold); false: u(x(t)) */
    vr_position_start = 31, /* parameter Real [m]: x1° the controller starts from when a master gives it a degenerate state (e.g. zeros) at the start time */
    vr_velocity_start = 32 /* parameter Real [m/s]: x2° the controller starts from when a master gives it a degenerate state at the start time */
} ValueReference;

#define N_VARIABLES 33

/* Start values. */
#define START_mass 1.0
#define START_c0 3.0
#define START_c1 2.0
#define START_c2 0.0
#define START_c3 -1.0
#define START_c4 0.0
#define START_c5 0.0
#define START_c6 0.0
#define START_c7 0.0
#define START_W11 1.0
#define START_W12 0.0
#define START_W22 4.0
#define START_lambda 0.0
#define START_fixed_stiffness 0
#define START_weight_equilibrium 1.0
#define START_weight_stiffness 1.0
#define START_weight_control 0.0
#define START_equilibrium_start -0.14110075567617883
#define START_stiffness_start 3.7656693989061605
#define START_position -2.0
#define START_velocity 0.0
#define START_equilibrium -0.14110075567617883
#define START_stiffness 3.7656693989061605
#define START_hold_compensation 1
#define START_position_start -2.0
#define START_velocity_start 0.0

/* Variable names by value reference, as an array initialiser. */
#define VARIABLE_NAMES_INIT {"mass", "c0", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "W11", "W12", "W22", "lambda", "fixed_stiffness", "weight_equilibrium", "weight_stiffness", "weight_control", "equilibrium_start", "stiffness_start", "position", "velocity", "equilibrium", "stiffness", "equilibrium_rate", "stiffness_rate", "residual", "cost", "cost_equilibrium", "cost_stiffness", "cost_control", "hold_compensation", "position_start", "velocity_start"}
/* 1 where the variable is an input (the master's value), by value reference. */
#define VARIABLE_IS_INPUT_INIT {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}
/* 1 where the variable is a parameter, by value reference. */
#define VARIABLE_IS_PARAMETER_INIT {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1}

#endif /* EMBODIMENT_CONTROLLER_CONTRACT_H */
