/* Split: y1 = u1 + c depends on u1 only (direct feedthrough); y2 = z with
 * z' = u2 by explicit Euler, z(0) = 0, depends on no input. */
#define NR 5
#define NI 0
#define NB 0
enum { U1, U2, Y1, Y2, C };
#include "fmu_core.h"

static void model_start(Model *m) { m->r[C] = 0.0; }
static void model_outputs(Model *m) { m->r[Y1] = m->r[U1] + m->r[C]; }
static fmi2Status model_step(Model *m, double t, double h) {
    m->r[Y2] += h * m->r[U2];
    return fmi2OK;
}
static fmi2Status model_access(Model *m, const char *function) { return fmi2OK; }
