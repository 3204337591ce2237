/* Controller model: one neural update per internal step, muscle sub-steps in between. */
#include "model.h"

#include <math.h>
#include <stdio.h>

/* Relative tolerance for "is a whole number of steps" checks (double rounding of decimal
 * inputs such as 0.0025 / 0.0005 is far below this). */
#define RW_WHOLE_TOLERANCE 1e-9

static const char *const rw_delay_names[RW_N_DELAY_CLASSES] = {"delay.short", "delay.medium", "delay.long"};
static const char *const rw_muscle_names[RW_N_MUSCLES] = {"GLU", "HF", "HAM", "VAS", "GAS", "SOL", "TA"};
static const char *const rw_leg_names[RW_N_LEGS] = {"left", "right"};

static long long rw_whole(double x)
{
    const double n = floor(x + 0.5);
    if (!(n >= 1.0) || fabs(x - n) > RW_WHOLE_TOLERANCE * n) {
        return -1;
    }
    return (long long)n;
}


int rw_model_check(const RwModel *m, char *msg, size_t msg_size)
{
    const double per_step = m->par.neural_step * (double)m->par.substeps / RW_SUBSTEP_BASE;
    int d;
    if (rw_whole(per_step) < 0) {
        snprintf(msg, msg_size,
                 "muscle.substeps = %d (per 1 ms) and delay.neural_step = %g s give %g muscle sub-steps per "
                 "neural step; a whole number >= 1 is required",
                 m->par.substeps, m->par.neural_step, per_step);
        return -1;
    }
    for (d = 0; d < RW_N_DELAY_CLASSES; d++) {
        const double steps = m->par.delay[d] / m->par.neural_step;
        const double n = floor(steps + 0.5);
        if (fabs(steps - n) > RW_WHOLE_TOLERANCE * (n > 1.0 ? n : 1.0)) {
            snprintf(msg, msg_size,
                     "%s = %g s is not a whole number of internal neural steps (delay.neural_step = %g s)",
                     rw_delay_names[d], m->par.delay[d], m->par.neural_step);
            return -1;
        }
        if (n >= RW_DELAY_CAPACITY) {
            snprintf(msg, msg_size, "%s = %g s needs %g neural steps; at most %d are supported",
                     rw_delay_names[d], m->par.delay[d], n, RW_DELAY_CAPACITY - 1);
            return -1;
        }
    }
    return 0;
}

double rw_model_time(const RwModel *m)
{
    return m->start_time + (double)m->st.k * m->par.neural_step;
}

int rw_model_check_time(const RwModel *m, double t, const char *what, char *msg, size_t msg_size)
{
    if (!isfinite(t) || !(fabs(t) / m->par.neural_step <= RW_MAX_GRID_INDEX)) {
        snprintf(msg, msg_size, "%s = %.17g s is outside the supported time range [-%g, %g] s (2^40 neural steps "
                 "of %g s)", what, t, RW_MAX_GRID_INDEX * m->par.neural_step, RW_MAX_GRID_INDEX * m->par.neural_step,
                 m->par.neural_step);
        return -1;
    }
    return 0;
}

long long rw_model_grid_index(const RwModel *m, double t)
{
    const double x = (t - m->start_time) / m->par.neural_step;
    double tolerance = RW_GRID_TOLERANCE * (x > 1.0 ? x : 1.0);
    if (tolerance > RW_GRID_TOLERANCE_MAX) {
        tolerance = RW_GRID_TOLERANCE_MAX;
    }
    return (long long)floor(x + tolerance);
}

int rw_model_do_step(RwModel *m, double point, double h, int stop_defined, double stop_time, char *msg,
                     size_t msg_size)
{
    const double expected = m->st.comm_time;
    double tolerance = RW_POINT_TOLERANCE * (1.0 + fabs(expected));
    double end;
    long long target;
    if (tolerance > RW_POINT_TOLERANCE_MAX * m->par.neural_step) {
        tolerance = RW_POINT_TOLERANCE_MAX * m->par.neural_step;
    }
    if (!(fabs(point - expected) <= tolerance)) {
        snprintf(msg, msg_size, "currentCommunicationPoint = %.17g, expected %.17g (the end of the previous step, "
                 "tolerance %g s)", point, expected, tolerance);
        return -1;
    }
    if (!(h > 0.0) || !isfinite(h)) {
        snprintf(msg, msg_size, "communicationStepSize = %g must be positive and finite", h);
        return -1;
    }
    end = point + h;
    if (rw_model_check_time(m, end, "currentCommunicationPoint + communicationStepSize", msg, msg_size) != 0) {
        return -1;
    }
    if (stop_defined && end > stop_time + tolerance) {
        snprintf(msg, msg_size, "step to %.17g passes stopTime = %.17g", end, stop_time);
        return -1;
    }
    target = rw_model_grid_index(m, end);
    if (target - m->st.k > RW_MAX_STEPS_PER_CALL) {
        snprintf(msg, msg_size, "communicationStepSize = %g s spans %lld neural steps of %g s; at most %lld per "
                 "step are allowed (split the step)", h, target - m->st.k, m->par.neural_step,
                 RW_MAX_STEPS_PER_CALL);
        return -1;
    }
    if (target > m->st.k) {
        rw_model_step(m, target - m->st.k);
    }
    m->st.comm_time = end;
    return 0;
}

