/* The shared, FMI-version-neutral logic of the generic co-simulation core
 * (model_core.h), written once: the start values, the admissibility checks
 * of values and of FMU states, the FMU state copies, the communication
 * step and the log text. It is included by exactly one FMI glue of an FMU
 * (fmi2_core.c or fmi3_core.c: one translation unit, its functions
 * static), which first defines MODEL_VARIABLES_TABLE (before any header
 * of the core: this translation unit holds VARIABLES[]) and the words its
 * messages use:
 *
 *   CORE_PREFIX       "fmi2" or "fmi3", before "ExitInitializationMode"
 *   CORE_TYPE_NAMES   the names of TYPE_REAL and TYPE_INTEGER
 *                     ("Real", "Integer" / "Float64", "Int32")
 *   CORE_INTEGER_NAME the C type of an Integer ("fmi2Integer", "fmi3Int32")
 *   CORE_STEP_MODE    the name of MODE_STEP ("StepComplete", "StepMode")
 *
 * and, for the call bodies below (CALL_PRELUDE, STATE_CALL), its macros
 * INSTANCE(function, modes) (the instance `inst` of the call's instance
 * argument, in one of `modes`, or return the logged error) and fail(inst, ...), and
 * CORE_OK, its OK status.
 *
 * Every check writes its reason in why[REASON_SIZE] and returns 1 (refused)
 * or 0; the glue logs the reason with its own logger and status type.
 */
#ifndef CORE_SHARED_H
#define CORE_SHARED_H

#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef MODEL_VARIABLES_TABLE
#error "a glue defines MODEL_VARIABLES_TABLE before it includes model_core.h"
#endif
#include "model_core.h"

#define ANY_MODE (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP | MODE_TERMINATED)
#define SETTABLE (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP)
#define REASON_SIZE 512  /* bytes of a refusal's reason */
#define MESSAGE_SIZE 1024 /* bytes of a logged message */

static const char MAGIC[8] = MODEL_STATE_MAGIC;
static const char *const TYPE_NAMES[] = CORE_TYPE_NAMES;

/* --- log text and modes -------------------------------------------------- */

/* The logger's message of `format` with `args` into message[MESSAGE_SIZE],
 * any '%' doubled, so hosts that print it with or without formatting show
 * the same. */
static void log_text(char message[MESSAGE_SIZE], const char *format, va_list args) {
    char text[512];
    size_t j = 0;
    vsnprintf(text, sizeof text, format, args);
    for (size_t i = 0; text[i] && j + 2 < MESSAGE_SIZE; i++) {
        if (text[i] == '%') message[j++] = '%';
        message[j++] = text[i];
    }
    message[j] = '\0';
}

