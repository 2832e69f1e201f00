/* The generic FMI 2.0 co-simulation layer (fmi2_core.c) on the
 * version-neutral core (model_core.h: the variable table, ModelState, Mode
 * and the model hooks, with their contract). A model includes
 * model_core.h; this header adds the FMI 2.0 types for code that uses them
 * (e.g. fmi2ValueReference, the same type as ValueReference). */
#ifndef FMI2_CORE_H
#define FMI2_CORE_H

#include "fmi2Functions.h"
#include "model_core.h"

#endif
