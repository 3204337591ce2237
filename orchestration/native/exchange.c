/* The compiled exchange step: see exchange.h. Each function names its Python twin. */
#include "exchange.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define X_EXTENT 1000.0 /* = terrain.X_EXTENT */
#define SLIDE 1.0
#define STICK 0.0
#define FMI2_WARNING 1
#define FMI2_DISCARD 2

/* Python's max(a, b) and min(a, b): the first argument unless the second is strictly larger (smaller); the same
 * as exudyn's symbolic max/min (std::max, std::min) on a tie. */
static double py_max(double a, double b) { return b > a ? b : a; }
static double py_min(double a, double b) { return b < a ? b : a; }
static double sign_of(double v) { return (double)((0.0 < v) - (v < 0.0)); } /* = FloatOps.sign */

rw_exchange *rw_exchange_new(void) { return (rw_exchange *)calloc(1, sizeof(rw_exchange)); }

int rw_exchange_size(void) { return (int)sizeof(rw_exchange); }

void rw_exchange_free(rw_exchange *x) {
    if (x == NULL) return;
    free(x->x_breaks);
    free(x->h_breaks);
    free(x->slopes);
    free(x->lines);
    free(x);
}

int rw_exchange_set_terrain(rw_exchange *x, int n_breaks, const double *x_breaks, const double *h_breaks,
                            const double *slopes, const double *lines) {
    size_t n = (size_t)n_breaks;
    if (n_breaks < 2) return 0;
    x->x_breaks = (double *)malloc(n * sizeof(double));
    x->h_breaks = (double *)malloc(n * sizeof(double));
    x->slopes = (double *)malloc((n - 1) * sizeof(double));
    x->lines = (double *)malloc(3 * (n - 1) * sizeof(double));
    if (!x->x_breaks || !x->h_breaks || !x->slopes || !x->lines) return 0;
    memcpy(x->x_breaks, x_breaks, n * sizeof(double));
    memcpy(x->h_breaks, h_breaks, n * sizeof(double));
    memcpy(x->slopes, slopes, (n - 1) * sizeof(double));
    memcpy(x->lines, lines, 3 * (n - 1) * sizeof(double));
    x->n_breaks = n_breaks;
    return 1;
}

/* = Terrain.segment_index: min(max(bisect_right(x_list, v) - 1, 0), n_lines - 1) */
static int segment_index(const rw_exchange *x, double v) {
    int lo = 0, hi = x->n_breaks;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (v < x->x_breaks[mid]) hi = mid; else lo = mid + 1;
    }
    int i = lo - 1;
    if (i < 0) i = 0;
    if (i > x->n_breaks - 2) i = x->n_breaks - 2;
    return i;
}

/* = Terrain.height_at (np.interp beyond the profile: its end heights, NaN for NaN) */
static double height_at(const rw_exchange *x, double v) {
    if (!(-X_EXTENT < v && v < X_EXTENT)) {
        if (isnan(v)) return v;
        return v <= x->x_breaks[0] ? x->h_breaks[0] : x->h_breaks[x->n_breaks - 1];
    }
    int i = x->single_line ? 0 : segment_index(x, v);
    return x->h_breaks[i] + (v - x->x_breaks[i]) * x->slopes[i];
}

/* = contact.contact_force with FloatOps: (F_t, F_n) in the frame of the point's ground line */
static void contact_force(const rw_exchange *x, double pen, double v_n, double v_t, double p_t, double anchor,
                          double mode, double *f_t, double *f_n) {
    double zero = 0.0, one = 1.0;
    double fn = pen > 0.0 ? py_max(x->k_n * pen * (1.0 - v_n / x->v_n_max), zero) : zero;
    double dist = p_t - anchor;
    double bracket = py_max(1.0 + sign_of(dist) * v_t / x->v_t_max, zero);
    double limit = x->mu_stick * fn;
    double f_stick = py_min(py_max(-x->k_t * dist * bracket, -limit), limit);
    double f_slide = -x->mu_slide * fn * py_min(py_max(v_t / x->v_reg, -one), one);
    *f_t = mode * f_slide + (1.0 - mode) * f_stick;
    *f_n = fn;
}