static const char *mode_name(Mode mode) {
    switch (mode) {
    case MODE_INSTANTIATED: return "Instantiated";
    case MODE_INITIALIZATION: return "InitializationMode";
    case MODE_STEP: return CORE_STEP_MODE;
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
static int reference_refused(const char *function, ValueReference vr, VariableType type,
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

/* NULL if values[vr] = `value` is possible for a variable of `type`: an
 * Integer is integral and within its C type (the getter converts it). */
static const char *type_problem(VariableType type, double value) {
    if (type == TYPE_INTEGER && !(value >= INT_MIN && value <= INT_MAX && value == floor(value)))
        return "is not an " CORE_INTEGER_NAME " (an integer in [-2147483648, 2147483647])";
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
static int set_refused(const ModelState *st, const char *function, ValueReference vr,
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
                 "%s is a fixed parameter: set it before " CORE_PREFIX "ExitInitializationMode",
                 var->name);
        return 1;
    }
    return value_refused(var, value, why);
}

/* Set an admissible value (set_refused said 0). */
static void apply_value(ModelState *st, ValueReference vr, double value) {
    st->values[vr] = value;
    model_value_set(st, vr);
    st->outputs_valid = 0;
}

/* 0 if output vr of `st` (outputs up to date) is finite, else 1 with the
 * reason, after "<function>: ". */
static int output_refused(const ModelState *st, const char *function, ValueReference vr,
                          char why[REASON_SIZE]) {
    if (isfinite(st->values[vr])) return 0;
    snprintf(why, REASON_SIZE, "%s: output %s = %g is not finite for the present inputs and state",
             function, VARIABLES[vr].name, unsigned_nan(st->values[vr]));
    return 1;
}

/* The first lines of a Get/Set body (the glue's GET_VALUES, SET_VALUES):
 * `why` declared, the instance in `modes`, a batch of a type the model has
 * with its arrays given. */
#define CALL_PRELUDE(function, type, modes)                                         \
    char why[REASON_SIZE];                                                          \
    INSTANCE(#function, modes);                                                     \
    if (nvr > 0 && !has_type(type))                                                 \
        return fail(inst, #function ": the model has no %s variables", TYPE_NAMES[type]); \
    if (nvr > 0 && (!vr || !value)) return fail(inst, #function ": vr or value is NULL")

/* --- instances ------------------------------------------------------------ */

/* A copy of `name` (malloc), NULL when out of memory. */
static char *copy_name(const char *name) {
    char *copy = (char *)malloc(strlen(name) + 1);
    if (copy) strcpy(copy, name);
    return copy;
}

/* The start values in mode Instantiated, the step warning re-armed
 * (instantiation and Reset). */
static void restart(ModelState *st, int *warned) {
    reset_values(st);
    st->mode = MODE_INSTANTIATED;
    *warned = 0;
}

/* 0 if `token` is the model's (MODEL_GUID), else 1 with the reason after
 * "<function>: " naming it `label` (GUID, instantiationToken). */
static int token_refused(const char *function, const char *label, const char *token,
                         char why[REASON_SIZE]) {
    if (token && strcmp(token, MODEL_GUID) == 0) return 0;
    snprintf(why, REASON_SIZE, "%s: %s %s does not match %s", function, label,
             token ? token : "(NULL)", MODEL_GUID);
    return 1;
}

/* 0 if an experiment may start at `start` (s) and stop at `stop` (when
 * stop_defined), else 1 with the reason; else the time set to `start`. */
static int start_refused(ModelState *st, double start, int stop_defined, double stop,
                         char why[REASON_SIZE]) {
    if (!isfinite(start))
        return snprintf(why, REASON_SIZE, "start time %g is not finite", start), 1;
    if (stop_defined && !(stop >= start))
        return snprintf(why, REASON_SIZE, "stop time %g is before start time %g", stop, start), 1;
    st->start_time = st->time = start;
    st->outputs_valid = 0;
    return 0;
}

/* --- FMU states ---------------------------------------------------------- */

/* The body of an FMU-state function: `call` (get_state, set_state, ...,
 * which writes `why`) in any mode, its reason logged if it refuses. */
#define STATE_CALL(function, call)                                                  \
    char why[REASON_SIZE];                                                          \
    INSTANCE(#function, ANY_MODE);                                                  \
    return (call) ? fail(inst, "%s", why) : CORE_OK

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
                 "InitializationMode (2), " CORE_STEP_MODE " (4), Terminated (8)",
                 (unsigned)st->mode);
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

static int is_state(const ModelState *st) { return memcmp(st->magic, MAGIC, sizeof MAGIC) == 0; }

/* Copy `st` into *state (a new one when *state is NULL, else *state, an
 * FMU state of this model, reused): 0, or 1 with the reason after
 * "<function>: " in why[]. */
static int get_state(const ModelState *st, const char *function, void **state,
                     char why[REASON_SIZE]) {
    ModelState *copy;
    if (!state) return snprintf(why, REASON_SIZE, "%s: state is NULL", function), 1;
    copy = *state ? (ModelState *)*state : (ModelState *)malloc(sizeof(ModelState));
    if (!copy) return snprintf(why, REASON_SIZE, "%s: out of memory", function), 1;
    if (*state && !is_state(copy))
        return snprintf(why, REASON_SIZE, "%s: *state is not an FMU state of this model", function), 1;
    *copy = *st;
    *state = copy;
    return 0;
}

/* Restore FMU state `state` into *st if state_refused accepts it (outputs
 * recomputed, never taken from the state): 0, or 1 with the reason after
 * "<function>: ", *st unchanged. */
static int set_state(ModelState *st, const char *function, const void *state,
                     char why[REASON_SIZE]) {
    char reason[REASON_SIZE];
    if (!state || !is_state((const ModelState *)state))
        return snprintf(why, REASON_SIZE, "%s: not an FMU state of this model", function), 1;
    if (state_refused((const ModelState *)state, reason))
        return snprintf(why, REASON_SIZE, "%s: %.400s", function, reason), 1;
    *st = *(const ModelState *)state;
    st->outputs_valid = 0;  /* computed outputs: recomputed, never taken from the state */
    return 0;
}

/* The serialized size of an FMU state into *size: 0, or 1 with the reason. */
static int state_size(const char *function, const void *state, size_t *size,
                      char why[REASON_SIZE]) {
    if (!state || !size) return snprintf(why, REASON_SIZE, "%s: state or size is NULL", function), 1;
    *size = sizeof(ModelState);
    return 0;
}

/* FMU state `state` as bytes[size] (the ModelState byte for byte): 0, or 1
 * with the reason after "<function>: ". */
static int serialize_state(const char *function, const void *state, unsigned char bytes[],
                           size_t size, char why[REASON_SIZE]) {
    if (!state || !bytes || !is_state((const ModelState *)state))
        return snprintf(why, REASON_SIZE, "%s: state or bytes is NULL or not an FMU state",
                        function), 1;
    if (size != sizeof(ModelState))
        return snprintf(why, REASON_SIZE, "%s: size %zu, expected %zu", function, size,
                        sizeof(ModelState)), 1;
    memcpy(bytes, state, sizeof(ModelState));
    return 0;
}

/* A new FMU state in *state from bytes[size] if it is a state of this model
 * that state_refused accepts: 0, or 1 with the reason after "<function>: ". */
static int deserialize_state(const char *function, const unsigned char bytes[], size_t size,
                             void **state, char why[REASON_SIZE]) {
    ModelState *copy;
    char reason[REASON_SIZE];
    if (!bytes || !state)
        return snprintf(why, REASON_SIZE, "%s: bytes or state is NULL", function), 1;
    if (size != sizeof(ModelState) || memcmp(bytes, MAGIC, sizeof MAGIC) != 0)
        return snprintf(why, REASON_SIZE, "%s: %zu bytes are not a serialized state of this model",
                        function, size), 1;
    copy = (ModelState *)malloc(sizeof(ModelState));
    if (!copy) return snprintf(why, REASON_SIZE, "%s: out of memory", function), 1;
    memcpy(copy, bytes, sizeof(ModelState));
    if (state_refused(copy, reason)) {
        free(copy);
        return snprintf(why, REASON_SIZE, "%s: %.400s", function, reason), 1;
    }
    *state = copy;
    return 0;
}

/* --- the communication step ---------------------------------------------- */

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

/* 1 if extra[i] of `st` is finite for i in [first, first + count), else 0
 * with the first that is not, as "extra[<i>] = <value>", in what[]. */
static int finite_extra(const ModelState *st, int first, int count, char what[REASON_SIZE]) {
    for (int i = first; i < first + count; i++)
        if (!isfinite(st->extra[i])) {
            snprintf(what, REASON_SIZE, "extra[%d] = %g", i, unsigned_nan(st->extra[i]));
            return 0;
        }
    return 1;
}

/* The refusal of a step from t over h whose result `what` is not finite. */
static void not_finite(const char *function, double t, double h, const char *what,
                       char why[REASON_SIZE]) {
    snprintf(why, REASON_SIZE, "%s: the step from t = %g over h = %g gives %.200s, not finite: "
             "refused, the state at t = %g is kept", function, t, h, what, t);
}

/* Advance *st over [t, t + h] (outputs at t up to date on entry): the
 * model's step, then time t + h and the outputs there; kept only when all
 * of it is finite. 0, or 1 with the reason after "<function>: " and *st as
 * it was. Without MODEL_STEP_EXTRA the step is computed into a copy; with
 * it, in place, what model_step_extra says it may change kept to be
 * restored when it is refused, as if it had been computed into a copy. */
static int step_refused(ModelState *st, const char *function, double t, double h,
                        char why[REASON_SIZE]) {
    char what[REASON_SIZE];
#ifdef MODEL_STEP_EXTRA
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
        finite = finite_extra(st, ranges[r][0], ranges[r][1], what);
    if (!finite) {  /* refused: the state at t again */
        memcpy(st->values, values, sizeof values);
        for (int r = 0, at = 0; r < n; at += ranges[r][1], r++)
            memcpy(st->extra + ranges[r][0], extra + at, (size_t)ranges[r][1] * sizeof(double));
        st->time = time;
        st->outputs_valid = outputs_valid;
        if (reason) snprintf(why, REASON_SIZE, "%s: %s", function, reason);
        else not_finite(function, t, h, what, why);
        return 1;
    }
    return 0;
#else
    ModelState next = *st;
    const char *reason = model_step(&next, t, h);
    if (reason) return snprintf(why, REASON_SIZE, "%s: %s", function, reason), 1;
    next.time = t + h;
    next.outputs_valid = 0;
    update_outputs(&next);
    if (!finite_values(&next, what) || !finite_extra(&next, 0, N_EXTRA, what))
        return not_finite(function, t, h, what, why), 1;
    *st = next;
    return 0;
#endif
}

/* 1 with the warning after "<function>: " in why[] when this is the
 * instance's first step warning (*warned 0: then set to 1;
 * model_step_warning after a committed step of size h), else 0. */
static int step_warned(const ModelState *st, const char *function, double h, int *warned,
                       char why[REASON_SIZE]) {
#ifdef MODEL_STEP_WARNING
    char text[REASON_SIZE];
    if (*warned || !model_step_warning(st, h, text, sizeof text)) return 0;
    *warned = 1;
    snprintf(why, REASON_SIZE, "%s: %.400s", function, text);
    return 1;
#else
    (void)st; (void)function; (void)h; (void)warned; (void)why;
    return 0;
#endif
}

/* The doStep from t over h (s): the arguments checked, the outputs at t
 * brought up to date, step_refused, then step_warned. STEP_DONE,
 * STEP_REFUSED or STEP_WARNED (the instance stepped), the reason or the
 * warning after "<function>: " in why[]. */
enum { STEP_DONE, STEP_REFUSED, STEP_WARNED };
static int do_step(ModelState *st, const char *function, double t, double h, int *warned,
                   char why[REASON_SIZE]) {
    if (!isfinite(t))
        return snprintf(why, REASON_SIZE, "%s: communication point %g is not finite", function, t),
               STEP_REFUSED;
    if (!(h > 0.0 && isfinite(h)))
        return snprintf(why, REASON_SIZE, "%s: step size %g must be > 0 and finite", function, h),
               STEP_REFUSED;
    update_outputs(st);
    if (step_refused(st, function, t, h, why)) return STEP_REFUSED;
    return step_warned(st, function, h, warned, why) ? STEP_WARNED : STEP_DONE;
}

#endif
