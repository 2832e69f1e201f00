/* Logic: Integer and Boolean signals. count = number of steps done (no
 * feedthrough), odd = count is odd (no feedthrough); twice = 2 k and
 * negated = !flag (direct feedthrough of k and flag). */
#define NR 0
#define NI 3
#define NB 3
enum { K, COUNT, TWICE };
enum { FLAG, ODD, NEGATED };
#include "fmu_core.h"

static void model_start(Model *m) { }
static void model_outputs(Model *m) {
    m->i[TWICE] = 2 * m->i[K];
    m->b[NEGATED] = !m->b[FLAG];
}
static fmi2Status model_step(Model *m, double t, double h) {
    m->i[COUNT] += 1;
    m->b[ODD] = m->i[COUNT] % 2;
    return fmi2OK;
}
static fmi2Status model_access(Model *m, const char *function) { return fmi2OK; }
