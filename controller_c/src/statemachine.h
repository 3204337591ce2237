/* Limb state machine SW / ST / STend from the raw vertical ground load (model.md 4.2). */
#ifndef RW_STATEMACHINE_H
#define RW_STATEMACHINE_H

#include "rw_config.h"

RW_HIDDEN_BEGIN

typedef struct {
    int state[RW_N_LEGS];               /* RW_SW, RW_ST, RW_STEND */
    long long touchdown_step[RW_N_LEGS]; /* internal step of the last touchdown */
} RwLimbStates;

/* Initial states: a loaded leg is in stance (ST); both loaded legs count as touched down
 * together, so neither starts in STend. */
void rw_limb_states_init(RwLimbStates *ls, const double ground_force[RW_N_LEGS], double threshold);

/* Update at internal step k. A leg is loaded if its force exceeds threshold [N] (no filter, no
 * debounce). Loaded legs are ST, except that while both are loaded the one that touched down
 * earlier is STend. took_off[leg] is set to 1 when the leg went from loaded to SW. */
void rw_limb_states_update(RwLimbStates *ls, long long k, const double ground_force[RW_N_LEGS],
                           double threshold, int took_off[RW_N_LEGS]);

RW_HIDDEN_END

#endif
