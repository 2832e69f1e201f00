/* Gain3: y = k u on Float64 arrays of 3 (direct feedthrough of u), the
 * maths of gain.c element by element. */
#define NR 7
#define NI 0
#define NB 0
enum { U = 0, Y = 3, K = 6 };
#define VARIABLES {{'r', 1, U, 3}, {'r', 2, Y, 3}, {'r', 3, K, 1}}
#include "fmu3_core.h"

static void model_start(Model *m) { m->r[K] = 1.0; }
static void model_outputs(Model *m) {
    for (int e = 0; e < 3; e++) m->r[Y + e] = m->r[K] * m->r[U + e];
}
static fmi3Status model_step(Model *m, double t, double h, Step *s) { return fmi3OK; }
static fmi3Status model_access(Model *m, const char *function) { return fmi3OK; }
