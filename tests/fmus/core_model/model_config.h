/* Counter's settings for the generic FMI 2.0 core (see __init__.py). */
#ifndef MODEL_CONFIG_H
#define MODEL_CONFIG_H

#define MODEL_STATE_MAGIC "COUNT1"  /* tags its FMU states */
#define N_EXTRA 1                   /* extra[0]: the number of steps done */

#endif
