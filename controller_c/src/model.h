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
    long long k;      /* internal neural steps since the start time (grid point reached) */
    double comm_time; /* communication point reached by the last step [s] (the master's time) */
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

/* Communication steps on the internal grid (docs/controller.md "Time stepping").
 * The grid points are t_k = start_time + k * neural_step. A communication step from the point t to
 * t + h advances through every grid point inside (t, t + h]; a grid point counts as reached when it is
 * within RW_GRID_TOLERANCE (relative to its index, at most RW_GRID_TOLERANCE_MAX neural steps) of t + h,
 * which absorbs the rounding of decimal step sizes. Between grid points the outputs hold. */
#define RW_GRID_TOLERANCE 1e-9
#define RW_GRID_TOLERANCE_MAX 1e-3
/* A communication point must equal the end of the previous step within this relative tolerance
 * (times 1 + |t|), but at most RW_POINT_TOLERANCE_MAX neural steps (so a whole step off is refused at
 * any |t|). */
#define RW_POINT_TOLERANCE 1e-9
#define RW_POINT_TOLERANCE_MAX 1e-3
/* Times are accepted up to 2^40 neural steps from 0 (5.5e8 s at 0.5 ms): there one double still
 * resolves 1/4096 of a neural step. */
#define RW_MAX_GRID_INDEX 1099511627776.0
/* At most this many neural steps per communication step (1049 s at 0.5 ms, about 10 s of CPU time):
 * a longer step is refused instead of hanging the caller. */
#define RW_MAX_STEPS_PER_CALL 2097152LL

/* Structural checks of the parameters that ranges cannot express; returns 0 or writes msg. */
int rw_model_check(const RwModel *m, char *msg, size_t msg_size);

/* Derives the prepared parameter members and the derived fields of RwModel from the parameters
 * (what rw_model_initialize does before it touches the state); the parameters must pass rw_model_check. */
void rw_model_derive(RwModel *m);

/* Equilibrium muscle state for the current inputs, delay lines filled, outputs computed. */
int rw_model_initialize(RwModel *m, double start_time, char *msg, size_t msg_size);

/* Current internal (grid) time t0 + k * neural_step (never accumulated). */
double rw_model_time(const RwModel *m);

/* Checks that time t [s] is finite and within RW_MAX_GRID_INDEX neural steps of 0; what names it in msg. */
int rw_model_check_time(const RwModel *m, double t, const char *what, char *msg, size_t msg_size);

/* Index of the last grid point at or before time t (with the grid tolerance); t must pass
 * rw_model_check_time and not be before the start time. */
long long rw_model_grid_index(const RwModel *m, double t);

/* One communication step from currentCommunicationPoint `point` of size h (any h > 0): checks the
 * point (the end of the previous step), h, the time range, the stop time (if stop_defined) and the
 * number of grid points in (point, point + h] (at most RW_MAX_STEPS_PER_CALL), then advances through
 * them with the inputs held. Returns 0, or -1 with the reason in msg and the model unchanged. */
int rw_model_do_step(RwModel *m, double point, double h, int stop_defined, double stop_time, char *msg,
                     size_t msg_size);

/* Advances n_neural_steps internal steps with the inputs held, then updates the outputs
 * (n_neural_steps >= 1; the communication time is not changed). */
void rw_model_step(RwModel *m, long long n_neural_steps);

RW_HIDDEN_END

#endif
