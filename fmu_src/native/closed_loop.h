/*
 * closed_loop.h - the closed loop of the method integrated in C: the engine
 * behind engine="native" (vsa_embody/simulate/compiled.py, through ctypes).
 *
 * The state is (x1, x2, x3, x4, I_eq, I_k, I_u): eq. 10 driven by the
 * embodiment law (eq. 14 in the metric W, with lambda and the fixed-stiffness
 * case) and the running integrals of the three unweighted terms of eq. 13,
 * exactly the system of vsa_embody/simulate/reference.py.  Every formula comes
 * from vsa_equations.c (the C twin of vsa_embody/model/equations.py); this file
 * only integrates.
 *
 * The integrator is Dormand-Prince 8(5,3) with the step-size control of
 * scipy.integrate.solve_ivp(method="DOP853"): the same tableau (written at
 * build time from scipy as C99 hex floats into dop853_tableau.h), the same
 * initial step, error norm, safety factor and step limits, so rtol and atol
 * mean what they mean there and both take (nearly) the same steps.  The run
 * stops when the stiffness x4 reaches 0 (Remark 1), located on the method's
 * dense output, as the reference's terminal event does.
 *
 * The same integrator also runs the desired motion alone, x1'' = phi(x1, x2) from
 * (x1°, x2°) (vsa_desired_motion), sampled on the dense output at given times as
 * solve_ivp's t_eval is: the optimisers' search interval and first guess need it,
 * and it costs well under a millisecond here.
 */
#ifndef VSA_CLOSED_LOOP_H
#define VSA_CLOSED_LOOP_H

#include "vsa_api.h"

/* The engine's own functions are the library's only exports; the equations it is built
 * on stay hidden (VSA_API), so their calls bind inside the library, with no PLT. */
#ifndef VSA_LOOP_API
#if defined(_WIN32)
#define VSA_LOOP_API __declspec(dllexport)
#elif defined(__GNUC__)
#define VSA_LOOP_API __attribute__((visibility("default")))
#else
#define VSA_LOOP_API
#endif
#endif

/* Version of the two structs below; the Python side checks it and their sizes. */
#define VSA_LOOP_ABI_VERSION 3
/* Largest number of entries n_coefficients x n_velocity_powers of phi's coefficient table. */
#define VSA_LOOP_MAX_COEFFICIENTS 64

/* How a run ended (vsa_loop_result.status). */
enum vsa_loop_status {
    VSA_LOOP_OK = 0,              /* reached the horizon */
    VSA_LOOP_STIFFNESS_ZERO = 1,  /* x4 reached 0 at t_end (Remark 1) */
    VSA_LOOP_STEP_CAP = 2,        /* max_steps accepted steps taken before the horizon */
    VSA_LOOP_NONFINITE = 3,       /* the control or the state became inf/NaN (singular law) */
    VSA_LOOP_STEP_TOO_SMALL = 4,  /* step size fell below 10 ulp of t, as in solve_ivp */
    VSA_LOOP_BAD_INPUT = 5        /* a parameter out of range (checked before integrating) */
};

/* The problem: everything but the candidate (x3°, x4°). */
typedef struct {
    double mass;                                   /* output inertia m [kg], > 0 */
    double coefficients[VSA_LOOP_MAX_COEFFICIENTS];/* phi = sum c[i nv + j] x1^i x2^j */
    int n_coefficients;                            /* rows n >= 1 (powers of x1) */
    int n_velocity_powers;                         /* columns nv >= 1 (powers of x2), */
                                                   /* n nv <= VSA_LOOP_MAX_COEFFICIENTS */
    int fixed_stiffness;                           /* 1: the comparison law u2 = 0 */
    double w11, w12, w22;                          /* control metric W, SPD */
    double lambda;                                 /* stabilisation gain [1/s], >= 0 */
    double weights[3];                             /* cost weights (eq, k, u), >= 0 */
    double x1_0, x2_0;                             /* initial position [m], velocity [m/s] */
    double horizon;                                /* T [s], > 0 */
    double rtol, atol;                             /* as in solve_ivp, > 0 */
    long max_steps;                                /* cap on accepted steps, > 0 */
} vsa_loop_problem;

