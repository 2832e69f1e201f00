/* OmniRobotNative's settings for the generic FMI 2.0 core
 * (core/fmi2_core.h). */
#ifndef MODEL_CONFIG_H
#define MODEL_CONFIG_H

#include "robot_model.h"

#define MODEL_STATE_MAGIC "ROBOT2"  /* tags its FMU states */
/* q, dq are the outputs q[1..3], dq[1..3]; extra[] caches the plant's two
 * constant sets: extra[0] = 1 when extra[1..] holds the RobotSwitched of
 * the present parameters, 0 when they are still to be computed. */
#define N_EXTRA (1 + (int)(sizeof(RobotSwitched) / sizeof(double)))

#endif
