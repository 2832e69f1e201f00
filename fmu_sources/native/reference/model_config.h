/* ReferenceNative's settings for the generic co-simulation core
 * (core/model_core.h). */
#ifndef MODEL_CONFIG_H
#define MODEL_CONFIG_H

#define MODEL_STATE_MAGIC "REFER1"  /* tags its FMU states */
#define N_EXTRA 1                   /* no extra state: the time is the core's */

#endif
