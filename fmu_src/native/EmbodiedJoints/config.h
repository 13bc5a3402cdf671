/*
 * config.h - identity, value references and data of the EmbodiedJoints FMU: n joints,
 * each a VSA, closed by the n-joint minimum-norm law in one block (variables:
 * fmu_src/contract/arrays/EmbodiedJoints.toml; docs/joints.md).
 */
#ifndef EMBODIED_JOINTS_CONFIG_H
#define EMBODIED_JOINTS_CONFIG_H

/* The model has FMI 3 array variables (fmu.h): the glue hands it their elements. */
#define MODEL_ARRAYS 1

/* Identity, GUID, DefaultExperiment, value references (vr_<name>), start values
 * (START_<name>, START_<name>_INIT for the arrays at joints = 2) and names: generated
 * from the contract. */
#include "contract.h"
#include "joint_equations.h"

/* Coefficients of a Duffing polynomial gamma - beta x - alpha x^3. */
#define JOINT_COEFFICIENTS 4
/* States: x1, x2, x3, x4 per joint, then I_eq, I_k, I_u. */
#define JOINT_STATES(n) (4 * (n) + 3)

/* Everything the FMU remembers; an FMU state is a copy of it. */
typedef struct {
    /* parameters; law.n is the structural parameter joints, law.M the mass matrix,
     * law.W the metric (the rest of law is derived at each step: see refresh_law) */
    vsa_joints_model law;
    double alpha[VSA_JOINTS_MAX], beta[VSA_JOINTS_MAX], gamma[VSA_JOINTS_MAX];
    double coupling;                          /* kappa of the chain [1/s^2] */
    double weights[3];                        /* cost weights (eq, k, u) */
    double position_start[VSA_JOINTS_MAX];    /* x1° [m] */
    double velocity_start[VSA_JOINTS_MAX];    /* x2° [m/s] */
    double equilibrium_start[VSA_JOINTS_MAX]; /* x3° [m] */
    double max_step;                          /* largest RK4 sub-step [s] */
    /* input, held over a communication step */
    double stabilisation;                     /* lambda [1/s] */
    /* state and the initial stiffness in use (on the manifold) */
    double y[JOINT_STATES(VSA_JOINTS_MAX)];
    double x4_0[VSA_JOINTS_MAX];
} ModelData;

#endif /* EMBODIED_JOINTS_CONFIG_H */
