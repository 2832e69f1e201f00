/* The four-wheeled omnidirectional robot (eq:rob) of the paper's
 * "Motivation Example": the C counterpart of mgsta_cosim/equations/robot.py,
 * with no FMI in it.
 *
 *   q'' = M^-1 [ (k_a r_e / r_a) R(theta)^T E nu - C(q') q' - f_r(q') + w ]
 *
 * q = [x, y, theta] (m, m, rad), nu armature voltages (V), w disturbance
 * (N, N, N m). Integrated over a communication step by explicit Euler or
 * classical RK4 in equal substeps (sub-time t + j (h / n)).
 *
 * Plant effects (RobotEffects, robot.PlantEffects in Python): from the
 * first substep whose start time t + j (h / n) is >= payload_time the body
 * mass is m1 + payload_mass and the body inertia J1 + payload_inertia (M
 * and M^-1 switch); from the first substep whose start time is >=
 * fault_time nu_i is multiplied by effectiveness[i]. Both constant sets
 * are computed once (robot_switched_constants). With nu_max > 0 (V) each
 * nu_i is first clipped to [-nu_max, nu_max] (saturation, before the
 * effectiveness factor; nu_max = 0: no limit; robot_applied_voltages).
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

/* The payload, the actuator fault and the saturation (robot.PlantEffects):
 * payload_mass (kg, >= 0), payload_inertia (kg m^2, >= 0), payload_time
 * (s), effectiveness (-, each in [0, 1]), fault_time (s), nu_max (V, >= 0,
 * 0 = no limit). */
typedef struct {
    double payload_mass, payload_inertia, payload_time;
    double effectiveness[4];
    double fault_time;
    double nu_max;
} RobotEffects;

/* Both constant sets of the plant with its effects (robot.SwitchedConstants):
 * unloaded before payload_time (s), loaded from it; effectiveness applied to
 * nu from fault_time (s). Doubles only (kept as such in an FMU state). */
typedef struct {
    RobotConstants unloaded, loaded;
    double payload_time;
    double effectiveness[4];
    double fault_time;
    double nu_max;
} RobotSwitched;

void robot_constants(const RobotParameters *par, RobotConstants *k);

/* Both constant sets for the plant par with the effects fx
 * (robot.switched_constants). */
void robot_switched_constants(const RobotParameters *par, const RobotEffects *fx,
                              RobotSwitched *sc);

/* q'' for configuration q, velocity dq, voltages nu and disturbance w. */
void robot_acceleration(const RobotConstants *k, const double q[3], const double dq[3],
                        const double nu[4], const double w[3], double a[3]);

/* Advance (q, dq) in place over [t, t + h] (s) in `substeps` substeps of
 * `integrator` (ROBOT_EULER or ROBOT_RK4), nu held over the step. */
void robot_advance(const RobotConstants *k, const RobotDisturbance *dist, const double nu[4],
                   double t, double h, int substeps, int integrator, double q[3], double dq[3]);

/* The voltages the motors receive over a substep starting at t (s)
 * (robot.applied_voltages): nu_i clipped to [-nu_max, nu_max] if nu_max
 * > 0, then times effectiveness[i] if t >= fault_time. */
void robot_applied_voltages(double nu_max, const double effectiveness[4], double fault_time,
                            const double nu[4], double t, double out[4]);

/* robot_advance with the effects: over the substep that starts at t_j =
 * t + j (h / n) the constants and voltages in force at t_j are held
 * (robot.advance_with_effects), the voltages robot_applied_voltages. */
void robot_advance_switched(const RobotSwitched *sc, const RobotDisturbance *dist,
                            const double nu[4], double t, double h, int substeps, int integrator,
                            double q[3], double dq[3]);

/* Admissibility of a value of parameter vector `vector` (e.g. "m1", "fv",
 * "substeps") or of an input: NULL if admissible, otherwise the reason,
 * printed after "<name> = <value> " (the pythonfmu plant's words). */
const char *robot_check_parameter(const char *vector, double value);
const char *robot_check_input(double value);

#endif
