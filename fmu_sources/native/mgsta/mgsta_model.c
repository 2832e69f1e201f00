/* The MGSTA equations (see mgsta_model.h): the operations of
 * mgsta_cosim/equations/mgsta.py and implicit.py in their order, plain IEEE
 * double arithmetic and libm's pow, sqrt, exp, log, cos and sin, which
 * Python's math module calls too: both agree bit for bit on every CPU. */
#include "mgsta_model.h"

#include "adjugate3.h"

#include <math.h>
#include <string.h>

/* Compiled with -ffp-contract=off (mgsta_cosim/fmus/toolchain.py): every
 * product and sum rounded, no fused multiply-add. */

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
            d += E[i][j] * E[i][j];
        }
        for (int j = 0; j < 4; j++) P[j][i] = E[i][j] * (1.0 / d);
    }
}

static double dot3(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* mgsta.structured_input: from phi1's value f, v and G = G0^-1, 1 (paper)
 * u = -k1 f + b G0^-1 v (eq:GSTA), 2 (G0-normalised) u = G0^-1 (-k1 f + b v). */
static void structured_input(const MgstaParameters *par, const double f[3], const double v[3],
                             const double G[3][3], int structure, double u[3]) {
    double w[3];
    if (structure == MGSTA_G0_NORMALISED) {
        for (int i = 0; i < 3; i++) w[i] = -par->k1 * f[i] + par->b * v[i];
        for (int i = 0; i < 3; i++) u[i] = dot3(G[i], w);
    } else {
        for (int i = 0; i < 3; i++) u[i] = -par->k1 * f[i] + par->b * dot3(G[i], v);
    }
}

/* mgsta.control_input: structured_input with f = phi1(s). */
void mgsta_control_input(const MgstaParameters *par, const double s[3], const double v[3],
                         double theta, int structure, double u[3]) {
    double f[3], G[3][3];
    phi1(par, s, f);
    nominal_input_matrix_inv(par, theta, G);
    structured_input(par, f, v, G, structure, u);
}

void mgsta_outputs_structure(const MgstaParameters *par, const double q[3], const double dq[3],
                             const double qd[3], const double dqd[3], const double v[3],
                             int structure, MgstaOutputs *out) {
    mgsta_sliding(par, q, dq, qd, dqd, out->s);
    mgsta_control_input(par, out->s, v, q[2], structure, out->u);
    mgsta_voltages(par, out->u, out->nu);
}

void mgsta_outputs(const MgstaParameters *par, const double q[3], const double dq[3],
                   const double qd[3], const double dqd[3], const double v[3],
                   MgstaOutputs *out) {
    mgsta_outputs_structure(par, q, dq, qd, dqd, v, MGSTA_PAPER, out);
}

void mgsta_sliding(const MgstaParameters *par, const double q[3], const double dq[3],
                   const double qd[3], const double dqd[3], double s[3]) {
    for (int i = 0; i < 3; i++) s[i] = par->Theta[i] * (q[i] - qd[i]) + (dq[i] - dqd[i]);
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
    if (strcmp(vector, "discretization") == 0)
        return value == MGSTA_EXPLICIT || value == MGSTA_IMPLICIT || value == MGSTA_IMPLICIT_D
                   ? NULL : "must be one of 1 (explicit Euler), 2 (implicit), 3 (implicit-d)";
    if (strcmp(vector, "structure") == 0)
        return value == MGSTA_PAPER || value == MGSTA_G0_NORMALISED
                   ? NULL : "must be one of 1 (paper), 2 (G0-normalised)";
    if (strcmp(vector, "sample_steps") == 0)
        return value >= 1 && value <= MGSTA_MAX_SAMPLE_STEPS ? NULL : "must lie in [1, 1000000]";
    if (strcmp(vector, "p") == 0) return value > 0.0 && value <= 0.5 ? NULL : "must lie in (0, 0.5]";
    return value > 0.0 ? NULL : "must be > 0";
}

/* --- implicit discretizations (mgsta_cosim/equations/implicit.py) ------- */

#define EPS 2.220446049250313e-16

void mgsta_voltages(const MgstaParameters *par, const double u[3], double nu[4]) {
    double P[4][3];
    wheel_pinv(par->L, par->r, P);
    for (int j = 0; j < 4; j++) nu[j] = dot3(P[j], u);
}

/* G0(q) = (k_an r_en / r_an) M_n^-1 R(theta)^T. */
static void nominal_input_matrix(const MgstaParameters *par, double theta, double G[3][3]) {
    double c = cos(theta), s = sin(theta), k = par->kan * par->ren / par->ran;
    double Rt[3][3] = {{c, -s, 0.0}, {s, c, 0.0}, {0.0, 0.0, 1.0}};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) G[i][j] = k * (Rt[i][j] / par->Mn[i]);
}

/* x = M^-1 w by the adjugate (implicit.solve3). */
static void solve3(const double m[3][3], const double w[3], double x[3]) {
    double adj[3][3];
    double det = adjugate3(m, adj);
    for (int i = 0; i < 3; i++) x[i] = (adj[i][0] * w[0] + adj[i][1] * w[1] + adj[i][2] * w[2]) / det;
}

typedef struct {
    double hk1, h2bk2, alpha, beta, p;
    const double (*G0)[3];
    const double *w;
} Solve;

