/* MGSTAControllerNative's settings for the generic FMI 2.0 core
 * (core/fmi2_core.h). */
#ifndef MODEL_CONFIG_H
#define MODEL_CONFIG_H

#define MODEL_STATE_MAGIC "MGSTA2"  /* tags its FMU states (2: with time and extra) */
#define N_EXTRA 4                   /* prediction p[0..2] and its flag (v is the output v[1..3]) */

#endif
