/*
 * joints_loop.h - n joints, each a VSA, under the minimum-norm law, integrated in C: the
 * engine of vsa_embody/simulate/joints_compiled.py (through ctypes), the twin of the
 * reference vsa_embody/simulate/joints.py.
 *
 * The state is (x1[n], x2[n], x3[n], x4[n], I_eq, I_k, I_u), the right-hand side
 * vsa_joints_closed_loop_rhs (joint_equations.c); the integrator is the engine's DOP853
 * with solve_ivp's step control (closed_loop.c), so rtol and atol mean what they mean
 * there.  A run stops when any stiffness x4_i reaches its floor (0 unless
 * stiffness_floor says otherwise, e.g. a qbmove's 2 k a), located on the dense output.
 */
#ifndef VSA_JOINTS_LOOP_H
#define VSA_JOINTS_LOOP_H

#include "closed_loop.h"
#include "joint_equations.h"

/* Version of the two structs below; the Python side checks it and their sizes. */
#define VSA_JOINTS_ABI_VERSION 2

typedef struct {
    vsa_joints_model model;        /* the engine fills in model.Q from model.W */
    double weights[3];             /* cost weights (eq, k, u), >= 0 */
    double x1_0[VSA_JOINTS_MAX];   /* initial positions */
    double x2_0[VSA_JOINTS_MAX];   /* initial velocities */
    double horizon;                /* T [s], > 0 */
    double rtol, atol;             /* as in solve_ivp, > 0 */
    long max_steps;                /* cap on accepted steps, > 0 */
    double stiffness_floor[VSA_JOINTS_MAX]; /* a run stops when x4_i reaches it, >= 0 */
} vsa_joints_problem;

typedef struct {
    double J;                          /* weights . cost_terms at t_end */
    double cost_terms[3];              /* the three integrals up to t_end */
    double x[4 * VSA_JOINTS_MAX];      /* (x1[n], x2[n], x3[n], x4[n]) at t_end */
    double t_end;                      /* horizon, or when the run stopped [s] */
    long nfev, nsteps, nrejected;
    int status;                        /* enum vsa_loop_status */
    int joint;                         /* the joint whose stiffness reached its floor, else -1 */
} vsa_joints_result;

/* VSA_JOINTS_ABI_VERSION, and sizeof of the two structs. */
VSA_LOOP_API int vsa_joints_abi(long *problem_size, long *result_size);

/* count runs, candidate r from x3_0[r n .. r n + n - 1], x4_0 likewise, into out[r].
 * Returns the number of runs that reached the horizon. */
VSA_LOOP_API long vsa_joints_closed_loop_batch(const vsa_joints_problem *p, long count,
                                               const double *x3_0, const double *x4_0,
                                               vsa_joints_result *out);

#endif /* VSA_JOINTS_LOOP_H */