/* = GroundContact.set_line */
static void set_line(rw_exchange *x, int i, int segment) {
    const double *l = x->lines + 3 * segment;
    x->segment[i] = segment;
    x->line_c[i] = l[0];
    x->line_s[i] = l[1];
    x->line_e[i] = l[2];
    x->anchor_t[i] = l[0] * x->anchor_x[i] + l[1] * x->anchor_y[i];
}

/* = GroundContact.update; returns 0, or -1 with x->message set (a MechanicsError) */
static int update_contact(rw_exchange *x, const double pos[][2], const double vel[][2], const double mvel[][2],
                          int *refresh, int *switched) {
    for (int i = 0; i < RW_NPOINTS; i++) {
        double px = pos[i][0], py = pos[i][1];
        if (!x->single_line) {
            int segment = segment_index(x, px);
            if (segment != x->segment[i]) {
                set_line(x, i, segment);
                *refresh = 1;
            }
        }
        double c = x->line_c[i], s = x->line_s[i], e = x->line_e[i];
        double height = c * py - s * px - e;
        double vx = vel[i][0], vy = vel[i][1];
        int near = height < x->clearance + x->lookahead * py_max(s * vx - c * vy, 0.0);
        if (near != x->contact_active[i]) {
            if (height < 0.0) {
                snprintf(x->message, RW_MESSAGE, "contact point %d is %.2f mm in the ground while its connector "
                         "was off: activation margin too small", i, -height * 1e3);
                return -1;
            }
            x->contact_active[i] = near;
            *switched = 1; /* no new Jacobian: its force and Jacobian are zero either way (= body.py) */
        }
        if (height >= 0.0) {
            x->forces[i][0] = 0.0;
            x->forces[i][1] = 0.0;
            if (x->mode[i] != SLIDE) {
                x->mode[i] = SLIDE;
                *refresh = 1;
            }
            continue;
        }
        double ux = mvel[i][0], uy = mvel[i][1], fx, fy;
        if (x->flat) {
            contact_force(x, -py, uy, ux, px, x->anchor_t[i], x->mode[i], &fx, &fy);
        } else {
            double f_t, f_n;
            contact_force(x, e - (-s * px + c * py), -s * ux + c * uy, c * ux + s * uy, c * px + s * py,
                          x->anchor_t[i], x->mode[i], &f_t, &f_n);
            fx = c * f_t - s * f_n;
            fy = s * f_t + c * f_n;
        }
        x->forces[i][0] = fx;
        x->forces[i][1] = fy;
        if (x->mode[i] == SLIDE) {
            if (fabs(c * vx + s * vy) < x->stick_speed) {
                x->anchor_x[i] = px;
                x->anchor_y[i] = py;
                x->anchor_t[i] = c * px + s * py;
                x->mode[i] = STICK;
                *refresh = 1;
            }
        } else if (fabs(c * fx + s * fy) >= x->mu_stick * (c * fy - s * fx) * (1.0 - 1e-9)) {
            x->mode[i] = SLIDE;
            *refresh = 1;
        }
    }
    return 0;
}

/* = Ligaments.update */
static int update_ligaments(rw_exchange *x, int *switched) {
    for (int k = 0; k < x->n_ligaments; k++) {
        double phi = x->lig_c[k] + x->lig_s[k] * (x->q[x->lig_dist[k]] - x->q[x->lig_prox[k]]);
        double margin = x->lig_margin + x->lig_lookahead * fabs(x->qt[x->lig_dist[k]] - x->qt[x->lig_prox[k]]);
        if (!x->lig_active[k] && (phi > x->lig_upper[k] || phi < x->lig_lower[k])) {
            snprintf(x->message, RW_MESSAGE, "ligament of joint %d past its limit (angle %.4f rad) while its "
                     "connector was off: activation margin too small", x->lig_joint[k], phi);
            return -1;
        }
        int near = phi > x->lig_upper[k] - margin || phi < x->lig_lower[k] + margin;
        if (near != x->lig_active[k]) {
            x->lig_active[k] = near;
            *switched = 1;
        }
    }
    return 0;
}

