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
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MODEL_VARIABLES_TABLE  /* VARIABLES[] is defined here only */
#include "fmi2_core.h"

#define ANY_MODE (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP | MODE_TERMINATED)
#define SETTABLE (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP)
#define REASON_SIZE 512  /* bytes of a refusal's reason */

static const char MAGIC[8] = MODEL_STATE_MAGIC;
static const char *const TYPE_NAMES[] = {"Real", "Integer"};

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
    char text[512], message[1024];
    size_t j = 0;
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    for (size_t i = 0; text[i] && j + 2 < sizeof message; i++) {
        if (text[i] == '%') message[j++] = '%';
        message[j++] = text[i];
    }
    message[j] = '\0';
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

static const char *mode_name(Mode mode) {
    switch (mode) {
    case MODE_INSTANTIATED: return "Instantiated";
    case MODE_INITIALIZATION: return "InitializationMode";
    case MODE_STEP: return "StepComplete";
    default: return "Terminated";
    }
}

/* --- values -------------------------------------------------------------- */

/* Start values, time 0, extra state 0, then the model's derived state. */
static void reset_values(ModelState *st) {
    memcpy(st->magic, MAGIC, sizeof MAGIC);
    for (int vr = 0; vr < N_VARIABLES; vr++) st->values[vr] = VARIABLES[vr].start;
    for (int i = 0; i < N_EXTRA; i++) st->extra[i] = 0.0;
    st->start_time = st->time = 0.0;
    st->outputs_valid = 0;
    model_reset(st);
}

/* `x`, a NaN without its sign (printed "nan" as Python does, not "-nan"). */
static double unsigned_nan(double x) { return isnan(x) ? fabs(x) : x; }

static void update_outputs(ModelState *st) {
    if (st->outputs_valid) return;
    model_outputs(st);
    st->outputs_valid = 1;
}

static int has_type(VariableType type) {
    for (int vr = 0; vr < N_VARIABLES; vr++)
        if (VARIABLES[vr].type == type) return 1;
    return 0;
}

/* 0 if vr names a variable of `type`, else 1 with the reason in why[]. */
static int reference_refused(const char *function, fmi2ValueReference vr, VariableType type,
                             char why[REASON_SIZE]) {
    if (vr >= N_VARIABLES) {
        snprintf(why, REASON_SIZE, "no variable has value reference %u", vr);
        return 1;
    }
    if (VARIABLES[vr].type != type) {
        snprintf(why, REASON_SIZE, "%s: %s is not a%s %s variable", function, VARIABLES[vr].name,
                 type == TYPE_INTEGER ? "n" : "", TYPE_NAMES[type]);
        return 1;
    }
    return 0;
}

/* fmi2OK if vr names a variable of `type`, else the logged fmi2Error. */
static fmi2Status check_reference(Instance *inst, const char *function, fmi2ValueReference vr,
                                  VariableType type) {
    char why[REASON_SIZE];
    return reference_refused(function, vr, type, why) ? fail(inst, "%s", why) : fmi2OK;
}

/* NULL if values[vr] = `value` is possible for a variable of `type`: an
 * Integer is integral and within fmi2Integer (fmi2GetInteger converts it). */
static const char *type_problem(VariableType type, double value) {
    if (type == TYPE_INTEGER && !(value >= INT_MIN && value <= INT_MAX && value == floor(value)))
        return "is not an fmi2Integer (an integer in [-2147483648, 2147483647])";
    return NULL;
}

/* 0 if `value` is admissible for `var`, else 1 with the reason in why[]:
 * type_problem for any variable, then model_check for a parameter or an
 * input. The setters and the FMU-state checks share it. */
static int value_refused(const Variable *var, double value, char why[REASON_SIZE]) {
    const char *reason = type_problem(var->type, value);
    if (!reason && var->causality != CAUSALITY_OUTPUT) reason = model_check(var, value);
    if (!reason) return 0;
    snprintf(why, REASON_SIZE, "%s%s = %.17g %s", var->causality == CAUSALITY_INPUT ? "input " : "",
             var->name, value, reason);
    return 1;
}

/* 0 if `value` may be set into vr of `type` now, else 1 with the reason. */
static int set_refused(const ModelState *st, const char *function, fmi2ValueReference vr,
                       VariableType type, double value, char why[REASON_SIZE]) {
    const Variable *var;
    if (reference_refused(function, vr, type, why)) return 1;
    var = &VARIABLES[vr];
    if (var->causality == CAUSALITY_OUTPUT) {
        snprintf(why, REASON_SIZE, "%s is an output and cannot be set", var->name);
        return 1;
    }
    if (var->causality == CAUSALITY_PARAMETER && st->mode == MODE_STEP) {
        snprintf(why, REASON_SIZE,
                 "%s is a fixed parameter: set it before fmi2ExitInitializationMode", var->name);
        return 1;
    }
    return value_refused(var, value, why);
}

