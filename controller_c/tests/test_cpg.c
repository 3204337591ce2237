/* C unit tests of the 3FBL CPG core (cpg.c): spline, phase slow-down, reset, convergence.
 * Prints one line per check and returns the number of failures. */
#include <math.h>
#include <stdio.h>

#include "cpg.h"

static int failures = 0;
static const double two_pi = 6.283185307179586;

static void check(int ok, const char *name, double got, double expected)
{
    printf("%s %s: got %.17g expected %.17g\n", ok ? "PASS" : "FAIL", name, got, expected);
    if (!ok) {
        failures++;
    }
}

static double shape_fn(double theta)
{
    return 0.5 + 0.3 * sin(two_pi * theta) + 0.1 * cos(2.0 * two_pi * theta);
}

static void sample_shape(double knots[RW_CPG_KNOTS])
{
    int k;
    for (k = 0; k < RW_CPG_KNOTS; k++) {
        knots[k] = shape_fn((double)k / RW_CPG_KNOTS);
    }
}

static void test_spline(void)
{
    double knots[RW_CPG_KNOTS];
    RwCpgSpline s;
    double worst = 0.0, worst_knot = 0.0, worst_slope = 0.0;
    double g0, d0, g1, d1;
    int i;
    sample_shape(knots);
    rw_cpg_spline_prepare(knots, &s);
    for (i = 0; i < RW_CPG_KNOTS; i++) {
        double g, dg;
        rw_cpg_spline_eval(&s, (double)i / RW_CPG_KNOTS, &g, &dg);
        worst_knot = fmax(worst_knot, fabs(g - knots[i]));
    }
    /* interpolation error of a cubic spline ~ (5/384) h^4 max|g''''|: about 1e-5 for this shape */
    for (i = 0; i <= 1000; i++) {
        const double th = i / 1000.0;
        double g, dg;
        const double slope = two_pi * (0.3 * cos(two_pi * th) - 0.2 * sin(2.0 * two_pi * th));
        rw_cpg_spline_eval(&s, th, &g, &dg);
        worst = fmax(worst, fabs(g - shape_fn(th)));
        worst_slope = fmax(worst_slope, fabs(dg - slope));
    }
    check(worst_knot < 1e-12, "spline passes through its knots", worst_knot, 0.0);
    check(worst < 1e-4, "spline reproduces a smooth periodic shape", worst, 0.0);
    check(worst_slope < 1e-2, "spline slope reproduces the shape's derivative", worst_slope, 0.0);
    rw_cpg_spline_eval(&s, 0.0, &g0, &d0);
    rw_cpg_spline_eval(&s, 1.0, &g1, &d1);
    check(fabs(g0 - g1) < 1e-12 && fabs(d0 - d1) < 1e-9, "spline is periodic (C1 at theta = 0 and 1)", g1, g0);
}

static void test_slowdown(void)
{
    /* omega = 1 Hz, p = 0.9, no synchronisation event for 5 periods */
    const double dt = 0.0005, omega = 1.0, p = 0.9;
    double theta = 0.0, max_theta = 0.0;
    double at_onset = 0.0, at_period = 0.0;
    int k;
    for (k = 1; k <= 10000; k++) {
        theta = rw_cpg_phase_advance(theta, omega, p, dt);
        max_theta = fmax(max_theta, theta);
        if (k == 1800) {
            at_onset = theta; /* t = 0.9 s */
        }
        if (k == 2000) {
            at_period = theta; /* t = 1 s */
        }
    }
    check(max_theta <= 1.0, "slow-down keeps theta <= 1 over 5 periods without event", max_theta, 1.0);
    check(fabs(at_onset - 0.9) < 1e-12, "theta = omega t before the onset p / omega", at_onset, 0.9);
    /* paper's c(t) = 10 omega exp(-10 omega t - ln 10 + 9): theta(1/omega) = 0.9 + 0.1 (1 - e^-1) */
    check(fabs(at_period - (0.9 + 0.1 * (1.0 - exp(-1.0)))) < 1e-12, "theta(1/omega) follows the paper's c(t)",
          at_period, 0.9 + 0.1 * (1.0 - exp(-1.0)));
    /* large omega over one big step still stays below 1 */
    theta = rw_cpg_phase_advance(0.0, 10.0, p, 1.0);
    check(theta <= 1.0, "one long step at omega = 10 Hz stays <= 1", theta, 1.0);
}

