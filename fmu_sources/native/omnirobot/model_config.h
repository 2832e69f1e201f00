/* OmniRobotNative's settings for the generic co-simulation core
 * (core/model_core.h). */
#ifndef MODEL_CONFIG_H
#define MODEL_CONFIG_H

#include "robot_model.h"
#include "sensor_noise.h"

#define MODEL_STATE_MAGIC "ROBOT3"  /* tags its FMU states */
/* q, dq are the outputs q[1..3], dq[1..3]; extra[] holds the rest of the
 * plant's state:
 *   extra[0]               1 when extra[1..] holds the RobotSwitched of the
 *                          present parameters, 0 when still to be computed;
 *   extra[EXTRA_STEPS]     k, the doSteps taken (a count);
 *   extra[EXTRA_APPLIED]   the 4 voltages applied over the last substep of
 *                          the last step (V; meaningful when k > 0);
 *   extra[EXTRA_HISTORY]   the measurements m_j = (qm, dqm) (6 doubles each)
 *                          in slot j mod (delay_steps + 1), for
 *                          j = max(k - delay_steps, 0) .. k (k > 0). */
#define N_SWITCHED ((int)(sizeof(RobotSwitched) / sizeof(double)))
#define EXTRA_STEPS (1 + N_SWITCHED)
#define EXTRA_APPLIED (EXTRA_STEPS + 1)
#define EXTRA_HISTORY (EXTRA_APPLIED + 4)
#define N_EXTRA (EXTRA_HISTORY + (SENSOR_MAX_DELAY_STEPS + 1) * SENSOR_CHANNELS)
#define MODEL_STEP_EXTRA 3  /* a step writes extra[0 .. EXTRA_HISTORY) and one or two
                               history slots (model_step_extra): stepped in place */

#endif