/* Set an admissible value (set_refused said 0). */
static void apply_value(ModelState *st, fmi2ValueReference vr, double value) {
    st->values[vr] = value;
    model_value_set(st, vr);
    st->outputs_valid = 0;
}

/* The legal FMI modes; a state holds exactly one. */
static int is_mode(Mode mode) {
    return mode == MODE_INSTANTIATED || mode == MODE_INITIALIZATION || mode == MODE_STEP ||
           mode == MODE_TERMINATED;
}

/* 0 if the instance could have reached ModelState `st` through its own
 * calls, else 1 with the reason in why[]: the mode is one FMI state, the
 * times are finite, every parameter and input passes value_refused (the
 * setters' checks; outputs its type check only), extra[] is finite and
 * the model accepts the rest (model_check_state). Computed outputs need
 * no more: a restore recomputes them. */
static int state_refused(const ModelState *st, char why[REASON_SIZE]) {
    const char *reason;
    if (!is_mode(st->mode)) {
        snprintf(why, REASON_SIZE, "mode %u is not one of the FMI states Instantiated (1), "
                 "InitializationMode (2), StepComplete (4), Terminated (8)", (unsigned)st->mode);
        return 1;
    }
    if (!isfinite(st->start_time)) {
        snprintf(why, REASON_SIZE, "start time %g is not finite", st->start_time);
        return 1;
    }
    if (!isfinite(st->time)) {
        snprintf(why, REASON_SIZE, "time %g is not finite", st->time);
        return 1;
    }
    for (int vr = 0; vr < N_VARIABLES; vr++)
        if (value_refused(&VARIABLES[vr], st->values[vr], why)) return 1;
    for (int i = 0; i < N_EXTRA; i++)
        if (!isfinite(st->extra[i])) {
            snprintf(why, REASON_SIZE, "extra[%d] = %g is not finite", i, st->extra[i]);
            return 1;
        }
    reason = model_check_state(st);
    if (reason) snprintf(why, REASON_SIZE, "%s", reason);
    return reason != NULL;
}

/* --- FMI 2.0: inquiry, creation, life cycle ------------------------------ */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    Instance probe = {0}, *inst;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions) return NULL;
    probe.cb = *functions;
    probe.name = (char *)(instanceName ? instanceName : "");
    if (!instanceName) return fail(&probe, "fmi2Instantiate: instanceName is NULL"), NULL;
    if (fmuType != fmi2CoSimulation)
        return fail(&probe, "fmi2Instantiate: only co-simulation is supported"), NULL;
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0)
        return fail(&probe, "fmi2Instantiate: GUID %s does not match %s",
                    fmuGUID ? fmuGUID : "(NULL)", MODEL_GUID), NULL;
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (inst) inst->name = (char *)malloc(strlen(instanceName) + 1);
    if (!inst || !inst->name) {
        free(inst);
        return fail(&probe, "fmi2Instantiate: out of memory"), NULL;
    }
    strcpy(inst->name, instanceName);
    inst->cb = *functions;
    (void)loggingOn;  /* errors are always logged, with their reason */
    reset_values(&inst->st);
    inst->st.mode = MODE_INSTANTIATED;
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
    INSTANCE("fmi2SetupExperiment", MODE_INSTANTIATED);
    (void)toleranceDefined;
    (void)tolerance;
    if (!isfinite(startTime)) return fail(inst, "start time %g is not finite", startTime);
    if (stopTimeDefined && !(stopTime >= startTime))
        return fail(inst, "stop time %g is before start time %g", stopTime, startTime);
    inst->st.start_time = inst->st.time = startTime;
    inst->st.outputs_valid = 0;
    return fmi2OK;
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
    reset_values(&inst->st);
    inst->st.mode = MODE_INSTANTIATED;
    inst->warned = 0;
    return fmi2OK;
}

/* --- FMI 2.0: variables -------------------------------------------------- */

/* The body of fmi2Get<Type>: every reference checked first, then the
 * outputs brought up to date, then the values copied; an output that is
 * not finite (inputs or parameters too large for the equations) makes the
 * call fmi2Error, copying none. */
