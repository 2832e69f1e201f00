/* Integrator: x' = u by explicit Euler over each step, x(0) = x0; output x
 * (no direct feedthrough). */
#define NR 3
#define NI 0
#define NB 0
enum { U, X, X0 };
#include "fmu_core.h"

static void model_start(Model *m) { m->r[X0] = 0.0; m->r[X] = NAN; }
static void model_outputs(Model *m) { if (isnan(m->r[X])) m->r[X] = m->r[X0]; }
static fmi2Status model_step(Model *m, double t, double h) {
    m->r[X] += h * m->r[U];
    return fmi2OK;
}
static fmi2Status model_access(Model *m, const char *function) { return fmi2OK; }
