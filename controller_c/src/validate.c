#include "validate.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const rw_leg_label[RW_N_LEGS] = {"left", "right"};

int rw_check_variable_value(const RwVariable *v, int type_is_boolean, double value, char *msg, size_t msg_size)
{
    if (!isfinite(value)) {
        snprintf(msg, msg_size, "%s = %g is not a finite number", v->name, value);
        return -1;
    }
    if (type_is_boolean ? (value != 0.0 && value != 1.0) : (value < v->min || value > v->max)) {
        if (type_is_boolean) {
            snprintf(msg, msg_size, "%s = %.12g is not a Boolean (0 or 1)", v->name, value);
        } else {
            snprintf(msg, msg_size, "%s = %.12g is outside its range [%g, %g]", v->name, value, v->min, v->max);
        }
        return -1;
    }
    return 0;
}

void rw_set_start_values(RwModel *m)
{
    int i;
    int leg;
    memset(m, 0, sizeof *m);
    for (i = 0; i < RW_N_REAL; i++) {
        if (rw_real_variables[i].has_start) {
            *(double *)(void *)((char *)m + rw_real_variables[i].offset) = rw_real_variables[i].start;
        }
    }
    for (i = 0; i < RW_N_INTEGER; i++) {
        if (rw_integer_variables[i].has_start) {
            *(int *)(void *)((char *)m + rw_integer_variables[i].offset) = (int)rw_integer_variables[i].start;
        }
    }
    for (i = 0; i < RW_N_BOOLEAN; i++) {
        if (rw_boolean_variables[i].has_start) {
            *(int *)(void *)((char *)m + rw_boolean_variables[i].offset) = rw_boolean_variables[i].start != 0.0;
        }
    }
    for (leg = 0; leg < RW_N_LEGS; leg++) { /* eq. 9 with alpha = 1: pure feedback */
        for (i = 0; i < RW_N_INTERNEURONS; i++) {
            m->st.alpha[leg][i] = 1.0;
            m->st.x_cpg[leg][i] = 0.0;
        }
    }
}

static const void *rw_field(const RwModel *m, const RwVariable *v)
{
    return (const char *)m + v->offset;
}

static int rw_check_table(const RwModel *m, const RwVariable *table, int n, int kind, char *msg, size_t msg_size)
{
    int i;
    for (i = 0; i < n; i++) {
        const RwVariable *v = &table[i];
        double value;
        if (v->causality == RW_CAUSALITY_OUTPUT) {
            continue;
        }
        if (kind == 0) {
            memcpy(&value, rw_field(m, v), sizeof value);
        } else {
            int x;
            memcpy(&x, rw_field(m, v), sizeof x);
            value = (double)x;
        }
        if (rw_check_variable_value(v, kind == 2, value, msg, msg_size) != 0) {
            return -1;
        }
    }
    return 0;
}

int rw_check_integration(const RwModel *m, char *msg, size_t msg_size)
{
    /* the sub-steps per neural step and the sub-step as rw_model_derive computes them (the parameters
     * passed rw_model_check, so the count is a whole number) */
    const double per_step = floor(m->par.neural_step * (double)m->par.substeps / 1e-3 + 0.5);
    const double dt = m->par.neural_step / per_step;
    if (!(dt / m->par.tau_activation <= 1.0)) {
        snprintf(msg, msg_size, "muscle.tau_activation = %g s is shorter than the muscle sub-step %g s "
                 "(delay.neural_step / whole sub-steps for muscle.substeps = %d): the explicit Euler activation "
                 "would overshoot and diverge; raise muscle.substeps or muscle.tau_activation",
                 m->par.tau_activation, dt, m->par.substeps);
        return -1;
    }
    return 0;
}

int rw_check_parameters_and_inputs(const RwModel *m, char *msg, size_t msg_size)
{
    if (rw_check_table(m, rw_real_variables, RW_N_REAL, 0, msg, msg_size) != 0
        || rw_check_table(m, rw_integer_variables, RW_N_INTEGER, 1, msg, msg_size) != 0
        || rw_check_table(m, rw_boolean_variables, RW_N_BOOLEAN, 2, msg, msg_size) != 0) {
        return -1;
    }
    return rw_model_check(m, msg, msg_size);
}

