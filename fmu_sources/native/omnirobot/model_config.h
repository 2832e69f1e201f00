/* OmniRobotNative's settings for the generic FMI 2.0 core
 * (core/fmi2_core.h). */
#ifndef MODEL_CONFIG_H
#define MODEL_CONFIG_H

#define MODEL_STATE_MAGIC "ROBOT1"  /* tags its FMU states */
#define N_EXTRA 1                   /* no extra state: q, dq are the outputs q[1..3], dq[1..3] */

#endif
