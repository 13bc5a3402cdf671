/*
 * contract.h - the EmbodimentController contract for the native C FMU.
 * Generated from fmu_src/contract/EmbodimentController.toml by `vsa-embody build-fmus`;
 * do not edit.
 */
#ifndef EMBODIMENT_CONTROLLER_CONTRACT_H
#define EMBODIMENT_CONTROLLER_CONTRACT_H

#define MODEL_IDENTIFIER_STRING "EmbodimentController"
#define MODEL_GUID "{0d4f7fc5-3393-568d-a66c-252bdb03d99d}"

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
    vr_residual = 25, /* output Real [m/s2]: manifold residual h = x4 (x3 - x1)/m - phi(x1, x2) of the law's phi (phi~ when restore_gain is not 0) */
    vr_cost = 26, /* output Real [1]: running cost J = w_eq I_eq + w_k I_k + w_u I_u */
    vr_cost_equilibrium = 27, /* output Real [m2.s]: I_eq = ∫ (x3 - x3°)^2 dt */
    vr_cost_stiffness = 28, /* output Real [N2.s/m2]: I_k = ∫ (x4 - x4°)^2 dt */
    vr_cost_control = 29, /* output Real [J.s]: I_u = ∫ u^T W u dt */
    vr_hold_compensation = 30, /* parameter Boolean: hold u from the law at the state predicted half a communication step ahead (second-order zero-order hold); false: u(x(t)) */
    vr_position_start = 31, /* parameter Real [m]: x1° the controller starts from when a master gives it a degenerate state (e.g. zeros) at the start time */
    vr_velocity_start = 32, /* parameter Real [m/s]: x2° the controller starts from when a master gives it a degenerate state at the start time */
    vr_c0_1 = 33, /* parameter Real [1/s]: coefficient of x1^0 x2^1 in phi(x1, x2) = sum c_ij x1^i x2^j (c0 is c0_0; velocity terms of a limit cycle) */
    vr_c0_2 = 34, /* parameter Real [1/m]: coefficient of x1^0 x2^2 in phi(x1, x2) = sum c_ij x1^i x2^j (c0 is c0_0; velocity terms of a limit cycle) */
    vr_c0_3 = 35, /* parameter Real [s/m2]: coefficient of x1^0 x2^3 in phi(x1, x2) = sum c_ij x1^i x2^j (c0 is c0_0; velocity terms of a limit cycle) */
    vr_c1_1 = 36, /* parameter Real [1/(m.s)]: coefficient of x1^1 x2^1 in phi(x1, x2) = sum c_ij x1^i x2^j (c1 is c1_0; velocity terms of a limit cycle) */
    vr_c1_2 = 37, /* parameter Real [1/m2]: coefficient of x1^1 x2^2 in phi(x1, x2) = sum c_ij x1^i x2^j (c1 is c1_0; velocity terms of a limit cycle) */
    vr_c1_3 = 38, /* parameter Real [s/m3]: coefficient of x1^1 x2^3 in phi(x1, x2) = sum c_ij x1^i x2^j (c1 is c1_0; velocity terms of a limit cycle) */
    vr_c2_1 = 39, /* parameter Real [1/(m2.s)]: coefficient of x1^2 x2^1 in phi(x1, x2) = sum c_ij x1^i x2^j (c2 is c2_0; velocity terms of a limit cycle) */
    vr_c2_2 = 40, /* parameter Real [1/m3]: coefficient of x1^2 x2^2 in phi(x1, x2) = sum c_ij x1^i x2^j (c2 is c2_0; velocity terms of a limit cycle) */
    vr_c2_3 = 41, /* parameter Real [s/m4]: coefficient of x1^2 x2^3 in phi(x1, x2) = sum c_ij x1^i x2^j (c2 is c2_0; velocity terms of a limit cycle) */
    vr_c3_1 = 42, /* parameter Real [1/(m3.s)]: coefficient of x1^3 x2^1 in phi(x1, x2) = sum c_ij x1^i x2^j (c3 is c3_0; velocity terms of a limit cycle) */
    vr_c3_2 = 43, /* parameter Real [1/m4]: coefficient of x1^3 x2^2 in phi(x1, x2) = sum c_ij x1^i x2^j (c3 is c3_0; velocity terms of a limit cycle) */
    vr_c3_3 = 44, /* parameter Real [s/m5]: coefficient of x1^3 x2^3 in phi(x1, x2) = sum c_ij x1^i x2^j (c3 is c3_0; velocity terms of a limit cycle) */
    vr_v_period = 45, /* parameter Real [s]: period P of the null-space input v(theta), theta = 2 pi t / P; 0 = no input (v = 0, the paper's law) */
    vr_v_a0 = 46, /* parameter Real: element 0 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a1 = 47, /* parameter Real: element 1 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a2 = 48, /* parameter Real: element 2 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a3 = 49, /* parameter Real: element 3 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a4 = 50, /* parameter Real: element 4 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a5 = 51, /* parameter Real: element 5 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a6 = 52, /* parameter Real: element 6 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a7 = 53, /* parameter Real: element 7 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a8 = 54, /* parameter Real: element 8 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a9 = 55, /* parameter Real: element 9 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a10 = 56, /* parameter Real: element 10 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a11 = 57, /* parameter Real: element 11 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a12 = 58, /* parameter Real: element 12 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a13 = 59, /* parameter Real: element 13 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a14 = 60, /* parameter Real: element 14 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a15 = 61, /* parameter Real: element 15 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a16 = 62, /* parameter Real: element 16 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a17 = 63, /* parameter Real: element 17 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a18 = 64, /* parameter Real: element 18 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a19 = 65, /* parameter Real: element 19 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_a20 = 66, /* parameter Real: element 20 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b1 = 67, /* parameter Real: element 21 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b2 = 68, /* parameter Real: element 22 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b3 = 69, /* parameter Real: element 23 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b4 = 70, /* parameter Real: element 24 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b5 = 71, /* parameter Real: element 25 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b6 = 72, /* parameter Real: element 26 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b7 = 73, /* parameter Real: element 27 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b8 = 74, /* parameter Real: element 28 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b9 = 75, /* parameter Real: element 29 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b10 = 76, /* parameter Real: element 30 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b11 = 77, /* parameter Real: element 31 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b12 = 78, /* parameter Real: element 32 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b13 = 79, /* parameter Real: element 33 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b14 = 80, /* parameter Real: element 34 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b15 = 81, /* parameter Real: element 35 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b16 = 82, /* parameter Real: element 36 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b17 = 83, /* parameter Real: element 37 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b18 = 84, /* parameter Real: element 38 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b19 = 85, /* parameter Real: element 39 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_v_b20 = 86, /* parameter Real: element 40 of the FMI 3 array v_coefficients: Fourier coefficients a0, a1 ... a20, b1 ... b20 of the null-space input v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta) [sqrt(J)], added to the law along the W-unit null direction n of A (u = u0 + n v, u^T W u = u0^T W u0 + v^2) */
    vr_hold_start = 87, /* parameter Real [s]: with hold_compensation, the hold the law is compensated for at the first communication step (later steps use the step just taken); a master sets its step size here (0: the plain law u(x) at the first step, first order there) */
    vr_restore_gain = 88, /* parameter Real [s/m2]: restore strategy's gain kappa >= 0: the law embodies phi~ = phi(x1, x2) - kappa x2 (E - E_d), E = x2^2/2 - Phi(x1), Phi' = phi(x1, 0), so that dE/dt = -kappa x2^2 (E - E_d) for phi(x1) (0 = phi itself) */
    vr_restore_energy = 89, /* parameter Real [J/kg]: restore strategy's desired energy E_d = x2^2/2 - Phi(x1) per unit mass that restore_gain steers the motion back to */
    vr_v_motion_phase = 90 /* parameter Boolean: evaluate the null-space input v at the phase of the plant's motion, t - delta, delta the lag of (position, velocity) behind the desired motion the controller integrates from (position_start, velocity_start) (co-simulation; in continuous time delta = 0); false: v at the controller's time t, which a sampled loop's O(H^2) period error puts out of phase with the motion */
} ValueReference;

