/* The whole controller model of one FMU instance: parameters, inputs, state, outputs.
 * Plain data without pointers, so an FMU state is a copy of this struct. */
#ifndef RW_MODEL_H
#define RW_MODEL_H

#include <stddef.h>

#include "cpg.h"
#include "delay.h"
#include "energy.h"
#include "geometry.h"
#include "muscle.h"
#include "reflex.h"
#include "statemachine.h"

RW_HIDDEN_BEGIN

typedef struct {
    RwMuscleShape shape;
    RwMuscleParams muscle[RW_N_MUSCLES];
    RwPairParams pair[RW_N_PAIRS];
    double tau_activation;     /* excitation-contraction time constant [s] */
    int substeps;              /* muscle sub-steps per 1 ms */
    double initial_activation; /* activation at initialisation [1] */
    double neural_step;        /* internal neural step [s] */
    double delay[RW_N_DELAY_CLASSES]; /* one-way delays [s] */
    RwReflexParams reflex;
    RwEnergyParams energy;
    RwCpgParams cpg;
} RwParams;

typedef struct {
    double angle[RW_N_LEGS][RW_N_JOINTS];            /* Geyer angles [rad] */
    double angular_velocity[RW_N_LEGS][RW_N_JOINTS]; /* [rad/s] */
    double pitch;                                    /* trunk pitch, forward positive [rad] */
    double pitch_rate;                               /* [rad/s] */
    double ground_force[RW_N_LEGS];                  /* vertical GRF, heel + ball [N] */
    double supraspinal_frequency; /* CPG frequency omega [Hz]; 0: cpg.frequency_start holds */
    double supraspinal_amplitude; /* CPG activity mu [1]; 0: cpg.amplitude_start holds */
} RwInputs;

typedef struct {
    double torque[RW_N_LEGS][RW_N_JOINTS];
    double stimulation[RW_N_LEGS][RW_N_MUSCLES];
    double activation[RW_N_LEGS][RW_N_MUSCLES];
    double force[RW_N_LEGS][RW_N_MUSCLES];
    double fiber_length[RW_N_LEGS][RW_N_MUSCLES];
    double metabolic_power[RW_N_LEGS][RW_N_MUSCLES];
    double interneuron[RW_N_LEGS][RW_N_INTERNEURONS];
    int limb_state[RW_N_LEGS];
    double metabolic_power_total;
    double metabolic_energy;
    double cpg[RW_N_LEGS][RW_N_CPG];       /* X_in,cpg (mu included) of the last neural update */
    double cpg_phase[RW_N_LEGS][RW_N_OSC]; /* oscillator phases theta */
    double omega;                          /* CPG frequency in use [Hz] */
    double mu;                             /* CPG activity in use [1] */
} RwOutputs;

typedef struct {
    RwDelayLine sensor[RW_N_SENSORS];         /* sensor -> interneuron */
    RwDelayLine pathway[RW_N_INTERNEURONS];   /* motoneuron -> muscle, per pathway */
    RwDelayLine basal[RW_N_MUSCLES];          /* motoneuron -> muscle, basal drive */
} RwLegDelays;

typedef struct {
    RwMuscleState muscle[RW_N_LEGS][RW_N_MUSCLES];
    double stimulation[RW_N_LEGS][RW_N_MUSCLES];        /* applied over the current neural step */
    double activity[RW_N_LEGS][RW_N_INTERNEURONS];      /* X_in of the last neural update */
    double alpha[RW_N_LEGS][RW_N_INTERNEURONS];         /* eq. 9 mixing, 1 for the FBL */
    double x_cpg[RW_N_LEGS][RW_N_INTERNEURONS];         /* eq. 9 CPG slot, 0 for the FBL */
    double theta_to[RW_N_LEGS];                         /* delayed pitch at the last take-off */
    RwCpgLegState cpg[RW_N_LEGS];                       /* 3FBL oscillators and outputs */
    double energy[RW_N_LEGS][RW_N_MUSCLES];             /* metabolic energy per muscle [J] */
    RwEnergyDrive drive[RW_N_LEGS][RW_N_MUSCLES];
    RwLimbStates limbs;
    RwLegDelays delays[RW_N_LEGS];
    long long k; /* internal neural steps since the start time */
} RwState;

typedef struct {
    RwParams par;
    RwInputs in;
    RwOutputs out;
    RwState st;
    /* derived at initialisation from the parameters */
    int substeps_per_neural_step;
    double muscle_dt;
    int delay_steps[RW_N_DELAY_CLASSES];
    double mass[RW_N_MUSCLES];
    double start_time;
    RwCpgSpline cpg_spline[RW_N_CPG]; /* g of each CPG pathway (eq. 13) */
    double cpg_decay;                 /* exp(-gamma neural_step), eq. 12 */
} RwModel;

/* Structural checks of the parameters that ranges cannot express; returns 0 or writes msg. */
int rw_model_check(const RwModel *m, char *msg, size_t msg_size);

/* Equilibrium muscle state for the current inputs, delay lines filled, outputs computed. */
int rw_model_initialize(RwModel *m, double start_time, char *msg, size_t msg_size);

/* Current internal time t0 + k * neural_step (never accumulated). */
double rw_model_time(const RwModel *m);

/* Advances n_neural_steps internal steps with the inputs held, then updates the outputs. */
void rw_model_step(RwModel *m, long long n_neural_steps);

/* Number of internal steps in h, or -1 if h is not a whole positive multiple of the neural step. */
long long rw_model_steps_in(const RwModel *m, double h);

RW_HIDDEN_END

#endif
