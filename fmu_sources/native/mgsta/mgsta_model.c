/* The MGSTA equations (see mgsta_model.h). Operations follow the order of
 * mgsta_cosim/equations/mgsta.py so both agree to rounding. */
#include "mgsta_model.h"

#include <math.h>
#include <string.h>

/* Compile in ISO C mode (-std=c99) or with -ffp-contract=off: no fused
 * multiply-add, so the rounding is NumPy's. */

/* ||x||^-p, 0 at x = 0. */
static double norm_pow(const double x[3], double p) {
    double n = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    return n > 0.0 ? 1.0 / pow(n, p) : 0.0;
}

/* (eq:ST1): phi1(x) = (alpha ||x||^-p + beta) x. */
static void phi1(const MgstaParameters *par, const double x[3], double out[3]) {
    double g = par->alpha * norm_pow(x, par->p) + par->beta;
    for (int i = 0; i < 3; i++) out[i] = g * x[i];
}

/* (eq:ST2): phi2(x) = c(x) phi1(x). */
static void phi2(const MgstaParameters *par, const double x[3], double out[3]) {
    double r = norm_pow(x, par->p);
    double cg = (par->alpha * (1.0 - par->p) * r + par->beta) * (par->alpha * r + par->beta);
    for (int i = 0; i < 3; i++) out[i] = cg * x[i];
}

/* G0(q)^-1 = (r_an / (k_an r_en)) R(theta) M_n, R = [[c, s, 0], [-s, c, 0], [0, 0, 1]]. */
static void nominal_input_matrix_inv(const MgstaParameters *par, double theta, double G[3][3]) {
    double c = cos(theta), s = sin(theta), k = par->ran / (par->kan * par->ren);
    double R[3][3] = {{c, s, 0.0}, {-s, c, 0.0}, {0.0, 0.0, 1.0}};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) G[i][j] = k * R[i][j] * par->Mn[j];
}

/* E^+ = E^T (E E^T)^-1 with E = (1/r) [[1,1,1,1],[1,-1,1,-1],[L,-L,-L,L]];
 * E E^T is diagonal, so E^+[j][i] = E[i][j] / (E E^T)[i][i]. */
static void wheel_pinv(double L, double r, double P[4][3]) {
    const double sign[3][4] = {{1, 1, 1, 1}, {1, -1, 1, -1}, {1, -1, -1, 1}};
    const double scale[3] = {1.0, 1.0, L};
    double E[3][4];
    for (int i = 0; i < 3; i++) {
        double d = 0.0;
        for (int j = 0; j < 4; j++) {
            E[i][j] = sign[i][j] * scale[i] / r;
            d = j == 0 ? E[i][0] * E[i][0] : d + E[i][j] * E[i][j];
        }
        for (int j = 0; j < 4; j++) P[j][i] = E[i][j] * (1.0 / d);
    }
}

static double dot3(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void mgsta_outputs(const MgstaParameters *par, const double q[3], const double dq[3],
                   const double qd[3], const double dqd[3], const double v[3],
                   MgstaOutputs *out) {
    double f[3], G[3][3], P[4][3];
    for (int i = 0; i < 3; i++) out->s[i] = par->Theta[i] * (q[i] - qd[i]) + (dq[i] - dqd[i]);
    phi1(par, out->s, f);
    nominal_input_matrix_inv(par, q[2], G);
    for (int i = 0; i < 3; i++) out->u[i] = -par->k1 * f[i] + par->b * dot3(G[i], v);
    wheel_pinv(par->L, par->r, P);
    for (int j = 0; j < 4; j++) out->nu[j] = dot3(P[j], out->u);
}

void mgsta_integrator_rate(const MgstaParameters *par, const double s[3], double rate[3]) {
    double f[3];
    phi2(par, s, f);
    for (int i = 0; i < 3; i++) rate[i] = -par->k2 * f[i];
}

const char *mgsta_check_input(double value) {
    return isfinite(value) ? NULL : "is not finite";
}

const char *mgsta_check_parameter(const char *vector, double value) {
    if (!isfinite(value)) return "is not finite";
    if (strcmp(vector, "v0") == 0) return NULL;
    if (strcmp(vector, "p") == 0) return value > 0.0 && value <= 0.5 ? NULL : "must lie in (0, 0.5]";
    return value > 0.0 ? NULL : "must be > 0";
}
