/* FMI 2.0 status shim for the project's pythonfmu FMUs.
 *
 * pythonfmu turns every Python exception into fmi2Fatal and destroys the
 * Python instance, so a pythonfmu slave cannot report fmi2Error. This shim
 * is the FMU's binary: it forwards every fmi2 call to the pythonfmu
 * library beside it (pythonfmu-export.so) and watches the log messages the
 * slave emits during the call. A call whose messages include one with
 * status fmi2Error (the slave refused a bad parameter or input and kept
 * the old value) returns fmi2Error instead of fmi2OK/fmi2Discard; one
 * whose worst message is an fmi2Warning (the controller's step warning)
 * returns fmi2Warning instead of fmi2OK.
 *
 * pythonfmu only emits messages while debug logging is on, so the shim
 * keeps it on inside and applies the host's setting itself: warnings and
 * errors always reach the host's logger, other messages only while the
 * host has logging on.
 */
#define _GNU_SOURCE /* dladdr */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define INNER_LIBRARY "pythonfmu-export.so"

typedef struct {
    fmi2Component inner;
    fmi2CallbackFunctions host;     /* the importer's callbacks */
    fmi2CallbackFunctions mine;     /* given to pythonfmu */
    int worst;                      /* worst status logged during the current call */
    fmi2Boolean hostLogging;        /* the host's loggingOn / fmi2SetDebugLogging */
} Shim;

static void *library = NULL;

#define INNER(name) ((name##TYPE *)dlsym(library, #name))

static void shim_logger(fmi2ComponentEnvironment env, fmi2String instanceName,
                        fmi2Status status, fmi2String category, fmi2String message, ...) {
    Shim *shim = (Shim *)env;
    char text[4096];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "", args);
    va_end(args);
    if ((int)status > shim->worst) shim->worst = (int)status;
    if (shim->host.logger && (shim->hostLogging || status >= fmi2Warning))
        shim->host.logger(shim->host.componentEnvironment, instanceName, status,
                          category ? category : "", "%s", text);
}

/* pythonfmu 0.7 keeps its interpreter state in a static shared_ptr and
 * resets it from a library destructor. Its library cannot be unloaded (C++
 * unique symbols), so that destructor runs at process exit, after the
 * shared_ptr's own static destructor freed the state: a use-after-free
 * that valgrind shows and that now and then aborts the process at exit
 * ("corrupted double-linked list"). Releasing the state through its
 * exported finalizePythonInterpreter() first, from an exit handler that
 * runs before pythonfmu's static destructors (or when the host unloads
 * the shim), leaves the destructor nothing to free. */
static void release_python_state(void) {
    void (*finalize)(void);
    if (!library) return;
    finalize = (void (*)(void))dlsym(library, "finalizePythonInterpreter");
    if (finalize) finalize();
}

static int load_inner(const fmi2CallbackFunctions *functions, fmi2String instanceName) {
    Dl_info info;
    char path[4096];
    const char *slash;
    if (library) return 1;
    if (!dladdr((void *)&fmi2Instantiate, &info) || !info.dli_fname) return 0;
    slash = strrchr(info.dli_fname, '/');
    snprintf(path, sizeof path, "%.*s/%s", slash ? (int)(slash - info.dli_fname) : 1,
             slash ? info.dli_fname : ".", INNER_LIBRARY);
    library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (library) atexit(release_python_state); /* registered after pythonfmu's statics: runs first */
    if (!library && functions && functions->logger)
        functions->logger(functions->componentEnvironment, instanceName, fmi2Fatal, "",
                          "cannot load %s: %s", path, dlerror());
    return library != NULL;
}


static fmi2Status verdict(Shim *shim, fmi2Status status) {
    if (shim->worst >= fmi2Error && status < fmi2Error) return fmi2Error;
    if (shim->worst == fmi2Warning && status == fmi2OK) return fmi2Warning;
    return status;
}