/* = Mechanics._check_fall; returns 1 (fall_reason set) or 0 */
static int check_fall(rw_exchange *x) {
    double sum = 0.0;
    for (int k = 0; k < RW_NQ; k++) sum += x->q[k];
    double sum_t = 0.0;
    for (int k = 0; k < RW_NQ; k++) sum_t += x->qt[k];
    if (!isfinite(sum + sum_t)) {
        snprintf(x->fall_reason, RW_REASON, "non-finite body state");
        return 1;
    }
    double px = x->q[0], py = x->q[1], a = x->q[2];
    double ca = cos(a), sa = sin(a);
    double hx = px + x->hip_dx * ca - x->hip_dy * sa, hy = py + x->hip_dx * sa + x->hip_dy * ca;
    double height = hy - height_at(x, hx);
    if (height < x->fall_hip_height) {
        snprintf(x->fall_reason, RW_REASON, "hip height %.2f m below %.2f m", height, x->fall_hip_height);
        return 1;
    }
    if (fabs(a) > x->fall_trunk_pitch) {
        const double deg = 180.0 / 3.141592653589793; /* = math.degrees: x * (180 / pi) */
        snprintf(x->fall_reason, RW_REASON, "trunk pitch %.0f deg beyond +-%.0f deg", -a * deg,
                 x->fall_trunk_pitch * deg);
        return 1;
    }
    return 0;
}

/* = Mechanics._read_state after _finish_step; returns 0, or -1 with message (MechanicsError). changed: a
 * discrete state (or a connector switch) that Python must hand to exudyn. */
static int read_state(rw_exchange *x, int *changed, int *fell) {
    int refresh = 0, switched = 0;
    double pos[RW_NPOINTS][2], vel[RW_NPOINTS][2], mvel[RW_NPOINTS][2];
    for (int f = 0; f < 2; f++) {
        int b = x->foot_base[f];
        double px = x->q[b], py = x->q[b + 1], a = x->q[b + 2];
        double vx = x->qt[b], vy = x->qt[b + 1], w = x->qt[b + 2];
        double ca = cos(a), sa = sin(a);
        for (int k = 0; k < 2; k++) {
            int i = 2 * f + k;
            double lx = x->point_lx[i];
            double c = lx * ca, s = lx * sa;
            pos[i][0] = px + c;
            pos[i][1] = py + s;
            vel[i][0] = vx - s * w;
            vel[i][1] = vy + c * w;
            double wl = w * lx;
            mvel[i][0] = vx - sa * wl;
            mvel[i][1] = vy + ca * wl;
        }
    }
    memcpy(x->points, pos, sizeof pos);
    if (x->contact_enabled) {
        int failed = update_contact(x, (const double(*)[2])pos, (const double(*)[2])vel,
                                    (const double(*)[2])mvel, &refresh, &switched);
        if (refresh) x->refresh_jacobian = 1;
        *changed = refresh || switched;
        if (failed) return -1;
    } else {
        memset(x->forces, 0, sizeof x->forces);
    }
    if (update_ligaments(x, &switched) != 0) {
        *changed = 1;
        return -1;
    }
    *changed = refresh || switched;
    *fell = check_fall(x);
    return 0;
}

