/* Integrator3: x' = u by explicit Euler over each step, x(0) = x0; output
 * x (no direct feedthrough): the maths of integrator.c. */
#define NR 3
#define NI 0
#define NB 0
enum { U, X, X0 };
#define VARIABLES {{'r', 1, U, 1}, {'r', 2, X, 1}, {'r', 3, X0, 1}}
#include "fmu3_core.h"

static void model_start(Model *m) { m->r[X0] = 0.0; m->r[X] = NAN; }
static void model_outputs(Model *m) { if (isnan(m->r[X])) m->r[X] = m->r[X0]; }
static fmi3Status model_step(Model *m, double t, double h, Step *s) {
    m->r[X] += h * m->r[U];
    return fmi3OK;
}
static fmi3Status model_access(Model *m, const char *function) { return fmi3OK; }
