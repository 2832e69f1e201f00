/* OmniRobotNative: the robot plant (robot_model.h) on the generic
 * co-simulation core (model_core.h). This file is the model's part only:
 * its hooks, on the variable table model_variables.h generated from
 * OmniRobot's modelDescription.xml.
 *
 *   inputs      nu (armature voltages, V), w (disturbance, N, N, N m)
 *   parameters  Table I (m1 m2 J1 L r ka ra re J2 J3 Jm l1 l2, fv, fd), q0,
 *               dq0 (initial state), w_amp, w_freq (rad/s), w_phase (rad)
 *               (built-in disturbance), integrator (1 Euler, 2 RK4),
 *               substeps (1 to 10000); payload_mass (kg), payload_inertia
 *               (kg m^2), payload_time (s), effectiveness[1..4] (-),
 *               fault_time (s) (the plant effects, robot_model.h); nu_max
 *               (V, 0 = no limit); the sensors: noise_q, noise_dq (sigma),
 *               noise_seed, quant_q, quant_dq (steps), delay_steps (a count)
 *   outputs     q = [x, y, theta] (m, m, rad), dq: the state itself (no
 *               direct feedthrough); qm, dqm: the sensors' report
 *               (sensor_noise.h); nu_applied (V): the voltages applied over
 *               the last substep of the last step, before the first step
 *               those the present nu give at the start time
 *
 * The state is q = q0, dq = dq0 until the first step (setting q0 or dq0,
 * possible before ExitInitializationMode only, sets it), then advanced
 * over each communication step with nu and w held, the applied
 * disturbance being w + w_amp sin(w_freq t + w_phase). The payload is on,
 * and the voltages are multiplied by effectiveness, over every substep
 * whose start time is >= payload_time, fault_time.
 *
 * The two constant sets (without and with the payload) are computed once,
 * at the first step after the parameters were set, and kept in extra[]
 * (model_config.h); a restored state's cache must equal what its
 * parameters give, or the state is refused.
 *
 * The measurement m_k = quantize(x_k + sigma gauss(seed, k, channel)) of
 * the k-th communication point (k counts the doSteps) is taken at the end
 * of each step (m_0 of the initial state at the first) and kept in a ring
 * of delay_steps + 1 slots in extra[]; qm, dqm report m_{max(k - d, 0)}.
 * Before the first step they are m_0 of the present state.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "model_core.h"
#include "robot_model.h"

#define N_AXES 3  /* x, y, theta */

/* The Table I parameters of values[] as the equations take them. */
static void parameters(const double *x, RobotParameters *par) {
    par->m1 = x[VR_m1]; par->m2 = x[VR_m2]; par->J1 = x[VR_J1]; par->J2 = x[VR_J2];
    par->J3 = x[VR_J3]; par->L = x[VR_L]; par->l1 = x[VR_l1]; par->l2 = x[VR_l2];
    par->r = x[VR_r]; par->Jm = x[VR_Jm]; par->ka = x[VR_ka]; par->ra = x[VR_ra];
    par->re = x[VR_re];
    for (int i = 0; i < N_AXES; i++) {
        par->fv[i] = x[VR_fv + i];
        par->fd[i] = x[VR_fd + i];
    }
}

/* The plant effects of values[]. */
static void effects(const double *x, RobotEffects *fx) {
    fx->payload_mass = x[VR_payload_mass];
    fx->payload_inertia = x[VR_payload_inertia];
    fx->payload_time = x[VR_payload_time];
    for (int i = 0; i < 4; i++) fx->effectiveness[i] = x[VR_effectiveness + i];
    fx->fault_time = x[VR_fault_time];
    fx->nu_max = x[VR_nu_max];
}

/* The measurement m_k of the state in values[] x into m[6] (qm then dqm). */
static void measure(const double *x, uint64_t k, double m[SENSOR_CHANNELS]) {
    int seed = (int)x[VR_noise_seed];
    sensor_measure(&x[VR_q], &x[VR_noise_q], &x[VR_quant_q], N_AXES, seed, k, 0, m);
    sensor_measure(&x[VR_dq], &x[VR_noise_dq], &x[VR_quant_dq], N_AXES, seed, k, N_AXES,
                   m + N_AXES);
}

/* The ring slot of measurement j with delay d (model_config.h). */
static double *slot(ModelState *st, uint64_t j, int d) {
    return &st->extra[EXTRA_HISTORY + (int)(j % (uint64_t)(d + 1)) * SENSOR_CHANNELS];
}

/* Both constant sets for the parameters of values[] x. */
static void switched(const double *x, RobotSwitched *sc) {
    RobotParameters par;
    RobotEffects fx;
    parameters(x, &par);
    effects(x, &fx);
    robot_switched_constants(&par, &fx, sc);
}

/* The disturbance input and the built-in profile's parameters. */
static void disturbance(const double *x, RobotDisturbance *d) {
    for (int i = 0; i < N_AXES; i++) {
        d->w[i] = x[VR_w + i];
        d->amp[i] = x[VR_w_amp + i];
        d->freq[i] = x[VR_w_freq + i];
        d->phase[i] = x[VR_w_phase + i];
    }
}

/* Table I must be > 0 (m1 m2 J1 L r ka ra re) or >= 0 (J2 J3 Jm l1 l2 fv
 * fd), integrator in {1, 2}, substeps in [1, 10000], the rest finite;
 * every input finite. */
const char *model_check(const Variable *var, double value) {
    if (var->causality == CAUSALITY_PARAMETER) return robot_check_parameter(var->vector, value);
    return robot_check_input(value);
}

/* A restored state's q and dq (kept in the outputs) must be finite, and
 * its cached constants, if any, those of its parameters. */
