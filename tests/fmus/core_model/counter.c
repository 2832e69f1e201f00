/* Counter, a test model on the generic FMI 2.0 core (see __init__.py):
 * y = gain u + n k, count = the number of steps done (kept in extra[0]). */
#include <limits.h>
#include <math.h>
#include <string.h>

#include "fmi2_core.h"

/* Every value finite; n >= 1, gain > 0. */
const char *model_check(const Variable *var, double value) {
    if (!isfinite(value)) return "is not finite";
    if (strcmp(var->name, "n") == 0) return value >= 1.0 ? NULL : "must be >= 1";
    if (strcmp(var->name, "gain") == 0) return value > 0.0 ? NULL : "must be > 0";
    return NULL;
}

/* The step count is a whole number in [0, INT_MAX] (the core has checked
 * that extra[0] is finite). */
const char *model_check_state(const ModelState *st) {
    double count = st->extra[0];
    return count >= 0.0 && count <= INT_MAX && count == floor(count)
               ? NULL : "the step count extra[0] is not a whole number in [0, 2147483647]";
}

void model_reset(ModelState *st) { (void)st; }

void model_value_set(ModelState *st, fmi2ValueReference vr) {
    (void)st;
    (void)vr;
}

void model_outputs(ModelState *st) {
    double *x = st->values;
    x[VR_y] = x[VR_gain] * x[VR_u] + x[VR_n] * x[VR_k];
    x[VR_count] = st->extra[0];
}

const char *model_step(ModelState *st, double t, double h) {
    (void)t;
    (void)h;
    if (st->extra[0] >= INT_MAX) return "the step count would overflow";
    st->extra[0] += 1.0;
    return NULL;
}
