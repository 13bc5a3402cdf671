/*
 * contract.h - the EmbodiedActuator contract for the native C FMU.
 * Generated from fmu_src/contract/EmbodiedActuator.toml by `vsa-embody build-fmus`;
 * do not edit.
 */
#ifndef EMBODIED_ACTUATOR_CONTRACT_H
#define EMBODIED_ACTUATOR_CONTRACT_H

#define MODEL_IDENTIFIER_STRING "EmbodiedActuator"
#define MODEL_GUID "{1a4e3301-e34a-508f-89c2-fa63f3fa35a4}"

/* DefaultExperiment of modelDescription.xml. */
#define DEFAULT_START_TIME 0.0
#define DEFAULT_STOP_TIME 100.0
#define DEFAULT_STEP_SIZE 0.01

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
    vr_weight_equilibrium = 12, /* parameter Real [1/(m2.s)]: weight of I_eq = ∫ (x3 - x3°)^2 dt in J */
    vr_weight_stiffness = 13, /* parameter Real [m2/(N2.s)]: weight of I_k = ∫ (x4 - x4°)^2 dt in J */
    vr_weight_control = 14, /* parameter Real [1/(J.s)]: weight of I_u = ∫ u^T W u dt in J */
    vr_position_start = 15, /* parameter Real [m]: initial output position x1° (r) */
    vr_velocity_start = 16, /* parameter Real [m/s]: initial output velocity x2° */
    vr_equilibrium_start = 17, /* parameter Real [m]: initial spring equilibrium x3° (r̄), must differ from position_start */
    vr_stiffness_start = 18, /* parameter Real [N/m]: initial stiffness x4°; 0 = on the manifold, m phi(x1°)/(x3° - x1°); a value > 0 must agree with it to 1e-9 (relative) */
    vr_max_step = 19, /* parameter Real [s]: largest internal RK4 sub-step; the law is evaluated at every stage, so J does not depend on the communication step */
    vr_disturbance_force = 20, /* input Real [N]: external force on the load, held over the communication step (0 = undisturbed) */
    vr_stabilisation = 21, /* input Real [1/s]: stabilisation gain lambda >= 0 of the law: dh/dt = -lambda h, held over the communication step */
    vr_position = 22, /* output Real [m]: output position x1 = r */
    vr_velocity = 23, /* output Real [m/s]: output velocity x2 = ṙ */
    vr_equilibrium = 24, /* output Real [m]: spring equilibrium x3 = r̄ */
    vr_stiffness = 25, /* output Real [N/m]: apparent stiffness x4 = k */
    vr_force = 26, /* output Real [N]: spring force on the load tau = x4 (x3 - x1) */
    vr_equilibrium_rate = 27, /* output Real [m/s]: u1 = dr̄/dt of the law at the current state */
    vr_stiffness_rate = 28, /* output Real [N/(m.s)]: u2 = dk/dt of the law at the current state */
    vr_control_power = 29, /* output Real [J]: u^T W u, the rates' squared norm in the metric W = M~ (twice the motors' kinetic energy) */
    vr_residual = 30, /* output Real [m/s2]: manifold residual h = x4 (x3 - x1)/m - phi(x1, x2) */
    vr_cost = 31, /* output Real [1]: J = w_eq I_eq + w_k I_k + w_u I_u */
    vr_cost_equilibrium = 32, /* output Real [m2.s]: I_eq = ∫ (x3 - x3°)^2 dt */
    vr_cost_stiffness = 33, /* output Real [N2.s/m2]: I_k = ∫ (x4 - x4°)^2 dt */
    vr_cost_control = 34, /* output Real [J.s]: I_u = ∫ u^T W u dt */
    vr_c0_1 = 35, /* parameter Real [1/s]: coefficient of x1^0 x2^1 in phi(x1, x2) = sum c_ij x1^i x2^j (c0 is c0_0; velocity terms of a limit cycle) */
    vr_c0_2 = 36, /* parameter Real [1/m]: coefficient of x1^0 x2^2 in phi(x1, x2) = sum c_ij x1^i x2^j (c0 is c0_0; velocity terms of a limit cycle) */
    vr_c0_3 = 37, /* parameter Real [s/m2]: coefficient of x1^0 x2^3 in phi(x1, x2) = sum c_ij x1^i x2^j (c0 is c0_0; velocity terms of a limit cycle) */
    vr_c1_1 = 38, /* parameter Real [1/(m.s)]: coefficient of x1^1 x2^1 in phi(x1, x2) = sum c_ij x1^i x2^j (c1 is c1_0; velocity terms of a limit cycle) */
    vr_c1_2 = 39, /* parameter Real [1/m2]: coefficient of x1^1 x2^2 in phi(x1, x2) = sum c_ij x1^i x2^j (c1 is c1_0; velocity terms of a limit cycle) */
    vr_c1_3 = 40, /* parameter Real [s/m3]: coefficient of x1^1 x2^3 in phi(x1, x2) = sum c_ij x1^i x2^j (c1 is c1_0; velocity terms of a limit cycle) */
    vr_c2_1 = 41, /* parameter Real [1/(m2.s)]: coefficient of x1^2 x2^1 in phi(x1, x2) = sum c_ij x1^i x2^j (c2 is c2_0; velocity terms of a limit cycle) */
    vr_c2_2 = 42, /* parameter Real [1/m3]: coefficient of x1^2 x2^2 in phi(x1, x2) = sum c_ij x1^i x2^j (c2 is c2_0; velocity terms of a limit cycle) */
    vr_c2_3 = 43, /* parameter Real [s/m4]: coefficient of x1^2 x2^3 in phi(x1, x2) = sum c_ij x1^i x2^j (c2 is c2_0; velocity terms of a limit cycle) */
    vr_c3_1 = 44, /* parameter Real [1/(m3.s)]: coefficient of x1^3 x2^1 in phi(x1, x2) = sum c_ij x1^i x2^j (c3 is c3_0; velocity terms of a limit cycle) */
    vr_c3_2 = 45, /* parameter Real [1/m4]: coefficient of x1^3 x2^2 in phi(x1, x2) = sum c_ij x1^i x2^j (c3 is c3_0; velocity terms of a limit cycle) */
    vr_c3_3 = 46 /* parameter Real [s/m5]: coefficient of x1^3 x2^3 in phi(x1, x2) = sum c_ij x1^i x2^j (c3 is c3_0; velocity terms of a limit cycle) */
} ValueReference;

