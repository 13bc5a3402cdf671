/*
 * config.h - identity, value references and data of the EmbodimentController
 * FMU: the nominal control of eq. 14 and the cost of eq. 13 (see
 * fmu_src/INTERFACE.md).
 */
#ifndef EMBODIMENT_CONTROLLER_CONFIG_H
#define EMBODIMENT_CONTROLLER_CONFIG_H

#define MODEL_IDENTIFIER_STRING "EmbodimentController"
#define MODEL_GUID "{cee21ea4-6482-40e1-aa7f-ae830d670df1}"

/* DefaultExperiment of modelDescription.xml. */
#define DEFAULT_STOP_TIME 100.0
#define DEFAULT_STEP_SIZE 1e-3

/* Number of coefficients c0 ... c7 of phi(x1) = sum c_i x1^i. */
#define N_COEFFICIENTS 8

/* Value references, in the order of the INTERFACE.md table (one numbering
 * across Real and Boolean variables). */
typedef enum {
    vr_mass = 0,
    vr_c0, vr_c1, vr_c2, vr_c3, vr_c4, vr_c5, vr_c6, vr_c7,
    vr_W11, vr_W12, vr_W22,
    vr_lambda,
    vr_fixed_stiffness,   /* Boolean */
    vr_weight_equilibrium,
    vr_weight_stiffness,
    vr_weight_control,
    vr_equilibrium_start,
    vr_stiffness_start,
    vr_position,
    vr_velocity,
    vr_equilibrium,
    vr_stiffness,
    vr_equilibrium_rate,
    vr_stiffness_rate,
    vr_residual,
    vr_cost,
    vr_cost_equilibrium,
    vr_cost_stiffness,
    vr_cost_control,
    vr_hold_compensation  /* Boolean */
} ValueReference;

/* Everything the FMU remembers; an FMU state is a copy of it. */
typedef struct {
    /* parameters */
    double mass;                 /* m [kg] */
    double c[N_COEFFICIENTS];    /* phi coefficients */
    double W11, W12, W22;        /* control metric W */
    double lambda;               /* stabilisation gain [1/s] */
    int fixed_stiffness;         /* comparison case u2 = 0 (fmi2Boolean) */
    double weights[3];           /* w_eq, w_k, w_u of the cost */
    double equilibrium_start;    /* x3 at t0 for the cost [m] */
    double stiffness_start;      /* x4 at t0 for the cost [N/m] */
    /* inputs: the plant state x = (x1, x2, x3, x4) */
    double x[4];
    /* cost integrals I_eq, I_k, I_u */
    double integral[3];
    /* hold compensation (fmi2Boolean) and the size of the latest communication step [s] */
    int hold_compensation;
    double last_step;
} ModelData;

#endif /* EMBODIMENT_CONTROLLER_CONFIG_H */