#define N_VARIABLES 91

/* Arrays: the first element's value reference (the FMI 3 array's) and the size. */
#define vr_v_coefficients vr_v_a0
#define SIZE_v_coefficients 41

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
#define START_equilibrium_start -0.1411007556761795
#define START_stiffness_start 3.765669398906162
#define START_position -2.0
#define START_velocity 0.0
#define START_equilibrium -0.1411007556761795
#define START_stiffness 3.765669398906162
#define START_hold_compensation 1
#define START_position_start -2.0
#define START_velocity_start 0.0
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
#define START_v_period 0.0
#define START_v_a0 0.0
#define START_v_a1 0.0
#define START_v_a2 0.0
#define START_v_a3 0.0
#define START_v_a4 0.0
#define START_v_a5 0.0
#define START_v_a6 0.0
#define START_v_a7 0.0
#define START_v_a8 0.0
#define START_v_a9 0.0
#define START_v_a10 0.0
#define START_v_a11 0.0
#define START_v_a12 0.0
#define START_v_a13 0.0
#define START_v_a14 0.0
#define START_v_a15 0.0
#define START_v_a16 0.0
#define START_v_a17 0.0
#define START_v_a18 0.0
#define START_v_a19 0.0
#define START_v_a20 0.0
#define START_v_b1 0.0
#define START_v_b2 0.0
#define START_v_b3 0.0
#define START_v_b4 0.0
#define START_v_b5 0.0
#define START_v_b6 0.0
#define START_v_b7 0.0
#define START_v_b8 0.0
#define START_v_b9 0.0
#define START_v_b10 0.0
#define START_v_b11 0.0
#define START_v_b12 0.0
#define START_v_b13 0.0
#define START_v_b14 0.0
#define START_v_b15 0.0
#define START_v_b16 0.0
#define START_v_b17 0.0
#define START_v_b18 0.0
#define START_v_b19 0.0
#define START_v_b20 0.0
#define START_hold_start 0.0
#define START_restore_gain 0.0
#define START_restore_energy 0.0
#define START_v_motion_phase 1