#define N_VARIABLES 47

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
#define START_weight_equilibrium 1.0
#define START_weight_stiffness 1.0
#define START_weight_control 0.0
#define START_position_start -2.0
#define START_velocity_start 0.0
#define START_equilibrium_start -0.1
#define START_stiffness_start 0.0
#define START_max_step 0.0001
#define START_disturbance_force 0.0
#define START_stabilisation 0.0
#define START_c0_1 0.0
#define START_c0_2 0.0
#define START_c0_3 0.0
#define START_c1_1 0.0
#define START_c1_2 0.0
#define START_c1_3 0.0
#define START_c2_1 0.0
#define START_c2_2 0.0
#define START_c2_3 0.0
#define START_c3_1 0.0
#define START_c3_2 0.0
#define START_c3_3 0.0

/* Model Exchange: the continuous states in state-vector order, and
 * the value references of their derivatives der(<state>):
 * DERIVATIVE_VR0 + k for state k (after the contract's variables and
 * FMI 3's time at N_VARIABLES). */
#define N_STATES 7
#define STATE_VR_INIT {vr_position, vr_velocity, vr_equilibrium, vr_stiffness, vr_cost_equilibrium, vr_cost_stiffness, vr_cost_control}
#define DERIVATIVE_VR0 48

/* Variable names by value reference, as an array initialiser. */
#define VARIABLE_NAMES_INIT {"mass", "c0", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "W11", "W12", "W22", "weight_equilibrium", "weight_stiffness", "weight_control", "position_start", "velocity_start", "equilibrium_start", "stiffness_start", "max_step", "disturbance_force", "stabilisation", "position", "velocity", "equilibrium", "stiffness", "force", "equilibrium_rate", "stiffness_rate", "control_power", "residual", "cost", "cost_equilibrium", "cost_stiffness", "cost_control", "c0_1", "c0_2", "c0_3", "c1_1", "c1_2", "c1_3", "c2_1", "c2_2", "c2_3", "c3_1", "c3_2", "c3_3"}
/* 1 where the variable is an input (the master's value), by value reference. */
#define VARIABLE_IS_INPUT_INIT {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}
/* 1 where the variable is a parameter, by value reference. */
#define VARIABLE_IS_PARAMETER_INIT {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}

#endif /* EMBODIED_ACTUATOR_CONTRACT_H */
