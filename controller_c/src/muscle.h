/* Hill-type muscle-tendon unit after Geyer et al. 2003 / Geyer & Herr 2010 (model.md 3.1-3.3). */
#ifndef RW_MUSCLE_H
#define RW_MUSCLE_H

#include "rw_config.h"

RW_HIDDEN_BEGIN

/* Shape constants shared by all muscles (model.md 3.1). */
typedef struct {
    double w;       /* force-length width [l_opt] */
    double c;       /* remaining force at +-w [1] */
    double N;       /* eccentric force enhancement [1] */
    double K;       /* force-velocity curvature [1] */
    double eps_ref; /* tendon reference strain [1] */
    /* derived by rw_muscle_shape_prepare */
    double ln_c;
    double inv_w;
    double inv_half_w;
    double inv_eps_ref;
    /* 1/(N - 1) if N - 1 is a power of two (N = 1.5), else 0: x/(N - 1) is then exactly
     * x * (1/(N - 1)), and a multiplication instead of a division shortens the sub-step chain */
    double inv_N_minus_1_exact;
} RwMuscleShape;

/* Compute the derived members (call after changing any constant). */
void rw_muscle_shape_prepare(RwMuscleShape *shape);

/* Muscle-specific constants (model.md 3.2). */
typedef struct {
    double F_max;   /* [N] */
    double v_max;   /* [l_opt/s] */
    double l_opt;   /* [m] */
    double l_slack; /* [m] */
    double slow_twitch_fraction; /* [1], energy only */
    /* derived by rw_muscle_prepare (reciprocals keep divisions out of the sub-step loop) */
    double inv_l_opt;
    double inv_l_slack;
    double v_scale; /* v_max l_opt [m/s] */
} RwMuscleParams;

void rw_muscle_prepare(RwMuscleParams *p);

/* Integrated state of one muscle. */
typedef struct {
    double l_ce;       /* contractile element length [m] */
    double activation; /* [1] */
} RwMuscleState;

/* Everything one sub-step evaluates at the current state (also used by the energy model). */
typedef struct {
    double F_se;  /* tendon (= MTU) force [N] */
    double f_l;   /* CE force-length factor [1] */
    double f_v;   /* CE force-velocity factor [1] */
    double v_ce;  /* CE velocity [m/s], negative = shortening */
} RwMuscleEval;

double rw_muscle_force_length(const RwMuscleShape *shape, double l_ce_norm);
double rw_muscle_force_velocity(const RwMuscleShape *shape, double v_norm);
double rw_muscle_velocity_from_fv(const RwMuscleShape *shape, double f_v);
double rw_muscle_tendon_force(const RwMuscleShape *shape, const RwMuscleParams *p, double l_se);
double rw_muscle_parallel_force(const RwMuscleShape *shape, const RwMuscleParams *p, double l_ce);
double rw_muscle_buffer_force(const RwMuscleShape *shape, const RwMuscleParams *p, double l_ce);

/* Evaluates forces and v_CE at state s for MTU length l_mtu (force balance solved for f_v). */
void rw_muscle_evaluate(const RwMuscleShape *shape, const RwMuscleParams *p, double l_mtu,
                        const RwMuscleState *s, RwMuscleEval *e);

/* One explicit Euler sub-step of l_CE and activation with stimulation u (not clamped here);
 * dt_over_tau = dt / tau_activation. */
void rw_muscle_advance(const RwMuscleParams *p, double dt_over_tau, double u, double dt,
                       const RwMuscleEval *e, RwMuscleState *s);

/* Static equilibrium (v_CE = 0) CE length for l_mtu at activation a; returns 0 on success. */
int rw_muscle_equilibrium(const RwMuscleShape *shape, const RwMuscleParams *p, double l_mtu,
                          double activation, double *l_ce);

RW_HIDDEN_END

#endif
