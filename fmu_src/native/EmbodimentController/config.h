/*
 * config.h - identity, value references and data of the EmbodimentController
 * FMU: the nominal control of eq. 14 and the cost of eq. 13 (see
 * fmu_src/INTERFACE.md).
 */
#ifndef EMBODIMENT_CONTROLLER_CONFIG_H
#define EMBODIMENT_CONTROLLER_CONFIG_H

/* Identity, GUID, DefaultExperiment, value references (vr_<name>), start values
 * (START_<name>) and names: generated from fmu_src/contract/EmbodimentController.toml. */
#include "contract.h"

/* Real outputs that are finite by construction, which the glue's finiteness probe after
 * each step skips (designated initialisers, by value reference; a restored state is still
 * probed for them):
 * u is 0 wherever the law is degenerate or not finite (model.c, control), and the
 * residual reads 0 where it is not finite. */
#define PROBE_SKIP_INIT {[vr_equilibrium_rate] = 1, [vr_stiffness_rate] = 1, [vr_residual] = 1}

/* phi's table: rows x1^0 ... x1^7 (c0 ... c7, vr_c0 ... vr_c7), each of the powers
 * x2^0 ... x2^3 (c<i>_<j>, vr_c0_1 ... vr_c3_3). */
#define N_COEFFICIENTS 8
#define N_PHI_POWERS 4

/* Everything the FMU remembers; an FMU state is a copy of it. */
typedef struct {
    /* parameters */
    double mass;                 /* m [kg] */
    double c[N_COEFFICIENTS * N_PHI_POWERS]; /* phi = sum c[i N_PHI_POWERS + j] x1^i x2^j */
    double restore_gain;       /* kappa of the restore strategy [s/m2]; 0 = phi itself */
    double restore_energy;     /* its desired energy E_d [J/kg] */
    double W11, W12, W22;        /* control metric W */
    double lambda;               /* stabilisation gain [1/s] */
    int fixed_stiffness;         /* comparison case u2 = 0 (fmi2Boolean) */
    double weights[3];           /* w_eq, w_k, w_u of the cost */
    double equilibrium_start;    /* x3 at t0 for the cost [m] */
    double stiffness_start;      /* x4 at t0 for the cost [N/m] */
    double position_start;       /* x1 at t0, the fallback for a degenerate start [m] */
    double velocity_start;       /* x2 at t0, the fallback for a degenerate start [m/s] */
    double v_period;             /* period of the null-space input v [s]; 0 = none */
    double v_coef[SIZE_v_coefficients]; /* a0, a1 ... aK, b1 ... bK of v */
    /* inputs: the plant state x = (x1, x2, x3, x4), as last set (any finite or not) */
    double x[4];
    /* the controller's estimate of the plant state at its own time: the inputs when
     * they were set since the latest step (fresh), else the model's prediction from
     * the state of the latest step with the control held over it */
    double estimate[4];
    int fresh;                   /* inputs set since the latest fmi2DoStep (or none yet) */
    int started;                 /* an fmi2DoStep was done since initialisation, or Model
                                  * Exchange is past it: the inputs are the plant state */
    int warned;                  /* the degenerate-start warning was logged */
    /* cost integrals I_eq, I_k, I_u */
    double integral[3];
    /* hold compensation (fmi2Boolean) and the size of the latest communication step [s] */
    int hold_compensation;
    double last_step;
    double hold_start;           /* the hold before the first step [s] (0: none) */
    /* v at the motion's phase (fmi2Boolean), in effect (not in Model Exchange), and the
     * desired motion (x1, x2) at the controller's time, integrated from the start values */
    int v_motion_phase;
    int phase_lock;
    double desired[2];
} ModelData;

#endif /* EMBODIMENT_CONTROLLER_CONFIG_H */
