/*
 * config.h - identity, value references and data of the EmbodiedActuator FMU:
 * the actuator of eq. 10 and the embodiment law of eq. 14 in one block
 * (variables: fmu_src/contract/EmbodiedActuator.toml).
 */
#ifndef EMBODIED_ACTUATOR_CONFIG_H
#define EMBODIED_ACTUATOR_CONFIG_H

/* Identity, GUID, DefaultExperiment, value references (vr_<name>), start values
 * (START_<name>) and names: generated from fmu_src/contract/EmbodiedActuator.toml. */
#include "contract.h"

/* phi's table: rows x1^0 ... x1^7 (c0 ... c7), each of the powers x2^0 ... x2^3 (c<i>_<j>). */
#define N_COEFFICIENTS 8
#define N_PHI_POWERS 4

/* Everything the FMU remembers; an FMU state is a copy of it. */
typedef struct {
    /* parameters */
    double mass;               /* m [kg] */
    double c[N_COEFFICIENTS * N_PHI_POWERS];  /* phi = sum c[i N_PHI_POWERS + j] x1^i x2^j */
    double restore_gain;       /* kappa of the restore strategy [s/m2]; 0 = phi itself */
    double restore_energy;     /* its desired energy E_d [J/kg] */
    double W11, W12, W22;      /* control metric W, SPD */
    double weights[3];         /* cost weights (eq, k, u) */
    double position_start;     /* x1° [m] */
    double velocity_start;     /* x2° [m/s] */
    double equilibrium_start;  /* x3° [m] */
    double stiffness_start;    /* x4° [N/m]; 0 = from the manifold */
    double max_step;           /* largest RK4 sub-step [s] */
    double v_period;           /* period of the null-space input v [s]; 0 = none */
    double v_coef[SIZE_v_coefficients]; /* a0, a1 ... aK, b1 ... bK of v */
    /* inputs, held over a communication step */
    double disturbance_force;  /* external force on the load [N] */
    double stabilisation;      /* lambda [1/s] */
    /* state (x1, x2, x3, x4, I_eq, I_k, I_u) */
    double y[7];
    double x4_0;               /* the initial stiffness in use (manifold or given) */
} ModelData;

#endif /* EMBODIED_ACTUATOR_CONFIG_H */