#define GET_VALUES(function, type, ctype)                                           \
    INSTANCE(#function, ANY_MODE);                                                  \
    if (nvr > 0 && !has_type(type))                                                 \
        return fail(inst, #function ": the model has no %s variables", TYPE_NAMES[type]); \
    if (nvr > 0 && (!vr || !value)) return fail(inst, #function ": vr or value is NULL"); \
    for (size_t k = 0; k < nvr; k++)                                                \
        if (check_reference(inst, #function, vr[k], type) != fmi2OK) return fmi2Error; \
    update_outputs(&inst->st);                                                      \
    for (size_t k = 0; k < nvr; k++)                                                \
        if (!isfinite(inst->st.values[vr[k]]))                                      \
            return fail(inst, #function ": output %s = %g is not finite for the "   \
                        "present inputs and state", VARIABLES[vr[k]].name,          \
                        unsigned_nan(inst->st.values[vr[k]]));                      \
    for (size_t k = 0; k < nvr; k++) value[k] = (ctype)inst->st.values[vr[k]];      \
    return fmi2OK

/* The body of fmi2Set<Type>: every reference and value checked first;
 * one refused makes the call fmi2Error and sets nothing, else all are set
 * in order. (Without variables of the type, only the empty call succeeds,
 * in any mode.) */
#define SET_VALUES(function, type)                                                  \
    char why[REASON_SIZE];                                                          \
    INSTANCE(#function, has_type(type) ? SETTABLE : ANY_MODE);                      \
    if (nvr > 0 && !has_type(type))                                                 \
        return fail(inst, #function ": the model has no %s variables", TYPE_NAMES[type]); \
    if (nvr > 0 && (!vr || !value)) return fail(inst, #function ": vr or value is NULL"); \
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

static int is_state(const ModelState *st) { return memcmp(st->magic, MAGIC, sizeof MAGIC) == 0; }

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    ModelState *copy;
    INSTANCE("fmi2GetFMUstate", ANY_MODE);
    if (!state) return fail(inst, "fmi2GetFMUstate: state is NULL");
    copy = *state ? (ModelState *)*state : (ModelState *)malloc(sizeof(ModelState));
    if (!copy) return fail(inst, "fmi2GetFMUstate: out of memory");
    if (*state && !is_state(copy)) return fail(inst, "fmi2GetFMUstate: *state is not an FMU state of this model");
    *copy = inst->st;
    *state = copy;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    char why[REASON_SIZE];
    INSTANCE("fmi2SetFMUstate", ANY_MODE);
    if (!state || !is_state((ModelState *)state))
        return fail(inst, "fmi2SetFMUstate: not an FMU state of this model");
    if (state_refused((ModelState *)state, why)) return fail(inst, "fmi2SetFMUstate: %s", why);
    inst->st = *(ModelState *)state;
    inst->st.outputs_valid = 0;  /* computed outputs: recomputed, never taken from the state */
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {  /* in any mode */
    COMPONENT();
    if (!state) return fail(inst, "fmi2FreeFMUstate: state is NULL");
    free(*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    INSTANCE("fmi2SerializedFMUstateSize", ANY_MODE);
    if (!state || !size) return fail(inst, "fmi2SerializedFMUstateSize: state or size is NULL");
    *size = sizeof(ModelState);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    INSTANCE("fmi2SerializeFMUstate", ANY_MODE);
    if (!state || !bytes || !is_state((ModelState *)state))
        return fail(inst, "fmi2SerializeFMUstate: state or bytes is NULL or not an FMU state");
    if (size != sizeof(ModelState))
        return fail(inst, "fmi2SerializeFMUstate: size %zu, expected %zu", size, sizeof(ModelState));
    memcpy(bytes, state, sizeof(ModelState));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                   fmi2FMUstate *state) {
    ModelState *copy;
    char why[REASON_SIZE];
    INSTANCE("fmi2DeSerializeFMUstate", ANY_MODE);
    if (!bytes || !state) return fail(inst, "fmi2DeSerializeFMUstate: bytes or state is NULL");
    if (size != sizeof(ModelState) || memcmp(bytes, MAGIC, sizeof MAGIC) != 0)
        return fail(inst, "fmi2DeSerializeFMUstate: %zu bytes are not a serialized state of this model", size);
    copy = (ModelState *)malloc(sizeof(ModelState));
    if (!copy) return fail(inst, "fmi2DeSerializeFMUstate: out of memory");
    memcpy(copy, bytes, sizeof(ModelState));
    if (state_refused(copy, why)) {
        free(copy);
        return fail(inst, "fmi2DeSerializeFMUstate: %s", why);
    }
    *state = copy;
    return fmi2OK;
}

/* --- FMI 2.0: co-simulation ---------------------------------------------- */

/* 1 if every values[vr] of `st` is finite, else 0 with the first that is
 * not, as "<name> = <value>", in what[]. */
static int finite_values(const ModelState *st, char what[REASON_SIZE]) {
    for (int vr = 0; vr < N_VARIABLES; vr++)
        if (!isfinite(st->values[vr])) {
            snprintf(what, REASON_SIZE, "%s = %g", VARIABLES[vr].name,
                     unsigned_nan(st->values[vr]));
            return 0;
        }
    return 1;
}

#ifndef MODEL_STEP_EXTRA
/* 1 if every values[vr] and extra[i] of `st` is finite, else 0 with the
 * first that is not, as "<name> = <value>", in what[]. */
static int finite_state(const ModelState *st, char what[REASON_SIZE]) {
    if (!finite_values(st, what)) return 0;
    for (int i = 0; i < N_EXTRA; i++)
        if (!isfinite(st->extra[i])) {
            snprintf(what, REASON_SIZE, "extra[%d] = %g", i, unsigned_nan(st->extra[i]));
            return 0;
        }
    return 1;
}
#endif

#ifdef MODEL_STEP_EXTRA
/* The step of fmi2DoStep (outputs at t up to date) with a model's
 * model_step_extra: in place, what it may change kept to be restored when
 * it is refused, as if it had been computed into a copy. */
static fmi2Status commit_step(Instance *inst, double t, double h, char what[REASON_SIZE]) {
    ModelState *st = &inst->st;
    int ranges[MODEL_STEP_EXTRA][2], n = model_step_extra(st, ranges), saved = 0;
    double values[N_VARIABLES], extra[N_EXTRA], time = st->time;
    int outputs_valid = st->outputs_valid;
    const char *reason;
    memcpy(values, st->values, sizeof values);
    for (int r = 0; r < n; r++) {
        memcpy(extra + saved, st->extra + ranges[r][0], (size_t)ranges[r][1] * sizeof(double));
        saved += ranges[r][1];
    }
    reason = model_step(st, t, h);
    if (!reason) {
        st->time = t + h;
        st->outputs_valid = 0;
        update_outputs(st);
    }
    int finite = !reason && finite_values(st, what);
    for (int r = 0; r < n && finite; r++)
        for (int i = ranges[r][0]; i < ranges[r][0] + ranges[r][1]; i++)
            if (!isfinite(st->extra[i])) {
                snprintf(what, REASON_SIZE, "extra[%d] = %g", i, unsigned_nan(st->extra[i]));
                finite = 0;
                break;
            }
    if (!finite) {  /* refused: the state at t again */
        memcpy(st->values, values, sizeof values);
        for (int r = 0, at = 0; r < n; at += ranges[r][1], r++)
            memcpy(st->extra + ranges[r][0], extra + at, (size_t)ranges[r][1] * sizeof(double));
        st->time = time;
        st->outputs_valid = outputs_valid;
        if (reason) return fail(inst, "fmi2DoStep: %s", reason);
        return fail(inst, "fmi2DoStep: the step from t = %g over h = %g gives %s, not finite: "
                    "refused, the state at t = %g is kept", t, h, what, t);
    }
#ifdef MODEL_STEP_WARNING
    if (!inst->warned && model_step_warning(st, h, what, REASON_SIZE)) {
        inst->warned = 1;
        return log_status(inst, fmi2Warning, "fmi2DoStep: %s", what);
    }
#endif
    return fmi2OK;
}
#endif

/* The step is computed into a copy of the state, its outputs at t + h
 * with it: committed only when all of it is finite, else refused with the
 * instance at t (a too large step, inputs or parameters too large or
 * small for the equations). */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    char what[REASON_SIZE];
    INSTANCE("fmi2DoStep", MODE_STEP);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!isfinite(currentCommunicationPoint))
        return fail(inst, "fmi2DoStep: communication point %g is not finite", currentCommunicationPoint);
    if (!(communicationStepSize > 0.0 && isfinite(communicationStepSize)))
        return fail(inst, "fmi2DoStep: step size %g must be > 0 and finite", communicationStepSize);
    update_outputs(&inst->st);
#ifdef MODEL_STEP_EXTRA
    return commit_step(inst, currentCommunicationPoint, communicationStepSize, what);
#else
    ModelState next = inst->st;
    const char *reason = model_step(&next, currentCommunicationPoint, communicationStepSize);
    if (reason) return fail(inst, "fmi2DoStep: %s", reason);
    next.time = currentCommunicationPoint + communicationStepSize;
    next.outputs_valid = 0;
    update_outputs(&next);
    if (!finite_state(&next, what))
        return fail(inst, "fmi2DoStep: the step from t = %g over h = %g gives %s, not finite: "
                    "refused, the state at t = %g is kept", currentCommunicationPoint,
                    communicationStepSize, what, currentCommunicationPoint);
    inst->st = next;
#ifdef MODEL_STEP_WARNING
    if (!inst->warned && model_step_warning(&inst->st, communicationStepSize, what, sizeof what)) {
        inst->warned = 1;
        return log_status(inst, fmi2Warning, "fmi2DoStep: %s", what);
    }
#endif
    return fmi2OK;
#endif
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