/* g(t) = log ||M(e^t)^-1 w|| - t, g'(t), y and psi1, psi2 (implicit._residual). */
static void residual(const Solve *sv, double t, double *g, double *dg, double y[3],
                     double *psi1_out, double *psi2_out) {
    double r = exp(t);
    double rp = 1.0 / pow(r, sv->p);
    double psi1 = sv->alpha * rp + sv->beta;
    double c = sv->alpha * (1.0 - sv->p) * rp + sv->beta;
    double d1 = -sv->p * sv->alpha * rp / r;
    double d2 = -sv->p * sv->alpha * (1.0 - sv->p) * rp / r * psi1 + c * d1;
    double psi2 = c * psi1;
    double a = 1.0 + sv->h2bk2 * psi2, cc = sv->hk1 * psi1;
    double M[3][3], My[3], dy[3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) M[i][j] = a * (i == j) + cc * sv->G0[i][j];
    solve3(M, sv->w, y);
    double da = sv->h2bk2 * d2, dc = sv->hk1 * d1;
    for (int i = 0; i < 3; i++)
        My[i] = da * y[i] + dc * (sv->G0[i][0] * y[0] + sv->G0[i][1] * y[1] + sv->G0[i][2] * y[2]);
    solve3(M, My, dy);
    double n2 = y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
    *g = 0.5 * log(n2) - t;
    *dg = -r * (y[0] * dy[0] + y[1] * dy[1] + y[2] * dy[2]) / n2 - 1.0;
    *psi1_out = psi1;
    *psi2_out = psi2;
}

/* The lower bound of the root (implicit._lower_radius). */
static double lower_radius(const Solve *sv, double nw, double c0, double norm_g0) {
    double coef[3], e[3];
    int n = 2;
    coef[0] = 1.0 + sv->h2bk2 * sv->beta * sv->beta + sv->hk1 * norm_g0 * sv->beta; e[0] = 1.0;
    coef[1] = sv->h2bk2 * (2.0 - sv->p) * sv->alpha * sv->beta + sv->hk1 * norm_g0 * sv->alpha;
    e[1] = 1.0 - sv->p;
    if (sv->p < 0.5) {
        coef[2] = sv->h2bk2 * sv->alpha * sv->alpha * (1.0 - sv->p); e[2] = 1.0 - 2.0 * sv->p;
        n = 3;
    }
    double share = (nw - c0) / n, low = INFINITY;
    for (int j = 0; j < n; j++)
        if (coef[j] > 0.0) {
            double x = pow(share / coef[j], 1.0 / e[j]);
            if (x < low) low = x;
        }
    return low > 1e-300 ? low : 1e-300;
}

/* Step 3 (implicit.solve_radius): y, phi1(y), phi2(y); returns the status. */
static int solve_radius(const MgstaParameters *par, const double w[3], const double G0[3][3],
                        double h, double y[3], double f1[3], double f2[3], int *iterations) {
    Solve sv = {h * par->k1, h * h * par->b * par->k2, par->alpha, par->beta, par->p, G0, w};
    double nw = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    double c0 = par->p >= 0.5 ? sv.h2bk2 * sv.alpha * sv.alpha * (1.0 - sv.p) : 0.0;
    double g, dg, psi1, psi2;
    *iterations = 0;
    if (nw <= c0) {
        for (int i = 0; i < 3; i++) {
            y[i] = 0.0; f1[i] = 0.0;
            f2[i] = nw > 0.0 ? w[i] / sv.h2bk2 : 0.0;
        }
        return MGSTA_OK;
    }
    double t_hi = log(nw);
    residual(&sv, t_hi, &g, &dg, y, &psi1, &psi2);
    *iterations = 1;
    if (g > 4.0 * EPS || !isfinite(g)) {
        for (int i = 0; i < 3; i++) y[i] = f1[i] = f2[i] = NAN;
        return MGSTA_BRACKET_FAILED;
    }
    double sum = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) sum += G0[i][j] * G0[i][j];
    double t_lo = log(lower_radius(&sv, nw, c0, sqrt(sum))), t = t_hi;
    while (fabs(g) > 4.0 * EPS && t_hi - t_lo > 4.0 * EPS * (1.0 + fabs(t))
           && *iterations < MGSTA_MAX_ITERATIONS) {
        if (g > 0.0) t_lo = t; else t_hi = t;
        double t_new = t - g / dg;
        t = t_lo < t_new && t_new < t_hi ? t_new : 0.5 * (t_lo + t_hi);
        residual(&sv, t, &g, &dg, y, &psi1, &psi2);
        ++*iterations;
    }
    for (int i = 0; i < 3; i++) { f1[i] = psi1 * y[i]; f2[i] = psi2 * y[i]; }
    return MGSTA_OK;
}

void mgsta_implicit_step(const MgstaParameters *par, const double s[3], const double v[3],
                         const double *prediction, double theta, double h, int variant,
                         int structure, MgstaImplicitStep *out) {
    double e[3], w[3], G0[3][3], G[3][3], y[3], f1[3], f2[3];
    for (int i = 0; i < 3; i++)
        e[i] = variant == MGSTA_IMPLICIT_D && prediction != NULL ? s[i] - prediction[i] : 0.0;
    for (int i = 0; i < 3; i++) w[i] = s[i] + e[i] + h * par->b * v[i];
    if (structure == MGSTA_G0_NORMALISED) {  /* step 3 with G0 replaced by I */
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) G0[i][j] = i == j ? 1.0 : 0.0;
    } else {
        nominal_input_matrix(par, theta, G0);
    }
    out->status = solve_radius(par, w, G0, h, y, f1, f2, &out->iterations);
    for (int i = 0; i < 3; i++) out->v_next[i] = v[i] - h * par->k2 * f2[i];
    nominal_input_matrix_inv(par, theta, G);
    structured_input(par, f1, out->v_next, G, structure, out->u);
    for (int i = 0; i < 3; i++) out->p_next[i] = y[i] - e[i];
}