#define SHIM ((Shim *)c)
#define FORWARD(name, ...)                                                    \
    do {                                                                      \
        fmi2Status status;                                                    \
        if (!c) return fmi2Error;                                             \
        SHIM->worst = fmi2OK;                                                 \
        status = INNER(name)(SHIM->inner, __VA_ARGS__);                       \
        return verdict(SHIM, status);                                         \
    } while (0)
#define FORWARD0(name)                                                        \
    do {                                                                      \
        fmi2Status status;                                                    \
        if (!c) return fmi2Error;                                             \
        SHIM->worst = fmi2OK;                                                 \
        status = INNER(name)(SHIM->inner);                                    \
        return verdict(SHIM, status);                                         \
    } while (0)

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    Shim *shim;
    if (!load_inner(functions, instanceName)) return NULL;
    shim = (Shim *)calloc(1, sizeof(Shim));
    if (!shim) return NULL;
    if (functions) shim->host = *functions;
    shim->mine = shim->host;
    shim->mine.logger = shim_logger;
    shim->mine.componentEnvironment = shim;
    shim->hostLogging = loggingOn;
    shim->inner = INNER(fmi2Instantiate)(instanceName, fmuType, fmuGUID, fmuResourceLocation,
                                         &shim->mine, visible, fmi2True);
    if (!shim->inner) {
        free(shim);
        return NULL;
    }
    return shim;
}

void fmi2FreeInstance(fmi2Component c) {
    if (!c) return;
    INNER(fmi2FreeInstance)(SHIM->inner);
    free(c);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    (void)nCategories;
    (void)categories;
    if (!c) return fmi2Error;
    SHIM->hostLogging = loggingOn;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime) {
    FORWARD(fmi2SetupExperiment, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { FORWARD0(fmi2EnterInitializationMode); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { FORWARD0(fmi2ExitInitializationMode); }
fmi2Status fmi2Terminate(fmi2Component c) { FORWARD0(fmi2Terminate); }
fmi2Status fmi2Reset(fmi2Component c) { FORWARD0(fmi2Reset); }
fmi2Status fmi2CancelStep(fmi2Component c) { FORWARD0(fmi2CancelStep); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    FORWARD(fmi2GetReal, vr, nvr, value);
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    FORWARD(fmi2GetInteger, vr, nvr, value);
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    FORWARD(fmi2GetBoolean, vr, nvr, value);
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    FORWARD(fmi2GetString, vr, nvr, value);
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    FORWARD(fmi2SetReal, vr, nvr, value);
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    FORWARD(fmi2SetInteger, vr, nvr, value);
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    FORWARD(fmi2SetBoolean, vr, nvr, value);
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    FORWARD(fmi2SetString, vr, nvr, value);
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) { FORWARD(fmi2GetFMUstate, state); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) { FORWARD(fmi2SetFMUstate, state); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) { FORWARD(fmi2FreeFMUstate, state); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    FORWARD(fmi2SerializedFMUstateSize, state, size);
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    FORWARD(fmi2SerializeFMUstate, state, bytes, size);
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                   fmi2FMUstate *state) {
    FORWARD(fmi2DeSerializeFMUstate, bytes, size, state);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    FORWARD(fmi2GetDirectionalDerivative, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown);
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    FORWARD(fmi2SetRealInputDerivatives, vr, nvr, order, value);
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    FORWARD(fmi2GetRealOutputDerivatives, vr, nvr, order, value);
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    FORWARD(fmi2DoStep, currentCommunicationPoint, communicationStepSize,
            noSetFMUStatePriorToCurrentPoint);
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    FORWARD(fmi2GetStatus, s, value);
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    FORWARD(fmi2GetRealStatus, s, value);
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    FORWARD(fmi2GetIntegerStatus, s, value);
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    FORWARD(fmi2GetBooleanStatus, s, value);
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    FORWARD(fmi2GetStringStatus, s, value);
}
