/* MGSTAControllerNative's settings for the generic co-simulation core
 * (core/model_core.h). */
#ifndef MODEL_CONFIG_H
#define MODEL_CONFIG_H

#define MODEL_STATE_MAGIC "MGSTA4"  /* tags its FMU states (3: with the sampling phase and hold,
                                       4: with the parameter structure) */
#define N_EXTRA 16                  /* prediction p[0..2] and its flag, the phase k mod N, the
                                       held nu, u, s, iterations (v is the output v[1..3]) */

#define MODEL_STEP_WARNING          /* model_step_warning: a doStep size that is not h / N in
                                       the explicit mode (issue 22, item 4) */

#endif