static void make_splines(RwCpgSpline splines[RW_N_CPG])
{
    double knots[RW_CPG_KNOTS];
    int c;
    sample_shape(knots);
    for (c = 0; c < RW_N_CPG; c++) {
        rw_cpg_spline_prepare(knots, &splines[c]);
    }
}

static void all_osc(RwCpgPathwayParams pathway[RW_N_CPG])
{
    int c;
    for (c = 0; c < RW_N_CPG; c++) {
        pathway[c].type = RW_CPG_OSC;
        pathway[c].alpha = 1.0;
        pathway[c].mean = 0.0;
    }
}

static void test_reset_and_convergence(void)
{
    static RwCpgSpline splines[RW_N_CPG];
    static RwCpgPathwayParams pathway[RW_N_CPG];
    RwCpgLegState st;
    const double dt = 0.0005, omega = 1.0, p = 0.9;
    const double decay = exp(-100.0 * dt);
    double err_late = 0.0, err_start;
    double g, dg;
    int k;
    make_splines(splines);
    all_osc(pathway);
    rw_cpg_leg_init(&st, splines);
    check(st.phase[RW_OSC_TOUCHDOWN] == 0.0 && !st.synced[RW_OSC_TOUCHDOWN], "oscillators start at phase 0, unsynced",
          st.phase[RW_OSC_TOUCHDOWN], 0.0);
    /* perturb the output far from the shape and let it converge (gamma = 100: e^-100t) */
    st.x[RW_CPG_SOL_SOL_FORCE] = 5.0;
    rw_cpg_spline_eval(&splines[RW_CPG_SOL_SOL_FORCE], 0.0, &g, &dg);
    err_start = fabs(st.x[RW_CPG_SOL_SOL_FORCE] - g);
    for (k = 1; k <= 1200; k++) { /* 0.6 s */
        rw_cpg_leg_advance(&st, splines, pathway, omega, p, dt, decay);
        if (k > 200) { /* after 0.1 s the error is below e^-10 of the start */
            rw_cpg_spline_eval(&splines[RW_CPG_SOL_SOL_FORCE], st.phase[RW_OSC_TOUCHDOWN], &g, &dg);
            err_late = fmax(err_late, fabs(st.x[RW_CPG_SOL_SOL_FORCE] - g));
        }
    }
    check(err_late < err_start * exp(-10.0) * 1.0001, "oscillator converges to its shape at rate gamma", err_late,
          err_start * exp(-10.0));
    /* on the limit cycle x follows g(theta) to round-off */
    check(err_late < 1e-3, "oscillator output on its shape after 0.1 s", err_late, 0.0);
    /* take-off event resets only the take-off oscillator */
    {
        const double td = st.phase[RW_OSC_TOUCHDOWN];
        rw_cpg_leg_sync(&st, 0, 1, 1, 7);
        check(st.phase[RW_OSC_TAKEOFF] == 0.0 && st.synced[RW_OSC_TAKEOFF] && st.phase[RW_OSC_TOUCHDOWN] == td,
              "take-off resets the take-off oscillator only", st.phase[RW_OSC_TOUCHDOWN], td);
        rw_cpg_leg_sync(&st, 1, 0, 1, 9);
        check(st.phase[RW_OSC_TOUCHDOWN] == 0.0 && st.synced[RW_OSC_TOUCHDOWN], "touchdown resets its oscillator",
              st.phase[RW_OSC_TOUCHDOWN], 0.0);
        /* the step of the first synchronisation is kept (cpg.engage_ramp counts from it), later ones do not move it */
        rw_cpg_leg_sync(&st, 1, 1, 1, 20);
        check(st.synced_step[RW_OSC_TAKEOFF] == 7 && st.synced_step[RW_OSC_TOUCHDOWN] == 9,
              "the first synchronisation step is kept", (double)st.synced_step[RW_OSC_TAKEOFF], 7.0);
    }
    /* cpg.engage_ramp: the CPG share 1 - alpha phased in linearly, then exactly alpha; no ramp: alpha at once */
    check(rw_cpg_engaged_alpha(0.3, 0.0, 0.0) == 0.3, "no ramp: alpha from the first synchronisation",
          rw_cpg_engaged_alpha(0.3, 0.0, 0.0), 0.3);
    check(rw_cpg_engaged_alpha(0.3, 2.0, 0.0) == 1.0, "ramp start: pure feedback", rw_cpg_engaged_alpha(0.3, 2.0, 0.0),
          1.0);
    check(fabs(rw_cpg_engaged_alpha(0.3, 2.0, 0.5) - 0.825) < 1e-15, "a quarter of the ramp: a quarter of the share",
          rw_cpg_engaged_alpha(0.3, 2.0, 0.5), 0.825);
    {
        const double after = rw_cpg_engaged_alpha(0.3, 2.0, 2.0);
        check(after == 0.3 && rw_cpg_engaged_alpha(0.3, 2.0, 50.0) == 0.3, "after the ramp: exactly alpha", after, 0.3);
    }
    check(rw_cpg_oscillator_of(RW_CPG_HAM_HAM_FORCE) == RW_OSC_TAKEOFF
              && rw_cpg_oscillator_of(RW_CPG_HF_LEAN) == RW_OSC_TAKEOFF
              && rw_cpg_oscillator_of(RW_CPG_SOL_SOL_FORCE) == RW_OSC_TOUCHDOWN
              && rw_cpg_oscillator_of(RW_CPG_TA_TA_LENGTH) == RW_OSC_TOUCHDOWN
              && rw_cpg_oscillator_of(RW_CPG_VAS_CONTRA_LOAD) == RW_OSC_TOUCHDOWN,
          "swing pathways use the take-off oscillator, the others the touchdown one", 0.0, 0.0);
}

