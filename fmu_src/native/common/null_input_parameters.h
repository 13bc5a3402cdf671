/*
 * null_input_parameters.h - the periodic null-space input of the Problem 1
 * controller (docs/problem1.md), written once for the two models that carry it:
 * EmbodimentController and EmbodiedActuator.
 *
 *   u = u0(x) + n(x) v(t),  v = a0 + sum_k a_k cos(k theta) + b_k sin(k theta),
 *   theta = 2 pi t / v_period,
 *
 * n the W-unit null direction of A (vsa_null_direction).  Included by their model.c
 * after fmu.h.  The includer's ModelData has the fields v_period and
 * v_coef[SIZE_v_coefficients], and its contract.h the value references vr_v_period,
 * vr_v_coefficients (the first of the SIZE_v_coefficients scalars v_a0 ... v_aK,
 * v_b1 ... v_bK) and their START_ values.  Only the bookkeeping is here; the formulas
 * are vsa_fourier_series and vsa_control_with_null_input in vsa_equations.c.
 */
#ifndef VSA_NULL_INPUT_PARAMETERS_H
#define VSA_NULL_INPUT_PARAMETERS_H

#include "fmu.h"
#include "vsa_equations.h"

/* Harmonics K of the series: SIZE_v_coefficients = 2 K + 1. */
#define V_HARMONICS ((SIZE_v_coefficients - 1) / 2)

/* The start values: v_period and the coefficients (all 0 by default: v = 0). */
static void null_input_start(ModelData *d) {
    int i;
    d->v_period = START_v_period;
    for (i = 0; i < SIZE_v_coefficients; i++) d->v_coef[i] = START_v_a0;
}

/* The slot of the null-input parameter with value reference vr, or NULL if vr is none. */
static double *null_input_parameter(ModelData *d, fmi2ValueReference vr) {
    if (vr == vr_v_period) return &d->v_period;
    if (vr >= vr_v_coefficients && vr < vr_v_coefficients + SIZE_v_coefficients)
        return &d->v_coef[vr - vr_v_coefficients];
    return NULL;
}

/* The index of the first coefficient that is not 0, or -1. */
static int null_input_active(const ModelData *d) {
    int i;
    for (i = 0; i < SIZE_v_coefficients; i++)
        if (d->v_coef[i] != 0.0) return i;
    return -1;
}

/* The checks at the end of initialisation: v_period >= 0, and > 0 where a coefficient is
 * not 0; no input with fixed_stiffness (there u2 = 0 and A u = -L_f h fixes u1).  names:
 * the model's variable names by value reference. */
static fmi2Status null_input_check(FmuInstance *inst, const char *const *names,
                                   int fixed_stiffness) {
    const ModelData *d = &inst->data;
    int k = null_input_active(d);
    if (!(d->v_period >= 0.0))
        return fmu_model_error(inst, "v_period = %g must be >= 0", d->v_period);
    if (k >= 0 && !(d->v_period > 0.0)) {
        return fmu_model_error(inst, "%s = %g needs v_period > 0 (the period of v), got "
                               "v_period = %g", names[vr_v_coefficients + k], d->v_coef[k],
                               d->v_period);
    }
    if (k >= 0 && fixed_stiffness) {
        return fmu_model_error(inst, "%s = %g: fixed_stiffness leaves no null space for v "
                               "(u2 = 0 fixes u1); set the v coefficients to 0",
                               names[vr_v_coefficients + k], d->v_coef[k]);
    }
    return fmi2OK;
}

/* v(t) of the configured series. */
static double null_input_at(const ModelData *d, double t) {
    return vsa_fourier_series(d->v_period, d->v_coef, V_HARMONICS, t);
}

#endif /* VSA_NULL_INPUT_PARAMETERS_H */
