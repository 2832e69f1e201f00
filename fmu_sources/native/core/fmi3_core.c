/* The generic FMI 3.0 co-simulation layer (see fmi3_core.h), the FMI 3.0
 * twin of fmi2_core.c on the same shared core (core_shared.h): the same
 * models, values, checks, FMU states and steps, so an FMI 3.0 FMU gives
 * its FMI 2.0 twin's numbers bit for bit.
 *
 * Variables: the FMI 2.0 table's vector q[1]..q[n] is one FMI 3.0 array
 * variable at its first element's value reference (native_build.py,
 * fmi3_model_description); a Get/Set of a batch of variables has nValues,
 * the sum of their sizes, else it is fmi3Error. Real -> Float64, Integer
 * -> Int32; the models have no variables of another type. The
 * independent variable time has the value reference N_VARIABLES (TIME_VR):
 * it can be got (the instance's time), not set.
 *
 * Co-simulation without event mode (eventModeUsed is refused), no early
 * return (accepted, never done), no intermediate update: fmi3DoStep always
 * completes the step. Every other function of fmi3Functions.h is exported
 * and returns fmi3Error with its reason logged.
 *
 * A bad value, a NULL pointer or a call in the wrong mode returns
 * fmi3Error with a logged reason and changes nothing, as in fmi2_core.c.
 */
#define MODEL_VARIABLES_TABLE  /* VARIABLES[] is defined here only (core_shared.h) */
#include "fmi3_core.h"

#define CORE_PREFIX "fmi3"
#define CORE_TYPE_NAMES {"Float64", "Int32"}
#define CORE_INTEGER_NAME "fmi3Int32"
#define CORE_STEP_MODE "StepMode"
#define CORE_OK fmi3OK
#include "core_shared.h"

typedef struct {
    char *name;
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback logger;  /* may be NULL: then nothing is logged */
    ModelState st;
    int warned;  /* a step warning was logged: once per instance, 0 again after fmi3Reset */
} Instance;

/* --- logging and guards ------------------------------------------------ */

/* Log the formatted text with `status` (fmi3Error: category
 * "logStatusError", fmi3Warning: "logStatusWarning") and return `status`;
 * the message as core_shared.h's log_text makes it. */
static fmi3Status log_status(Instance *inst, fmi3Status status, const char *format, ...) {
    char message[MESSAGE_SIZE];
    va_list args;
    va_start(args, format);
    log_text(message, format, args);
    va_end(args);
    if (inst->logger)
        inst->logger(inst->environment, status,
                     status == fmi3Warning ? "logStatusWarning" : "logStatusError", message);
    return status;
}

/* Log the formatted reason with status fmi3Error and return fmi3Error. */
#define fail(inst, ...) log_status((inst), fmi3Error, __VA_ARGS__)

/* The instance of a call allowed in every mode, whatever st.mode holds
 * (fmi3Reset, fmi3FreeFMUState). */
#define COMPONENT()                                                                \
    Instance *inst = (Instance *)instance;                                         \
    if (!inst) return fmi3Error

#define INSTANCE(function, modes)                                                  \
    COMPONENT();                                                                   \
    if (!(inst->st.mode & (modes)))                                                \
        return fail(inst, "%s is not allowed in mode %s", function, mode_name(inst->st.mode))

