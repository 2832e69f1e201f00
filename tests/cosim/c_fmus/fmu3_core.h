/* A minimal FMI 3.0 co-simulation FMU for the master's tests (the FMI 3.0
 * counterpart of fmu_core.h; fmi3_stubs.c adds the functions it lacks).
 *
 * A model file defines NR, NI, NB (numbers of Float64, Int32 and Boolean
 * values it stores), VARIABLES, the table of its variables: {type ('r',
 * 'i' or 'b'), value reference, first value, number of values} (value reference 0 is time,
 * an array variable has several values), and
 *   static void model_start(Model *m);                      start values
 *   static void model_outputs(Model *m);                    outputs from inputs and state
 *   static fmi3Status model_step(Model *m, double t, double h, Step *s);
 *   static fmi3Status model_access(Model *m, const char *function);
 * then includes this file. model_step may set s->terminate, s->early and
 * s->reached (the time reached, t + h unless it says otherwise).
 * model_access is asked before every get and set (the faulty model uses
 * it to fail on demand). A get or set must name whole arrays: nValues is
 * the sum of their sizes, else fmi3Error.
 */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

typedef struct { char type; fmi3ValueReference vr; size_t at, size; } Var;
static const Var VARS[] = VARIABLES;

typedef struct Model {
    double r[NR + 1];
    int32_t i[NI + 1];
    bool b[NB + 1];
    double time;
    double state[4]; /* the model's own values, not variables */
    char name[256];
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback logger;
} Model;

typedef struct { bool terminate, early; double reached; } Step;

static void model_start(Model *m);
static void model_outputs(Model *m);
static fmi3Status model_step(Model *m, double t, double h, Step *s);
static fmi3Status model_access(Model *m, const char *function);

__attribute__((unused)) static void say(Model *m, fmi3Status status, const char *format, ...) {
    char text[512];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    if (m->logger) m->logger(m->env, status, "test", text);
}

/* The variable of type `type` with value reference `vr`, or NULL. */
static const Var *find(char type, fmi3ValueReference vr) {
    for (size_t k = 0; k < sizeof VARS / sizeof VARS[0]; k++)
        if (VARS[k].type == type && VARS[k].vr == vr) return &VARS[k];
    return NULL;
}

const char *fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cat[]) { return fmi3OK; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
                                         fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference required[], size_t nRequired,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback logger,
                                         fmi3IntermediateUpdateCallback update) {
    Model *m;
    if (eventModeUsed || earlyReturnAllowed) return NULL; /* the master asks for neither */
    m = (Model *)calloc(1, sizeof(Model));
    if (!m) return NULL;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "");
    m->env = env;
    m->logger = logger;
    model_start(m);
    return m;
}

void fmi3FreeInstance(fmi3Instance c) { free(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDef, fmi3Float64 tol,
                                       fmi3Float64 start, fmi3Boolean stopDef, fmi3Float64 stop) {
    ((Model *)c)->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) { model_start((Model *)c); return fmi3OK; }

#include "access.h"

/* fmi3Get<Type> and fmi3Set<Type> on the values `field` of variables of
 * type `letter`; a get computes the outputs first (time: vr 0). */
#define ACCESSORS(Type, CType, field, letter)                                                  \
    fmi3Status fmi3Get##Type(fmi3Instance c, const fmi3ValueReference vr[], size_t n,           \
                             CType v[], size_t nv) {                                            \
        Model *m = (Model *)c;                                                                  \
        size_t at = 0;                                                                          \
        ACCESS(m, "fmi3Get" #Type);                                                             \
        model_outputs(m);                                                                       \
        for (size_t k = 0; k < n; k++) {                                                        \
            const Var *var = find(letter, vr[k]);                                               \
            if (letter == 'r' && vr[k] == 0 && at < nv) { v[at++] = (CType)m->time; continue; } \
            if (!var || at + var->size > nv) return fmi3Error;                                  \
            for (size_t e = 0; e < var->size; e++) v[at++] = m->field[var->at + e];             \
        }                                                                                       \
        return at == nv ? fmi3OK : fmi3Error;                                                   \
    }                                                                                           \
    fmi3Status fmi3Set##Type(fmi3Instance c, const fmi3ValueReference vr[], size_t n,           \
                             const CType v[], size_t nv) {                                      \
        Model *m = (Model *)c;                                                                  \
        size_t at = 0;                                                                          \
        ACCESS(m, "fmi3Set" #Type);                                                             \
        for (size_t k = 0; k < n; k++) {                                                        \
            const Var *var = find(letter, vr[k]);                                               \
            if (!var || at + var->size > nv) return fmi3Error;                                  \
            for (size_t e = 0; e < var->size; e++) m->field[var->at + e] = v[at++];             \
        }                                                                                       \
        return at == nv ? fmi3OK : fmi3Error;                                                   \
    }

ACCESSORS(Float64, fmi3Float64, r, 'r')
ACCESSORS(Int32, fmi3Int32, i, 'i')
ACCESSORS(Boolean, fmi3Boolean, b, 'b')

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noPrior,
                      fmi3Boolean *eventNeeded, fmi3Boolean *terminate, fmi3Boolean *early,
                      fmi3Float64 *reached) {
    Model *m = (Model *)c;
    Step s = {false, false, t + h};
    fmi3Status status;
    model_outputs(m);
    status = model_step(m, t, h, &s);
    *eventNeeded = false;
    *terminate = s.terminate;
    *early = s.early;
    *reached = s.reached;
    if (status <= fmi3Discard) m->time = s.reached;
    return status;
}
