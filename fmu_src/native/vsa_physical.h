/*
 * vsa_physical.h - the physical plant's equations in C, once: the C twin of
 * vsa_embody/designs/plant_equations.py.  Same functions (prefixed vsa_),
 * same formulas, same order of floating-point operations, so the results
 * agree with the Python ones to the last bit or so (tested by
 * tests/native/test_native_physical.py through ctypes).
 *
 * Antagonistic power-law springs: motors q = (q1, q2) pull the output r
 * through springs of elongation s1 = r - q1, s2 = q2 - r and tension
 * f_i = a max(s_i, 0)^p (p > 1, a > 0).  Closed-form change of coordinates
 * (valid for q2 > q1): r-bar = (q1 + q2)/2, k = 2 p a d^(p-1), d = (q2 - q1)/2.
 * Plant state y = (r, v, q1, q2, q1', q2', r-bar_d, k_d); inputs
 * u = (u1, u2) = (d r-bar/dt, dk/dt).  Vectors are caller-provided arrays,
 * 2x2 matrices row-major arrays of 4.
 */
#ifndef VSA_PHYSICAL_H
#define VSA_PHYSICAL_H

#include "vsa_api.h"

/* Status codes (plant_equations.OK, DEMAND_STIFFNESS, CONFIGURATION, NOT_FINITE). */
#define VSA_PLANT_OK 0
#define VSA_PLANT_DEMAND_STIFFNESS 1 /* k_d <= 0: S^-1 undefined */
#define VSA_PLANT_CONFIGURATION 2    /* q2 <= q1: S undefined */
#define VSA_PLANT_NOT_FINITE 3       /* the state is not finite */
#define VSA_PLANT_BAD_STEP 4         /* vsa_substep_count refuses h, max_step */

/* Spring laws (plant_equations.LAW_POWER, LAW_SINH): f = a max(s, 0)^p, f = a sinh(p s). */
#define VSA_LAW_POWER 0
#define VSA_LAW_SINH 1

#define VSA_PLANT_N_STATES 8
#define VSA_PLANT_N_WORK 2

/* Parameters of the power-law plant (plant_equations.power_law_parameters). */
typedef struct {
    double mass;       /* output inertia m [kg] */
    double a;          /* spring constant [N/m^p] */
    double p;          /* spring exponent, > 1 */
    double inertia[2]; /* motor inertias m1, m2 [kg] */
    double kp[2];      /* servo proportional gains [N/m] */
    double kd[2];      /* servo derivative gains [N s/m] */
    int feedforward;   /* add the spring load at q_d to the servo torque */
    int law;           /* VSA_LAW_POWER or VSA_LAW_SINH */
} VsaPlantParams;

/* --- springs --- */
VSA_API double vsa_tension(double a, double p, double s);
VSA_API void vsa_spring_tensions(double a, double p, double q1, double q2, double r, double f[2]);
VSA_API double vsa_output_reaction(double a, double p, double q1, double q2, double r);
VSA_API double vsa_output_force(double a, double p, double q1, double q2, double r);
VSA_API double vsa_output_stiffness(double a, double p, double q1, double q2, double r);
VSA_API void vsa_motor_load(double a, double p, double q1, double q2, double r, double load[2]);

/* --- change of coordinates; the int functions return a status (0 = defined) --- */
VSA_API int vsa_half_span(double a, double p, double k, double *d);
VSA_API int vsa_S(double a, double p, double q1, double q2, double s[2]);
VSA_API int vsa_S_inverse(double a, double p, double equilibrium, double stiffness, double q[2]);
VSA_API void vsa_S_jacobian(double a, double p, double q1, double q2, double J[4]);
VSA_API void vsa_solve2(const double J[4], double b1, double b2, double x[2]);

/* --- the spring laws (law first; VSA_LAW_POWER calls the functions above) --- */
VSA_API void vsa_law_tensions(int law, double a, double p, double q1, double q2, double r,
                              double f[2]);
VSA_API double vsa_law_stiffness(int law, double a, double p, double q1, double q2, double r);
VSA_API double vsa_law_min_stiffness(int law, double a, double p);
VSA_API int vsa_law_S(int law, double a, double p, double q1, double q2, double s[2]);
VSA_API int vsa_law_S_inverse(int law, double a, double p, double equilibrium,
                              double stiffness, double q[2]);
VSA_API void vsa_law_S_jacobian(int law, double a, double p, double q1, double q2, double J[4]);

/* --- servo, plant, power --- */
VSA_API void vsa_servo_gains(const double inertia[2], double bandwidth, double damping,
                             double kp[2], double kd[2]);
VSA_API void vsa_servo_torques(const double kp[2], const double kd[2], const double ff[2],
                               const double q_d[2], const double qdot_d[2], const double q[2],
                               const double qdot[2], double tau[2]);
VSA_API void vsa_plant_derivatives(double mass, const double inertia[2], double v,
                                   const double qdot[2], double force, const double load[2],
                                   const double tau[2], double u1, double u2, double dy[8]);
VSA_API double vsa_motor_power(const double tau[2], const double qdot[2]);
/* (|tau . q'|, |tau1 q1'| + |tau2 q2'|): the integrands of E_abs and E_sum. */
VSA_API void vsa_motor_work_rates(const double tau[2], const double qdot[2], double rates[2]);

/* --- the power-law plant as the PhysicalActuator FMUs integrate it --- */
VSA_API void vsa_power_law_parameters(double mass, double a, double p, double m1, double m2,
                                      double bandwidth, double damping, int feedforward,
                                      int law, VsaPlantParams *params);
VSA_API int vsa_power_law_demand(const VsaPlantParams *params, double equilibrium,
                                 double stiffness, double u1, double u2, double q_d[2],
                                 double qdot_d[2]);
VSA_API int vsa_power_law_torques(const VsaPlantParams *params, const double y[8], double u1,
                                  double u2, double tau[2]);
VSA_API int vsa_power_law_rhs(const VsaPlantParams *params, const double y[8], double u1,
                              double u2, double dy[8], double tau[2]);
VSA_API int vsa_power_law_initial_state(const VsaPlantParams *params, double position,
                                        double velocity, double equilibrium, double stiffness,
                                        double u1, double u2, double y[8]);
/* (r-bar(q), k(q), F(q, r), tau1, tau2, tau . q') at state y with inputs u. */
VSA_API int vsa_power_law_outputs(const VsaPlantParams *params, const double y[8], double u1,
                                  double u2, double out[6]);
/* Status of the n values z: NOT_FINITE, else DEMAND_STIFFNESS if z[7] <= 0, else
 * CONFIGURATION if z[3] <= z[2], else OK. */
VSA_API int vsa_check_state(const double *z, int n);
/* Advance by h with u held: vsa_substep_count(h, max_step) (vsa_equations.h) equal RK4
 * sub-steps of y (8) and the motor-work integrals work (2), in place.  Returns the
 * status; on failure y and work hold the values at the start of the failing sub-step and
 * *elapsed its time (VSA_PLANT_BAD_STEP: untouched, *elapsed = 0). */
VSA_API int vsa_power_law_step(const VsaPlantParams *params, double y[8], double work[2],
                               double u1, double u2, double h, double max_step,
                               double *elapsed);

#endif /* VSA_PHYSICAL_H */