/* The doubles of RwOutputs: everything before limb_state and everything after it (arrays of doubles and
 * doubles have no padding between them). */
static int rw_outputs_finite(const RwOutputs *out)
{
    const double *a = &out->torque[0][0];
    const size_t n_before = offsetof(RwOutputs, limb_state) / sizeof(double);
    const double *b = &out->metabolic_power_total;
    const size_t n_after = (sizeof *out - offsetof(RwOutputs, metabolic_power_total)) / sizeof(double);
    double sum = 0.0;
    size_t i;
    for (i = 0; i < n_before; i++) {
        sum += a[i] * 0.0; /* 0 for every finite value, NaN for inf and NaN */
    }
    for (i = 0; i < n_after; i++) {
        sum += b[i] * 0.0;
    }
    return sum == 0.0;
}

int rw_check_outputs(const RwModel *m, char *msg, size_t msg_size)
{
    int i;
    int leg;
    int limbs_valid = 1;
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        limbs_valid = limbs_valid && m->out.limb_state[leg] >= RW_SW && m->out.limb_state[leg] <= RW_STEND;
    }
    if (limbs_valid && rw_outputs_finite(&m->out)) {
        return 0; /* the fast path of every fmi2DoStep; the table below names the culprit */
    }
    for (i = 0; i < RW_N_REAL; i++) {
        const RwVariable *v = &rw_real_variables[i];
        double value;
        if (v->causality != RW_CAUSALITY_OUTPUT) {
            continue;
        }
        memcpy(&value, rw_field(m, v), sizeof value);
        if (!isfinite(value)) {
            snprintf(msg, msg_size, "output %s = %g is not a finite number", v->name, value);
            return -1;
        }
    }
    for (i = 0; i < RW_N_INTEGER; i++) {
        const RwVariable *v = &rw_integer_variables[i];
        int x;
        if (v->causality != RW_CAUSALITY_OUTPUT) {
            continue;
        }
        memcpy(&x, rw_field(m, v), sizeof x);
        if ((double)x < v->min || (double)x > v->max) {
            snprintf(msg, msg_size, "output %s = %d is outside its range [%g, %g]", v->name, x, v->min, v->max);
            return -1;
        }
    }
    return 0;
}

/* Range checks with the field named in the message; each returns nonzero on a violation. */
static int rw_bad_real(double x, double lo, double hi, const char *field, int leg, int i, char *msg, size_t msg_size)
{
    if (isfinite(x) && x >= lo && x <= hi) {
        return 0;
    }
    snprintf(msg, msg_size, "state field %s[%s][%d] = %g is outside [%g, %g]", field, rw_leg_label[leg], i, x, lo, hi);
    return 1;
}

static int rw_bad_finite(double x, const char *field, int leg, int i, char *msg, size_t msg_size)
{
    return rw_bad_real(x, -HUGE_VAL, HUGE_VAL, field, leg, i, msg, msg_size);
}

static int rw_bad_line(const RwDelayLine *line, int steps, const char *field, int leg, int i, char *msg,
                       size_t msg_size)
{
    int j;
    if (line->steps != steps) {
        snprintf(msg, msg_size, "state field %s[%s][%d].steps = %d, the parameters give %d", field, rw_leg_label[leg],
                 i, line->steps, steps);
        return 1;
    }
    for (j = 0; j < RW_DELAY_CAPACITY; j++) {
        if (rw_bad_finite(line->buffer[j], field, leg, i, msg, msg_size)) {
            return 1;
        }
    }
    return 0;
}

/* Derived fields equal to their recomputation (bitwise: the same code on the same parameters). */
static int rw_check_derived(const RwModel *m, char *msg, size_t msg_size)
{
    RwModel *copy = (RwModel *)malloc(sizeof *copy);
    const char *field = NULL;
    if (copy == NULL) {
        snprintf(msg, msg_size, "out of memory (%lu bytes) while checking the state", (unsigned long)sizeof *copy);
        return -1;
    }
    memcpy(copy, m, sizeof *copy);
    rw_model_derive(copy);
    if (memcmp(&copy->par, &m->par, sizeof m->par) != 0) {
        field = "prepared parameters";
    } else if (copy->substeps_per_neural_step != m->substeps_per_neural_step) {
        field = "substeps_per_neural_step";
    } else if (memcmp(&copy->muscle_dt, &m->muscle_dt, sizeof m->muscle_dt) != 0) {
        field = "muscle_dt";
    } else if (memcmp(copy->delay_steps, m->delay_steps, sizeof m->delay_steps) != 0) {
        field = "delay_steps";
    } else if (memcmp(copy->mass, m->mass, sizeof m->mass) != 0) {
        field = "mass";
    } else if (memcmp(copy->cpg_spline, m->cpg_spline, sizeof m->cpg_spline) != 0) {
        field = "cpg_spline";
    } else if (memcmp(&copy->cpg_decay, &m->cpg_decay, sizeof m->cpg_decay) != 0) {
        field = "cpg_decay";
    }
    free(copy);
    if (field != NULL) {
        snprintf(msg, msg_size, "state field %s does not match its value derived from the parameters", field);
        return -1;
    }
    return 0;
}

