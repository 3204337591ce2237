/* Sensors, the 15 sensory interneurons of Table 1 and the motoneuron stage (paper eqs. 1-3, 8, 9;
 * GH2010 reflex laws as in model.md 4.4). */
#ifndef RW_REFLEX_H
#define RW_REFLEX_H

#include "muscle.h"

RW_HIDDEN_BEGIN

typedef struct {
    double G_SOL, G_SOL_TA, G_GAS, G_VAS, G_HAM, G_GLU, G_TA, G_HF, G_HAM_HF; /* gains [1] */
    double l_off_TA, l_off_HF, l_off_HAM; /* length offsets [l_opt] */
    double k_bw;      /* load scaling of trunk balance and contralateral load [1] */
    double k_p;       /* trunk position gain [1/rad] */
    double k_d;       /* trunk velocity gain [s/rad] */
    double theta_ref; /* trunk reference pitch [rad] */
    double delta_S;   /* swing initiation [1] */
    double k_lean;    /* trunk lean at take-off [1/rad] */
    double k_phi;     /* knee over-extension gain [1/rad] */
    double phi_k_off; /* knee over-extension threshold [rad] */
    double stance_threshold; /* vertical load that counts as contact [N] */
    double body_weight;      /* load normaliser m g [N] */
    double glu_position_factor; /* factor on k_p in the GLU balance term [1] */
    int trunk_balance_rectified; /* 1: [P]+ / [-P]+, 0: signed P */
    double basal_stance[RW_N_MUSCLES];
    double basal_swing[RW_N_MUSCLES];
    /* Not GH2010 (issue 13): extra basal stimulation in the loading response, the first loading_time s of
     * stance after a touchdown (adults' TA is active from late swing through the loading response). 0 = off. */
    double basal_loading[RW_N_MUSCLES];
    double loading_time; /* [s] */
} RwReflexParams;

/* Gate G^s of a pathway. */
enum { RW_GATE_STANCE = 0, RW_GATE_SWING, RW_GATE_CYCLE, RW_GATE_STANCE_END };

typedef struct {
    int muscle;      /* target motoneuron */
    double sign;     /* +1 excitatory, -1 inhibitory */
    int gate;        /* RW_GATE_* */
    int delay_class; /* one-way delay of both the sensor and the motoneuron segment */
} RwPathway;

extern const RwPathway rw_pathways[RW_N_INTERNEURONS];
extern const int rw_sensor_delay_class[RW_N_SENSORS];
extern const int rw_muscle_delay_class[RW_N_MUSCLES];

/* Raw (undelayed) sensor signals of one leg: force F/F_max, length l_CE/l_opt, load F/(m g),
 * trunk pitch and rate, contralateral load, knee angle and velocity. */
void rw_sensors(const RwReflexParams *rp, const RwMuscleParams muscle[RW_N_MUSCLES],
                const double force[RW_N_MUSCLES], const double l_ce[RW_N_MUSCLES],
                double ground_force, double ground_force_contra, double pitch, double pitch_rate,
                double knee_angle, double knee_velocity, double sensor[RW_N_SENSORS]);

/* Interneuron activities X_in from delayed sensors; theta_to = delayed pitch sampled at take-off. */
void rw_interneurons(const RwReflexParams *rp, const double sensor[RW_N_SENSORS], double theta_to,
                     double activity[RW_N_INTERNEURONS]);

/* G^s for a pathway in limb state (0 or 1). */
double rw_gate(int gate, int limb_state);

/* Motoneuron drive of pathway p, eq. 9: G^s (alpha X_sen + (1 - alpha) X_cpg), signed. */
double rw_motoneuron_term(int p, int limb_state, double x_sen, double alpha, double x_cpg);

/* Basal stimulation X_mn^0 of muscle m in limb state, including swing initiation delta_S in STend. */
double rw_basal(const RwReflexParams *rp, int m, int limb_state);

/* Loading-response stimulation of muscle m: basal_loading[m] in stance while since_touchdown [s] is below
 * loading_time, else 0 (exactly 0.0, so that adding it leaves a basal drive bitwise unchanged). */
double rw_loading_drive(const RwReflexParams *rp, int m, int limb_state, double since_touchdown);

/* Clamp of the stimulation to [0.01, 1] ([SEED] 2.1C). */
double rw_clamp_stimulation(double s);

RW_HIDDEN_END

#endif