const char *model_check_state(const ModelState *st) {
    static const char *const NOT_FINITE[2 * N_AXES] = {
        "state q[1] is not finite", "state q[2] is not finite", "state q[3] is not finite",
        "state dq[1] is not finite", "state dq[2] is not finite", "state dq[3] is not finite"};
    for (int i = 0; i < N_AXES; i++) {
        if (!isfinite(st->values[VR_q + i])) return NOT_FINITE[i];
        if (!isfinite(st->values[VR_dq + i])) return NOT_FINITE[N_AXES + i];
    }
    double k = st->extra[EXTRA_STEPS];
    if (!(k >= 0.0 && k <= 9007199254740992.0 && k == floor(k)))
        return "the step count is not a count in [0, 2^53]";
    if (st->extra[0] == 1.0) {
        RobotSwitched sc;
        switched(st->values, &sc);
        if (memcmp(&sc, &st->extra[1], sizeof sc) != 0)
            return "the cached plant constants are not those of the parameters";
    } else if (st->extra[0] != 0.0) {
        return "the plant constants' cache flag is neither 0 nor 1";
    }
    return NULL;
}

/* The state starts at q = q0, dq = dq0. */
void model_reset(ModelState *st) {
    for (int i = 0; i < N_AXES; i++) {
        st->values[VR_q + i] = st->values[VR_q0 + i];
        st->values[VR_dq + i] = st->values[VR_dq0 + i];
    }
}

/* vr is one of the n value references from `first` on (unsigned: a vr
 * below `first` wraps to a large difference). */
static int in_vector(ValueReference vr, ValueReference first, ValueReference n) {
    return vr - first < n;
}

/* Setting q0 or dq0 (before ExitInitializationMode only) sets the
 * state; setting any parameter clears the constants' cache. */
void model_value_set(ModelState *st, ValueReference vr) {
    if (!in_vector(vr, VR_nu, 4) && !in_vector(vr, VR_w, N_AXES))
        st->extra[0] = 0.0;  /* not an input: a parameter */
    if (vr >= VR_q0 && vr < VR_q0 + N_AXES) st->values[VR_q + (vr - VR_q0)] = st->values[vr];
    if (vr >= VR_dq0 && vr < VR_dq0 + N_AXES) st->values[VR_dq + (vr - VR_dq0)] = st->values[vr];
}

/* The outputs q, dq are the state; qm, dqm the delayed measurement (m_0
 * of the present state before the first step); nu_applied kept by the
 * last step (before the first: the present nu at the start time). */
void model_outputs(ModelState *st) {
    double *x = st->values;
    uint64_t k = (uint64_t)st->extra[EXTRA_STEPS];
    double m[SENSOR_CHANNELS];
    const double *reported = m;
    if (k == 0) {
        measure(x, 0, m);
        robot_applied_voltages(x[VR_nu_max], &x[VR_effectiveness], x[VR_fault_time], &x[VR_nu],
                               st->time, &x[VR_nu_applied]);
    } else {
        int d = (int)x[VR_delay_steps];
        reported = slot(st, k >= (uint64_t)d ? k - (uint64_t)d : 0, d);
        memcpy(&x[VR_nu_applied], &st->extra[EXTRA_APPLIED], 4 * sizeof(double));
    }
    memcpy(&x[VR_qm], reported, N_AXES * sizeof(double));
    memcpy(&x[VR_dqm], reported + N_AXES, N_AXES * sizeof(double));
}

/* What model_step(st) writes in extra[]: the constants, the count and the
 * voltages before the history, the slot of m_(k+1) and, at k = 0, that of
 * m_0 (the same slot without a delay). */
int model_step_extra(const ModelState *st, int ranges[][2]) {
    uint64_t k = (uint64_t)st->extra[EXTRA_STEPS];
    int delay = (int)st->values[VR_delay_steps], n = 0;
    int next = EXTRA_HISTORY + (int)((k + 1) % (uint64_t)(delay + 1)) * SENSOR_CHANNELS;
    ranges[n][0] = 0;
    ranges[n++][1] = EXTRA_HISTORY;
    if (k == 0 && next != EXTRA_HISTORY) {
        ranges[n][0] = EXTRA_HISTORY;
        ranges[n++][1] = SENSOR_CHANNELS;
    }
    ranges[n][0] = next;
    ranges[n++][1] = SENSOR_CHANNELS;
    return n;
}

/* Advance q, dq over [t, t + h] with nu and w held (the constants
 * computed at the first step, then taken from the cache); count the step,
 * keep its measurement and the voltages applied over its last substep. */
const char *model_step(ModelState *st, double t, double h) {
    RobotSwitched *sc = (RobotSwitched *)&st->extra[1];
    RobotDisturbance d;
    double *x = st->values;
    if (st->extra[0] != 1.0) {
        switched(x, sc);
        st->extra[0] = 1.0;
    }
    uint64_t k = (uint64_t)st->extra[EXTRA_STEPS];
    int n = (int)x[VR_substeps], delay = (int)x[VR_delay_steps];
    if (k == 0) measure(x, 0, slot(st, 0, delay));  /* m_0 of the initial state */
    disturbance(x, &d);
    robot_advance_switched(sc, &d, &x[VR_nu], t, h, n, (int)x[VR_integrator],
                           &x[VR_q], &x[VR_dq]);
    measure(x, k + 1, slot(st, k + 1, delay));
    st->extra[EXTRA_STEPS] = (double)(k + 1);
    robot_applied_voltages(sc->nu_max, sc->effectiveness, sc->fault_time, &x[VR_nu],
                           t + (n - 1) * (h / n), &st->extra[EXTRA_APPLIED]);  /* last substep */
    return NULL;
}
