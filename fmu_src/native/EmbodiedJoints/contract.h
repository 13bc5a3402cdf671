/*
 * contract.h - the EmbodiedJoints contract for the native C FMU.
 * Generated from fmu_src/contract/EmbodiedJoints.toml by `vsa-embody build-fmus`;
 * do not edit.
 */
#ifndef EMBODIED_JOINTS_CONTRACT_H
#define EMBODIED_JOINTS_CONTRACT_H

#define MODEL_IDENTIFIER_STRING "EmbodiedJoints"
#define MODEL_GUID "{e969f8a2-28b2-51a6-a571-16014fd5ad0b}"

/* DefaultExperiment of modelDescription.xml. */
#define DEFAULT_START_TIME 0.0
#define DEFAULT_STOP_TIME 100.0
#define DEFAULT_STEP_SIZE 0.01

/* Value references (one numbering across all types). */
typedef enum {
    vr_joints = 0, /* structuralParameter UInt64: number of joints n, 1 to 8 (FMI 3 only; setting it puts every array at its start for n: the default joint n times, uncoupled) */
    vr_mass_matrix = 1, /* parameter Real [kg]: mass matrix M of the loads, n x n, symmetric positive definite */
    vr_alpha = 2, /* parameter Real [1/(m2.s2)]: cubic coefficient alpha_i of joint i's Duffing motion */
    vr_beta = 3, /* parameter Real [1/s2]: linear coefficient beta_i of joint i's Duffing motion */
    vr_gamma = 4, /* parameter Real [m/s2]: constant term gamma_i of joint i's Duffing motion */
    vr_coupling = 5, /* parameter Real [1/s2]: coupling spring kappa between neighbouring joints of the Duffing chain */
    vr_metric = 6, /* parameter Real: metric W of the inputs (r-bar_1', k_1', r-bar_2', ...), 2n x 2n symmetric positive definite, element [i, a, j, b] = W[2i + a, 2j + b] (row-major, the 2n x 2n matrix); the units of the one-joint W11, W12, W22 per 2 x 2 block */
    vr_weight_equilibrium = 7, /* parameter Real [1/(m2.s)]: weight of I_eq = ∫ |x3 - x3°|^2 dt in J */
    vr_weight_stiffness = 8, /* parameter Real [m2/(N2.s)]: weight of I_k = ∫ |x4 - x4°|^2 dt in J */
    vr_weight_control = 9, /* parameter Real [1/(J.s)]: weight of I_u = ∫ u^T W u dt in J */
    vr_position_start = 10, /* parameter Real [m]: initial load positions x1° */
    vr_velocity_start = 11, /* parameter Real [m/s]: initial load velocities x2° */
    vr_equilibrium_start = 12, /* parameter Real [m]: initial spring equilibria x3°; the stiffnesses start on the manifold, x4_i° = (M phi(x1°))_i / (x3_i° - x1_i°), each > 0 */
    vr_max_step = 13, /* parameter Real [s]: largest internal RK4 sub-step; the law is evaluated at every stage */
    vr_stabilisation = 14, /* input Real [1/s]: stabilisation gain lambda >= 0 of the law: dh/dt = -lambda h, held over the communication step */
    vr_position = 15, /* output Real [m]: load positions x1 */
    vr_velocity = 16, /* output Real [m/s]: load velocities x2 */
    vr_equilibrium = 17, /* output Real [m]: spring equilibria x3 = r-bar */
    vr_stiffness = 18, /* output Real [N/m]: stiffnesses x4 = k */
    vr_equilibrium_rate = 19, /* output Real [m/s]: u_(2i) = r-bar_i' of the law at the current state */
    vr_stiffness_rate = 20, /* output Real [N/(m.s)]: u_(2i+1) = k_i' of the law at the current state */
    vr_control_power = 21, /* output Real [J]: u^T W u at the current state */
    vr_residual = 22, /* output Real [m/s2]: manifold residual h = M^-1 diag(x4)(x3 - x1) - phi(x1) */
    vr_cost = 23, /* output Real [1]: J = w_eq I_eq + w_k I_k + w_u I_u */
    vr_cost_equilibrium = 24, /* output Real [m2.s]: I_eq = ∫ |x3 - x3°|^2 dt */
    vr_cost_stiffness = 25, /* output Real [N2.s/m2]: I_k = ∫ |x4 - x4°|^2 dt */
    vr_cost_control = 26 /* output Real [J.s]: I_u = ∫ u^T W u dt */
} ValueReference;

#define N_VARIABLES 27

/* Start values. */
#define START_joints 2
#define START_mass_matrix_INIT {1.0, 0.0, 0.0, 1.0}
#define START_alpha_INIT {1.0, 1.0}
#define START_beta_INIT {-2.0, -2.0}
#define START_gamma_INIT {3.0, 3.0}
#define START_coupling 0.0
#define START_metric_INIT {1.0, 0.0, 0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 4.0}
#define START_weight_equilibrium 1.0
#define START_weight_stiffness 1.0
#define START_weight_control 0.0
#define START_position_start_INIT {-2.0, -2.0}
#define START_velocity_start_INIT {0.0, 0.0}
#define START_equilibrium_start_INIT {-0.1411007556761795, -0.1411007556761795}
#define START_max_step 0.001
#define START_stabilisation 0.0

/* Variable names by value reference, as an array initialiser. */
#define VARIABLE_NAMES_INIT {"joints", "mass_matrix", "alpha", "beta", "gamma", "coupling", "metric", "weight_equilibrium", "weight_stiffness", "weight_control", "position_start", "velocity_start", "equilibrium_start", "max_step", "stabilisation", "position", "velocity", "equilibrium", "stiffness", "equilibrium_rate", "stiffness_rate", "control_power", "residual", "cost", "cost_equilibrium", "cost_stiffness", "cost_control"}
/* 1 where the variable is an input (the master's value), by value reference. */
#define VARIABLE_IS_INPUT_INIT {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}
/* 1 where the variable is a parameter, by value reference. */
#define VARIABLE_IS_PARAMETER_INIT {0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}
/* FMI 3: number of values of the variable with this value reference (1 a
 * scalar, n an array of n elements, whose further elements are 0: they are
 * FMI 2's scalars only), by value reference. */
#define VARIABLE_FMI3_SIZE_INIT {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}

#endif /* EMBODIED_JOINTS_CONTRACT_H */