static void rw_leg_mtu_lengths(const RwModel *m, int leg, double l_mtu[RW_N_MUSCLES])
{
    double l_rest[RW_N_MUSCLES];
    int i;
    for (i = 0; i < RW_N_MUSCLES; i++) {
        l_rest[i] = m->par.muscle[i].l_slack + m->par.muscle[i].l_opt;
    }
    rw_mtu_lengths(m->par.pair, l_rest, m->in.angle[leg], l_mtu);
}

/* Tendon forces and CE lengths of one leg at the current state. */
static void rw_leg_forces(const RwModel *m, int leg, const double l_mtu[RW_N_MUSCLES],
                          double force[RW_N_MUSCLES], double l_ce[RW_N_MUSCLES])
{
    int i;
    for (i = 0; i < RW_N_MUSCLES; i++) {
        l_ce[i] = m->st.muscle[leg][i].l_ce;
        force[i] = rw_muscle_tendon_force(&m->par.shape, &m->par.muscle[i], l_mtu[i] - l_ce[i]);
    }
}

static void rw_leg_sensors(const RwModel *m, int leg, const double l_mtu[RW_N_MUSCLES], double sensor[RW_N_SENSORS])
{
    double force[RW_N_MUSCLES];
    double l_ce[RW_N_MUSCLES];
    rw_leg_forces(m, leg, l_mtu, force, l_ce);
    rw_sensors(&m->par.reflex, m->par.muscle, force, l_ce, m->in.ground_force[leg], m->in.ground_force[1 - leg],
               m->in.pitch, m->in.pitch_rate, m->in.angle[leg][RW_KNEE], m->in.angular_velocity[leg][RW_KNEE],
               sensor);
}

/* Supraspinal signals in use (section 2.7): an input of 0 means "not driven", the start parameter holds. */
static double rw_cpg_omega(const RwModel *m)
{
    return m->in.supraspinal_frequency > 0.0 ? m->in.supraspinal_frequency : m->par.cpg.frequency_start;
}

static double rw_cpg_mu(const RwModel *m)
{
    return m->in.supraspinal_amplitude > 0.0 ? m->in.supraspinal_amplitude : m->par.cpg.amplitude_start;
}

/* X_in,cpg and alpha of every interneuron of a leg for eq. 9. A pathway without CPG, or whose
 * oscillator has not yet seen its first synchronisation event since cpg.engage_time, is pure feedback
 * (alpha = 1): the CPGs take over from a settled gait, not from the start-up transient. */
static void rw_cpg_mixing(RwModel *m, int leg)
{
    const double mu = rw_cpg_mu(m);
    RwCpgLegState *cs = &m->st.cpg[leg];
    int c;
    for (c = 0; c < RW_N_OSC; c++) {
        cs->mixed_phase[c] = cs->phase[c];
    }
    for (c = 0; c < RW_N_CPG; c++) {
        const RwCpgPathwayParams *pp = &m->par.cpg.pathway[c];
        const int i = rw_cpg_interneuron[c];
        const int o = rw_cpg_oscillator_of(c);
        const int active = pp->type != RW_CPG_NONE && cs->synced[o];
        m->st.x_cpg[leg][i] = rw_cpg_predictor(pp, cs->x[c], mu);
        m->st.alpha[leg][i] = active ? rw_cpg_engaged_alpha(pp->alpha, m->par.cpg.engage_ramp,
                                                           (double)(m->st.k - cs->synced_step[o]) * m->par.neural_step)
                                     : 1.0;
    }
}