/* --- FMI 3.0: inquiry, creation, life cycle ------------------------------ */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
    Instance probe = {0}, *inst;
    char why[REASON_SIZE];
    (void)resourcePath; (void)visible; (void)requiredIntermediateVariables; (void)intermediateUpdate;
    (void)earlyReturnAllowed;  /* accepted: fmi3DoStep never returns early */
    probe.environment = instanceEnvironment;
    probe.logger = logMessage;
    probe.name = (char *)(instanceName ? instanceName : "");
    if (!instanceName) return fail(&probe, "fmi3InstantiateCoSimulation: instanceName is NULL"), NULL;
    if (eventModeUsed)
        return fail(&probe, "fmi3InstantiateCoSimulation: eventModeUsed is not supported "
                    "(hasEventMode=false: the FMU has no events)"), NULL;
    if (nRequiredIntermediateVariables > 0)
        return fail(&probe, "fmi3InstantiateCoSimulation: intermediate variables are not "
                    "supported (providesIntermediateUpdate=false)"), NULL;
    if (token_refused("fmi3InstantiateCoSimulation", "instantiationToken", instantiationToken, why))
        return fail(&probe, "%s", why), NULL;
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (inst) inst->name = copy_name(instanceName);
    if (!inst || !inst->name) {
        free(inst);
        return fail(&probe, "fmi3InstantiateCoSimulation: out of memory"), NULL;
    }
    inst->environment = instanceEnvironment;
    inst->logger = logMessage;
    (void)loggingOn;  /* errors are always logged, with their reason */
    restart(&inst->st, &inst->warned);
    return inst;
}

/* Only co-simulation: the other interfaces log why and give no instance. */
fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    Instance probe = {0};
    (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    probe.environment = instanceEnvironment;
    probe.logger = logMessage;
    probe.name = (char *)(instanceName ? instanceName : "");
    return fail(&probe, "fmi3InstantiateModelExchange: only co-simulation is supported"), NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption) {
    Instance probe = {0};
    (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    probe.environment = instanceEnvironment;
    probe.logger = logMessage;
    probe.name = (char *)(instanceName ? instanceName : "");
    return fail(&probe, "fmi3InstantiateScheduledExecution: only co-simulation is supported"), NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    Instance *inst = (Instance *)instance;
    if (!inst) return;
    free(inst->name);
    free(inst);
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    INSTANCE("fmi3SetDebugLogging", ANY_MODE);
    if (nCategories > 0 && !categories) return fail(inst, "fmi3SetDebugLogging: categories is NULL");
    (void)loggingOn;  /* errors are always logged */
    return fmi3OK;
}

/* The start time of fmi3EnterInitializationMode, as fmi2SetupExperiment's. */
fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    char why[REASON_SIZE];
    INSTANCE("fmi3EnterInitializationMode", MODE_INSTANTIATED);
    (void)toleranceDefined;
    (void)tolerance;
    if (start_refused(&inst->st, startTime, stopTimeDefined, stopTime, why))
        return fail(inst, "%s", why);
    inst->st.mode = MODE_INITIALIZATION;
    return fmi3OK;
}

/* A life-cycle call allowed in `from` that moves the instance to mode `to`. */
static fmi3Status transition(fmi3Instance instance, const char *function, int from, Mode to) {
    INSTANCE(function, from);
    inst->st.mode = to;
    inst->st.outputs_valid = 0;
    return fmi3OK;
}

/* Without event mode, straight to Step Mode. */
fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    return transition(instance, "fmi3ExitInitializationMode", MODE_INITIALIZATION, MODE_STEP);
}
fmi3Status fmi3Terminate(fmi3Instance instance) {
    return transition(instance, "fmi3Terminate", MODE_STEP, MODE_TERMINATED);
}
fmi3Status fmi3Reset(fmi3Instance instance) {  /* back to the start values, from any mode */
    COMPONENT();
    restart(&inst->st, &inst->warned);
    return fmi3OK;
}

/* --- FMI 3.0: variables -------------------------------------------------- */

#define TIME_VR N_VARIABLES  /* the independent variable time (s), after the table's */

/* The number of values of the FMI 3.0 variable at vr (a scalar, or an
 * array: the elements of one vector of the table from vr on; time: 1), 0
 * if vr is no FMI 3.0 variable (out of range, or not a vector's first
 * element). */
static size_t variable_size(ValueReference vr) {
    if (vr == TIME_VR) return 1;
    return vr > TIME_VR ? 0 : VARIABLES[vr].size;
}

/* 0 if every vr[k] is an FMI 3.0 variable of `type` (time a Float64 to
 * get) and their sizes add up to nValues, else 1 with the reason in why[]. */
