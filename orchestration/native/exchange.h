/* The compiled exchange step of the co-simulation master (docs/performance.md, "The native step").
 *
 * Everything that runs once per 1 ms exchange step, between two exudyn solver steps, without Python in between:
 * the body's sensors, the contact and ligament switching, the fall check, the trace row, the controller FMU's
 * fmi2SetReal / fmi2DoStep / fmi2GetReal (called through the FMU's own exported functions, whose addresses the
 * Python master hands over), and the generalized force vector of the next body step.
 *
 * It is a second implementation of the reference master in Python (orchestration/simulation.py with
 * mechanics/body.py, contact.py, ligaments.py): every expression below has its twin there, with the same
 * floating-point operations in the same order, so that both give the same trace bit for bit (tested in
 * tests/orchestration/test_native_master.py). Where a comment says "= name", name is that Python twin.
 *
 * Plain C99, libm only, all state in one struct; no Python API (it is loaded with ctypes). Compiled with
 * -ffp-contract=off so that no compiler fuses a multiply and an add that Python rounds twice.
 */
#ifndef RW_EXCHANGE_H
#define RW_EXCHANGE_H

#include <stddef.h>

#define RW_NQ 21
#define RW_NPOINTS 4
#define RW_MAX_LIGAMENTS 6
#define RW_MAX_PUSHES 64
#define RW_MESSAGE 512
#define RW_REASON 128

/* FMI 2.0 function types (fmi2FunctionTypes.h), without the FMI headers: the types are plain C. */
typedef int (*rw_fmi2SetReal)(void *c, const unsigned int *vr, size_t n, const double *value);
typedef int (*rw_fmi2GetReal)(void *c, const unsigned int *vr, size_t n, double *value);
typedef int (*rw_fmi2GetInteger)(void *c, const unsigned int *vr, size_t n, int *value);
typedef int (*rw_fmi2DoStep)(void *c, double t, double h, int no_set_prior_state);

/* rw_exchange_step result bits */
enum {
    RW_REFRESH_JACOBIAN = 1, /* the next body step starts with a new Newton Jacobian */
    RW_DISCRETE_CHANGED = 2, /* contact lines, anchors, modes or connector switches changed: apply them */
    RW_TICK = 4,             /* every 100 steps: Python looks at Ctrl-C and the progress display */
    RW_STOP = 8              /* the run ends here: see rw_exchange.stop */
};

/* why a run stopped (rw_exchange.stop) */
enum {
    RW_RUNNING = 0,
    RW_STOP_FALL = 1,        /* the body fell: fall_reason */
    RW_STOP_DISCARD = 2,     /* fmi2DoStep returned fmi2Discard */
    RW_STOP_NONFINITE = 3,   /* non-finite torques */
    RW_STOP_FMU_ERROR = 4,   /* an FMI call returned fmi2Error or fmi2Fatal: fmu_call, fmu_status */
    RW_STOP_MECHANICS = 5    /* a connector was off where it had to act: message */
};

/* which FMI call failed (RW_STOP_FMU_ERROR) */
enum { RW_CALL_SET_REAL = 1, RW_CALL_DO_STEP = 2, RW_CALL_GET_REAL = 3, RW_CALL_GET_INTEGER = 4 };