/* Time since the leg's last touchdown [s] (the loading response, reflex.h). */
static double rw_since_touchdown(const RwModel *m, int leg)
{
    return (double)(m->st.k - m->st.limbs.touchdown_step[leg]) * m->par.neural_step;
}

/* One neural update at internal step k: state machine, sensor delays, interneurons,
 * motoneurons (eq. 9), motoneuron delays, stimulation. */
static void rw_neural_update(RwModel *m, double l_mtu[RW_N_LEGS][RW_N_MUSCLES])
{
    const long long k = m->st.k;
    const double omega = rw_cpg_omega(m);
    int took_off[RW_N_LEGS];
    int was_swing[RW_N_LEGS];
    int leg;
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        was_swing[leg] = m->st.limbs.state[leg] == RW_SW;
    }
    rw_limb_states_update(&m->st.limbs, k, m->in.ground_force, m->par.reflex.stance_threshold, took_off);
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        RwLegDelays *dl = &m->st.delays[leg];
        const int limb_state = m->st.limbs.state[leg];
        double raw[RW_N_SENSORS];
        double sensor[RW_N_SENSORS];
        double drive[RW_N_MUSCLES];
        const double since_touchdown = rw_since_touchdown(m, leg);
        int i;
        rw_leg_sensors(m, leg, l_mtu[leg], raw);
        for (i = 0; i < RW_N_SENSORS; i++) {
            sensor[i] = rw_delay_push(&dl->sensor[i], k, raw[i]);
        }
        if (took_off[leg]) {
            m->st.theta_to[leg] = sensor[RW_SEN_PITCH];
        }
        rw_interneurons(&m->par.reflex, sensor, m->st.theta_to[leg], m->st.activity[leg]);
        rw_cpg_leg_sync(&m->st.cpg[leg], was_swing[leg] && limb_state != RW_SW, took_off[leg],
                        rw_model_time(m) >= m->par.cpg.engage_time, k);
        rw_cpg_mixing(m, leg);
        rw_cpg_leg_advance(&m->st.cpg[leg], m->cpg_spline, m->par.cpg.pathway, omega, m->par.cpg.slowdown_onset,
                           m->par.neural_step, m->cpg_decay);
        for (i = 0; i < RW_N_MUSCLES; i++) {
            drive[i] = rw_delay_push(&dl->basal[i], k, rw_basal(&m->par.reflex, i, limb_state)
                                     + rw_loading_drive(&m->par.reflex, i, limb_state, since_touchdown));
        }
        for (i = 0; i < RW_N_INTERNEURONS; i++) {
            const double term = rw_motoneuron_term(i, limb_state, m->st.activity[leg][i], m->st.alpha[leg][i],
                                                   m->st.x_cpg[leg][i]);
            drive[rw_pathways[i].muscle] += rw_delay_push(&dl->pathway[i], k, term);
        }
        for (i = 0; i < RW_N_MUSCLES; i++) {
            const double u = rw_clamp_stimulation(drive[i]);
            /* the heat rates are a function of u alone (their parameters are fixed): recomputed only
             * when u changed, which saves the sin/cos of every muscle held at the clamp's bound */
            if (u != m->st.stimulation[leg][i]) {
                rw_energy_drive(&m->par.energy, &m->par.muscle[i], m->mass[i], u, &m->st.drive[leg][i]);
            }
            m->st.stimulation[leg][i] = u;
        }
    }
}

/* Muscle sub-steps over one neural step with the stimulation held. The sub-step loop is outside the
 * muscle loop: each muscle's Euler chain (l_CE -> exp -> divisions -> l_CE) is latency-bound, and the
 * 14 independent chains side by side let the CPU overlap them. Every muscle still sees exactly the
 * same operations in the same order as with one muscle at a time. */
static void rw_muscle_substeps(RwModel *m, double l_mtu[RW_N_LEGS][RW_N_MUSCLES])
{
    const int n = m->substeps_per_neural_step;
    const double dt = m->muscle_dt;
    const double dt_over_tau = m->muscle_dt / m->par.tau_activation;
    double energy[RW_N_LEGS][RW_N_MUSCLES] = {{0.0}};
    int leg;
    int i;
    int j;
    for (j = 0; j < n; j++) {
        for (leg = 0; leg < RW_N_LEGS; leg++) {
            for (i = 0; i < RW_N_MUSCLES; i++) {
                const RwMuscleParams *p = &m->par.muscle[i];
                RwMuscleState *s = &m->st.muscle[leg][i];
                RwMuscleEval e;
                rw_muscle_evaluate(&m->par.shape, p, l_mtu[leg][i], s, &e);
                energy[leg][i] += rw_metabolic_power(&m->par.energy, p, &m->st.drive[leg][i], s, &e) * dt;
                rw_muscle_advance(p, dt_over_tau, m->st.stimulation[leg][i], dt, &e, s);
            }
        }
    }
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        for (i = 0; i < RW_N_MUSCLES; i++) {
            m->st.energy[leg][i] += energy[leg][i];
        }
    }
}

