/*
 * vsa_physical.c - the physical plant's equations (see vsa_physical.h).
 *
 * Each function mirrors the Python function of the same name in
 * vsa_embody/designs/plant_equations.py statement by statement; keep them in
 * step.  (Python's float ** float is the C library's pow.)
 */
#include <math.h>

#include "vsa_equations.h" /* vsa_substep_count, vsa_rk4_step: inline; nothing else */
#include "vsa_physical.h"

#define N_Z (VSA_PLANT_N_STATES + VSA_PLANT_N_WORK)

/* --- springs ------------------------------------------------------------- */

double vsa_tension(double a, double p, double s) {
    return s > 0.0 ? a * pow(s, p) : 0.0;
}

void vsa_spring_tensions(double a, double p, double q1, double q2, double r, double f[2]) {
    f[0] = vsa_tension(a, p, r - q1);
    f[1] = vsa_tension(a, p, q2 - r);
}

double vsa_output_reaction(double a, double p, double q1, double q2, double r) {
    double f[2];
    vsa_spring_tensions(a, p, q1, q2, r, f);
    return f[0] - f[1];
}

double vsa_output_force(double a, double p, double q1, double q2, double r) {
    double f[2];
    vsa_spring_tensions(a, p, q1, q2, r, f);
    return f[1] - f[0];
}

double vsa_output_stiffness(double a, double p, double q1, double q2, double r) {
    double s1 = r - q1, s2 = q2 - r;
    return a * p * ((s1 > 0.0 ? pow(s1, p - 1.0) : 0.0) + (s2 > 0.0 ? pow(s2, p - 1.0) : 0.0));
}

void vsa_motor_load(double a, double p, double q1, double q2, double r, double load[2]) {
    double f[2];
    vsa_spring_tensions(a, p, q1, q2, r, f);
    load[0] = -f[0];
    load[1] = f[1];
}

/* --- change of coordinates ---------------------------------------------- */

int vsa_half_span(double a, double p, double k, double *d) {
    if (!(k > 0.0)) return VSA_PLANT_DEMAND_STIFFNESS;
    *d = pow(k / (2.0 * p * a), 1.0 / (p - 1.0));
    return VSA_PLANT_OK;
}

int vsa_S(double a, double p, double q1, double q2, double s[2]) {
    if (!(q2 > q1)) return VSA_PLANT_CONFIGURATION;
    s[0] = 0.5 * (q1 + q2);
    s[1] = 2.0 * p * a * pow(0.5 * (q2 - q1), p - 1.0);
    return VSA_PLANT_OK;
}

int vsa_S_inverse(double a, double p, double equilibrium, double stiffness, double q[2]) {
    double d = 0.0;
    int status = vsa_half_span(a, p, stiffness, &d);
    if (status != VSA_PLANT_OK) return status;
    q[0] = equilibrium - d;
    q[1] = equilibrium + d;
    return VSA_PLANT_OK;
}

void vsa_S_jacobian(double a, double p, double q1, double q2, double J[4]) {
    double c = p * (p - 1.0) * a * pow(0.5 * (q2 - q1), p - 2.0);
    J[0] = 0.5;
    J[1] = 0.5;
    J[2] = -c;
    J[3] = c;
}

void vsa_solve2(const double J[4], double b1, double b2, double x[2]) {
    double det = J[0] * J[3] - J[1] * J[2];
    x[0] = (J[3] * b1 - J[1] * b2) / det;
    x[1] = (J[0] * b2 - J[2] * b1) / det;
}

/* --- the spring laws ---------------------------------------------------- */

void vsa_law_tensions(int law, double a, double p, double q1, double q2, double r, double f[2]) {
    if (law == VSA_LAW_POWER) {
        vsa_spring_tensions(a, p, q1, q2, r, f);
        return;
    }
    f[0] = a * sinh(p * (r - q1));
    f[1] = a * sinh(p * (q2 - r));
}

double vsa_law_stiffness(int law, double a, double p, double q1, double q2, double r) {
    if (law == VSA_LAW_POWER) return vsa_output_stiffness(a, p, q1, q2, r);
    return a * p * (cosh(p * (r - q1)) + cosh(p * (q2 - r)));
}

double vsa_law_min_stiffness(int law, double a, double p) {
    return law == VSA_LAW_POWER ? 0.0 : 2.0 * a * p;
}

int vsa_law_S(int law, double a, double p, double q1, double q2, double s[2]) {
    if (law == VSA_LAW_POWER) return vsa_S(a, p, q1, q2, s);
    if (!(q2 > q1)) return VSA_PLANT_CONFIGURATION;
    s[0] = 0.5 * (q1 + q2);
    s[1] = 2.0 * a * p * cosh(p * (0.5 * (q2 - q1)));
    return VSA_PLANT_OK;
}