/* The advance reuses g at the start of a step from the previous step and skips pathways that are not
 * osc; both must leave the osc outputs bitwise equal to the plain formula with two fresh spline
 * evaluations per step, also across synchronisation events. */
static void test_advance_matches_formula(void)
{
    static RwCpgSpline splines[RW_N_CPG];
    static RwCpgPathwayParams pathway[RW_N_CPG];
    RwCpgLegState st;
    double x_ref[RW_N_CPG];
    double phase_ref[RW_N_OSC];
    const double dt = 0.0005, omega = 1.3, p = 0.9;
    const double decay = exp(-100.0 * dt);
    int mismatches = 0;
    int k, c;
    make_splines(splines);
    all_osc(pathway);
    pathway[RW_CPG_TA_SOL_FORCE].type = RW_CPG_NONE;
    pathway[RW_CPG_HF_LEAN].type = RW_CPG_CST;
    rw_cpg_leg_init(&st, splines);
    for (c = 0; c < RW_N_CPG; c++) {
        st.x[c] += 0.01 * c; /* off the shape, so that g0 matters */
        x_ref[c] = st.x[c];
    }
    for (k = 0; k < 3000; k++) {
        const int touchdown = k % 700 == 350, takeoff = k % 700 == 600;
        rw_cpg_leg_sync(&st, touchdown, takeoff, 1, k);
        for (c = 0; c < RW_N_OSC; c++) {
            phase_ref[c] = st.phase[c];
        }
        rw_cpg_leg_advance(&st, splines, pathway, omega, p, dt, decay);
        for (c = 0; c < RW_N_CPG; c++) {
            const int o = rw_cpg_oscillator_of(c);
            double g0, g1, dg;
            rw_cpg_spline_eval(&splines[c], phase_ref[o], &g0, &dg);
            rw_cpg_spline_eval(&splines[c], rw_cpg_phase_advance(phase_ref[o], omega, p, dt), &g1, &dg);
            x_ref[c] = g1 + (x_ref[c] - g0) * decay;
            if (pathway[c].type == RW_CPG_OSC && st.x[c] != x_ref[c]) {
                mismatches++;
            }
        }
    }
    check(mismatches == 0, "osc outputs bitwise equal to two fresh spline evaluations per step", mismatches, 0.0);
}

static void test_predictor(void)
{
    RwCpgPathwayParams pp;
    pp.alpha = 0.5;
    pp.mean = 0.25;
    pp.type = RW_CPG_OSC;
    check(rw_cpg_predictor(&pp, 0.4, 2.0) == 0.8, "osc predictor = mu x", rw_cpg_predictor(&pp, 0.4, 2.0), 0.8);
    pp.type = RW_CPG_CST;
    check(rw_cpg_predictor(&pp, 0.4, 2.0) == 0.5, "cst predictor = mu mean", rw_cpg_predictor(&pp, 0.4, 2.0), 0.5);
    pp.type = RW_CPG_NONE;
    check(rw_cpg_predictor(&pp, 0.4, 2.0) == 0.0, "no CPG predicts 0", rw_cpg_predictor(&pp, 0.4, 2.0), 0.0);
}

int main(void)
{
    test_spline();
    test_slowdown();
    test_reset_and_convergence();
    test_advance_matches_formula();
    test_predictor();
    printf("%d failure(s)\n", failures);
    return failures;
}