/* Outputs at the current time; power per muscle = energy over the last communication step / h,
 * or the instantaneous power when h = 0 (initialisation). */
static void rw_update_outputs(RwModel *m, double l_mtu[RW_N_LEGS][RW_N_MUSCLES],
                              double energy_before[RW_N_LEGS][RW_N_MUSCLES], double h)
{
    double total_power = 0.0;
    double total_energy = 0.0;
    int leg;
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        double force[RW_N_MUSCLES];
        double l_ce[RW_N_MUSCLES];
        int i;
        rw_leg_forces(m, leg, l_mtu[leg], force, l_ce);
        rw_joint_torques(m->par.pair, m->in.angle[leg], force, m->out.torque[leg]);
        for (i = 0; i < RW_N_MUSCLES; i++) {
            double power;
            if (h > 0.0) {
                power = (m->st.energy[leg][i] - energy_before[leg][i]) / h;
            } else {
                RwMuscleEval e;
                rw_muscle_evaluate(&m->par.shape, &m->par.muscle[i], l_mtu[leg][i], &m->st.muscle[leg][i], &e);
                power = rw_metabolic_power(&m->par.energy, &m->par.muscle[i], &m->st.drive[leg][i],
                                           &m->st.muscle[leg][i], &e);
            }
            m->out.stimulation[leg][i] = m->st.stimulation[leg][i];
            m->out.activation[leg][i] = m->st.muscle[leg][i].activation;
            m->out.force[leg][i] = force[i];
            m->out.fiber_length[leg][i] = l_ce[i];
            m->out.metabolic_power[leg][i] = power;
            total_power += power;
            total_energy += m->st.energy[leg][i];
        }
        for (i = 0; i < RW_N_INTERNEURONS; i++) {
            m->out.interneuron[leg][i] = m->st.activity[leg][i];
        }
        m->out.limb_state[leg] = m->st.limbs.state[leg];
        for (i = 0; i < RW_N_CPG; i++) {
            m->out.cpg[leg][i] = m->st.x_cpg[leg][rw_cpg_interneuron[i]];
        }
        for (i = 0; i < RW_N_OSC; i++) {
            m->out.cpg_phase[leg][i] = m->st.cpg[leg].mixed_phase[i];
        }
    }
    m->out.omega = rw_cpg_omega(m);
    m->out.mu = rw_cpg_mu(m);
    m->out.metabolic_power_total = total_power;
    m->out.metabolic_energy = total_energy;
}

void rw_model_derive(RwModel *m)
{
    int i;
    rw_muscle_shape_prepare(&m->par.shape);
    for (i = 0; i < RW_N_MUSCLES; i++) {
        rw_muscle_prepare(&m->par.muscle[i]);
    }
    for (i = 0; i < RW_N_PAIRS; i++) {
        rw_pair_prepare(&m->par.pair[i]);
    }
    m->substeps_per_neural_step = (int)rw_whole(m->par.neural_step * (double)m->par.substeps / RW_SUBSTEP_BASE);
    m->muscle_dt = m->par.neural_step / (double)m->substeps_per_neural_step;
    for (i = 0; i < RW_N_DELAY_CLASSES; i++) {
        m->delay_steps[i] = (int)floor(m->par.delay[i] / m->par.neural_step + 0.5);
    }
    for (i = 0; i < RW_N_MUSCLES; i++) {
        double rho = 1.0;
        int k;
        for (k = 0; k < RW_N_PAIRS; k++) { /* first pair of the muscle, as in libnmm */
            if (rw_pair_anatomy[k].muscle == i) {
                rho = m->par.pair[k].rho;
                break;
            }
        }
        m->mass[i] = rw_muscle_mass(&m->par.energy, &m->par.muscle[i], rho);
    }
    for (i = 0; i < RW_N_CPG; i++) {
        rw_cpg_spline_prepare(m->par.cpg.pathway[i].shape, &m->cpg_spline[i]);
    }
    m->cpg_decay = exp(-m->par.cpg.gamma * m->par.neural_step);
}

