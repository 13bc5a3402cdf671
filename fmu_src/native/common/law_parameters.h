/*
 * law_parameters.h - the parameters of the embodiment law (eq. 14) and of its
 * cost (eq. 13), written once for the two models that carry them:
 * EmbodimentController and EmbodiedActuator.
 *
 * Included by their model.c after fmu.h.  The includer's ModelData has the
 * fields mass, c[N_COEFFICIENTS * N_PHI_POWERS] (phi's table, row i the powers of x2
 * times x1^i), restore_gain and restore_energy (the restore strategy's, law_table), W11,
 * W12, W22 and weights[3], and its contract.h the value references
 * vr_mass, vr_c0 ... vr_c7 (the x2^0 column), vr_c0_1 ... vr_c3_3 (c<i>_<j> of
 * x1^i x2^j, i-major, contiguous), vr_W11, vr_W12,
 * vr_W22, vr_restore_gain, vr_restore_energy, vr_weight_equilibrium, vr_weight_stiffness, vr_weight_control and
 * their START_ values.  Only the bookkeeping is here: start values, get/set
 * by value reference and the checks at the end of initialisation; every
 * formula stays in vsa_equations.c.
 */
#ifndef VSA_LAW_PARAMETERS_H
#define VSA_LAW_PARAMETERS_H

#include "fmu.h"
#include "vsa_equations.h"

/* The velocity terms c<i>_<j>: x1^0 ... x1^3 times x2^1 ... x2^3. */
#define VELOCITY_POWERS 3
#define VELOCITY_TERMS (4 * VELOCITY_POWERS)

/* The table slot of velocity term k (0 = c0_1, 1 = c0_2, ..., 11 = c3_3). */
static double *velocity_term(ModelData *d, int k) {
    return &d->c[(k / VELOCITY_POWERS) * N_PHI_POWERS + k % VELOCITY_POWERS + 1];
}

/* Doubles of a buffer for law_table: phi's rows and one more. */
#define LAW_TABLE_SIZE ((N_COEFFICIENTS + 1) * N_PHI_POWERS)

/* The table the law runs, with its number of rows in *rows: phi's own (d->c) while
 * restore_gain = 0, the law of phi bit for bit; else the restore strategy's energy-shaped
 * phi~ = phi - restore_gain x2 (x2^2/2 - Phi(x1) - restore_energy), one row more, built
 * into buf (LAW_TABLE_SIZE doubles) by vsa_restore_coefficients.  Built at each use, so the
 * FMU state holds no derived table that a restored state could contradict. */
static const double *law_table(const ModelData *d, double *buf, int *rows) {
    if (d->restore_gain == 0.0) {
        *rows = N_COEFFICIENTS;
        return d->c;
    }
    vsa_restore_coefficients(d->c, N_COEFFICIENTS, N_PHI_POWERS, d->restore_gain,
                             d->restore_energy, buf);
    *rows = N_COEFFICIENTS + 1;
    return buf;
}

/* The start values of the law's parameters. */
static void law_parameters_start(ModelData *d) {
    static const double c_start[N_COEFFICIENTS] = {START_c0, START_c1, START_c2, START_c3,
                                                   START_c4, START_c5, START_c6, START_c7};
    static const double v_start[VELOCITY_TERMS] = {
        START_c0_1, START_c0_2, START_c0_3, START_c1_1, START_c1_2, START_c1_3,
        START_c2_1, START_c2_2, START_c2_3, START_c3_1, START_c3_2, START_c3_3};
    int i;
    d->mass = START_mass;
    for (i = 0; i < N_COEFFICIENTS * N_PHI_POWERS; i++) d->c[i] = 0.0;
    for (i = 0; i < N_COEFFICIENTS; i++) d->c[i * N_PHI_POWERS] = c_start[i];
    for (i = 0; i < VELOCITY_TERMS; i++) *velocity_term(d, i) = v_start[i];
    d->W11 = START_W11;
    d->W12 = START_W12;
    d->W22 = START_W22;
    d->weights[0] = START_weight_equilibrium;
    d->weights[1] = START_weight_stiffness;
    d->weights[2] = START_weight_control;
    d->restore_gain = START_restore_gain;
    d->restore_energy = START_restore_energy;
}

/* The slot of the law parameter with value reference vr, or NULL if vr is none. */
static double *law_parameter(ModelData *d, fmi2ValueReference vr) {
    if (vr >= vr_c0 && vr <= vr_c7) return &d->c[(vr - vr_c0) * N_PHI_POWERS];
    if (vr >= vr_c0_1 && vr <= vr_c3_3) return velocity_term(d, (int)(vr - vr_c0_1));
    switch (vr) {
        case vr_mass: return &d->mass;
        case vr_W11: return &d->W11;
        case vr_W12: return &d->W12;
        case vr_W22: return &d->W22;
        case vr_restore_gain: return &d->restore_gain;
        case vr_restore_energy: return &d->restore_energy;
        case vr_weight_equilibrium: return &d->weights[0];
        case vr_weight_stiffness: return &d->weights[1];
        case vr_weight_control: return &d->weights[2];
        default: return NULL;
    }
}

/* 1 if vr is a cost weight or the restore gain: finite and >= 0 (a negative weight would
 * reward deviation, a negative gain repel the motion from the desired energy). */
static int law_is_nonnegative(fmi2ValueReference vr) {
    return vr == vr_weight_equilibrium || vr == vr_weight_stiffness || vr == vr_weight_control
           || vr == vr_restore_gain;
}

/* The law's checks at the end of initialisation: m > 0 and W positive definite. */
static fmi2Status law_parameters_check(FmuInstance *inst) {
    const ModelData *d = &inst->data;
    if (!(d->mass > 0.0)) return fmu_model_error(inst, "mass = %g must be > 0", d->mass);
    if (!(d->W11 > 0.0 && d->W22 > 0.0 && d->W11 * d->W22 - d->W12 * d->W12 > 0.0)) {
        return fmu_model_error(inst, "W = [[%g, %g], [%g, %g]] must be positive definite",
                               d->W11, d->W12, d->W12, d->W22);
    }
    return fmi2OK;
}

#endif /* VSA_LAW_PARAMETERS_H */
