/* Gain: y = k u (direct feedthrough of u). */
#define NR 3
#define NI 0
#define NB 0
enum { U, Y, K };
#include "fmu_core.h"

static void model_start(Model *m) { m->r[K] = 1.0; }
static void model_outputs(Model *m) { m->r[Y] = m->r[K] * m->r[U]; }
static fmi2Status model_step(Model *m, double t, double h) { return fmi2OK; }
static fmi2Status model_access(Model *m, const char *function) { return fmi2OK; }