int rw_model_initialize(RwModel *m, double start_time, char *msg, size_t msg_size)
{
    double l_mtu[RW_N_LEGS][RW_N_MUSCLES];
    int leg;
    int i;
    if (rw_model_check(m, msg, msg_size) != 0) {
        return -1;
    }
    if (rw_model_check_time(m, start_time, "startTime", msg, msg_size) != 0) {
        return -1;
    }
    m->start_time = start_time;
    rw_model_derive(m);
    m->st.k = 0;
    m->st.comm_time = start_time;
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        rw_leg_mtu_lengths(m, leg, l_mtu[leg]);
        for (i = 0; i < RW_N_MUSCLES; i++) {
            RwMuscleState *s = &m->st.muscle[leg][i];
            s->activation = m->par.initial_activation;
            if (rw_muscle_equilibrium(&m->par.shape, &m->par.muscle[i], l_mtu[leg][i], s->activation, &s->l_ce) != 0) {
                snprintf(msg, msg_size, "no static equilibrium for %s.%s: MTU length %g m from the initial joint angles",
                         rw_leg_names[leg], rw_muscle_names[i], l_mtu[leg][i]);
                return -1;
            }
            m->st.energy[leg][i] = 0.0;
        }
    }
    rw_limb_states_init(&m->st.limbs, m->in.ground_force, m->par.reflex.stance_threshold);
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        RwLegDelays *dl = &m->st.delays[leg];
        const int limb_state = m->st.limbs.state[leg];
        double sensor[RW_N_SENSORS];
        double drive[RW_N_MUSCLES];
        rw_leg_sensors(m, leg, l_mtu[leg], sensor);
        for (i = 0; i < RW_N_SENSORS; i++) {
            rw_delay_reset(&dl->sensor[i], m->delay_steps[rw_sensor_delay_class[i]], sensor[i]);
        }
        m->st.theta_to[leg] = sensor[RW_SEN_PITCH];
        rw_interneurons(&m->par.reflex, sensor, m->st.theta_to[leg], m->st.activity[leg]);
        for (i = 0; i < RW_N_INTERNEURONS; i++) {
            m->st.alpha[leg][i] = 1.0;
            m->st.x_cpg[leg][i] = 0.0;
        }
        rw_cpg_leg_init(&m->st.cpg[leg], m->cpg_spline);
        rw_cpg_mixing(m, leg);
        for (i = 0; i < RW_N_MUSCLES; i++) {
            drive[i] = rw_basal(&m->par.reflex, i, limb_state)
                       + rw_loading_drive(&m->par.reflex, i, limb_state, rw_since_touchdown(m, leg));
            rw_delay_reset(&dl->basal[i], m->delay_steps[rw_muscle_delay_class[i]], drive[i]);
        }
        for (i = 0; i < RW_N_INTERNEURONS; i++) {
            const double term = rw_motoneuron_term(i, limb_state, m->st.activity[leg][i], m->st.alpha[leg][i],
                                                   m->st.x_cpg[leg][i]);
            rw_delay_reset(&dl->pathway[i], m->delay_steps[rw_pathways[i].delay_class], term);
            drive[rw_pathways[i].muscle] += term;
        }
        for (i = 0; i < RW_N_MUSCLES; i++) {
            m->st.stimulation[leg][i] = rw_clamp_stimulation(drive[i]);
            rw_energy_drive(&m->par.energy, &m->par.muscle[i], m->mass[i], m->st.stimulation[leg][i],
                            &m->st.drive[leg][i]);
        }
    }
    rw_update_outputs(m, l_mtu, m->st.energy, 0.0);
    return 0;
}

void rw_model_step(RwModel *m, long long n_neural_steps)
{
    double l_mtu[RW_N_LEGS][RW_N_MUSCLES];
    double energy_before[RW_N_LEGS][RW_N_MUSCLES];
    long long n;
    int leg;
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        int i;
        rw_leg_mtu_lengths(m, leg, l_mtu[leg]);
        for (i = 0; i < RW_N_MUSCLES; i++) {
            energy_before[leg][i] = m->st.energy[leg][i];
        }
    }
    for (n = 0; n < n_neural_steps; n++) {
        rw_neural_update(m, l_mtu);
        rw_muscle_substeps(m, l_mtu);
        m->st.k++;
    }
    rw_update_outputs(m, l_mtu, energy_before, (double)n_neural_steps * m->par.neural_step);
}
