/* A minimal FMI 2.0 co-simulation FMU for the master's tests.
 *
 * A model file defines NR, NI, NB (numbers of Real, Integer and Boolean
 * variables, value references 0..N-1 of each type), and
 *   static void model_start(Model *m);                      start values
 *   static void model_outputs(Model *m);                    outputs from inputs and state
 *   static fmi2Status model_step(Model *m, double t, double h);
 *   static fmi2Status model_access(Model *m, const char *function);
 * then includes this file. A model defining MODEL_STATUS defines
 * fmi2GetRealStatus and fmi2GetBooleanStatus itself (the others say
 * fmi2Error to them). model_access is asked before every get and set
 * (the faulty model uses it to fail on demand).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

typedef struct Model {
    double r[NR + 1];
    int i[NI + 1];
    int b[NB + 1];
    double time;
    double state[4]; /* the model's own values, not variables */
    char name[256];
    fmi2CallbackFunctions cb;
} Model;

static void model_start(Model *m);
static void model_outputs(Model *m);
static fmi2Status model_step(Model *m, double t, double h);
static fmi2Status model_access(Model *m, const char *function);

static void say(Model *m, fmi2Status status, const char *format, ...) {
    char text[512];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    if (m->cb.logger) m->cb.logger(m->cb.componentEnvironment, m->name, status, "test", "%s", text);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    Model *m = (Model *)calloc(1, sizeof(Model));
    if (!m) return NULL;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "");
    if (functions) m->cb = *functions;
    model_start(m);
    return m;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDef, fmi2Real stop) {
    ((Model *)c)->time = start;
    return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { model_start((Model *)c); return fmi2OK; }

#include "access.h"

/* fmi2Get<Type> and fmi2Set<Type> on the array `field` of N values; a
 * get computes the outputs first, a set converts with `convert`. */
#define ACCESSORS(Type, CType, field, N, convert)                                              \
    fmi2Status fmi2Get##Type(fmi2Component c, const fmi2ValueReference vr[], size_t n,          \
                             CType v[]) {                                                       \
        Model *m = (Model *)c;                                                                  \
        ACCESS(m, "fmi2Get" #Type);                                                             \
        model_outputs(m);                                                                       \
        for (size_t k = 0; k < n; k++) {                                                        \
            if (vr[k] >= N) return fmi2Error;                                                   \
            v[k] = m->field[vr[k]];                                                             \
        }                                                                                       \
        return fmi2OK;                                                                          \
    }                                                                                           \
    fmi2Status fmi2Set##Type(fmi2Component c, const fmi2ValueReference vr[], size_t n,          \
                             const CType v[]) {                                                 \
        Model *m = (Model *)c;                                                                  \
        ACCESS(m, "fmi2Set" #Type);                                                             \
        for (size_t k = 0; k < n; k++) {                                                        \
            if (vr[k] >= N) return fmi2Error;                                                   \
            m->field[vr[k]] = convert(v[k]);                                                    \
        }                                                                                       \
        return fmi2OK;                                                                          \
    }

#define AS_IS(x) (x)
#define AS_BOOL(x) ((x) ? 1 : 0)
ACCESSORS(Real, fmi2Real, r, NR, AS_IS)
ACCESSORS(Integer, fmi2Integer, i, NI, AS_IS)
ACCESSORS(Boolean, fmi2Boolean, b, NB, AS_BOOL)

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { return n ? fmi2Error : fmi2OK; }

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior) {
    Model *m = (Model *)c;
    fmi2Status s;
    model_outputs(m);
    s = model_step(m, t, h);
    if (s <= fmi2Warning) m->time = t + h;
    return s;
}

/* Not supported by the test FMUs. */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real du[], fmi2Real dz[]) { return fmi2Error; }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[]) { return fmi2Error; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[]) { return fmi2Error; }
fmi2Status fmi2CancelStep(fmi2Component c) { return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { return fmi2Error; }
#ifndef MODEL_STATUS /* a model that answers fmi2GetRealStatus/fmi2GetBooleanStatus itself */
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) { return fmi2Error; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) { return fmi2Error; }
#endif
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) { return fmi2Error; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) { return fmi2Error; }
