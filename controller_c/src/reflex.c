#include "reflex.h"

#include <math.h>

/* Pathways of Table 1 with the per-pathway one-way delays of model.md 4.3. */
const RwPathway rw_pathways[RW_N_INTERNEURONS] = {
    {RW_SOL, +1.0, RW_GATE_STANCE, RW_DELAY_LONG},       /* SOL <- SOL force */
    {RW_TA, -1.0, RW_GATE_STANCE, RW_DELAY_LONG},        /* TA <- SOL force */
    {RW_GAS, +1.0, RW_GATE_STANCE, RW_DELAY_LONG},       /* GAS <- GAS force */
    {RW_VAS, +1.0, RW_GATE_STANCE, RW_DELAY_MEDIUM},     /* VAS <- VAS force */
    {RW_TA, +1.0, RW_GATE_CYCLE, RW_DELAY_LONG},         /* TA <- TA length */
    {RW_HF, +1.0, RW_GATE_SWING, RW_DELAY_SHORT},        /* HF <- HF length */
    {RW_HF, -1.0, RW_GATE_SWING, RW_DELAY_SHORT},        /* HF <- HAM length */
    {RW_HAM, +1.0, RW_GATE_SWING, RW_DELAY_SHORT},       /* HAM <- HAM force */
    {RW_GLU, +1.0, RW_GATE_SWING, RW_DELAY_SHORT},       /* GLU <- GLU force */
    {RW_HF, +1.0, RW_GATE_STANCE, RW_DELAY_SHORT},       /* HF <- load x trunk (drive to HF) */
    {RW_HAM, +1.0, RW_GATE_STANCE, RW_DELAY_SHORT},      /* HAM <- load x trunk */
    {RW_GLU, +1.0, RW_GATE_STANCE, RW_DELAY_SHORT},      /* GLU <- load x trunk */
    {RW_VAS, -1.0, RW_GATE_STANCE_END, RW_DELAY_SHORT},  /* VAS <- contralateral load */
    {RW_HF, +1.0, RW_GATE_SWING, RW_DELAY_SHORT},        /* HF <- trunk lean at take-off */
    {RW_VAS, -1.0, RW_GATE_STANCE, RW_DELAY_MEDIUM},     /* VAS <- knee over-extension */
};

const int rw_sensor_delay_class[RW_N_SENSORS] = {
    RW_DELAY_LONG,   /* F_SOL */
    RW_DELAY_LONG,   /* F_GAS */
    RW_DELAY_MEDIUM, /* F_VAS */
    RW_DELAY_SHORT,  /* F_HAM */
    RW_DELAY_SHORT,  /* F_GLU */
    RW_DELAY_LONG,   /* L_TA */
    RW_DELAY_SHORT,  /* L_HF */
    RW_DELAY_SHORT,  /* L_HAM */
    RW_DELAY_SHORT,  /* load */
    RW_DELAY_SHORT,  /* pitch */
    RW_DELAY_SHORT,  /* pitch rate */
    RW_DELAY_SHORT,  /* contralateral load */
    RW_DELAY_MEDIUM, /* knee angle */
    RW_DELAY_MEDIUM, /* knee velocity */
};

/* Motoneuron -> muscle delay of the basal drive: hip short, knee medium, ankle long. */
const int rw_muscle_delay_class[RW_N_MUSCLES] = {
    RW_DELAY_SHORT, RW_DELAY_SHORT, RW_DELAY_SHORT, RW_DELAY_MEDIUM, RW_DELAY_LONG, RW_DELAY_LONG, RW_DELAY_LONG,
};

static double rw_positive(double x)
{
    return x > 0.0 ? x : 0.0;
}

void rw_sensors(const RwReflexParams *rp, const RwMuscleParams muscle[RW_N_MUSCLES],
                const double force[RW_N_MUSCLES], const double l_ce[RW_N_MUSCLES],
                double ground_force, double ground_force_contra, double pitch, double pitch_rate,
                double knee_angle, double knee_velocity, double sensor[RW_N_SENSORS])
{
    /* type 1b force F/F_max, type 1a length l_CE/l_opt (offsets are applied at the interneuron) */
    sensor[RW_SEN_F_SOL] = force[RW_SOL] / muscle[RW_SOL].F_max;
    sensor[RW_SEN_F_GAS] = force[RW_GAS] / muscle[RW_GAS].F_max;
    sensor[RW_SEN_F_VAS] = force[RW_VAS] / muscle[RW_VAS].F_max;
    sensor[RW_SEN_F_HAM] = force[RW_HAM] / muscle[RW_HAM].F_max;
    sensor[RW_SEN_F_GLU] = force[RW_GLU] / muscle[RW_GLU].F_max;
    sensor[RW_SEN_L_TA] = l_ce[RW_TA] / muscle[RW_TA].l_opt;
    sensor[RW_SEN_L_HF] = l_ce[RW_HF] / muscle[RW_HF].l_opt;
    sensor[RW_SEN_L_HAM] = l_ce[RW_HAM] / muscle[RW_HAM].l_opt;
    /* type 3 ground load normalised by body weight, type 4 trunk, type 2 knee */
    sensor[RW_SEN_LOAD] = ground_force / rp->body_weight;
    sensor[RW_SEN_PITCH] = pitch;
    sensor[RW_SEN_PITCH_RATE] = pitch_rate;
    sensor[RW_SEN_LOAD_CONTRA] = ground_force_contra / rp->body_weight;
    sensor[RW_SEN_KNEE_ANGLE] = knee_angle;
    sensor[RW_SEN_KNEE_VELOCITY] = knee_velocity;
}

