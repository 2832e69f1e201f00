/* The robot equations (see robot_model.h): the operations of
 * mgsta_cosim/equations/robot.py in its order (its dot, matvec, adjugate3,
 * inertia_matrix, constants, acceleration), plain IEEE double arithmetic
 * and libm's sin, cos and tanh, which Python's math module calls too: both
 * agree bit for bit on every CPU. */
#include "robot_model.h"

#include "adjugate3.h"
#include "sensor_noise.h"

#include <math.h>
#include <string.h>

/* Compiled with -ffp-contract=off (mgsta_cosim/fmus/toolchain.py): every
 * product and sum rounded, no fused multiply-add. */

/* sum_j a[j] b[j] as ((a0 b0 + a1 b1) + a2 b2) + ... (robot.dot), n >= 1. */
static double dot(const double *a, const double *b, int n) {
    double s = a[0] * b[0];
    for (int j = 1; j < n; j++) s = s + a[j] * b[j];
    return s;
}

/* E = (1/r) [[1,1,1,1],[1,-1,1,-1],[L,-L,-L,L]] (wheel_matrix). */
static void wheel_matrix(double L, double r, double E[3][4]) {
    const double sign[3][4] = {{1, 1, 1, 1}, {1, -1, 1, -1}, {1, -1, -1, 1}};
    const double scale[3] = {1.0, 1.0, L};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++) E[i][j] = (sign[i][j] > 0 ? scale[i] : -scale[i]) / r;
}

/* k->Minv = adj(M) / det(M), entry by entry (robot.inverse3). */
static void inverse3(RobotConstants *k) {
    double adj[3][3];
    double det = adjugate3((const double (*)[3])k->M, adj);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) k->Minv[i][j] = adj[i][j] / det;
}

void robot_constants(const RobotParameters *par, RobotConstants *k) {
    double M12 = par->m1 + 4.0 * par->m2;
    double M3 = 4.0 * par->m2 * (par->l1 * par->l1 + par->l2 * par->l2) + par->J1 + 4.0 * par->J3;
    double shaft = par->J2 + par->Jm * (par->re * par->re);
    double diag[3] = {M12, M12, M3};
    wheel_matrix(par->L, par->r, k->E);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            k->M[i][j] = (i == j ? diag[i] : 0.0) + shaft * dot(k->E[i], k->E[j], 4);
    inverse3(k);
    k->gain = par->ka * par->re / par->ra;
    k->coriolis = 4.0 / (par->r * par->r) * shaft;
    memcpy(k->fv, par->fv, sizeof k->fv);
    memcpy(k->fd, par->fd, sizeof k->fd);
}

void robot_acceleration(const RobotConstants *k, const double q[3], const double dq[3],
                        const double nu[4], const double w[3], double a[3]) {
    double c = cos(q[2]), s = sin(q[2]);
    double e[3], drive[3], coriolis[3], force[3];
    double g = k->coriolis * tanh(dq[2]);  /* C(q') = g B, B = [[0,1,0],[-1,0,0],[0,0,0]] */
    for (int i = 0; i < 3; i++) e[i] = dot(k->E[i], nu, 4);
    drive[0] = c * e[0] - s * e[1];  /* R(theta)^T E nu */
    drive[1] = s * e[0] + c * e[1];
    drive[2] = e[2];
    coriolis[0] = g * dq[1];
    coriolis[1] = -g * dq[0];
    coriolis[2] = 0.0;
    for (int i = 0; i < 3; i++) {
        double friction = k->fv[i] * dq[i] + k->fd[i] * tanh(dq[i]);
        force[i] = k->gain * drive[i] - coriolis[i] - friction + w[i];
    }
    for (int i = 0; i < 3; i++) a[i] = dot(k->Minv[i], force, 3);
}

/* w(t) = w + amp sin(freq t + phase). */
static void disturbance(const RobotDisturbance *d, double t, double w[3]) {
    for (int i = 0; i < 3; i++) w[i] = d->w[i] + d->amp[i] * sin(d->freq[i] * t + d->phase[i]);
}

/* The acceleration at time t (s) with the disturbance there. */
static void rate(const RobotConstants *k, const RobotDisturbance *d, const double nu[4], double t,
                 const double q[3], const double dq[3], double a[3]) {
    double w[3];
    disturbance(d, t, w);
    robot_acceleration(k, q, dq, nu, w, a);
}

/* One explicit-Euler step of length h (s) from t (step_euler). */
static void step_euler(const RobotConstants *k, const RobotDisturbance *d, const double nu[4],
                       double t, double h, double q[3], double dq[3]) {
    double a[3];
    rate(k, d, nu, t, q, dq, a);
    for (int i = 0; i < 3; i++) {
        q[i] = q[i] + h * dq[i];
        dq[i] = dq[i] + h * a[i];
    }
}

/* One classical Runge-Kutta step of length h (s) from t (step_rk4). */
static void step_rk4(const RobotConstants *k, const RobotDisturbance *d, const double nu[4],
                     double t, double h, double q[3], double dq[3]) {
    double kq[4][3], kv[4][3], qq[3], vv[3];
    const double frac[4] = {0.0, h / 2, h / 2, h};  /* stage offsets, as h / 2 and h */
    memcpy(kq[0], dq, sizeof kq[0]);
    rate(k, d, nu, t, q, dq, kv[0]);
    for (int n = 1; n < 4; n++) {
        for (int i = 0; i < 3; i++) {
            qq[i] = q[i] + frac[n] * kq[n - 1][i];
            vv[i] = dq[i] + frac[n] * kv[n - 1][i];
        }
        memcpy(kq[n], vv, sizeof kq[n]);
        rate(k, d, nu, t + frac[n], qq, vv, kv[n]);
    }
    for (int i = 0; i < 3; i++) {
        q[i] = q[i] + h / 6 * (kq[0][i] + 2 * kq[1][i] + 2 * kq[2][i] + kq[3][i]);
        dq[i] = dq[i] + h / 6 * (kv[0][i] + 2 * kv[1][i] + 2 * kv[2][i] + kv[3][i]);
    }
}

