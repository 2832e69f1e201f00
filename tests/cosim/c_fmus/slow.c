/* Slow: y = t (the time reached); every doStep sleeps `delay` seconds
 * (a model whose steps take real time, for the output flush tests). */
#define _POSIX_C_SOURCE 199309L
#include <time.h>
#define NR 2
#define NI 0
#define NB 0
enum { Y, DELAY };
#include "fmu_core.h"

static void model_start(Model *m) { }
static void model_outputs(Model *m) { m->r[Y] = m->time; }
static fmi2Status model_step(Model *m, double t, double h) {
    struct timespec pause;
    pause.tv_sec = (time_t)m->r[DELAY];
    pause.tv_nsec = (long)((m->r[DELAY] - (double)pause.tv_sec) * 1e9);
    nanosleep(&pause, NULL);
    return fmi2OK;
}
static fmi2Status model_access(Model *m, const char *function) { return fmi2OK; }