/* The outcome of one run. */
typedef struct {
    double J;               /* weights . cost_terms at t_end */
    double cost_terms[3];   /* integrals of (x3-x3°)^2, (x4-x4°)^2, u^T W u up to t_end */
    double x[4];            /* state (x1, x2, x3, x4) at t_end */
    double t_end;           /* horizon, or when the run stopped [s] */
    long nfev;              /* right-hand-side evaluations */
    long nsteps;            /* accepted steps */
    long nrejected;         /* rejected steps */
    int status;             /* enum vsa_loop_status */
    int pad_;               /* keeps the layout explicit (sizeof a multiple of 8) */
} vsa_loop_result;

/* The outcome of a run of the desired motion alone (vsa_desired_motion). */
typedef struct {
    double y_end[3];        /* (x1, x2[, integral of x1]) at t_end */
    double t_end;           /* horizon, or when the run stopped [s] */
    long nfev;              /* right-hand-side evaluations */
    long nsteps;            /* accepted steps */
    long nrejected;         /* rejected steps */
    long n_samples;         /* rows of samples written */
    int status;             /* enum vsa_loop_status */
    int pad_;               /* keeps the layout explicit (sizeof a multiple of 8) */
} vsa_motion_result;

/* Whether every field of p is in range (what VSA_LOOP_BAD_INPUT refuses); internal to the
 * engine (physical_loop.c checks its loop with it). */
VSA_API int vsa_loop_problem_ok(const vsa_loop_problem *p);

/* VSA_LOOP_ABI_VERSION, and sizeof of the two structs (for the ctypes mirror). */
VSA_LOOP_API int vsa_loop_abi(long *problem_size, long *result_size);

/* One run from (x1°, x2°, x3_0, x4_0).  Returns out->status. */
VSA_LOOP_API int vsa_closed_loop(const vsa_loop_problem *p, double x3_0, double x4_0,
                            vsa_loop_result *out);

/* n independent runs, candidate i from (x3_0[i], x4_0[i]) into out[i].
 * Returns the number of runs that reached the horizon. */
VSA_LOOP_API long vsa_closed_loop_batch(const vsa_loop_problem *p, long n, const double *x3_0,
                                   const double *x4_0, vsa_loop_result *out);

/* n independent runs of several problems in one call (a sweep's points side by side):
 * candidate i is problems[problem_of[i]] from (x3_0[i], x4_0[i]) into out[i].
 * Returns the number of runs that reached the horizon. */
VSA_LOOP_API long vsa_closed_loop_multi(const vsa_loop_problem *problems, const long *problem_of,
                                        long n, const double *x3_0, const double *x4_0,
                                        vsa_loop_result *out);

/* sizeof(vsa_motion_result) (for the ctypes mirror). */
VSA_LOOP_API long vsa_motion_result_size(void);

/* The desired motion alone, x1'' = phi(x1, x2) from (p->x1_0, p->x2_0) over p->horizon, with
 * p's coefficients, rtol, atol and max_steps (the loop's other fields are checked, unused).
 * with_integral != 0 adds the state I' = x1 (I(0) = 0), so y_end[2] / T is the time mean.
 * The state at the n_eval times t_eval (ascending, in [0, T]) is written row by row into
 * samples (n_eval x 2, or x 3 with the integral), from the dense output of the step that
 * holds each time, as solve_ivp(t_eval=...) does.  Returns out->status. */
VSA_LOOP_API int vsa_desired_motion(const vsa_loop_problem *p, int with_integral, long n_eval,
                                    const double *t_eval, double *samples,
                                    vsa_motion_result *out);

#endif /* VSA_CLOSED_LOOP_H */
