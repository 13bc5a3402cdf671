/*
 * physical_loop.h - the physical closed loop in the compiled engine: the physical
 * plant of a design (vsa_physical.c: output mass, springs, motors, servo) under
 * the embodiment law, the system vsa_embody/simulate/physical.py integrates
 * with scipy (simulate_physical), integrated by the engine's DOP853 (dop853.h)
 * with solve_ivp's step-size control, so rtol and atol mean what they mean there.
 *
 * The state is the plant's (r, v, q1, q2, q1', q2', r-bar_d, k_d), the motor work
 * E_abs, E_sum and the three unweighted cost integrals of eq. 13 on the actual
 * coordinates (r-bar(q), k(q)): 13 numbers.  The controller sees (r, v, r-bar(q),
 * k(q)); its rates u drive the demand, which the servo tracks through S^-1.
 *
 * A run stops where the stiffness is lost: where the demand k_d or the actual
 * stiffness k(q) would reach zero (S^-1 or S undefined).  The integrator rejects
 * every step that leaves that domain, closes in on its edge and ends there
 * (status VSA_LOOP_STIFFNESS_ZERO, t_end the last time inside).
 */
#ifndef VSA_PHYSICAL_LOOP_H
#define VSA_PHYSICAL_LOOP_H

#include "closed_loop.h"
#include "vsa_physical.h"

/* Version of the two structs below; the Python side checks it and their sizes. */
#define VSA_PHYSICAL_ABI_VERSION 2
/* The physical loop's state: 8 plant states, E_abs, E_sum, three cost integrals. */
#define VSA_PHYSICAL_N_STATES 13

/* A physical problem: the loop (motion, metric, law, horizon, tolerances; its mass is
 * the output's), and the plant (design and servo; plant.mass must equal loop.mass). */
typedef struct {
    vsa_loop_problem loop;
    VsaPlantParams plant;
} vsa_physical_problem;

/* The outcome of one physical run. */
typedef struct {
    double J;               /* loop.weights . cost_terms at t_end */
    double cost_terms[3];   /* eq. 13's integrals on (r-bar(q), k(q)) up to t_end */
    double motor_work[2];   /* E_abs, E_sum [J] up to t_end */
    double y[8];            /* plant state at t_end */
    double t_end;           /* horizon, or when the run stopped [s] */
    long nfev;              /* right-hand-side evaluations */
    long nsteps;            /* accepted steps */
    long nrejected;         /* rejected steps */
    long n_samples;         /* rows of samples written */
    int status;             /* enum vsa_loop_status */
    int pad_;
} vsa_physical_result;

/* VSA_PHYSICAL_ABI_VERSION, and sizeof of the two structs (for the ctypes mirror). */
VSA_LOOP_API int vsa_physical_abi(long *problem_size, long *result_size);

/* One run from (x1°, x2°) with the motors at S^-1(x3_0, x4_0) moving at q'_d of the law's
 * first rates (no servo error).  The 13 states at the n_eval times t_eval (ascending, in
 * [0, T]) are written row by row into samples, from the dense output of the step that
 * holds each time (solve_ivp's t_eval).  Returns out->status. */
VSA_LOOP_API int vsa_physical_loop(const vsa_physical_problem *p, double x3_0, double x4_0,
                                   long n_eval, const double *t_eval, double *samples,
                                   vsa_physical_result *out);

/* n independent runs, run i of problem p[i] from (x3_0[i], x4_0[i]) into out[i] (no
 * samples).  Returns the number of runs that reached the horizon. */
VSA_LOOP_API long vsa_physical_loop_batch(long n, const vsa_physical_problem *p,
                                          const double *x3_0, const double *x4_0,
                                          vsa_physical_result *out);

/* One piece of a run under a constant force on the load (the strategies after a disturbance,
 * vsa_embody/simulate/strategies.py): integrates z, the 13 states followed by the target
 * stiffness x4* (14 numbers, in place), for `duration` seconds.  The law is vsa_control_law
 * of p->loop (its coefficients and lambda) at (r, v, r-bar(q), k(q)); with track_rate > 0
 * the null-space input v = (x4*' - u2 - track_rate (k - x4*)) / n2 moves the stiffness onto
 * x4*(t), the v = 0 law's stiffness on the manifold point (x1 + m phi / x4*, x4*), which
 * z[13] integrates (x4*' = 0 for track_rate = 0).  The force adds force / m to r''; the
 * cost integrals are about (x3_ref, x4_ref).  out as vsa_physical_loop's (t_end from the
 * piece's start; no samples).  Returns out->status. */
VSA_LOOP_API int vsa_physical_piece(const vsa_physical_problem *p, double x3_ref, double x4_ref,
                                    double force, double duration, double track_rate, double *z,
                                    vsa_physical_result *out);

#endif /* VSA_PHYSICAL_LOOP_H */