/* GH2010 laws (model.md 4.4, numbers in brackets). */
void rw_interneurons(const RwReflexParams *rp, const double sensor[RW_N_SENSORS], double theta_to,
                     double activity[RW_N_INTERNEURONS])
{
    const double pitch_error = sensor[RW_SEN_PITCH] - rp->theta_ref;
    const double p = rp->k_p * pitch_error + rp->k_d * sensor[RW_SEN_PITCH_RATE];                   /* [5] */
    const double p_glu = rp->glu_position_factor * rp->k_p * pitch_error + rp->k_d * sensor[RW_SEN_PITCH_RATE];
    const double load = rp->k_bw * fabs(sensor[RW_SEN_LOAD]);
    const double knee_excess = sensor[RW_SEN_KNEE_ANGLE] - rp->phi_k_off;

    activity[RW_IN_SOL_SOL_FORCE] = rp->G_SOL * sensor[RW_SEN_F_SOL];                              /* [1] */
    activity[RW_IN_TA_SOL_FORCE] = rp->G_SOL_TA * sensor[RW_SEN_F_SOL];                            /* [2] */
    activity[RW_IN_GAS_GAS_FORCE] = rp->G_GAS * sensor[RW_SEN_F_GAS];                              /* [3] */
    activity[RW_IN_VAS_VAS_FORCE] = rp->G_VAS * sensor[RW_SEN_F_VAS];                              /* [4] */
    activity[RW_IN_TA_TA_LENGTH] = rp->G_TA * rw_positive(sensor[RW_SEN_L_TA] - rp->l_off_TA);     /* [2,10] */
    activity[RW_IN_HF_HF_LENGTH] = rp->G_HF * rw_positive(sensor[RW_SEN_L_HF] - rp->l_off_HF);     /* [7] */
    activity[RW_IN_HF_HAM_LENGTH] = rp->G_HAM_HF * rw_positive(sensor[RW_SEN_L_HAM] - rp->l_off_HAM); /* [7] */
    activity[RW_IN_HAM_HAM_FORCE] = rp->G_HAM * sensor[RW_SEN_F_HAM];                              /* [8] */
    activity[RW_IN_GLU_GLU_FORCE] = rp->G_GLU * sensor[RW_SEN_F_GLU];                              /* [9] */
    if (rp->trunk_balance_rectified) {
        activity[RW_IN_HF_TRUNK] = load * rw_positive(-p);
        activity[RW_IN_HAM_TRUNK] = load * rw_positive(p);
        activity[RW_IN_GLU_TRUNK] = load * rw_positive(p_glu);
    } else {
        activity[RW_IN_HF_TRUNK] = -load * p;
        activity[RW_IN_HAM_TRUNK] = load * p;
        activity[RW_IN_GLU_TRUNK] = load * p_glu;
    }
    activity[RW_IN_VAS_CONTRA_LOAD] = rp->k_bw * fabs(sensor[RW_SEN_LOAD_CONTRA]);                 /* [4] */
    activity[RW_IN_HF_LEAN] = rp->k_lean * (theta_to - rp->theta_ref);                            /* [7] */
    activity[RW_IN_VAS_KNEE] = (knee_excess > 0.0 && sensor[RW_SEN_KNEE_VELOCITY] > 0.0)          /* [4] */
        ? rp->k_phi * knee_excess : 0.0;
}

double rw_gate(int gate, int limb_state)
{
    switch (gate) {
    case RW_GATE_STANCE:
        return limb_state != RW_SW ? 1.0 : 0.0;
    case RW_GATE_SWING:
        return limb_state == RW_SW ? 1.0 : 0.0;
    case RW_GATE_STANCE_END:
        return limb_state == RW_STEND ? 1.0 : 0.0;
    default:
        return 1.0;
    }
}

/* Paper eq. 9 (one pathway's share of X_mn); alpha = 1 and x_cpg = 0 in the FBL model. */
double rw_motoneuron_term(int p, int limb_state, double x_sen, double alpha, double x_cpg)
{
    const RwPathway *pw = &rw_pathways[p];
    return pw->sign * rw_gate(pw->gate, limb_state) * (alpha * x_sen + (1.0 - alpha) * x_cpg);
}

double rw_basal(const RwReflexParams *rp, int m, int limb_state)
{
    double basal = limb_state == RW_SW ? rp->basal_swing[m] : rp->basal_stance[m];
    if (limb_state == RW_STEND) { /* [6] swing initiation */
        if (m == RW_GLU) {
            basal -= rp->delta_S;
        } else if (m == RW_HF) {
            basal += rp->delta_S;
        }
    }
    return basal;
}

double rw_loading_drive(const RwReflexParams *rp, int m, int limb_state, double since_touchdown)
{
    if (limb_state == RW_SW || rp->basal_loading[m] == 0.0 || since_touchdown >= rp->loading_time) {
        return 0.0;
    }
    return rp->basal_loading[m];
}

double rw_clamp_stimulation(double s)
{
    if (s < RW_STIM_MIN) {
        return RW_STIM_MIN;
    }
    if (s > RW_STIM_MAX) {
        return RW_STIM_MAX;
    }
    return s;
}
