/* The version-neutral part of the generic co-simulation core, written once
 * for every native FMU of the project and both FMI versions: the FMI 2.0
 * glue (fmi2_core.c) and the FMI 3.0 glue (fmi3_core.c) share it, and the
 * models include it (and no FMI header). A model supplies three things:
 *
 *   model_variables.h   its variable table, generated from its
 *                       modelDescription.xml by the build (native_build.py,
 *                       variables_header): MODEL_GUID, N_VARIABLES,
 *                       VR_<vector> (first value reference of each
 *                       vector), and VARIABLES[] (name, vector, causality,
 *                       type, start) where MODEL_VARIABLES_TABLE is
 *                       defined (the core only);
 *   model_config.h      MODEL_STATE_MAGIC (at most 7 characters, tags its
 *                       FMU states) and N_EXTRA (>= 1, doubles of
 *                       model-specific state in ModelState.extra);
 *   the hooks below     its equations.
 *
 * The core keeps every variable's value as a double in values[vr] at its
 * FMI 2.0 value reference (Integers exactly; an FMI 3.0 array variable is
 * its elements' consecutive values, from its first element's reference),
 * checks the life-cycle mode and the arguments of every call, logs the
 * reason of every refusal (fmi2Error, fmi3Error), and saves and restores
 * the whole ModelState as the FMU state. A refused call changes nothing:
 * a set call checks every reference and value of its batch before it sets
 * any. Parameters are fixed: settable before ExitInitializationMode only;
 * inputs in every mode but Terminated. The shared logic (start values,
 * the admissibility checks, FMU states, the step, the log text) is
 * core_shared.h, included by each glue.
 *
 * A state to restore (Set/DeSerialize FMU state) must be one the instance
 * could have reached by its own calls: the magic and size of this model,
 * exactly one legal Mode, finite times, every parameter and input
 * admissible to the setters, every Integer an integer of its type, finite
 * extra[], and model_check_state's approval; else it is refused with the
 * reason logged and the instance is unchanged. The outputs are recomputed
 * after a restore, never taken from the state. Nothing non-finite is
 * handed out or kept: a get of an output that is not finite and a doStep
 * whose state or outputs are not are refused with the reason logged, the
 * instance unchanged. FreeInstance, Reset and FreeFMUState work in every
 * mode.
 */
#ifndef MODEL_CORE_H
#define MODEL_CORE_H

#include "model_config.h"
#include "model_variables.h"

typedef unsigned int ValueReference;  /* fmi2ValueReference, fmi3ValueReference */

typedef enum {
    MODE_INSTANTIATED = 1,
    MODE_INITIALIZATION = 2,
    MODE_STEP = 4,        /* slave initialized / step complete (FMI 3.0: Step Mode) */
    MODE_TERMINATED = 8,
} Mode;

/* Everything an FMU state saves and restores (and serializes). */
typedef struct {
    char magic[8];              /* MODEL_STATE_MAGIC */
    Mode mode;
    int outputs_valid;          /* values[] of the outputs are up to date */
    double start_time;          /* t_0 of fmi2SetupExperiment / fmi3EnterInitializationMode (s), 0 before */
    double time;                /* current time t (s): t_0, then t_k + h after a step */
    double values[N_VARIABLES]; /* every variable at its value reference */
    double extra[N_EXTRA];      /* model-specific state, 0 after a reset */
} ModelState;

/* --- hooks: implemented by the model, called by the core ---------------- */

/* Admissibility of `value` for the parameter or input `var` (the core
 * refuses to set outputs, and parameters after initialization, itself):
 * NULL if admissible, else the reason, logged as
 * "[input ]<name> = <value> <reason>". */
const char *model_check(const Variable *var, double value);

/* Admissibility of a restored FMU state (Set/DeSerialize FMU state)
 * beyond what the core checks itself: the core has already refused an
 * illegal mode, non-finite times, any parameter or input that model_check
 * refuses, a non-integral or out-of-range Integer and non-finite extra[].
 * The model checks the rest of its state, e.g. a state kept in an output.
 * NULL if the model can continue from `st`, else the reason, logged after
 * "<function>: ". The core recomputes the outputs afterwards
 * (model_outputs), so those it computes need no check. */
const char *model_check_state(const ModelState *st);

/* The derived initial state: called when the core has set every values[vr]
 * to its start value and extra[] to 0 (instantiation, Reset). */
void model_reset(ModelState *st);

/* Called after values[vr] was set to an admissible value (in modes
 * Instantiated and InitializationMode for parameters, also the step mode
 * for inputs), e.g. to carry a start parameter over to its state. An FMI
 * 3.0 array is set element by element, in order. */
void model_value_set(ModelState *st, ValueReference vr);

/* Compute every output values[VR_<output>] from the parameters, inputs,
 * state and st->time. The core calls it before outputs are read and
 * before a step when a set or a step has made them stale. */
void model_outputs(ModelState *st);

/* Advance the state over the communication step [t, t + h] (s); the
 * outputs at t are up to date on entry. `st` is a copy of the instance's
 * state (the state itself with MODEL_STEP_EXTRA, below). NULL on success
 * (the core then sets st->time = t + h, computes the outputs at t + h and
 * keeps the copy only if every value and extra[] is finite, else the
 * doStep is an error naming the first that is not), else the reason: the
 * doStep logs it and returns an error; either way a refused step leaves
 * the instance as it was. */
const char *model_step(ModelState *st, double t, double h);

#ifdef MODEL_STEP_EXTRA
/* Optional, for a model whose model_config.h defines MODEL_STEP_EXTRA (the
 * most ranges it returns) and whose extra[] is large (e.g. a history): the
 * ranges of extra[] that model_step(st, ...) may write, as (first, count)
 * pairs in ranges[], in increasing order and not overlapping; returns their
 * number. The core then steps the instance's state in place, keeping a
 * copy of the rest of it (times, values[], those ranges) to restore on a
 * refusal, and checks only those ranges of extra[] for finiteness (the
 * rest is unchanged, and finite: every state the core keeps is), so a step
 * gives the same state, status and message as on a whole copy. */
int model_step_extra(const ModelState *st, int ranges[][2]);
#endif

#ifdef MODEL_STEP_WARNING
#include <stddef.h>
/* Optional, for a model whose model_config.h defines MODEL_STEP_WARNING:
 * after a step of size h the core has committed (st is the new state), 1
 * with a warning about the step in text[size] (e.g. a step size the model
 * was not made for), else 0. The first warning of an instance is logged
 * with the warning status (fmi2Warning, fmi3Warning), category
 * "logStatusWarning", as "<doStep function>: <text>", and that doStep
 * returns the warning status; the hook is not called again until Reset
 * (once per instance: the flag is no part of the FMU state, so restoring a
 * state does not re-arm it). */
int model_step_warning(const ModelState *st, double h, char *text, size_t size);
#endif

#endif
