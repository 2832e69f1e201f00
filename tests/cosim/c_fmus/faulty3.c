/* Faulty3: y = t (the time reached); u is only stored. On command:
 * - the doStep that reaches end_at sets terminateSimulation, reaching
 *   min(t + h, end_at) (lastSuccessfulTime): fmi3OK if that is t + h, else
 *   fmi3Discard;
 * - the doStep that passes early_at returns early (earlyReturn, at early_at);
 * - from fail_at on, the call chosen by fail_in (1 doStep, 2 getFloat64,
 *   3 setFloat64) returns fail_status, with a logged reason. */
#define NR 5
#define NI 2
#define NB 0
enum { U, Y, FAIL_AT, END_AT, EARLY_AT };
enum { FAIL_STATUS, FAIL_IN };
#define VARIABLES {{'r', 1, U, 1}, {'r', 2, Y, 1}, {'r', 3, FAIL_AT, 1},\
                  {'r', 4, END_AT, 1}, {'r', 5, EARLY_AT, 1},\
                  {'i', 6, FAIL_STATUS, 1}, {'i', 7, FAIL_IN, 1}}
#include "fmu3_core.h"

static void model_start(Model *m) {
    m->r[FAIL_AT] = m->r[END_AT] = m->r[EARLY_AT] = 1e300;
    m->i[FAIL_STATUS] = fmi3Error;
    m->i[FAIL_IN] = 1;
}
static void model_outputs(Model *m) { m->r[Y] = m->time; }
static fmi3Status model_step(Model *m, double t, double h, Step *s) {
    if (m->i[FAIL_IN] == 1 && t + h > m->r[FAIL_AT]) {
        say(m, (fmi3Status)m->i[FAIL_STATUS], "failing on command at t = %g", t);
        return (fmi3Status)m->i[FAIL_STATUS];
    }
    if (t + h > m->r[EARLY_AT]) {
        s->early = true;
        s->reached = m->r[EARLY_AT];
        return fmi3OK;
    }
    if (t + h >= m->r[END_AT] - 1e-12 * h) {
        s->terminate = true;
        s->reached = t + h < m->r[END_AT] ? t + h : m->r[END_AT];
        say(m, fmi3OK, "asking to stop at t = %g", s->reached);
        return s->reached == t + h ? fmi3OK : fmi3Discard;
    }
    return fmi3OK;
}
static fmi3Status model_access(Model *m, const char *function) {
    int in = strcmp(function, "fmi3GetFloat64") == 0 ? 2
             : strcmp(function, "fmi3SetFloat64") == 0 ? 3 : 0;
    if (in && in == m->i[FAIL_IN] && m->time >= m->r[FAIL_AT]) {
        say(m, (fmi3Status)m->i[FAIL_STATUS], "%s failing on command", function);
        return (fmi3Status)m->i[FAIL_STATUS];
    }
    return fmi3OK;
}
