#include "geometry.h"

#include <math.h>

/* Action of each pair (model.md 3.4 "s" column). */
const RwPairAnatomy rw_pair_anatomy[RW_N_PAIRS] = {
    {RW_GLU, RW_HIP, -1.0},   /* hip extensor */
    {RW_HF, RW_HIP, +1.0},    /* hip flexor */
    {RW_HAM, RW_HIP, -1.0},   /* hip extensor */
    {RW_HAM, RW_KNEE, +1.0},  /* knee flexor */
    {RW_VAS, RW_KNEE, -1.0},  /* knee extensor */
    {RW_GAS, RW_KNEE, +1.0},  /* knee flexor */
    {RW_GAS, RW_ANKLE, -1.0}, /* plantarflexor */
    {RW_SOL, RW_ANKLE, -1.0}, /* plantarflexor */
    {RW_TA, RW_ANKLE, +1.0},  /* dorsiflexor */
};

void rw_pair_prepare(RwPairParams *p)
{
    p->sin_ref = sin(p->phi_ref - p->phi_max);
}

double rw_pair_moment_arm(const RwPairParams *p, double phi)
{
    if (p->arm_model == RW_ARM_CONSTANT) {
        return p->r0;
    }
    return p->r0 * cos(phi - p->phi_max); /* [SEED] 2.1D */
}

double rw_pair_length_change(const RwPairParams *p, double phi)
{
    if (p->arm_model == RW_ARM_CONSTANT) {
        return p->r0 * (phi - p->phi_ref);
    }
    return p->r0 * (sin(phi - p->phi_max) - p->sin_ref);
}

void rw_mtu_lengths(const RwPairParams pairs[RW_N_PAIRS], const double l_rest[RW_N_MUSCLES],
                    const double angle[RW_N_JOINTS], double l_mtu[RW_N_MUSCLES])
{
    int m;
    int k;
    for (m = 0; m < RW_N_MUSCLES; m++) {
        l_mtu[m] = l_rest[m];
    }
    for (k = 0; k < RW_N_PAIRS; k++) {
        const RwPairAnatomy *a = &rw_pair_anatomy[k];
        l_mtu[a->muscle] += a->s * pairs[k].rho * rw_pair_length_change(&pairs[k], angle[a->joint]);
    }
}

void rw_joint_torques(const RwPairParams pairs[RW_N_PAIRS], const double angle[RW_N_JOINTS],
                      const double force[RW_N_MUSCLES], double torque[RW_N_JOINTS])
{
    int j;
    int k;
    for (j = 0; j < RW_N_JOINTS; j++) {
        torque[j] = 0.0;
    }
    for (k = 0; k < RW_N_PAIRS; k++) {
        const RwPairAnatomy *a = &rw_pair_anatomy[k];
        torque[a->joint] += -a->s * rw_pair_moment_arm(&pairs[k], angle[a->joint]) * force[a->muscle];
    }
}
