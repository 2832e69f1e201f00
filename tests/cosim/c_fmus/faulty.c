/* Faulty: y = t (the time reached), and NaN from t >= nan_at on. From
 * t >= fail_at on, the call named by fail_in (1 fmi2DoStep, 2 fmi2GetReal,
 * 3 fmi2SetReal) logs a message and returns fail_status (2 fmi2Discard,
 * 3 fmi2Error, 4 fmi2Fatal). Input u is only stored. */
#define NR 4
#define NI 2
#define NB 0
enum { U, Y, FAIL_AT, NAN_AT };
enum { FAIL_STATUS, FAIL_IN };
#include "fmu_core.h"

static const char *CALLS[] = {"", "fmi2DoStep", "fmi2GetReal", "fmi2SetReal"};

static void model_start(Model *m) {
    m->r[FAIL_AT] = 1e300;
    m->r[NAN_AT] = 1e300;
    m->i[FAIL_STATUS] = 3;
    m->i[FAIL_IN] = 1;
}
static void model_outputs(Model *m) { m->r[Y] = m->time >= m->r[NAN_AT] ? NAN : m->time; }

static fmi2Status fail(Model *m, const char *function, double t) {
    int in = m->i[FAIL_IN];
    if (in < 1 || in > 3 || strcmp(CALLS[in], function) != 0 || t < m->r[FAIL_AT]) return fmi2OK;
    say(m, (fmi2Status)m->i[FAIL_STATUS], "failing on demand in %s at t = %g", function, t);
    return (fmi2Status)m->i[FAIL_STATUS];
}
static fmi2Status model_step(Model *m, double t, double h) { return fail(m, "fmi2DoStep", t); }
static fmi2Status model_access(Model *m, const char *function) { return fail(m, function, m->time); }
