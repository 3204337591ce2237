/* Muscle-skeleton geometry: MTU lengths and moment arms from Geyer joint angles
 * (GH2010 / [SEED] Table 2, model.md 3.4). */
#ifndef RW_GEOMETRY_H
#define RW_GEOMETRY_H

#include "rw_config.h"

RW_HIDDEN_BEGIN

typedef struct {
    double r0;      /* moment arm [m] */
    double phi_max; /* angle of maximal moment arm [rad] (cosine model) */
    double phi_ref; /* angle where l_MTU = l_slack + l_opt [rad] */
    double rho;     /* geometry (pennation) factor of the length change [1] */
    int arm_model;  /* RW_ARM_COSINE or RW_ARM_CONSTANT */
    /* derived by rw_pair_prepare: sin(phi_ref - phi_max), a constant of the cosine length change */
    double sin_ref;
} RwPairParams;

/* Compute the derived member (call after changing phi_ref or phi_max). */
void rw_pair_prepare(RwPairParams *p);

/* Anatomy of a pair: which muscle, which joint, and s = -1 if the muscle increases the angle. */
typedef struct {
    int muscle;
    int joint;
    double s;
} RwPairAnatomy;

extern const RwPairAnatomy rw_pair_anatomy[RW_N_PAIRS];

/* Moment arm r(phi): r0 cos(phi - phi_max) (cosine) or r0 (constant). */
double rw_pair_moment_arm(const RwPairParams *p, double phi);

/* Length change Delta(phi), the integral of r from phi_ref to phi (p prepared). */
double rw_pair_length_change(const RwPairParams *p, double phi);

/* l_MTU of every muscle of one leg: l_slack + l_opt + sum_j s_j rho_j Delta_j. */
void rw_mtu_lengths(const RwPairParams pairs[RW_N_PAIRS], const double l_rest[RW_N_MUSCLES],
                    const double angle[RW_N_JOINTS], double l_mtu[RW_N_MUSCLES]);

/* Joint torques of one leg: tau_j = sum_m -s_j r_j(phi_j) F_SE,m (rho does not enter). */
void rw_joint_torques(const RwPairParams pairs[RW_N_PAIRS], const double angle[RW_N_JOINTS],
                      const double force[RW_N_MUSCLES], double torque[RW_N_JOINTS]);

RW_HIDDEN_END

#endif
