/*
 * contract.h - the PhysicalActuator contract for the native C FMU.
 * Generated from fmu_src/contract/PhysicalActuator.toml by `vsa-embody build-fmus`;
 * do not edit.
 */
#ifndef PHYSICAL_ACTUATOR_CONTRACT_H
#define PHYSICAL_ACTUATOR_CONTRACT_H

#define MODEL_IDENTIFIER_STRING "PhysicalActuator"
#define MODEL_GUID "{885dd830-8845-5694-acb3-397fa030afd2}"

/* DefaultExperiment of modelDescription.xml. */
#define DEFAULT_START_TIME 0.0
#define DEFAULT_STOP_TIME 100.0
#define DEFAULT_STEP_SIZE 0.001

/* Value references (one numbering across all types). */
typedef enum {
    vr_mass = 0, /* parameter Real [kg]: output inertia m */
    vr_position_start = 1, /* parameter Real [m]: initial output position x1° (r) */
    vr_velocity_start = 2, /* parameter Real [m/s]: initial output velocity x2° */
    vr_equilibrium_start = 3, /* parameter Real [m]: initial spring equilibrium x3° (r̄); the motors start at S^-1(x3°, x4°) */
    vr_stiffness_start = 4, /* parameter Real [N/m]: initial stiffness x4° (k), must be > 0 */
    vr_max_step = 5, /* parameter Real [s]: largest internal RK4 sub-step inside one communication step */
    vr_spring_exponent = 6, /* parameter Real [1]: exponent p > 1 of the spring force law f = a s^p: 2 = antagonistic-quadratic (exact), 3 = antagonistic-cubic */
    vr_spring_constant = 7, /* parameter Real [N/m2]: spring constant a > 0 of f = a s^p; its unit is N/m^p, so the declared N/m2 holds for the default p = 2 only (p = 3: N/m3) */
    vr_motor1_inertia = 8, /* parameter Real [kg]: inertia m1 of motor 1 (pulls the output towards -r) */
    vr_motor2_inertia = 9, /* parameter Real [kg]: inertia m2 of motor 2 (pulls the output towards +r) */
    vr_bandwidth = 10, /* parameter Real [1/s]: servo bandwidth omega [rad/s]: K_p,i = m_i omega^2 */
    vr_damping = 11, /* parameter Real [1]: servo damping ratio zeta > 0: K_d,i = 2 zeta m_i omega */
    vr_spring_feedforward = 12, /* parameter Boolean: servo adds the spring load dV/dq at the demanded configuration to its PD torque */
    vr_equilibrium_rate = 13, /* input Real [m/s]: u1 = dr̄/dt, held over the communication step */
    vr_stiffness_rate = 14, /* input Real [N/(m.s)]: u2 = dk/dt, held over the communication step */
    vr_position = 15, /* output Real [m]: output position x1 = r */
    vr_velocity = 16, /* output Real [m/s]: output velocity x2 = ṙ */
    vr_equilibrium = 17, /* output Real [m]: spring equilibrium x3 = r̄(q) of the actual motor positions */
    vr_stiffness = 18, /* output Real [N/m]: apparent stiffness x4 = k(q) of the actual motor positions */
    vr_force = 19, /* output Real [N]: spring force on the load F(q, r) = -dV/dr (= x4 (x3 - x1) for p = 2) */
    vr_motor1_position = 20, /* output Real [m]: motor 1 position q1 */
    vr_motor2_position = 21, /* output Real [m]: motor 2 position q2 */
    vr_motor1_velocity = 22, /* output Real [m/s]: motor 1 velocity q1' */
    vr_motor2_velocity = 23, /* output Real [m/s]: motor 2 velocity q2' */
    vr_motor1_torque = 24, /* output Real [N]: servo torque tau1 on motor 1 */
    vr_motor2_torque = 25, /* output Real [N]: servo torque tau2 on motor 2 */
    vr_motor_power = 26, /* output Real [W]: mechanical motor power tau1 q1' + tau2 q2' */
    vr_motor_work = 27, /* output Real [J]: E_abs = ∫ abs(tau1 q1' + tau2 q2') dt (motor_work of designs.simulate_physical) */
    vr_motor_work_per_motor = 28, /* output Real [J]: E_sum = ∫ abs(tau1 q1') + abs(tau2 q2') dt (motor_work_per_motor of designs.simulate_physical) */
    vr_equilibrium_demand = 29, /* output Real [m]: servo demand r̄_d = ∫ u1 dt */
    vr_stiffness_demand = 30, /* output Real [N/m]: servo demand k_d = ∫ u2 dt */
    vr_exponential_springs = 31 /* parameter Boolean: the spring law: false, f = a s^p (spring_constant a, spring_exponent p); true, the qbmove's exponential springs f = a sinh(p s) (spring_constant a = k [N m], spring_exponent p = the rate [1/rad], stiffness above 2 a p) */
} ValueReference;

#define N_VARIABLES 32

/* Start values. */
#define START_mass 1.0
#define START_position_start -2.0
#define START_velocity_start 0.0
#define START_equilibrium_start -0.1
#define START_stiffness_start 3.68421052631579
#define START_max_step 0.001
#define START_spring_exponent 2.0
#define START_spring_constant 0.125
#define START_motor1_inertia 0.5
#define START_motor2_inertia 0.5
#define START_bandwidth 300.0
#define START_damping 1.0
#define START_spring_feedforward 1
#define START_equilibrium_rate 0.0
#define START_stiffness_rate 0.0
#define START_exponential_springs 0

/* Model Exchange: the continuous states in state-vector order, and
 * the value references of their derivatives der(<state>):
 * DERIVATIVE_VR0 + k for state k (after the contract's variables and
 * FMI 3's time at N_VARIABLES). */
#define N_STATES 10
#define STATE_VR_INIT {vr_position, vr_velocity, vr_motor1_position, vr_motor2_position, vr_motor1_velocity, vr_motor2_velocity, vr_equilibrium_demand, vr_stiffness_demand, vr_motor_work, vr_motor_work_per_motor}
#define DERIVATIVE_VR0 33

/* Variable names by value reference, as an array initialiser. */
#define VARIABLE_NAMES_INIT {"mass", "position_start", "velocity_start", "equilibrium_start", "stiffness_start", "max_step", "spring_exponent", "spring_constant", "motor1_inertia", "motor2_inertia", "bandwidth", "damping", "spring_feedforward", "equilibrium_rate", "stiffness_rate", "position", "velocity", "equilibrium", "stiffness", "force", "motor1_position", "motor2_position", "motor1_velocity", "motor2_velocity", "motor1_torque", "motor2_torque", "motor_power", "motor_work", "motor_work_per_motor", "equilibrium_demand", "stiffness_demand", "exponential_springs"}
/* 1 where the variable is an input (the master's value), by value reference. */
#define VARIABLE_IS_INPUT_INIT {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}
/* 1 where the variable is a parameter, by value reference. */
#define VARIABLE_IS_PARAMETER_INIT {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1}
/* FMI 3: number of values of the variable with this value reference (1 a
 * scalar, n an array of n elements, whose further elements are 0: they are
 * FMI 2's scalars only), by value reference. */
#define VARIABLE_FMI3_SIZE_INIT {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}

#endif /* PHYSICAL_ACTUATOR_CONTRACT_H */
