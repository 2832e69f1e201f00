/* The robot equations (see robot_model.h), in the order of operations of
 * mgsta_cosim/equations/robot.py as NumPy evaluates it on this build
 * (OpenBLAS): the matrix products are written out as OpenBLAS's kernels
 * sum them, fused multiply-adds (C99 fma) where those use them, so that
 * both agree bit for bit except for tanh (NumPy's vectorized tanh and
 * libm's differ by an ulp now and then). */
#include "robot_model.h"

#include <math.h>
#include <string.h>

/* Compile in ISO C mode (-std=c99) or with -ffp-contract=off: no fused
 * multiply-add but the explicit fma() calls. */

/* sum_j a[j] b[j] over j = 0..n-1 as s = fma(a_j, b_j, s) from s = 0: an
 * F-ordered matrix times a vector (OpenBLAS dgemv_n), and E E^T (dsyrk). */
static double dot_fma(const double *a, const double *b, int n) {
    double s = 0.0;
    for (int j = 0; j < n; j++) s = fma(a[j], b[j], s);
    return s;
}

/* A C-ordered 3x3 matrix row times a vector (OpenBLAS dgemv_t, n = 3). */
static double dot3_rows(const double a[3], const double b[3]) {
    return fma(a[2], b[2], fma(a[0], b[0], a[1] * b[1]));
}

/* A C-ordered 3x4 matrix row times a vector (OpenBLAS dgemv_t, n = 4). */
static double dot4_rows(const double a[4], const double b[4]) {
    return (a[0] * b[0] + a[2] * b[2]) + (a[1] * b[1] + a[3] * b[3]);
}

/* E = (1/r) [[1,1,1,1],[1,-1,1,-1],[L,-L,-L,L]] (wheel_matrix). */
static void wheel_matrix(double L, double r, double E[3][4]) {
    const double sign[3][4] = {{1, 1, 1, 1}, {1, -1, 1, -1}, {1, -1, -1, 1}};
    const double scale[3] = {1.0, 1.0, L};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++) E[i][j] = (sign[i][j] > 0 ? scale[i] : -scale[i]) / r;
}

/* k->Minv, the inverse of k->M as np.linalg.inv computes it (LAPACK dgesv on the
 * identity, OpenBLAS): LU with partial pivoting, the column scaled by the
 * pivot's reciprocal (dgetf2), updates as fused multiply-adds, then per
 * column of the identity a forward substitution and a column-oriented
 * back substitution multiplying by the diagonal's reciprocal (dtrsm).
 * Measured equal to NumPy's bit for bit on Table I and 1000 random
 * parameter sets (tests/fmus/test_native_twins_equivalence.py). */
static void inverse3(RobotConstants *k) {
    double A[3][3], (*X)[3] = k->Minv;
    int perm[3] = {0, 1, 2};
    memcpy(A, k->M, sizeof A);
    for (int j = 0; j < 3; j++) {
        int p = j;
        for (int i = j + 1; i < 3; i++)
            if (fabs(A[i][j]) > fabs(A[p][j])) p = i;
        if (p != j) {
            double row[3];
            int t = perm[j];
            memcpy(row, A[j], sizeof row);
            memcpy(A[j], A[p], sizeof row);
            memcpy(A[p], row, sizeof row);
            perm[j] = perm[p];
            perm[p] = t;
        }
        double inv = 1.0 / A[j][j];
        for (int i = j + 1; i < 3; i++) {
            A[i][j] = A[i][j] * inv;
            for (int l = j + 1; l < 3; l++) A[i][l] = fma(-A[i][j], A[j][l], A[i][l]);
        }
    }
    for (int c = 0; c < 3; c++) {
        double y[3];
        for (int i = 0; i < 3; i++) {
            y[i] = perm[i] == c ? 1.0 : 0.0;
            for (int l = 0; l < i; l++) y[i] = fma(-A[i][l], y[l], y[i]);
        }
        for (int i = 2; i >= 0; i--) {
            y[i] = y[i] * (1.0 / A[i][i]);
            for (int l = 0; l < i; l++) y[l] = fma(-A[l][i], y[i], y[l]);
        }
        for (int i = 0; i < 3; i++) X[i][c] = y[i];
    }
}