/* Upper bound of l_CE [m] for muscle i that no state reached by the model exceeds: a CE longer than both
 * l_MTU - l_slack (slack tendon) and (1 - w) l_opt (no buffer force) has f_v = 0 and shortens at v_max, so
 * l_CE stays below the largest l_MTU - l_slack over the declared angle range plus one sub-step at v_max.
 * |length change| of a pair is at most 2 r0 (cosine model) or r0 |phi - phi_ref| <= 3 pi r0 (constant model,
 * phi in [-pi, 3 pi], phi_ref in [0, 2 pi]); 16 r0 covers both, and the initial equilibrium (in
 * [0, l_MTU]) too. The factor 2 is a margin for rounding. */
static double rw_l_ce_bound(const RwModel *m, int i)
{
    const RwMuscleParams *p = &m->par.muscle[i];
    double bound = p->l_slack + p->l_opt;
    int k;
    for (k = 0; k < RW_N_PAIRS; k++) {
        if ((int)rw_pair_anatomy[k].muscle == i) {
            bound += 16.0 * m->par.pair[k].rho * m->par.pair[k].r0;
        }
    }
    return 2.0 * (bound + p->v_max * p->l_opt * m->muscle_dt);
}

static int rw_check_leg(const RwModel *m, int leg, char *msg, size_t msg_size)
{
    const RwState *st = &m->st;
    const RwCpgLegState *cs = &st->cpg[leg];
    const RwLegDelays *dl = &st->delays[leg];
    int i;
    for (i = 0; i < RW_N_MUSCLES; i++) {
        /* l_CE positive (the integrator keeps it >= 1e-3 l_opt, the equilibrium > 0) and below the bound
         * no reachable state exceeds; the activation stays in [0, 1] because rw_check_integration keeps the
         * Euler factor dt / tau <= 1 and u, A(0) are in [0.01, 1] */
        const RwMuscleState *ms = &st->muscle[leg][i];
        if (!(ms->l_ce > 0.0)) {
            snprintf(msg, msg_size, "state field muscle.l_ce[%s][%d] = %g is not a positive length",
                     rw_leg_label[leg], i, ms->l_ce);
            return -1;
        }
        if (rw_bad_real(ms->l_ce, 0.0, rw_l_ce_bound(m, i), "muscle.l_ce", leg, i, msg, msg_size)
            || rw_bad_real(ms->activation, 0.0, 1.0, "muscle.activation", leg, i, msg, msg_size)
            || rw_bad_real(st->stimulation[leg][i], 0.0, 1.0, "stimulation", leg, i, msg, msg_size)
            || rw_bad_finite(st->energy[leg][i], "energy", leg, i, msg, msg_size)
            || rw_bad_finite(st->drive[leg][i].activation_rate, "drive.activation_rate", leg, i, msg, msg_size)
            || rw_bad_finite(st->drive[leg][i].maintenance_rate, "drive.maintenance_rate", leg, i, msg, msg_size)
            || rw_bad_line(&dl->basal[i], m->delay_steps[rw_muscle_delay_class[i]], "delays.basal", leg, i, msg,
                           msg_size)) {
            return -1;
        }
    }
    for (i = 0; i < RW_N_INTERNEURONS; i++) {
        if (rw_bad_finite(st->activity[leg][i], "activity", leg, i, msg, msg_size)
            || rw_bad_real(st->alpha[leg][i], 0.0, 1.0, "alpha", leg, i, msg, msg_size)
            || rw_bad_finite(st->x_cpg[leg][i], "x_cpg", leg, i, msg, msg_size)
            || rw_bad_line(&dl->pathway[i], m->delay_steps[rw_pathways[i].delay_class], "delays.pathway", leg, i,
                           msg, msg_size)) {
            return -1;
        }
    }
    for (i = 0; i < RW_N_SENSORS; i++) {
        if (rw_bad_line(&dl->sensor[i], m->delay_steps[rw_sensor_delay_class[i]], "delays.sensor", leg, i, msg,
                        msg_size)) {
            return -1;
        }
    }
    for (i = 0; i < RW_N_OSC; i++) {
        if (rw_bad_real(cs->phase[i], 0.0, 1.0, "cpg.phase", leg, i, msg, msg_size)
            || rw_bad_real(cs->mixed_phase[i], 0.0, 1.0, "cpg.mixed_phase", leg, i, msg, msg_size)
            || rw_bad_real(cs->theta_g[i], 0.0, 1.0, "cpg.theta_g", leg, i, msg, msg_size)
            || rw_bad_real((double)cs->synced[i], 0.0, 1.0, "cpg.synced", leg, i, msg, msg_size)
            || rw_bad_real((double)cs->synced_step[i], 0.0, (double)st->k, "cpg.synced_step", leg, i, msg,
                           msg_size)) {
            return -1;
        }
    }
    for (i = 0; i < RW_N_CPG; i++) {
        if (rw_bad_finite(cs->x[i], "cpg.x", leg, i, msg, msg_size)
            || rw_bad_finite(cs->g[i], "cpg.g", leg, i, msg, msg_size)) {
            return -1;
        }
    }
    if (rw_bad_finite(st->theta_to[leg], "theta_to", leg, 0, msg, msg_size)
        || rw_bad_real((double)st->limbs.state[leg], RW_SW, RW_STEND, "limbs.state", leg, 0, msg, msg_size)
        || rw_bad_real((double)m->out.limb_state[leg], RW_SW, RW_STEND, "out.limb_state", leg, 0, msg, msg_size)
        || rw_bad_real((double)st->limbs.touchdown_step[leg], 0.0, (double)st->k, "limbs.touchdown_step", leg, 0,
                       msg, msg_size)) {
        return -1;
    }
    return 0;
}