/* = Mechanics.sensor_sums + controller_values: the 17 controller values */
static void controller_values(const rw_exchange *x, double values[17], double lin[10], double rate[9]) {
    for (int j = 0; j < 6; j++) {
        lin[j] = x->joint_c[j] + x->joint_s[j] * (x->q[x->joint_dist[j]] - x->q[x->joint_prox[j]]);
        rate[j] = x->joint_s[j] * (x->qt[x->joint_dist[j]] - x->qt[x->joint_prox[j]]);
    }
    lin[6] = -x->q[2];
    rate[6] = -x->qt[2];
    double cx = 0.0, cy = 0.0, vx = 0.0, vy = 0.0, potential = 0.0;
    for (int b = 0; b < 7; b++) {
        cx += x->com_w[b] * x->q[3 * b];
        cy += x->com_w[b] * x->q[3 * b + 1];
        vx += x->com_w[b] * x->qt[3 * b];
        vy += x->com_w[b] * x->qt[3 * b + 1];
        potential += x->pot_w[b] * x->q[3 * b + 1];
    }
    lin[7] = cx;
    lin[8] = cy;
    lin[9] = potential;
    rate[7] = vx;
    rate[8] = vy;
    for (int j = 0; j < 6; j++) {
        values[j] = lin[j];
        values[6 + j] = rate[j];
    }
    values[12] = lin[6];
    values[13] = rate[6];
    values[14] = x->forces[0][1] + x->forces[1][1];
    values[15] = x->forces[2][1] + x->forces[3][1];
    values[16] = lin[7];
}

/* = Mechanics.kinetic_energy */
static double kinetic_energy(const rw_exchange *x) {
    double energy = 0.0;
    for (int k = 0; k < RW_NQ; k++) energy += x->kin_w[k] * (x->qt[k] * x->qt[k]);
    return energy;
}

static int fmu_failed(rw_exchange *x, int call, int status) {
    x->stop = RW_STOP_FMU_ERROR;
    x->fmu_call = call;
    x->fmu_status = status;
    return RW_STOP;
}

/* = simulation.observe: signals, trace row, fall; returns RW_STOP or 0 */
static int observe(rw_exchange *x, long n, const double values[17], const double lin[10], const double rate[9],
                   int fell) {
    double t = (double)n * x->h;
    if (n < x->signal_capacity) { /* = _store_signals */
        x->signals[0][n] = t;
        x->signals[1][n] = values[16];
        x->signals[2][n] = values[14];
        x->signals[3][n] = values[15];
        x->signals[4][n] = values[1];
        x->signals[5][n] = values[4];
        x->signals[6][n] = x->y[x->i_energy];
    }
    if (x->record && n % x->every == 0 && x->rows < x->trace_capacity) { /* = _Recorder.add */
        if (x->n_int > 0) {
            int status = x->get_integer(x->component, x->vr_int, (size_t)x->n_int, x->limb);
            if (status > FMI2_WARNING) return fmu_failed(x, RW_CALL_GET_INTEGER, status);
        }
        double *src = x->source;
        int k = 0;
        for (int i = 0; i < x->n_in; i++) src[k++] = x->u[i];
        for (int i = 0; i < x->n_out; i++) src[k++] = x->y[i];
        for (int i = 0; i < x->n_int; i++) src[k++] = (double)x->limb[i];
        /* = Mechanics.channel_values */
        src[k++] = lin[7];
        src[k++] = lin[8];
        src[k++] = rate[7];
        src[k++] = rate[8];
        src[k++] = x->forces[0][0] + x->forces[1][0];
        src[k++] = x->forces[2][0] + x->forces[3][0];
        for (int i = 0; i < RW_NPOINTS; i++) {
            src[k++] = x->points[i][0];
            src[k++] = x->points[i][1];
        }
        src[k++] = kinetic_energy(x);
        src[k++] = lin[9];
        for (int i = 0; i < RW_NQ; i++) src[k++] = x->q[i];
        double *row = x->trace_values + x->rows * x->n_columns;
        for (int c = 0; c < x->n_columns; c++) row[c] = src[x->column_source[c]];
        x->trace_time[x->rows] = t;
        x->rows++;
    }
    if (fell) {
        x->stop = RW_STOP_FALL;
        snprintf(x->message, RW_MESSAGE, "fell at t = %.3f s: %.127s", t, x->fall_reason);
        return RW_STOP;
    }
    return 0;
}

