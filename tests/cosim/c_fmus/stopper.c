/* Stopper: y = t (the time reached); u is only stored. The doStep that
 * reaches end_at asks to stop: it sets fmi2Terminated, reaches
 * min(t + h, end_at) (fmi2LastSuccessfulTime) and returns fmi2Discard.
 * answers = 0 makes fmi2GetBooleanStatus/fmi2GetRealStatus return
 * fmi2Discard (not implemented, as the native controller does). A set
 * after the FMU asked to stop is refused with fmi2Error (the standard
 * allows none). */
#define NR 3
#define NI 1
#define NB 0
#define MODEL_STATUS
enum { U, Y, END_AT };
enum { ANSWERS };
enum { TERMINATED, REACHED };
#include "fmu_core.h"

static void model_start(Model *m) {
    m->r[END_AT] = 1e300;
    m->i[ANSWERS] = 1;
}
static void model_outputs(Model *m) { m->r[Y] = m->time; }

static fmi2Status model_step(Model *m, double t, double h) {
    if (t + h < m->r[END_AT] - 1e-12 * h) return fmi2OK;
    m->state[TERMINATED] = 1;
    m->state[REACHED] = t + h < m->r[END_AT] ? t + h : m->r[END_AT];
    m->time = m->state[REACHED];
    say(m, fmi2OK, "asking to stop at t = %g", m->time);
    return fmi2Discard;
}
static fmi2Status model_access(Model *m, const char *function) {
    if (m->state[TERMINATED] && strncmp(function, "fmi2Set", 7) == 0) {
        say(m, fmi2Error, "%s after the FMU asked to stop", function);
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    Model *m = (Model *)c;
    if (!m->i[ANSWERS] || k != fmi2Terminated) return fmi2Discard;
    *v = m->state[TERMINATED] ? fmi2True : fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    Model *m = (Model *)c;
    if (!m->i[ANSWERS] || k != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = m->state[TERMINATED] ? m->state[REACHED] : m->time;
    return fmi2OK;
}