static int batch_refused(const char *function, const fmi3ValueReference vr[], size_t nvr,
                         size_t nValues, VariableType type, int set, char why[REASON_SIZE]) {
    size_t total = 0;
    for (size_t k = 0; k < nvr; k++) {
        size_t n = variable_size(vr[k]);
        if (n == 0) return snprintf(why, REASON_SIZE, "no variable has value reference %u", vr[k]), 1;
        if (vr[k] == TIME_VR && (set || type != TYPE_REAL))
            return snprintf(why, REASON_SIZE, "%s: time is the independent variable%s", function,
                            set ? " and cannot be set" : ", a Float64"), 1;
        if (vr[k] != TIME_VR && reference_refused(function, vr[k], type, why)) return 1;
        total += n;
    }
    if (total != nValues)
        return snprintf(why, REASON_SIZE, "%s: nValues is %zu, but the %zu variables hold %zu values",
                        function, nValues, nvr, total), 1;
    return 0;
}

/* The body of fmi3Get<Type>: every reference and the size checked first,
 * then the outputs brought up to date, then the values copied (arrays
 * element by element; time is st.time); an output that is not finite
 * makes the call fmi3Error, copying none. */
#define GET_VALUES(function, type, ctype)                                           \
    CALL_PRELUDE(function, type, ANY_MODE);                                         \
    if (batch_refused(#function, vr, nvr, nValues, type, 0, why)) return fail(inst, "%s", why); \
    update_outputs(&inst->st);                                                      \
    for (size_t k = 0; k < nvr; k++)                                                \
        for (size_t e = 0, n = vr[k] == TIME_VR ? 0 : variable_size(vr[k]); e < n; e++) \
            if (output_refused(&inst->st, #function, vr[k] + e, why)) return fail(inst, "%s", why); \
    for (size_t k = 0, at = 0; k < nvr; k++)                                        \
        for (size_t e = 0, n = variable_size(vr[k]); e < n; e++)                    \
            value[at++] = (ctype)(vr[k] == TIME_VR ? inst->st.time : inst->st.values[vr[k] + e]); \
    return fmi3OK

/* The body of fmi3Set<Type>: every reference, the size and every value
 * checked first; one refused makes the call fmi3Error and sets nothing,
 * else all are set in order (arrays element by element). */
#define SET_VALUES(function, type)                                                  \
    CALL_PRELUDE(function, type, has_type(type) ? SETTABLE : ANY_MODE);             \
    if (batch_refused(#function, vr, nvr, nValues, type, 1, why)) return fail(inst, "%s", why); \
    for (size_t k = 0, at = 0; k < nvr; k++)                                        \
        for (size_t e = 0, n = variable_size(vr[k]); e < n; e++, at++)              \
            if (set_refused(&inst->st, #function, vr[k] + e, type, (double)value[at], why)) \
                return nValues == 1 ? fail(inst, "%s", why)                         \
                    : fail(inst, "%s; none of the %zu values of this call was set", why, nValues); \
    for (size_t k = 0, at = 0; k < nvr; k++)                                        \
        for (size_t e = 0, n = variable_size(vr[k]); e < n; e++, at++)              \
            apply_value(&inst->st, vr[k] + e, (double)value[at]);                   \
    return fmi3OK

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 value[], size_t nValues) {
    GET_VALUES(fmi3GetFloat64, TYPE_REAL, fmi3Float64);
}
fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Int32 value[], size_t nValues) {
    GET_VALUES(fmi3GetInt32, TYPE_INTEGER, fmi3Int32);
}
fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 value[], size_t nValues) {
    SET_VALUES(fmi3SetFloat64, TYPE_REAL);
}
fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Int32 value[], size_t nValues) {
    SET_VALUES(fmi3SetInt32, TYPE_INTEGER);
}

/* The types no model has: only the empty call succeeds. */
#define NO_VARIABLES_OF_TYPE(function, type)                                        \
    INSTANCE(#function, ANY_MODE);                                                  \
    if (nvr > 0) return fail(inst, #function ": the model has no " type " variables"); \
    (void)vr;                                                                       \
    return fmi3OK

#define NO_GET(type, ctype)                                                          \
    fmi3Status fmi3Get##type(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, \
                             ctype value[], size_t nValues) {                       \
        (void)value; (void)nValues;                                                 \
        NO_VARIABLES_OF_TYPE(fmi3Get##type, #type);                                 \
    }                                                                               \
    fmi3Status fmi3Set##type(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, \
                             const ctype value[], size_t nValues) {                 \
        (void)value; (void)nValues;                                                 \
        NO_VARIABLES_OF_TYPE(fmi3Set##type, #type);                                 \
    }
NO_GET(Float32, fmi3Float32)
NO_GET(Int8, fmi3Int8)
NO_GET(UInt8, fmi3UInt8)
NO_GET(Int16, fmi3Int16)
NO_GET(UInt16, fmi3UInt16)
NO_GET(UInt32, fmi3UInt32)
NO_GET(Int64, fmi3Int64)
NO_GET(UInt64, fmi3UInt64)
NO_GET(Boolean, fmi3Boolean)
NO_GET(String, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         size_t valueSizes[], fmi3Binary value[], size_t nValues) {
    (void)valueSizes; (void)value; (void)nValues;
    NO_VARIABLES_OF_TYPE(fmi3GetBinary, "Binary");
}
fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const size_t valueSizes[], const fmi3Binary value[], size_t nValues) {
    (void)valueSizes; (void)value; (void)nValues;
    NO_VARIABLES_OF_TYPE(fmi3SetBinary, "Binary");
}
fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Clock value[]) {
    (void)value;
    NO_VARIABLES_OF_TYPE(fmi3GetClock, "Clock");
}
fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Clock value[]) {
    (void)value;
    NO_VARIABLES_OF_TYPE(fmi3SetClock, "Clock");
}

/* --- FMI 3.0: FMU state (canGetAndSetFMUState, canSerializeFMUState) ---- */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *state) {
    STATE_CALL(fmi3GetFMUState, get_state(&inst->st, "fmi3GetFMUState", state, why));
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState state) {
    STATE_CALL(fmi3SetFMUState, set_state(&inst->st, "fmi3SetFMUState", state, why));
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *state) {  /* in any mode */
    COMPONENT();
    if (!state) return fail(inst, "fmi3FreeFMUState: state is NULL");
    free(*state);
    *state = NULL;
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState state, size_t *size) {
    STATE_CALL(fmi3SerializedFMUStateSize,
               state_size("fmi3SerializedFMUStateSize", state, size, why));
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState state, fmi3Byte bytes[],
                                 size_t size) {
    STATE_CALL(fmi3SerializeFMUState, serialize_state("fmi3SerializeFMUState", state, bytes, size,
                                                      why));
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte bytes[], size_t size,
                                   fmi3FMUState *state) {
    STATE_CALL(fmi3DeserializeFMUState, deserialize_state("fmi3DeserializeFMUState", bytes, size,
                                                          state, why));
}

/* --- FMI 3.0: co-simulation ---------------------------------------------- */

/* The step of fmi2DoStep (core_shared.h, do_step), always completed:
 * no event, no early return, *lastSuccessfulTime = t + h (t on a refusal:
 * the instance stays at t). */
fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    char why[REASON_SIZE];
    INSTANCE("fmi3DoStep", MODE_STEP);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = currentCommunicationPoint;
    int done = do_step(&inst->st, "fmi3DoStep", currentCommunicationPoint, communicationStepSize,
                       &inst->warned, why);
    if (done == STEP_REFUSED) return fail(inst, "%s", why);
    if (lastSuccessfulTime) *lastSuccessfulTime = inst->st.time;
    return done == STEP_WARNED ? log_status(inst, fmi3Warning, "%s", why) : fmi3OK;
}

/* --- FMI 3.0: what these FMUs do not provide ------------------------------ */

/* A function of fmi3Functions.h the FMU does not provide: fmi3Error with
 * `reason` logged, in any mode. */
#define NOT_PROVIDED(function, reason)                                               \
    INSTANCE(#function, ANY_MODE);                                                  \
    return fail(inst, #function ": " reason)

#define NO_EVENTS "not supported (hasEventMode=false: co-simulation without events)"
#define NO_ME "not supported (co-simulation only, no model exchange)"
#define NO_CLOCKS "not supported (the FMU has no clocks)"

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { NOT_PROVIDED(fmi3EnterEventMode, NO_EVENTS); }
fmi3Status fmi3EnterStepMode(fmi3Instance instance) { NOT_PROVIDED(fmi3EnterStepMode, NO_EVENTS); }
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    NOT_PROVIDED(fmi3EvaluateDiscreteStates, NO_EVENTS);
}
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime) {
    NOT_PROVIDED(fmi3UpdateDiscreteStates, NO_EVENTS);
}
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    NOT_PROVIDED(fmi3EnterConfigurationMode, "not supported (the FMU has no structural parameters)");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    NOT_PROVIDED(fmi3ExitConfigurationMode, "not supported (the FMU has no structural parameters)");
}
fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    NOT_PROVIDED(fmi3GetNumberOfVariableDependencies,
                 "not supported (the dependencies are in the modelDescription's ModelStructure)");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies) {
    NOT_PROVIDED(fmi3GetVariableDependencies,
                 "not supported (the dependencies are in the modelDescription's ModelStructure)");
}
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                        size_t nUnknowns, const fmi3ValueReference knowns[],
                                        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity) {
    NOT_PROVIDED(fmi3GetDirectionalDerivative, "not provided (providesDirectionalDerivative=false)");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity) {
    NOT_PROVIDED(fmi3GetAdjointDerivative, "not provided (providesAdjointDerivatives=false)");
}
fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[],
                                    size_t nvr, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    NOT_PROVIDED(fmi3GetOutputDerivatives, "not provided (maxOutputDerivativeOrder=0)");
}
fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    NOT_PROVIDED(fmi3GetIntervalDecimal, NO_CLOCKS);
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    NOT_PROVIDED(fmi3GetIntervalFraction, NO_CLOCKS);
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               fmi3Float64 shifts[]) {
    NOT_PROVIDED(fmi3GetShiftDecimal, NO_CLOCKS);
}
fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    NOT_PROVIDED(fmi3GetShiftFraction, NO_CLOCKS);
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[]) {
    NOT_PROVIDED(fmi3SetIntervalDecimal, NO_CLOCKS);
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    NOT_PROVIDED(fmi3SetIntervalFraction, NO_CLOCKS);
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Float64 shifts[]) {
    NOT_PROVIDED(fmi3SetShiftDecimal, NO_CLOCKS);
}
fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    NOT_PROVIDED(fmi3SetShiftFraction, NO_CLOCKS);
}
fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    NOT_PROVIDED(fmi3ActivateModelPartition, "not supported (co-simulation only, no scheduled execution)");
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    NOT_PROVIDED(fmi3EnterContinuousTimeMode, NO_ME);
}
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    NOT_PROVIDED(fmi3CompletedIntegratorStep, NO_ME);
}
fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) { NOT_PROVIDED(fmi3SetTime, NO_ME); }
fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    NOT_PROVIDED(fmi3SetContinuousStates, NO_ME);
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    NOT_PROVIDED(fmi3GetContinuousStateDerivatives, NO_ME);
}
fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators) {
    NOT_PROVIDED(fmi3GetEventIndicators, NO_ME);
}
fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    NOT_PROVIDED(fmi3GetContinuousStates, NO_ME);
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates) {
    NOT_PROVIDED(fmi3GetNominalsOfContinuousStates, NO_ME);
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    NOT_PROVIDED(fmi3GetNumberOfEventIndicators, NO_ME);
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    NOT_PROVIDED(fmi3GetNumberOfContinuousStates, NO_ME);
}