/* = Mechanics._begin_step */
static void begin_step(rw_exchange *x, const double *tau, long jacobians, long newton_steps) {
    memcpy(x->force, x->gravity, sizeof x->force);
    for (int b = 0; b < 7; b++) {
        int i = x->angle_i[b], j = x->angle_j[b];
        x->force[3 * b + 2] = j >= 0 ? 0.0 + (x->angle_si[b] * tau[i] + x->angle_sj[b] * tau[j])
                                     : 0.0 + x->angle_si[b] * tau[i];
    }
    double push_x = 0.0;
    for (int p = 0; p < x->n_pushes; p++)
        if (x->push_start[p] <= x->step_index && x->step_index < x->push_stop[p]) push_x += x->push_force[p];
    x->force[0] = push_x;
    if (jacobians != x->jacobians) {
        x->jacobians = jacobians;
        x->extra_iterations = 0;
    }
    long extra = newton_steps - x->min_iterations;
    x->extra_iterations += extra > 0 ? extra : 0;
    if (x->extra_iterations >= x->jacobian_cost_iterations) x->refresh_jacobian = 1;
}

int rw_exchange_step(rw_exchange *x, int finish, long jacobians, long newton_steps, int final) {
    int bits = 0, changed = 0, fell = 0;
    if (finish) { /* = Mechanics._finish_step */
        x->step_index++;
        x->refresh_jacobian = 0;
        if (read_state(x, &changed, &fell) != 0) {
            x->stop = RW_STOP_MECHANICS;
            return RW_STOP | (changed ? RW_DISCRETE_CHANGED : 0);
        }
    } else {
        fell = check_fall(x); /* the state before the first step (= Mechanics._read_state at construction) */
    }
    if (changed) bits |= RW_DISCRETE_CHANGED;
    long n = x->step_index;
    double values[17], lin[10], rate[9];
    controller_values(x, values, lin, rate);
    if (observe(x, n, values, lin, rate, fell) != 0) return bits | RW_STOP;
    if (final) return bits;
    double t = (double)n * x->h;
    for (int i = 0; i < 16; i++) x->u[i] = values[i];
    if (x->schedule != NULL && n < x->n_schedule) {
        x->u[16] = x->schedule[2 * n];
        x->u[17] = x->schedule[2 * n + 1];
    }
    /* = ControllerFmu.step */
    int status = x->set_real(x->component, x->vr_in, (size_t)x->n_in, x->u);
    if (status > FMI2_WARNING) return bits | fmu_failed(x, RW_CALL_SET_REAL, status);
    status = x->do_step(x->component, t, x->h, 1);
    if (status == FMI2_DISCARD) {
        x->stop = RW_STOP_DISCARD;
        snprintf(x->message, RW_MESSAGE, "controller FMU discarded the step at t = %.3f s", t);
        return bits | RW_STOP;
    }
    if (status > FMI2_WARNING) return bits | fmu_failed(x, RW_CALL_DO_STEP, status);
    status = x->get_real(x->component, x->vr_out, (size_t)x->n_out, x->y);
    if (status > FMI2_WARNING) return bits | fmu_failed(x, RW_CALL_GET_REAL, status);
    for (int i = 0; i < 6; i++) {
        if (!isfinite(x->y[i])) {
            x->stop = RW_STOP_NONFINITE;
            snprintf(x->message, RW_MESSAGE, "controller FMU returned non-finite torques at t = %.3f s", t);
            return bits | RW_STOP;
        }
    }
    if (n % 100 == 99) bits |= RW_TICK;
    begin_step(x, x->y, jacobians, newton_steps);
    if (x->refresh_jacobian) bits |= RW_REFRESH_JACOBIAN;
    return bits;
}
