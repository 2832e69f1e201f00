/* The generic FMI 3.0 co-simulation layer (fmi3_core.c) on the
 * version-neutral core (model_core.h: the variable table, ModelState, Mode
 * and the model hooks, with their contract), for code that uses the FMI
 * 3.0 types. A model includes model_core.h only. */
#ifndef FMI3_CORE_H
#define FMI3_CORE_H

#include "fmi3Functions.h"
#include "model_core.h"

#endif
