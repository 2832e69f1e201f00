/* ReferenceNative: the desired trajectory q_d(t), q_d'(t) of the tracking
 * study (mgsta_cosim/equations/reference.py) on the generic
 * co-simulation core (model_core.h), on the variable table
 * model_variables.h generated from Reference's modelDescription.xml.
 *
 *   parameters  shape (1 line, 2 circle), start[3] (line: q_d(0), m, m,
 *               rad; circle: start[3] is the heading), velocity[3] (line:
 *               q_d', m/s, m/s, rad/s), center[2] (m), radius (m, > 0),
 *               omega (rad/s) (circle)
 *   outputs     qd, dqd at the core's time st->time: the start time before
 *               the first step, t_k + h after the step from t_k
 */
#include <math.h>
#include <string.h>

#include "model_core.h"

#define LINE 1
#define CIRCLE 2

/* shape in {1, 2}, radius > 0, the rest finite (reference_slave.py). */
const char *model_check(const Variable *var, double value) {
    if (strcmp(var->vector, "shape") == 0)
        return value == LINE || value == CIRCLE ? NULL : "must be one of 1 (line), 2 (circle)";
    if (!isfinite(value)) return "is not finite";
    if (strcmp(var->vector, "radius") == 0 && !(value > 0.0)) return "must be > 0";
    return NULL;
}

/* No state beyond the parameters and the time, which the core checks. */
const char *model_check_state(const ModelState *st) {
    (void)st;
    return NULL;
}

void model_reset(ModelState *st) { (void)st; }

void model_value_set(ModelState *st, ValueReference vr) {
    (void)st;
    (void)vr;
}

/* Line: q_d = start + velocity t, q_d' = velocity. Circle: angle a = omega t,
 * q_d = [cx + radius cos a, cy + radius sin a, heading], q_d' =
 * [-radius omega sin a, radius omega cos a, 0]. */
void model_outputs(ModelState *st) {
    double *x = st->values, t = st->time;
    if (x[VR_shape] == CIRCLE) {
        double a = x[VR_omega] * t, radius = x[VR_radius], omega = x[VR_omega];
        x[VR_qd] = x[VR_center] + radius * cos(a);
        x[VR_qd + 1] = x[VR_center + 1] + radius * sin(a);
        x[VR_qd + 2] = x[VR_start + 2];
        x[VR_dqd] = -radius * omega * sin(a);
        x[VR_dqd + 1] = radius * omega * cos(a);
        x[VR_dqd + 2] = 0.0;
    } else {
        for (int i = 0; i < 3; i++) {
            x[VR_qd + i] = x[VR_start + i] + x[VR_velocity + i] * t;
            x[VR_dqd + i] = x[VR_velocity + i];
        }
    }
}

/* Nothing to integrate: the core advances the time to t + h. */
const char *model_step(ModelState *st, double t, double h) {
    (void)st;
    (void)t;
    (void)h;
    return NULL;
}
