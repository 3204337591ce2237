#include "cpg.h"

#include <math.h>

#include "reflex.h"

const int rw_cpg_interneuron[RW_N_CPG] = {
    RW_IN_SOL_SOL_FORCE, RW_IN_TA_SOL_FORCE, RW_IN_GAS_GAS_FORCE, RW_IN_VAS_VAS_FORCE,
    RW_IN_TA_TA_LENGTH, RW_IN_HF_HF_LENGTH, RW_IN_HF_HAM_LENGTH, RW_IN_HAM_HAM_FORCE,
    RW_IN_GLU_GLU_FORCE, RW_IN_VAS_CONTRA_LOAD, RW_IN_HF_LEAN,
};

/* Tridiagonal solve (Thomas) of sub/diag/super = 1/diag[i]/1 with right-hand side r, into x. */
static void rw_tridiagonal_ones(const double diag[RW_CPG_KNOTS], const double r[RW_CPG_KNOTS], double x[RW_CPG_KNOTS])
{
    double c[RW_CPG_KNOTS];
    double d[RW_CPG_KNOTS];
    int i;
    c[0] = 1.0 / diag[0];
    d[0] = r[0] / diag[0];
    for (i = 1; i < RW_CPG_KNOTS; i++) {
        const double m = diag[i] - c[i - 1];
        c[i] = 1.0 / m;
        d[i] = (r[i] - d[i - 1]) / m;
    }
    x[RW_CPG_KNOTS - 1] = d[RW_CPG_KNOTS - 1];
    for (i = RW_CPG_KNOTS - 2; i >= 0; i--) {
        x[i] = d[i] - c[i] * x[i + 1];
    }
}

/* Second derivatives of the periodic interpolating cubic spline with knot spacing h = 1/K:
 * m[k-1] + 4 m[k] + m[k+1] = 6 (y[k+1] - 2 y[k] + y[k-1]) / h^2 (indices mod K). The cyclic system
 * A = T + u v^T is solved with the Sherman-Morrison formula: T is A without its two corner entries and
 * with the first and last diagonal entries corrected (shift g = -4), u = (g, 0, .., 0, 1),
 * v = (1, 0, .., 0, 1/g); then m = y1 - (v.y1) / (1 + v.z) z with T y1 = rhs, T z = u. */
void rw_cpg_spline_prepare(const double knots[RW_CPG_KNOTS], RwCpgSpline *s)
{
    enum { K = RW_CPG_KNOTS };
    const double h = 1.0 / (double)K;
    const double g = -4.0;
    double diag[RW_CPG_KNOTS], rhs[RW_CPG_KNOTS], u[RW_CPG_KNOTS], y1[RW_CPG_KNOTS], z[RW_CPG_KNOTS];
    double factor;
    int k;
    for (k = 0; k < K; k++) {
        s->y[k] = knots[k];
        diag[k] = 4.0;
        u[k] = 0.0;
    }
    for (k = 0; k < K; k++) {
        rhs[k] = 6.0 * (s->y[(k + 1) % K] - 2.0 * s->y[k] + s->y[(k + K - 1) % K]) / (h * h);
    }
    diag[0] -= g;
    diag[K - 1] -= 1.0 / g;
    u[0] = g;
    u[K - 1] = 1.0;
    rw_tridiagonal_ones(diag, rhs, y1);
    rw_tridiagonal_ones(diag, u, z);
    factor = (y1[0] + y1[K - 1] / g) / (1.0 + z[0] + z[K - 1] / g);
    for (k = 0; k < K; k++) {
        s->m[k] = y1[k] - factor * z[k];
    }
}

void rw_cpg_spline_eval(const RwCpgSpline *s, double theta, double *g, double *dg)
{
    enum { K = RW_CPG_KNOTS };
    const double h = 1.0 / (double)K;
    double pos = theta * (double)K;
    int j;
    double u, v;
    int j1;
    if (!(pos >= 0.0)) {
        pos = 0.0;
    }
    j = (int)floor(pos);
    if (j > K - 1) {
        j = K - 1;
    }
    u = pos - (double)j;
    v = 1.0 - u;
    j1 = (j + 1) % K;
    *g = v * s->y[j] + u * s->y[j1] + h * h / 6.0 * ((v * v * v - v) * s->m[j] + (u * u * u - u) * s->m[j1]);
    *dg = (s->y[j1] - s->y[j]) / h + h / 6.0 * (-(3.0 * v * v - 1.0) * s->m[j] + (3.0 * u * u - 1.0) * s->m[j1]);
}

