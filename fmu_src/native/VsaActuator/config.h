/*
 * config.h - identity, value references and data of the VsaActuator FMU:
 * the variable stiffness actuator of eq. 10 (variables: fmu_src/contract/VsaActuator.toml).
 */
#ifndef VSA_ACTUATOR_CONFIG_H
#define VSA_ACTUATOR_CONFIG_H

/* Identity, GUID, DefaultExperiment, value references (vr_<name>), start values
 * (START_<name>) and names: generated from fmu_src/contract/VsaActuator.toml. */
#include "contract.h"

/* Everything the FMU remembers; an FMU state is a copy of it. */
typedef struct {
    /* parameters */
    double mass;              /* m, output inertia [kg] */
    double position_start;    /* x1 at t0 [m] */
    double velocity_start;    /* x2 at t0 [m/s] */
    double equilibrium_start; /* x3 at t0 [m] */
    double stiffness_start;   /* x4 at t0 [N/m] */
    double max_step;          /* largest RK4 sub-step [s] */
    /* inputs, held over a communication step */
    double equilibrium_rate;  /* u1 = d x3/dt [m/s] */
    double stiffness_rate;    /* u2 = d x4/dt [N/(m s)] */
    /* state x = (x1, x2, x3, x4) = (r, r', r-bar, k) */
    double x[4];
} ModelData;

#endif /* VSA_ACTUATOR_CONFIG_H */
