#include "statemachine.h"

static void rw_assign_trailing(RwLimbStates *ls)
{
    const int both_loaded = ls->state[RW_LEFT] != RW_SW && ls->state[RW_RIGHT] != RW_SW;
    int leg;
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        const int other = 1 - leg;
        if (ls->state[leg] == RW_SW) {
            continue;
        }
        ls->state[leg] = (both_loaded && ls->touchdown_step[leg] < ls->touchdown_step[other]) ? RW_STEND : RW_ST;
    }
}

void rw_limb_states_init(RwLimbStates *ls, const double ground_force[RW_N_LEGS], double threshold)
{
    int leg;
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        ls->state[leg] = ground_force[leg] > threshold ? RW_ST : RW_SW;
        ls->touchdown_step[leg] = 0;
    }
    rw_assign_trailing(ls);
}

void rw_limb_states_update(RwLimbStates *ls, long long k, const double ground_force[RW_N_LEGS],
                           double threshold, int took_off[RW_N_LEGS])
{
    int leg;
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        const int loaded = ground_force[leg] > threshold;
        took_off[leg] = 0;
        if (loaded && ls->state[leg] == RW_SW) {
            ls->state[leg] = RW_ST;
            ls->touchdown_step[leg] = k;
        } else if (!loaded && ls->state[leg] != RW_SW) {
            ls->state[leg] = RW_SW;
            took_off[leg] = 1;
        }
    }
    rw_assign_trailing(ls);
}
