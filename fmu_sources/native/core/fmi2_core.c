/* The generic FMI 2.0 co-simulation layer (see fmi2_core.h): creation,
 * life cycle, Get/Set of Real and Integer variables, FMU states and the
 * status functions, for any model that provides its variable table, its
 * config and the model_* hooks. No equations here.
 *
 * A bad value, a NULL pointer or a call in the wrong mode returns
 * fmi2Error with a logged reason and changes nothing: a set call checks
 * its whole batch before it sets anything, a state to restore passes
 * the setters' checks (state_refused) before it replaces the instance's,
 * and a step is computed into a copy kept only when it is finite (or, for
 * a model with MODEL_STEP_EXTRA, in place with what it writes restored).
 */
#define MODEL_VARIABLES_TABLE  /* VARIABLES[] is defined here only (core_shared.h) */
#include "fmi2_core.h"

#define CORE_PREFIX "fmi2"
#define CORE_TYPE_NAMES {"Real", "Integer"}
#define CORE_INTEGER_NAME "fmi2Integer"
#define CORE_STEP_MODE "StepComplete"
#define CORE_OK fmi2OK
#include "core_shared.h"

typedef struct {
    char *name;
    fmi2CallbackFunctions cb;
    ModelState st;
    int warned;  /* a step warning was logged: once per instance, 0 again after fmi2Reset */
} Instance;

/* --- logging and guards ------------------------------------------------ */

/* Log the formatted text with `status` (fmi2Error: category
 * "logStatusError", fmi2Warning: "logStatusWarning") and return `status`.
 * The text goes as the logger's message with any '%' doubled, so hosts
 * that print it with or without formatting show the same. */
static fmi2Status log_status(Instance *inst, fmi2Status status, const char *format, ...) {
    char message[MESSAGE_SIZE];
    va_list args;
    va_start(args, format);
    log_text(message, format, args);
    va_end(args);
    if (inst->cb.logger)
        inst->cb.logger(inst->cb.componentEnvironment, inst->name, status,
                        status == fmi2Warning ? "logStatusWarning" : "logStatusError", message);
    return status;
}

/* Log the formatted reason with status fmi2Error and return fmi2Error. */
#define fail(inst, ...) log_status((inst), fmi2Error, __VA_ARGS__)

/* The instance of a call allowed in every mode, whatever st.mode holds
 * (fmi2Reset, fmi2FreeFMUstate). */
#define COMPONENT()                                                                \
    Instance *inst = (Instance *)c;                                                \
    if (!inst) return fmi2Error

#define INSTANCE(function, modes)                                                  \
    COMPONENT();                                                                   \
    if (!(inst->st.mode & (modes)))                                                \
        return fail(inst, "%s is not allowed in mode %s", function, mode_name(inst->st.mode))

/* --- FMI 2.0: inquiry, creation, life cycle ------------------------------ */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    Instance probe = {0}, *inst;
    char why[REASON_SIZE];
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions) return NULL;
    probe.cb = *functions;
    probe.name = (char *)(instanceName ? instanceName : "");
    if (!instanceName) return fail(&probe, "fmi2Instantiate: instanceName is NULL"), NULL;
    if (fmuType != fmi2CoSimulation)
        return fail(&probe, "fmi2Instantiate: only co-simulation is supported"), NULL;
    if (token_refused("fmi2Instantiate", "GUID", fmuGUID, why)) return fail(&probe, "%s", why), NULL;
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (inst) inst->name = copy_name(instanceName);
    if (!inst || !inst->name) {
        free(inst);
        return fail(&probe, "fmi2Instantiate: out of memory"), NULL;
    }
    inst->cb = *functions;
    (void)loggingOn;  /* errors are always logged, with their reason */
    restart(&inst->st, &inst->warned);
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!inst) return;
    free(inst->name);
    free(inst);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    INSTANCE("fmi2SetDebugLogging", ANY_MODE);
    if (nCategories > 0 && !categories) return fail(inst, "fmi2SetDebugLogging: categories is NULL");
    (void)loggingOn;  /* errors are always logged */
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime) {
    char why[REASON_SIZE];
    INSTANCE("fmi2SetupExperiment", MODE_INSTANTIATED);
    (void)toleranceDefined;
    (void)tolerance;
    return start_refused(&inst->st, startTime, stopTimeDefined, stopTime, why)
               ? fail(inst, "%s", why) : fmi2OK;
}

/* A life-cycle call allowed in `from` that moves the instance to mode `to`. */
static fmi2Status transition(fmi2Component c, const char *function, int from, Mode to) {
    INSTANCE(function, from);
    inst->st.mode = to;
    inst->st.outputs_valid = 0;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    return transition(c, "fmi2EnterInitializationMode", MODE_INSTANTIATED, MODE_INITIALIZATION);
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    return transition(c, "fmi2ExitInitializationMode", MODE_INITIALIZATION, MODE_STEP);
}
fmi2Status fmi2Terminate(fmi2Component c) {
    return transition(c, "fmi2Terminate", MODE_STEP, MODE_TERMINATED);
}
fmi2Status fmi2Reset(fmi2Component c) {  /* back to the start values, from any mode */
    COMPONENT();
    restart(&inst->st, &inst->warned);
    return fmi2OK;
}

/* --- FMI 2.0: variables -------------------------------------------------- */

/* The body of fmi2Get<Type>: every reference checked first, then the
 * outputs brought up to date, then the values copied; an output that is
 * not finite (inputs or parameters too large for the equations) makes the
 * call fmi2Error, copying none. */
