/* The MGSTA equations for the omnidirectional robot (paper, "Problem
 * Statement" and "The Motivation Example"): the C counterpart of
 * mgsta_cosim/equations/mgsta.py, with no FMI in it.
 *
 *   s  = Theta (q - qd) + (dq - dqd)                 sliding variable
 *   u  = -k1 phi1(s) + b G0(q)^-1 v                  (eq:GSTA), structure 1
 *   u  = G0(q)^-1 (-k1 phi1(s) + b v)                G0-normalised, structure 2
 *   v' = -k2 phi2(s)
 *   phi1(x) = (alpha ||x||^-p + beta) x              (eq:ST1)
 *   phi2(x) = c(x) phi1(x),
 *   c(x) = alpha (1 - p) ||x||^-p + beta             (eq:ST2)
 *   nu = E^+ u                                       armature voltages (V)
 *
 * ||x||^-p is taken as 0 at x = 0, so phi1(0) = phi2(0) = 0.
 *
 * The implicit discretizations ("implicit", "implicit-d", issue 12) are the
 * C counterpart of mgsta_cosim/equations/implicit.py (see its docstring for
 * the scheme, the scalar solve and its stopping rule).
 */
#ifndef MGSTA_MODEL_H
#define MGSTA_MODEL_H

#include <stddef.h>

typedef struct {
    double k1, k2, alpha, beta, b, p;
    double Theta[3];        /* diagonal of Theta (1/s) */
    double Mn[3];           /* diagonal of the nominal inertia M_n */
    double kan, ran, ren;   /* nominal torque constant, resistance, gear ratio */
    double L, r;            /* centre-to-wheel distance, wheel radius (m) */
} MgstaParameters;

typedef struct {
    double nu[4];   /* armature voltages E^+ u (V) */
    double u[3];    /* MGSTA control (eq:GSTA) */
    double s[3];    /* sliding variable */
} MgstaOutputs;

/* s = Theta (q - qd) + (dq - dqd) (m/s, m/s, rad/s). */
void mgsta_sliding(const MgstaParameters *par, const double q[3], const double dq[3],
                   const double qd[3], const double dqd[3], double s[3]);

/* Values of the parameter `structure` (mgsta.STRUCTURES). */
#define MGSTA_PAPER 1
#define MGSTA_G0_NORMALISED 2

/* s, u and nu for configuration q = [x, y, theta], velocity dq, desired
 * qd, dqd and integrator state v (the direct-feedthrough part), with the
 * paper's law (eq:GSTA). */
void mgsta_outputs(const MgstaParameters *par, const double q[3], const double dq[3],
                   const double qd[3], const double dqd[3], const double v[3],
                   MgstaOutputs *out);

/* The same in the controller structure `structure`: MGSTA_PAPER
 * (eq:GSTA) or MGSTA_G0_NORMALISED, u = G0(q)^-1 (-k1 phi1(s) + b v). */
void mgsta_outputs_structure(const MgstaParameters *par, const double q[3], const double dq[3],
                             const double qd[3], const double dqd[3], const double v[3],
                             int structure, MgstaOutputs *out);

/* u of structure `structure` from s, v and the heading theta (rad) of G0. */
void mgsta_control_input(const MgstaParameters *par, const double s[3], const double v[3],
                         double theta, int structure, double u[3]);

/* Values of the parameter `discretization` and of the solve's status. */
#define MGSTA_EXPLICIT 1
#define MGSTA_IMPLICIT 2
#define MGSTA_IMPLICIT_D 3
#define MGSTA_MAX_ITERATIONS 200
#define MGSTA_MAX_SAMPLE_STEPS 1000000  /* the largest sample_steps (mgsta.MAX_SAMPLE_STEPS) */
#define MGSTA_OK 0
#define MGSTA_BRACKET_FAILED 1

typedef struct {
    double u[3];        /* u_k */
    double v_next[3];   /* v_{k+1} */
    double p_next[3];   /* p_{k+1}, the prediction of s_{k+1} */
    int iterations;     /* of the scalar solve */
    int status;         /* MGSTA_OK or MGSTA_BRACKET_FAILED (then NaN) */
} MgstaImplicitStep;

/* One implicit step from s_k, v_k, the prediction p_k (NULL at the first
 * step: p_0 = s_0), heading theta, sampling period h (s), variant
 * MGSTA_IMPLICIT or MGSTA_IMPLICIT_D, structure MGSTA_PAPER or
 * MGSTA_G0_NORMALISED (the solve with G0 replaced by I, then
 * u = G0^-1 (-k1 phi1(y) + b v_{k+1}); implicit.implicit_step). */
void mgsta_implicit_step(const MgstaParameters *par, const double s[3], const double v[3],
                         const double *prediction, double theta, double h, int variant,
                         int structure, MgstaImplicitStep *out);

/* E^+ u: the armature voltages (V) of a control u. */
void mgsta_voltages(const MgstaParameters *par, const double u[3], double nu[4]);

/* v' = -k2 phi2(s) of (eq:GSTA). */
void mgsta_integrator_rate(const MgstaParameters *par, const double s[3], double rate[3]);

/* Admissibility of a value of parameter vector `vector` (e.g. "k1",
 * "Theta") or of an input: NULL if admissible, otherwise the reason, to be
 * printed after "<name> = <value> ". */
const char *mgsta_check_parameter(const char *vector, double value);
const char *mgsta_check_input(double value);

#endif