int rw_model_validate(const RwModel *m, int initialized, char *msg, size_t msg_size)
{
    int leg;
    if (rw_check_parameters_and_inputs(m, msg, msg_size) != 0) {
        return -1;
    }
    if (!initialized) {
        return 0;
    }
    if (rw_check_integration(m, msg, msg_size) != 0 || rw_check_derived(m, msg, msg_size) != 0
        || rw_model_check_time(m, m->start_time, "state field start_time", msg, msg_size) != 0
        || rw_model_check_time(m, m->st.comm_time, "state field comm_time", msg, msg_size) != 0) {
        return -1;
    }
    if (!(m->st.k >= 0 && (double)m->st.k <= 2.0 * RW_MAX_GRID_INDEX)) {
        snprintf(msg, msg_size, "state field k = %lld (internal steps) is outside [0, 2^41]", m->st.k);
        return -1;
    }
    if (!(fabs(m->st.comm_time - rw_model_time(m)) <= 2.0 * m->par.neural_step)) {
        snprintf(msg, msg_size, "state field comm_time = %.17g s is not within two neural steps of the grid time "
                 "%.17g s", m->st.comm_time, rw_model_time(m));
        return -1;
    }
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        if (rw_check_leg(m, leg, msg, msg_size) != 0) {
            return -1;
        }
    }
    if (rw_check_outputs(m, msg, msg_size) != 0) {
        snprintf(msg + strlen(msg), msg_size - strlen(msg), " (state field)");
        return -1;
    }
    return 0;
}

unsigned long long rw_checksum(const void *data, size_t n)
{
    const unsigned char *p = (const unsigned char *)data;
    unsigned long long h = 0xcbf29ce484222325ULL;
    const unsigned long long prime = 0x100000001b3ULL;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        unsigned long long w;
        memcpy(&w, p + i, sizeof w);
        h = (h ^ w) * prime;
    }
    for (; i < n; i++) {
        h = (h ^ p[i]) * prime;
    }
    return h ^ (h >> 29);
}