#define GET_VALUES(function, type, ctype)                                           \
    CALL_PRELUDE(function, type, ANY_MODE);                                         \
    for (size_t k = 0; k < nvr; k++)                                                \
        if (reference_refused(#function, vr[k], type, why)) return fail(inst, "%s", why); \
    update_outputs(&inst->st);                                                      \
    for (size_t k = 0; k < nvr; k++)                                                \
        if (output_refused(&inst->st, #function, vr[k], why)) return fail(inst, "%s", why); \
    for (size_t k = 0; k < nvr; k++) value[k] = (ctype)inst->st.values[vr[k]];      \
    return fmi2OK

/* The body of fmi2Set<Type>: every reference and value checked first;
 * one refused makes the call fmi2Error and sets nothing, else all are set
 * in order. (Without variables of the type, only the empty call succeeds,
 * in any mode.) */
#define SET_VALUES(function, type)                                                  \
    CALL_PRELUDE(function, type, has_type(type) ? SETTABLE : ANY_MODE);             \
    for (size_t k = 0; k < nvr; k++)                                                \
        if (set_refused(&inst->st, #function, vr[k], type, (double)value[k], why))  \
            return nvr == 1 ? fail(inst, "%s", why)                                 \
                : fail(inst, "%s; none of the %zu values of this call was set", why, nvr); \
    for (size_t k = 0; k < nvr; k++) apply_value(&inst->st, vr[k], (double)value[k]); \
    return fmi2OK

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    GET_VALUES(fmi2GetReal, TYPE_REAL, fmi2Real);
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    GET_VALUES(fmi2GetInteger, TYPE_INTEGER, fmi2Integer);
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    SET_VALUES(fmi2SetReal, TYPE_REAL);
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    SET_VALUES(fmi2SetInteger, TYPE_INTEGER);
}

/* No model has Boolean or String variables. */
#define NO_VARIABLES_OF_TYPE(function, type)                                        \
    INSTANCE(#function, ANY_MODE);                                                  \
    (void)value;                                                                    \
    if (nvr > 0) return fail(inst, #function ": the model has no " type " variables"); \
    (void)vr;                                                                       \
    return fmi2OK

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    NO_VARIABLES_OF_TYPE(fmi2GetBoolean, "Boolean");
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    NO_VARIABLES_OF_TYPE(fmi2GetString, "String");
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    NO_VARIABLES_OF_TYPE(fmi2SetBoolean, "Boolean");
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    NO_VARIABLES_OF_TYPE(fmi2SetString, "String");
}

/* --- FMI 2.0: FMU state (canGetAndSetFMUstate, canSerializeFMUstate) ---- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    STATE_CALL(fmi2GetFMUstate, get_state(&inst->st, "fmi2GetFMUstate", state, why));
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    STATE_CALL(fmi2SetFMUstate, set_state(&inst->st, "fmi2SetFMUstate", state, why));
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {  /* in any mode */
    COMPONENT();
    if (!state) return fail(inst, "fmi2FreeFMUstate: state is NULL");
    free(*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    STATE_CALL(fmi2SerializedFMUstateSize,
               state_size("fmi2SerializedFMUstateSize", state, size, why));
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    STATE_CALL(fmi2SerializeFMUstate, serialize_state("fmi2SerializeFMUstate", state,
                                                      (unsigned char *)bytes, size, why));
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                   fmi2FMUstate *state) {
    STATE_CALL(fmi2DeSerializeFMUstate, deserialize_state("fmi2DeSerializeFMUstate",
                                                          (const unsigned char *)bytes, size,
                                                          state, why));
}

/* --- FMI 2.0: co-simulation ---------------------------------------------- */

/* The step is computed into a copy of the state, its outputs at t + h
 * with it (or in place, with what it writes restored on a refusal:
 * MODEL_STEP_EXTRA): committed only when all of it is finite, else
 * refused with the instance at t (a too large step, inputs or parameters
 * too large or small for the equations); core_shared.h, step_refused. */
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    char why[REASON_SIZE];
    INSTANCE("fmi2DoStep", MODE_STEP);
    (void)noSetFMUStatePriorToCurrentPoint;
    switch (do_step(&inst->st, "fmi2DoStep", currentCommunicationPoint, communicationStepSize,
                    &inst->warned, why)) {
    case STEP_REFUSED: return fail(inst, "%s", why);
    case STEP_WARNED: return log_status(inst, fmi2Warning, "%s", why);
    default: return fmi2OK;
    }
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    INSTANCE("fmi2CancelStep", ANY_MODE);
    return fail(inst, "fmi2CancelStep: fmi2DoStep is never asynchronous");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    INSTANCE("fmi2GetDirectionalDerivative", ANY_MODE);
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return fail(inst, "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative=false)");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    INSTANCE("fmi2SetRealInputDerivatives", ANY_MODE);
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail(inst, "fmi2SetRealInputDerivatives: inputs are not interpolated (canInterpolateInputs=false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    INSTANCE("fmi2GetRealOutputDerivatives", ANY_MODE);
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail(inst, "fmi2GetRealOutputDerivatives: not provided (maxOutputDerivativeOrder=0)");
}

/* fmi2DoStep always completes, so no asynchronous status is available. */
#define NO_STATUS(function, type)                                                   \
    fmi2Status function(fmi2Component c, const fmi2StatusKind s, type *value) {     \
        INSTANCE(#function, ANY_MODE);                                              \
        (void)s;                                                                    \
        (void)value;                                                                \
        return fmi2Discard;                                                         \
    }
NO_STATUS(fmi2GetStatus, fmi2Status)
NO_STATUS(fmi2GetRealStatus, fmi2Real)
NO_STATUS(fmi2GetIntegerStatus, fmi2Integer)
NO_STATUS(fmi2GetBooleanStatus, fmi2Boolean)
NO_STATUS(fmi2GetStringStatus, fmi2String)
