/* CPG feedback predictors of the 3FBL model (Dzeladini et al. 2014, sections 2.4 to 2.7):
 * morphed phase oscillators (eqs. 11-15) shaped by a periodic cubic spline (eq. 13), the constant
 * model, and their supraspinal modulation (frequency omega, activity mu). */
#ifndef RW_CPG_H
#define RW_CPG_H

#include "rw_config.h"

RW_HIDDEN_BEGIN

/* Knots of one CPG shape: g is the periodic cubic spline through (k / K, shape[k]), k = 0..K-1. */
#define RW_CPG_KNOTS 80

/* Type of a CPG pathway (parameter cpg.<pathway>.type). */
enum { RW_CPG_NONE = 0, RW_CPG_OSC = 1, RW_CPG_CST = 2 };

/* The two oscillators of a leg: synchronised at touchdown (stance, stance-end and whole-cycle
 * pathways) and at take-off (swing pathways), section 2.5.2.2. */
enum { RW_OSC_TOUCHDOWN = 0, RW_OSC_TAKEOFF = 1, RW_N_OSC = 2 };

/* Pathways that may carry a CPG: the 9 muscle-sensor interneurons of Table 3, and VAS <- GCF
 * (contralateral load) and HF <- TLF (trunk lean) used by 3FBL_fdb_min. */
enum {
    RW_CPG_SOL_SOL_FORCE = 0, RW_CPG_TA_SOL_FORCE, RW_CPG_GAS_GAS_FORCE, RW_CPG_VAS_VAS_FORCE,
    RW_CPG_TA_TA_LENGTH, RW_CPG_HF_HF_LENGTH, RW_CPG_HF_HAM_LENGTH, RW_CPG_HAM_HAM_FORCE,
    RW_CPG_GLU_GLU_FORCE, RW_CPG_VAS_CONTRA_LOAD, RW_CPG_HF_LEAN,
    RW_N_CPG
};

/* Interneuron (RW_IN_*) predicted by each CPG pathway. */
extern const int rw_cpg_interneuron[RW_N_CPG];

typedef struct {
    int type;                    /* RW_CPG_* */
    double alpha;                /* eq. 9 share of the feedback, [0, 1] */
    double mean;                 /* constant model: mean of X_in,sen over the active phase */
    double shape[RW_CPG_KNOTS];  /* knot values of g (shared by both legs) */
} RwCpgPathwayParams;

typedef struct {
    RwCpgPathwayParams pathway[RW_N_CPG];
    double gamma;           /* eq. 12 convergence rate [1/s], 100 in the paper */
    double slowdown_onset;  /* p of eq. 14, 0.9 in the paper */
    double frequency_start; /* omega while the input supraspinal.frequency is 0 [Hz] */
    double amplitude_start; /* mu while the input supraspinal.amplitude is 0 [1] */
    double engage_time;     /* CPGs act from the first synchronisation event at or after this time [s] */
    double engage_ramp;     /* from that event the CPG share rises linearly from 0 to 1 - alpha over this time [s];
                             * 0: the whole share at once */
} RwCpgParams;

/* Periodic cubic spline through K equidistant knots on [0, 1): values and second derivatives. */
typedef struct {
    double y[RW_CPG_KNOTS];
    double m[RW_CPG_KNOTS]; /* d2g/dtheta2 at the knots */
} RwCpgSpline;

/* Oscillator and predictor state of one leg. */
typedef struct {
    double phase[RW_N_OSC];  /* theta in [0, 1] */
    int synced[RW_N_OSC];    /* 1 after the first synchronisation event of the oscillator */
    long long synced_step[RW_N_OSC]; /* internal step of that event (0 while not synced) */
    double x[RW_N_CPG];      /* morphed oscillator outputs (eq. 12); only type osc pathways advance */
    double mixed_phase[RW_N_OSC]; /* phases at the last mixing (what X_in,cpg was computed at) */
    /* g(theta) of each pathway at the phase theta_g[o] of its oscillator, as of the last advance:
     * the next step starts where this one ended unless a synchronisation event moved the phase. */
    double g[RW_N_CPG];
    double theta_g[RW_N_OSC];
} RwCpgLegState;

/* Fits the periodic cubic spline through knots (eq. 13, "third order spline"). */
void rw_cpg_spline_prepare(const double knots[RW_CPG_KNOTS], RwCpgSpline *s);

/* g(theta) and dg/dtheta for theta in [0, 1] (theta = 1 is theta = 0 by periodicity). */
void rw_cpg_spline_eval(const RwCpgSpline *s, double theta, double *g, double *dg);

/* Phase after dt at frequency omega [Hz] with the slow-down (eq. 14) from theta = p on:
 * d theta / dt = omega min(1, (1 - theta) / (1 - p)), so theta never exceeds 1. */
double rw_cpg_phase_advance(double theta, double omega, double p, double dt);

/* Oscillator that synchronises pathway c. */
int rw_cpg_oscillator_of(int c);

/* Puts every oscillator of a leg at phase 0 and every output on its shape (x = g(0)). */
void rw_cpg_leg_init(RwCpgLegState *st, const RwCpgSpline splines[RW_N_CPG]);

/* Phase reset at the synchronisation events of this internal step (eq. 15 / 2.5.2.2 item 1);
 * engaged = 0 resets the phase without marking the oscillator synchronised (before cpg.engage_time);
 * k is the internal step, kept as the step of an oscillator's first synchronisation (cpg.engage_ramp). */
void rw_cpg_leg_sync(RwCpgLegState *st, int touched_down, int took_off, int engaged, long long k);

/* Advances phases and outputs by dt: eq. 12 with K = 0 integrated exactly for the step,
 * x(t + dt) = g(theta(t + dt)) + (x(t) - g(theta(t))) exp(-gamma dt); decay = exp(-gamma dt).
 * Every phase advances; the output x only of the pathways of type osc (the only type whose predictor
 * reads x, see rw_cpg_predictor; types are fixed parameters, so skipping the others is unobservable). */
void rw_cpg_leg_advance(RwCpgLegState *st, const RwCpgSpline splines[RW_N_CPG],
                        const RwCpgPathwayParams pathway[RW_N_CPG], double omega, double p, double dt,
                        double decay);

/* Feedback share of an acting pathway `since` s after its oscillator's first synchronisation: with
 * cpg.engage_ramp = ramp > 0 the CPG share 1 - alpha is phased in linearly over ramp s (the CPGs take over
 * from the feedback gradually: a command far from the gait the shapes were learnt on would else act all at
 * once); with ramp = 0, and from the ramp's end on, exactly alpha. */
double rw_cpg_engaged_alpha(double alpha, double ramp, double since);

/* X_in,cpg of pathway c: mu x for the oscillator, mu mean for the constant model, 0 for none. */
double rw_cpg_predictor(const RwCpgPathwayParams *pp, double x, double mu);

RW_HIDDEN_END

#endif
