/* The four-wheeled omnidirectional robot (eq:rob) of the paper's
 * "Motivation Example": the C counterpart of mgsta_cosim/equations/robot.py,
 * with no FMI in it.
 *
 *   q'' = M^-1 [ (k_a r_e / r_a) R(theta)^T E nu - C(q') q' - f_r(q') + w ]
 *
 * q = [x, y, theta] (m, m, rad), nu armature voltages (V), w disturbance
 * (N, N, N m). Integrated over a communication step by explicit Euler or
 * classical RK4 in equal substeps (sub-time t + j (h / n)).
 */
#ifndef ROBOT_MODEL_H
#define ROBOT_MODEL_H

#define ROBOT_EULER 1     /* integrator codes (the `integrator` parameter) */
#define ROBOT_RK4 2
#define ROBOT_MAX_SUBSTEPS 10000

/* Table I of the paper (see RobotParameters in robot.py for the units). */
typedef struct {
    double m1, m2, J1, J2, J3, L, l1, l2, r, Jm, ka, ra, re;
    double fv[3], fd[3];  /* viscous (kg/s, kg/s, kg m^2/s) and dry (N, N, N m) friction */
} RobotParameters;

/* The state-independent part of (eq:rob) (robot.constants). */
typedef struct {
    double M[3][3], Minv[3][3];  /* inertia matrix and its inverse */
    double E[3][4];              /* transpose of the wheel Jacobian (1/m) */
    double gain;                 /* k_a r_e / r_a (N m / V) */
    double coriolis;             /* 4 (J2 + Jm r_e^2) / r^2 (kg) */
    double fv[3], fd[3];
} RobotConstants;

/* The applied disturbance w + amp sin(freq t + phase) (N, N, N m; rad/s; rad). */
typedef struct {
    double w[3], amp[3], freq[3], phase[3];
} RobotDisturbance;

void robot_constants(const RobotParameters *par, RobotConstants *k);

/* q'' for configuration q, velocity dq, voltages nu and disturbance w. */
void robot_acceleration(const RobotConstants *k, const double q[3], const double dq[3],
                        const double nu[4], const double w[3], double a[3]);

/* Advance (q, dq) in place over [t, t + h] (s) in `substeps` substeps of
 * `integrator` (ROBOT_EULER or ROBOT_RK4), nu held over the step. */
void robot_advance(const RobotConstants *k, const RobotDisturbance *dist, const double nu[4],
                   double t, double h, int substeps, int integrator, double q[3], double dq[3]);

/* Admissibility of a value of parameter vector `vector` (e.g. "m1", "fv",
 * "substeps") or of an input: NULL if admissible, otherwise the reason,
 * printed after "<name> = <value> " (the pythonfmu plant's words). */
const char *robot_check_parameter(const char *vector, double value);
const char *robot_check_input(double value);

#endif