/* Eq. 14 at constant omega: theta = omega t_i until t_i = p / omega, then
 * c(t_i) = omega exp(-(omega t_i - p) / (1 - p)) (the paper's 10 omega exp(-10 omega t_i - ln 10 + 9)
 * for p = 0.9), which is d theta / dt = omega (1 - theta) / (1 - p) as a function of the phase. */
double rw_cpg_phase_advance(double theta, double omega, double p, double dt)
{
    double rest = dt;
    if (theta < p) {
        const double to_onset = (p - theta) / omega;
        if (to_onset >= rest) {
            return theta + omega * rest;
        }
        rest -= to_onset;
        theta = p;
    }
    return 1.0 - (1.0 - theta) * exp(-omega * rest / (1.0 - p));
}

int rw_cpg_oscillator_of(int c)
{
    return rw_pathways[rw_cpg_interneuron[c]].gate == RW_GATE_SWING ? RW_OSC_TAKEOFF : RW_OSC_TOUCHDOWN;
}

void rw_cpg_leg_init(RwCpgLegState *st, const RwCpgSpline splines[RW_N_CPG])
{
    int c;
    for (c = 0; c < RW_N_OSC; c++) {
        st->phase[c] = 0.0;
        st->synced[c] = 0;
        st->synced_step[c] = 0;
        st->theta_g[c] = 0.0;
    }
    for (c = 0; c < RW_N_CPG; c++) {
        double dg;
        rw_cpg_spline_eval(&splines[c], 0.0, &st->x[c], &dg);
        st->g[c] = st->x[c];
    }
}

static void rw_cpg_sync_one(RwCpgLegState *st, int o, int engaged, long long k)
{
    st->phase[o] = 0.0;
    if (engaged && !st->synced[o]) {
        st->synced[o] = 1;
        st->synced_step[o] = k;
    }
}

void rw_cpg_leg_sync(RwCpgLegState *st, int touched_down, int took_off, int engaged, long long k)
{
    if (touched_down) {
        rw_cpg_sync_one(st, RW_OSC_TOUCHDOWN, engaged, k);
    }
    if (took_off) {
        rw_cpg_sync_one(st, RW_OSC_TAKEOFF, engaged, k);
    }
}

double rw_cpg_engaged_alpha(double alpha, double ramp, double since)
{
    const double fraction = ramp > 0.0 ? since / ramp : 1.0;
    return fraction >= 1.0 ? alpha : 1.0 - (1.0 - alpha) * fraction;
}

void rw_cpg_leg_advance(RwCpgLegState *st, const RwCpgSpline splines[RW_N_CPG],
                        const RwCpgPathwayParams pathway[RW_N_CPG], double omega, double p, double dt,
                        double decay)
{
    double before[RW_N_OSC];
    int moved[RW_N_OSC]; /* the phase is not where g was last evaluated (a synchronisation event) */
    int c;
    for (c = 0; c < RW_N_OSC; c++) {
        before[c] = st->phase[c];
        moved[c] = st->phase[c] != st->theta_g[c];
        st->phase[c] = rw_cpg_phase_advance(st->phase[c], omega, p, dt);
        st->theta_g[c] = st->phase[c];
    }
    for (c = 0; c < RW_N_CPG; c++) {
        int o;
        double g0, g1, dg;
        if (pathway[c].type != RW_CPG_OSC) {
            continue;
        }
        o = rw_cpg_oscillator_of(c);
        /* g at the start of the step: the last step's end value (same phase, same spline) unless
         * the phase was reset, which saves one spline evaluation per step */
        g0 = st->g[c];
        if (moved[o]) {
            rw_cpg_spline_eval(&splines[c], before[o], &g0, &dg);
        }
        rw_cpg_spline_eval(&splines[c], st->phase[o], &g1, &dg);
        st->x[c] = g1 + (st->x[c] - g0) * decay; /* eq. 12: d(x - g)/dt = -gamma (x - g) */
        st->g[c] = g1;
    }
}

double rw_cpg_predictor(const RwCpgPathwayParams *pp, double x, double mu)
{
    switch (pp->type) {
    case RW_CPG_OSC:
        return mu * x;
    case RW_CPG_CST:
        return mu * pp->mean;
    default:
        return 0.0;
    }
}