int vsa_law_S_inverse(int law, double a, double p, double equilibrium, double stiffness,
                      double q[2]) {
    double kmin, d;
    if (law == VSA_LAW_POWER) return vsa_S_inverse(a, p, equilibrium, stiffness, q);
    kmin = 2.0 * a * p;
    if (!(stiffness > kmin)) return VSA_PLANT_DEMAND_STIFFNESS;
    d = acosh(stiffness / kmin) / p;
    q[0] = equilibrium - d;
    q[1] = equilibrium + d;
    return VSA_PLANT_OK;
}

void vsa_law_S_jacobian(int law, double a, double p, double q1, double q2, double J[4]) {
    double c;
    if (law == VSA_LAW_POWER) {
        vsa_S_jacobian(a, p, q1, q2, J);
        return;
    }
    c = a * p * p * sinh(p * (0.5 * (q2 - q1)));
    J[0] = 0.5;
    J[1] = 0.5;
    J[2] = -c;
    J[3] = c;
}

/* --- servo, plant, power ------------------------------------------------- */

void vsa_servo_gains(const double inertia[2], double bandwidth, double damping, double kp[2],
                     double kd[2]) {
    int i;
    for (i = 0; i < 2; i++) {
        kp[i] = inertia[i] * bandwidth * bandwidth;
        kd[i] = 2.0 * damping * inertia[i] * bandwidth;
    }
}

void vsa_servo_torques(const double kp[2], const double kd[2], const double ff[2],
                       const double q_d[2], const double qdot_d[2], const double q[2],
                       const double qdot[2], double tau[2]) {
    int i;
    for (i = 0; i < 2; i++)
        tau[i] = ff[i] + kp[i] * (q_d[i] - q[i]) + kd[i] * (qdot_d[i] - qdot[i]);
}

void vsa_plant_derivatives(double mass, const double inertia[2], double v, const double qdot[2],
                           double force, const double load[2], const double tau[2], double u1,
                           double u2, double dy[8]) {
    dy[0] = v;
    dy[1] = force / mass;
    dy[2] = qdot[0];
    dy[3] = qdot[1];
    dy[4] = (tau[0] - load[0]) / inertia[0];
    dy[5] = (tau[1] - load[1]) / inertia[1];
    dy[6] = u1;
    dy[7] = u2;
}

double vsa_motor_power(const double tau[2], const double qdot[2]) {
    return tau[0] * qdot[0] + tau[1] * qdot[1];
}

void vsa_motor_work_rates(const double tau[2], const double qdot[2], double rates[2]) {
    double p1 = tau[0] * qdot[0], p2 = tau[1] * qdot[1];
    rates[0] = fabs(p1 + p2);
    rates[1] = fabs(p1) + fabs(p2);
}

/* --- the power-law plant ------------------------------------------------- */

void vsa_power_law_parameters(double mass, double a, double p, double m1, double m2,
                              double bandwidth, double damping, int feedforward, int law,
                              VsaPlantParams *params) {
    params->mass = mass;
    params->a = a;
    params->p = p;
    params->inertia[0] = m1;
    params->inertia[1] = m2;
    vsa_servo_gains(params->inertia, bandwidth, damping, params->kp, params->kd);
    params->feedforward = feedforward ? 1 : 0;
    params->law = law;
}

int vsa_power_law_demand(const VsaPlantParams *params, double equilibrium, double stiffness,
                         double u1, double u2, double q_d[2], double qdot_d[2]) {
    double J[4];
    int status = vsa_law_S_inverse(params->law, params->a, params->p, equilibrium, stiffness,
                                   q_d);
    if (status != VSA_PLANT_OK) return status;
    vsa_law_S_jacobian(params->law, params->a, params->p, q_d[0], q_d[1], J);
    vsa_solve2(J, u1, u2, qdot_d);
    return VSA_PLANT_OK;
}

int vsa_power_law_torques(const VsaPlantParams *params, const double y[8], double u1, double u2,
                          double tau[2]) {
    double q_d[2], qdot_d[2], ff[2] = {0.0, 0.0};
    const double q[2] = {y[2], y[3]}, qdot[2] = {y[4], y[5]};
    int status = vsa_power_law_demand(params, y[6], y[7], u1, u2, q_d, qdot_d);
    if (status != VSA_PLANT_OK) return status;
    if (params->feedforward) { /* motor_load: dV/dq at q_d */
        double f[2];
        vsa_law_tensions(params->law, params->a, params->p, q_d[0], q_d[1], y[0], f);
        ff[0] = -f[0];
        ff[1] = f[1];
    }
    vsa_servo_torques(params->kp, params->kd, ff, q_d, qdot_d, q, qdot, tau);
    return VSA_PLANT_OK;
}

int vsa_power_law_rhs(const VsaPlantParams *params, const double y[8], double u1, double u2,
                      double dy[8], double tau[2]) {
    double load[2], f[2], force;
    const double qdot[2] = {y[4], y[5]};
    int status = vsa_power_law_torques(params, y, u1, u2, tau);
    if (status != VSA_PLANT_OK) return status;
    vsa_law_tensions(params->law, params->a, params->p, y[2], y[3], y[0], f);
    load[0] = -f[0]; /* motor_load */
    load[1] = f[1];
    force = f[1] - f[0]; /* output_force */
    vsa_plant_derivatives(params->mass, params->inertia, y[1], qdot, force, load, tau, u1, u2,
                          dy);
    return VSA_PLANT_OK;
}