typedef struct rw_exchange {
    /* ---- buffers shared with Python (numpy views) */
    double q[RW_NQ], qt[RW_NQ];   /* the body's coordinates and velocities at the end of the last step */
    double force[RW_NQ];          /* generalized forces of the coming step (= Mechanics._force) */

    /* ---- body (= Mechanics._build, _build_sensor_maps) */
    double gravity[RW_NQ];
    double com_w[7], pot_w[7], kin_w[RW_NQ];
    int joint_prox[6], joint_dist[6]; /* angle coordinate indices */
    double joint_c[6], joint_s[6];
    int angle_i[7], angle_j[7];       /* torques on each angle coordinate (j = -1: one torque) */
    double angle_si[7], angle_sj[7];
    int foot_base[2];                 /* 3 * foot body index, left and right */
    double point_lx[RW_NPOINTS];      /* local x of heel and ball, left then right */
    double hip_dx, hip_dy;
    double fall_hip_height, fall_trunk_pitch;

    /* ---- terrain (= Terrain) */
    int n_breaks;                     /* break points; n_breaks - 1 lines */
    double *x_breaks, *h_breaks, *slopes, *lines; /* lines: (c, s, e) per segment */
    int single_line, flat;

    /* ---- contact (= GroundContact) */
    int contact_enabled;
    double k_n, v_n_max, k_t, v_t_max, mu_slide, mu_stick, stick_speed, v_reg;
    double clearance, lookahead;
    int segment[RW_NPOINTS];
    double mode[RW_NPOINTS];          /* SLIDE 1, STICK 0 */
    double anchor_x[RW_NPOINTS], anchor_y[RW_NPOINTS], anchor_t[RW_NPOINTS];
    double line_c[RW_NPOINTS], line_s[RW_NPOINTS], line_e[RW_NPOINTS];
    int contact_active[RW_NPOINTS];
    double forces[RW_NPOINTS][2];     /* ground on each point (N) */
    double points[RW_NPOINTS][2];     /* contact point positions */

    /* ---- ligaments (= Ligaments) */
    int n_ligaments;
    int lig_prox[RW_MAX_LIGAMENTS], lig_dist[RW_MAX_LIGAMENTS], lig_joint[RW_MAX_LIGAMENTS];
    double lig_c[RW_MAX_LIGAMENTS], lig_s[RW_MAX_LIGAMENTS], lig_lower[RW_MAX_LIGAMENTS], lig_upper[RW_MAX_LIGAMENTS];
    double lig_margin, lig_lookahead;
    int lig_active[RW_MAX_LIGAMENTS];

    /* ---- pushes */
    int n_pushes;
    long push_start[RW_MAX_PUSHES], push_stop[RW_MAX_PUSHES];
    double push_force[RW_MAX_PUSHES];

    /* ---- Jacobian reuse (= Mechanics._begin_step) */
    int refresh_jacobian;
    long jacobians, extra_iterations;
    int min_iterations, jacobian_cost_iterations;

    /* ---- time */
    long step_index;
    double h;

    /* ---- controller FMU */
    void *component;
    rw_fmi2SetReal set_real;
    rw_fmi2GetReal get_real;
    rw_fmi2GetInteger get_integer;
    rw_fmi2DoStep do_step;
    const unsigned int *vr_in, *vr_out, *vr_int;
    int n_in, n_out, n_int;
    double *u, *y;                    /* the master's input and output arrays (n_in, n_out) */
    int *limb;                        /* n_int */
    int i_energy;
    const double *schedule;           /* (n_steps + 1, 2) supraspinal inputs, or NULL */
    long n_schedule;

    /* ---- recording (= _Recorder) and analysis signals (= AnalysisSignals) */
    int record, every, n_columns;
    const int *column_source;         /* per trace column: index into the row's source vector */
    double *trace_time, *trace_values;
    long trace_capacity, rows;
    double *source;                   /* n_in + n_out + n_int + 37 */
    double *signals[7];               /* time, com_x, grf_left, grf_right, knee_left, knee_right, energy */
    long signal_capacity;

    /* ---- outcome */
    int stop, fmu_call, fmu_status;
    char fall_reason[RW_REASON];
    char message[RW_MESSAGE];
} rw_exchange;

rw_exchange *rw_exchange_new(void);
void rw_exchange_free(rw_exchange *x);
int rw_exchange_set_terrain(rw_exchange *x, int n_breaks, const double *x_breaks, const double *h_breaks,
                            const double *slopes, const double *lines);
int rw_exchange_size(void);

/* One exchange step at the end of a 1 ms body step (finish = 1) or before the first one (finish = 0), with the
 * solver's Newton Jacobian count and the Newton iterations of the last step. final = 1: the state after the last
 * step of a run, observed without an FMU step. Returns RW_* bits. */
int rw_exchange_step(rw_exchange *x, int finish, long jacobians, long newton_steps, int final);

#endif