/* Model Exchange: the continuous states in state-vector order, and
 * the value references of their derivatives der(<state>):
 * DERIVATIVE_VR0 + k for state k (after the contract's variables and
 * FMI 3's time at N_VARIABLES). */
#define N_STATES 3
#define STATE_VR_INIT {vr_cost_equilibrium, vr_cost_stiffness, vr_cost_control}
#define DERIVATIVE_VR0 92

/* Variable names by value reference, as an array initialiser. */
#define VARIABLE_NAMES_INIT {"mass", "c0", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "W11", "W12", "W22", "lambda", "fixed_stiffness", "weight_equilibrium", "weight_stiffness", "weight_control", "equilibrium_start", "stiffness_start", "position", "velocity", "equilibrium", "stiffness", "equilibrium_rate", "stiffness_rate", "residual", "cost", "cost_equilibrium", "cost_stiffness", "cost_control", "hold_compensation", "position_start", "velocity_start", "c0_1", "c0_2", "c0_3", "c1_1", "c1_2", "c1_3", "c2_1", "c2_2", "c2_3", "c3_1", "c3_2", "c3_3", "v_period", "v_a0", "v_a1", "v_a2", "v_a3", "v_a4", "v_a5", "v_a6", "v_a7", "v_a8", "v_a9", "v_a10", "v_a11", "v_a12", "v_a13", "v_a14", "v_a15", "v_a16", "v_a17", "v_a18", "v_a19", "v_a20", "v_b1", "v_b2", "v_b3", "v_b4", "v_b5", "v_b6", "v_b7", "v_b8", "v_b9", "v_b10", "v_b11", "v_b12", "v_b13", "v_b14", "v_b15", "v_b16", "v_b17", "v_b18", "v_b19", "v_b20", "hold_start", "restore_gain", "restore_energy", "v_motion_phase"}
/* 1 where the variable is an input (the master's value), by value reference. */
#define VARIABLE_IS_INPUT_INIT {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}
/* 1 where the variable is a parameter, by value reference. */
#define VARIABLE_IS_PARAMETER_INIT {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}
/* FMI 3: number of values of the variable with this value reference (1 a
 * scalar, n an array of n elements, whose further elements are 0: they are
 * FMI 2's scalars only), by value reference. */
#define VARIABLE_FMI3_SIZE_INIT {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 41, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1}

#endif /* EMBODIMENT_CONTROLLER_CONTRACT_H */