void robot_constants(const RobotParameters *par, RobotConstants *k) {
    double M12 = par->m1 + 4.0 * par->m2;
    double M3 = 4.0 * par->m2 * (pow(par->l1, 2.0) + pow(par->l2, 2.0)) + par->J1 + 4.0 * par->J3;
    double shaft = par->J2 + par->Jm * pow(par->re, 2.0);
    double diag[3] = {M12, M12, M3};
    wheel_matrix(par->L, par->r, k->E);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            k->M[i][j] = (i == j ? diag[i] : 0.0) + shaft * dot_fma(k->E[i], k->E[j], 4);
    inverse3(k);
    k->gain = par->ka * par->re / par->ra;
    k->coriolis = 4.0 / pow(par->r, 2.0) * shaft;
    memcpy(k->fv, par->fv, sizeof k->fv);
    memcpy(k->fd, par->fd, sizeof k->fd);
}

void robot_acceleration(const RobotConstants *k, const double q[3], const double dq[3],
                        const double nu[4], const double w[3], double a[3]) {
    double c = cos(q[2]), s = sin(q[2]);
    const double Rt[3][3] = {{c, -s, 0.0}, {s, c, 0.0}, {0.0, 0.0, 1.0}};  /* R(theta)^T */
    double Enu[3], drive[3], coriolis[3], force[3];
    double g = k->coriolis * tanh(dq[2]);  /* C(q') = g B, B = [[0,1,0],[-1,0,0],[0,0,0]] */
    for (int i = 0; i < 3; i++) Enu[i] = dot4_rows(k->E[i], nu);
    for (int i = 0; i < 3; i++) drive[i] = dot_fma(Rt[i], Enu, 3);
    coriolis[0] = g * dq[1];
    coriolis[1] = -g * dq[0];
    coriolis[2] = 0.0;
    for (int i = 0; i < 3; i++) {
        double friction = k->fv[i] * dq[i] + k->fd[i] * tanh(dq[i]);
        force[i] = k->gain * drive[i] - coriolis[i] - friction + w[i];
    }
    for (int i = 0; i < 3; i++) a[i] = dot3_rows(k->Minv[i], force);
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
}

void robot_advance_switched(const RobotSwitched *sc, const RobotDisturbance *dist,
                            const double nu[4], double t, double h, int substeps, int integrator,
                            double q[3], double dq[3]) {
    double hs = h / substeps, effective[4];
    for (int i = 0; i < 4; i++) effective[i] = sc->effectiveness[i] * nu[i];  /* effective_voltages */
    for (int j = 0; j < substeps; j++) {
        double tj = t + j * hs;  /* t + j (h / n), never summed */
        const RobotConstants *k = tj >= sc->payload_time ? &sc->loaded : &sc->unloaded;
        substep(k, dist, tj >= sc->fault_time ? effective : nu, integrator, tj, hs, q, dq);
    }
}

const char *robot_check_input(double value) {
    return isfinite(value) ? NULL : "is not finite";
}

/* The checks of omnirobot_slave.py: POSITIVE, NONNEGATIVE (with fv, fd,
 * payload_mass, payload_inertia), effectiveness in [0, 1], the finite rest
 * (payload_time and fault_time included), integrator in {1, 2}, substeps in
 * [1, 10000]. */
const char *robot_check_parameter(const char *vector, double value) {
    static const char *const POSITIVE[] = {"m1", "m2", "J1", "L", "r", "ka", "ra", "re"};
    static const char *const NONNEGATIVE[] = {"J2", "J3", "Jm", "l1", "l2", "fv", "fd",
                                              "payload_mass", "payload_inertia"};
    if (strcmp(vector, "integrator") == 0)
        return value == ROBOT_EULER || value == ROBOT_RK4
            ? NULL : "must be one of 1 (explicit Euler), 2 (RK4)";
    if (strcmp(vector, "substeps") == 0)
        return value >= 1 && value <= ROBOT_MAX_SUBSTEPS ? NULL : "must lie in [1, 10000]";
    if (!isfinite(value)) return "is not finite";
    for (size_t i = 0; i < sizeof POSITIVE / sizeof *POSITIVE; i++)
        if (strcmp(vector, POSITIVE[i]) == 0) return value > 0.0 ? NULL : "must be > 0";
    for (size_t i = 0; i < sizeof NONNEGATIVE / sizeof *NONNEGATIVE; i++)
        if (strcmp(vector, NONNEGATIVE[i]) == 0) return value >= 0.0 ? NULL : "must be >= 0";
    if (strcmp(vector, "effectiveness") == 0)
        return value >= 0.0 && value <= 1.0 ? NULL : "must lie in [0, 1]";
    return NULL;
}