/* One substep of `integrator` of length hs (s) from tj. */
static void substep(const RobotConstants *k, const RobotDisturbance *d, const double nu[4],
                    int integrator, double tj, double hs, double q[3], double dq[3]) {
    if (integrator == ROBOT_RK4)
        step_rk4(k, d, nu, tj, hs, q, dq);
    else
        step_euler(k, d, nu, tj, hs, q, dq);
}

void robot_advance(const RobotConstants *k, const RobotDisturbance *dist, const double nu[4],
                   double t, double h, int substeps, int integrator, double q[3], double dq[3]) {
    double hs = h / substeps;
    for (int j = 0; j < substeps; j++)
        substep(k, dist, nu, integrator, t + j * hs, hs, q, dq);  /* t + j (h / n), never summed */
}

void robot_switched_constants(const RobotParameters *par, const RobotEffects *fx,
                              RobotSwitched *sc) {
    RobotParameters loaded = *par;  /* loaded_parameters */
    loaded.m1 = par->m1 + fx->payload_mass;
    loaded.J1 = par->J1 + fx->payload_inertia;
    robot_constants(par, &sc->unloaded);
    robot_constants(&loaded, &sc->loaded);
    sc->payload_time = fx->payload_time;
    memcpy(sc->effectiveness, fx->effectiveness, sizeof sc->effectiveness);
    sc->fault_time = fx->fault_time;
    sc->nu_max = fx->nu_max;
}

/* robot.saturated_voltages: comparisons only; nu itself when nu_max is 0. */
static void saturated(double nu_max, const double nu[4], double out[4]) {
    for (int i = 0; i < 4; i++) {
        double v = nu[i];
        out[i] = nu_max == 0.0 ? v : (v > nu_max ? nu_max : (v < -nu_max ? -nu_max : v));
    }
}

void robot_applied_voltages(double nu_max, const double effectiveness[4], double fault_time,
                            const double nu[4], double t, double out[4]) {
    double sat[4];
    saturated(nu_max, nu, sat);
    for (int i = 0; i < 4; i++) out[i] = t >= fault_time ? effectiveness[i] * sat[i] : sat[i];
}

void robot_advance_switched(const RobotSwitched *sc, const RobotDisturbance *dist,
                            const double nu[4], double t, double h, int substeps, int integrator,
                            double q[3], double dq[3]) {
    double hs = h / substeps, sat[4], effective[4];
    saturated(sc->nu_max, nu, sat);  /* saturated_voltages */
    for (int i = 0; i < 4; i++) effective[i] = sc->effectiveness[i] * sat[i];  /* effective_voltages */
    for (int j = 0; j < substeps; j++) {
        double tj = t + j * hs;  /* t + j (h / n), never summed */
        const RobotConstants *k = tj >= sc->payload_time ? &sc->loaded : &sc->unloaded;
        substep(k, dist, tj >= sc->fault_time ? effective : sat, integrator, tj, hs, q, dq);
    }
}

const char *robot_check_input(double value) {
    return isfinite(value) ? NULL : "is not finite";
}

/* The checks of omnirobot_slave.py: POSITIVE, NONNEGATIVE (with fv, fd,
 * payload_mass, payload_inertia, nu_max and the sensors' noise_q, noise_dq,
 * quant_q, quant_dq), effectiveness in [0, 1], the finite rest
 * (payload_time and fault_time included), integrator in {1, 2}, substeps in
 * [1, 10000], delay_steps in [0, 1000], noise_seed any Integer. */
const char *robot_check_parameter(const char *vector, double value) {
    static const char *const POSITIVE[] = {"m1", "m2", "J1", "L", "r", "ka", "ra", "re"};
    static const char *const NONNEGATIVE[] = {"J2", "J3", "Jm", "l1", "l2", "fv", "fd",
                                              "payload_mass", "payload_inertia", "nu_max",
                                              "noise_q", "noise_dq", "quant_q", "quant_dq"};
    if (strcmp(vector, "integrator") == 0)
        return value == ROBOT_EULER || value == ROBOT_RK4
            ? NULL : "must be one of 1 (explicit Euler), 2 (RK4)";
    if (strcmp(vector, "substeps") == 0)
        return value >= 1 && value <= ROBOT_MAX_SUBSTEPS ? NULL : "must lie in [1, 10000]";
    if (strcmp(vector, "delay_steps") == 0)
        return value >= 0 && value <= SENSOR_MAX_DELAY_STEPS ? NULL : "must lie in [0, 1000]";
    if (!isfinite(value)) return "is not finite";
    for (size_t i = 0; i < sizeof POSITIVE / sizeof *POSITIVE; i++)
        if (strcmp(vector, POSITIVE[i]) == 0) return value > 0.0 ? NULL : "must be > 0";
    for (size_t i = 0; i < sizeof NONNEGATIVE / sizeof *NONNEGATIVE; i++)
        if (strcmp(vector, NONNEGATIVE[i]) == 0) return value >= 0.0 ? NULL : "must be >= 0";
    if (strcmp(vector, "effectiveness") == 0)
        return value >= 0.0 && value <= 1.0 ? NULL : "must lie in [0, 1]";
    return NULL;
}