int vsa_power_law_initial_state(const VsaPlantParams *params, double position, double velocity,
                                double equilibrium, double stiffness, double u1, double u2,
                                double y[8]) {
    double q_d[2], qdot_d[2];
    int status = vsa_power_law_demand(params, equilibrium, stiffness, u1, u2, q_d, qdot_d);
    if (status != VSA_PLANT_OK) return status;
    y[0] = position;
    y[1] = velocity;
    y[2] = q_d[0];
    y[3] = q_d[1];
    y[4] = qdot_d[0];
    y[5] = qdot_d[1];
    y[6] = equilibrium;
    y[7] = stiffness;
    return VSA_PLANT_OK;
}

int vsa_power_law_outputs(const VsaPlantParams *params, const double y[8], double u1, double u2,
                          double out[6]) {
    double s[2], tau[2], f[2];
    const double qdot[2] = {y[4], y[5]};
    int status = vsa_law_S(params->law, params->a, params->p, y[2], y[3], s);
    if (status == VSA_PLANT_OK) status = vsa_power_law_torques(params, y, u1, u2, tau);
    if (status != VSA_PLANT_OK) return status;
    vsa_law_tensions(params->law, params->a, params->p, y[2], y[3], y[0], f);
    out[0] = s[0];
    out[1] = s[1];
    out[2] = f[1] - f[0];
    out[3] = tau[0];
    out[4] = tau[1];
    out[5] = vsa_motor_power(tau, qdot);
    return VSA_PLANT_OK;
}

int vsa_check_state(const double *z, int n) {
    int i;
    for (i = 0; i < n; i++) {
        if (!isfinite(z[i])) return VSA_PLANT_NOT_FINITE;
    }
    if (!(z[7] > 0.0)) return VSA_PLANT_DEMAND_STIFFNESS;
    if (!(z[3] > z[2])) return VSA_PLANT_CONFIGURATION;
    return VSA_PLANT_OK;
}

/* The parameters and the inputs held over a step (vsa_rk4_step's context). */
typedef struct {
    const VsaPlantParams *params;
    double u1, u2;
} PlantHeld;

/* dy/dt and the two motor-work integrands of the state z (10 numbers); VSA_PLANT_OK (0) or
 * the status that stops the sub-step. */
static int rates(const void *ctx, const double *z, double *k) {
    const PlantHeld *held = (const PlantHeld *)ctx;
    double tau[2];
    const double qdot[2] = {z[4], z[5]};
    int status = vsa_power_law_rhs(held->params, z, held->u1, held->u2, k, tau);
    if (status != VSA_PLANT_OK) return status;
    vsa_motor_work_rates(tau, qdot, k + VSA_PLANT_N_STATES);
    return VSA_PLANT_OK;
}

/* One RK4 sub-step of z (10 numbers) by dt into next; the status of the first failing
 * stage, or that of the state reached. */
static int rk4_substep(const VsaPlantParams *params, const double z[N_Z], double u1, double u2,
                       double dt, double next[N_Z]) {
    PlantHeld held;
    double work[5 * N_Z];
    int status;
    held.params = params;
    held.u1 = u1;
    held.u2 = u2;
    status = vsa_rk4_step(N_Z, z, dt, rates, &held, work, next);
    return status != VSA_PLANT_OK ? status : vsa_check_state(next, N_Z);
}

int vsa_power_law_step(const VsaPlantParams *params, double y[8], double work[2], double u1,
                       double u2, double h, double max_step, double *elapsed) {
    double z[N_Z], next[N_Z], dt;
    double kmin = vsa_law_min_stiffness(params->law, params->a, params->p);
    long n = vsa_substep_count(h, max_step), step;
    int i, status = VSA_PLANT_OK;
    *elapsed = 0.0;
    if (n < 0) return VSA_PLANT_BAD_STEP;
    dt = h / (double)n;
    for (i = 0; i < VSA_PLANT_N_STATES; i++) z[i] = y[i];
    for (i = 0; i < VSA_PLANT_N_WORK; i++) z[VSA_PLANT_N_STATES + i] = work[i];
    *elapsed = h;
    for (step = 0; step < n; step++) {
        /* k_d is linear in time: its value at the sub-step's end decides */
        status = z[7] + dt * u2 > kmin ? rk4_substep(params, z, u1, u2, dt, next)
                                      : VSA_PLANT_DEMAND_STIFFNESS;
        if (status != VSA_PLANT_OK) {
            *elapsed = (double)step * dt;
            break;
        }
        for (i = 0; i < N_Z; i++) z[i] = next[i];
    }
    for (i = 0; i < VSA_PLANT_N_STATES; i++) y[i] = z[i];
    for (i = 0; i < VSA_PLANT_N_WORK; i++) work[i] = z[VSA_PLANT_N_STATES + i];
    return status;
}
