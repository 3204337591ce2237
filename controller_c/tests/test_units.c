/* C unit tests of the controller core: muscle model, delay line, state machine, loading drive, energy.
 * Prints one line per check and returns the number of failures. */
#include <math.h>
#include <stdio.h>

#include "delay.h"
#include "energy.h"
#include "muscle.h"
#include "reflex.h"
#include "statemachine.h"

static int failures = 0;

static void check(int ok, const char *name, double got, double expected)
{
    printf("%s %s: got %.17g expected %.17g\n", ok ? "PASS" : "FAIL", name, got, expected);
    if (!ok) {
        failures++;
    }
}

/* GH2010 shape and the SOL constants (model.md 3.1, 3.2). */
static RwMuscleShape shape = {0.56, 0.05, 1.5, 5.0, 0.04, 0.0, 0.0, 0.0, 0.0, 0.0};
static RwMuscleParams sol = {4000.0, 6.0, 0.04, 0.26, 0.81, 0.0, 0.0, 0.0};

static void test_force_length(void)
{
    check(rw_muscle_force_length(&shape, 1.0) == 1.0, "f_l(l_opt) = 1 (peak)", rw_muscle_force_length(&shape, 1.0), 1.0);
    check(rw_muscle_force_length(&shape, 0.999) < 1.0 && rw_muscle_force_length(&shape, 1.001) < 1.0,
          "f_l < 1 on both sides of l_opt", rw_muscle_force_length(&shape, 1.001), 1.0);
    /* exp(ln c) = c up to one rounding of log/exp */
    check(fabs(rw_muscle_force_length(&shape, 1.0 + shape.w) - shape.c) < 1e-15, "f_l(1 + w) = c",
          rw_muscle_force_length(&shape, 1.0 + shape.w), shape.c);
}

static void test_force_velocity(void)
{
    double v;
    double previous = 1.0;
    int monotonic = 1;
    check(rw_muscle_force_velocity(&shape, 0.0) == 1.0, "f_v(0) = 1", rw_muscle_force_velocity(&shape, 0.0), 1.0);
    check(rw_muscle_force_velocity(&shape, -1.0) == 0.0, "f_v(-v_max) = 0 (no force)",
          rw_muscle_force_velocity(&shape, -1.0), 0.0);
    for (v = 0.01; v <= 1.0 + 1e-12; v += 0.01) {
        const double f = rw_muscle_force_velocity(&shape, v);
        monotonic = monotonic && f > previous && f <= shape.N + 1e-12;
        previous = f;
    }
    check(monotonic, "eccentric f_v rises monotonically towards N", previous, shape.N);
    check(fabs(rw_muscle_force_velocity(&shape, 1.0) - shape.N) < 1e-15, "f_v(+v_max) = N",
          rw_muscle_force_velocity(&shape, 1.0), shape.N);
    /* the inverse used by the force balance reproduces v (round-off only) */
    for (v = -0.95; v <= 0.95; v += 0.05) {
        const double back = rw_muscle_velocity_from_fv(&shape, rw_muscle_force_velocity(&shape, v));
        if (fabs(back - v) > 1e-12) {
            check(0, "f_v inverse", back, v);
            return;
        }
    }
    check(1, "f_v inverse reproduces v on [-0.95, 0.95]", 0.0, 0.0);
}

/* With N - 1 a power of two the eccentric inverse multiplies by 1/(N - 1) instead of dividing:
 * bitwise the same result for every f_v (a million points of (1, N], plus the ends). */
static void test_force_velocity_inverse_exact(void)
{
    RwMuscleShape divided = shape;
    RwMuscleShape other = shape;
    unsigned long long x = 88172645463325252ULL;
    int mismatches = 0;
    int i;
    divided.inv_N_minus_1_exact = 0.0; /* forces the division */
    for (i = 0; i <= 1000001; i++) {
        double f_v;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        f_v = i == 0 ? 1.0 : i == 1 ? shape.N : 1.0 + (shape.N - 1.0) * (double)(x >> 11) / 9007199254740992.0;
        if (rw_muscle_velocity_from_fv(&shape, f_v) != rw_muscle_velocity_from_fv(&divided, f_v)) {
            mismatches++;
        }
    }
    check(shape.inv_N_minus_1_exact == 2.0 && mismatches == 0,
          "eccentric f_v inverse: x * 1/(N - 1) is bitwise x / (N - 1) for N = 1.5", mismatches, 0.0);
    other.N = 1.7;
    rw_muscle_shape_prepare(&other);
    check(other.inv_N_minus_1_exact == 0.0, "N - 1 not a power of two: the division is kept",
          other.inv_N_minus_1_exact, 0.0);
}

static void test_tendon(void)
{
    const double l_se = sol.l_slack * (1.0 + shape.eps_ref);
    const double f = rw_muscle_tendon_force(&shape, &sol, l_se);
    check(fabs(f - sol.F_max) < 1e-9 * sol.F_max, "F_SE(eps_ref) = F_max", f, sol.F_max);
    check(rw_muscle_tendon_force(&shape, &sol, 0.99 * sol.l_slack) == 0.0, "slack tendon carries no force",
          rw_muscle_tendon_force(&shape, &sol, 0.99 * sol.l_slack), 0.0);
}

/* Passive quasi-static stretch (A = 0, l_CE > l_opt): F_PE = F_SE gives the closed form
 * F = F_max x^2, x = (l_MTU - l_opt - l_slack) / (w l_opt + eps_ref l_slack). Staircase of 2 mm
 * steps, each held 5 s: the slowest relaxation (largest stretch, ~5.6 1/s) has then decayed by e^-28. */
static void test_quasi_static_stretch(void)
{
    RwMuscleState s;
    const double dt = 0.001 / 20.0;
    const double l_rest = sol.l_opt + sol.l_slack;
    double worst = 0.0;
    int step;
    s.activation = 0.0;
    s.l_ce = sol.l_opt * 1.01;
    for (step = 1; step <= 10; step++) {
        const double l_mtu = l_rest + 0.002 * step;
        const double x = (l_mtu - l_rest) / (shape.w * sol.l_opt + shape.eps_ref * sol.l_slack);
        const double expected = sol.F_max * x * x;
        RwMuscleEval e;
        int i;
        for (i = 0; i < 100000; i++) {
            rw_muscle_evaluate(&shape, &sol, l_mtu, &s, &e);
            rw_muscle_advance(&sol, dt / 0.01, 0.0, dt, &e, &s);
        }
        rw_muscle_evaluate(&shape, &sol, l_mtu, &s, &e);
        if (fabs(e.F_se - expected) / expected > worst) {
            worst = fabs(e.F_se - expected) / expected;
        }
    }
    check(worst < 1e-6, "quasi-static passive stretch matches F_max x^2 (worst relative error)", worst, 0.0);
}

static void test_equilibrium(void)
{
    const double l_mtu = sol.l_opt + sol.l_slack - 0.005;
    double l_ce = 0.0;
    RwMuscleState s;
    RwMuscleEval e;
    const int rc = rw_muscle_equilibrium(&shape, &sol, l_mtu, 0.3, &l_ce);
    s.l_ce = l_ce;
    s.activation = 0.3;
    rw_muscle_evaluate(&shape, &sol, l_mtu, &s, &e);
    /* |v_CE| at the bisection resolution of l_CE (1e-17 m) times the balance slope */
    check(rc == 0 && fabs(e.v_ce) < 1e-9, "equilibrium l_CE gives v_CE = 0", e.v_ce, 0.0);
}

static void test_delay_line(void)
{
    static RwDelayLine line;
    const int delay = 20;
    long long k;
    int exact = 1;
    rw_delay_reset(&line, delay, 0.25);
    for (k = 0; k < 100; k++) {
        const double in = k >= 30 ? 1.0 : 0.25;
        const double out = rw_delay_push(&line, k, in);
        const double expected = k >= 30 + delay ? 1.0 : 0.25;
        exact = exact && out == expected;
    }
    check(exact, "delay line returns a step exactly 20 steps later (and the initial value before)", exact, 1);
    rw_delay_reset(&line, 0, 0.0);
    check(rw_delay_push(&line, 5, 3.0) == 3.0, "zero delay passes through", 3.0, 3.0);
}

static void test_state_machine(void)
{
    /* scripted loads [N]: left, right; expected states after each update */
    static const double loads[][2] = {{500, 0}, {500, 0}, {400, 50}, {300, 300}, {0, 500}, {0, 500}, {60, 400},
                                      {400, 0.05}};
    static const int expected[][2] = {{RW_ST, RW_SW}, {RW_ST, RW_SW}, {RW_STEND, RW_ST}, {RW_STEND, RW_ST},
                                      {RW_SW, RW_ST}, {RW_SW, RW_ST}, {RW_ST, RW_STEND}, {RW_ST, RW_SW}};
    RwLimbStates ls;
    int took_off[2];
    int i;
    int ok = 1;
    int left_took_off = 0;
    const double none[2] = {0.0, 0.0};
    rw_limb_states_init(&ls, none, 0.1);
    ok = ls.state[0] == RW_SW && ls.state[1] == RW_SW;
    for (i = 0; i < (int)(sizeof loads / sizeof loads[0]); i++) {
        rw_limb_states_update(&ls, i + 1, loads[i], 0.1, took_off);
        if (ls.state[0] != expected[i][0] || ls.state[1] != expected[i][1]) {
            printf("  state machine step %d: got %d %d expected %d %d\n", i, ls.state[0], ls.state[1], expected[i][0],
                   expected[i][1]);
            ok = 0;
        }
        if (i == 4) {
            left_took_off = took_off[0];
        }
    }
    check(ok && left_took_off, "state machine ST -> STend -> SW -> ST on scripted loads", ok, 1);
}

static void test_loading_drive(void)
{
    /* basal.loading (not GH2010): on in stance (ST and STend) before loading_time, exactly 0 otherwise */
    RwReflexParams rp = {0};
    int ok;
    rp.basal_loading[RW_TA] = 0.2;
    rp.loading_time = 0.1;
    ok = rw_loading_drive(&rp, RW_TA, RW_ST, 0.0) == 0.2 && rw_loading_drive(&rp, RW_TA, RW_STEND, 0.099) == 0.2
         && rw_loading_drive(&rp, RW_TA, RW_ST, 0.1) == 0.0 && rw_loading_drive(&rp, RW_TA, RW_SW, 0.01) == 0.0
         && rw_loading_drive(&rp, RW_SOL, RW_ST, 0.01) == 0.0;
    check(ok, "loading drive on in stance for loading_time after touchdown only", ok, 1);
}

static void test_metabolic_power_positive(void)
{
    const RwEnergyParams ep = {40.0, 133.0, 74.0, 111.0, 0.25, 1060.0, 250000.0};
    const double mass = rw_muscle_mass(&ep, &sol, 0.5);
    double u;
    double l;
    double v;
    double lowest = 1e300;
    for (u = 0.0; u <= 1.0; u += 0.05) {
        RwEnergyDrive d;
        rw_energy_drive(&ep, &sol, mass, u, &d);
        for (l = 0.2; l <= 2.0; l += 0.05) {
            for (v = -1.0; v <= 1.0; v += 0.05) {
                RwMuscleState s;
                RwMuscleEval e;
                double p;
                s.l_ce = l * sol.l_opt;
                s.activation = u;
                e.F_se = 1000.0;
                e.f_l = rw_muscle_force_length(&shape, l);
                e.f_v = rw_muscle_force_velocity(&shape, v);
                e.v_ce = v * sol.v_max * sol.l_opt;
                p = rw_metabolic_power(&ep, &sol, &d, &s, &e);
                if (p < lowest) {
                    lowest = p;
                }
            }
        }
    }
    check(lowest >= 0.0, "metabolic power never negative (minimum over a grid)", lowest, 0.0);
    check(fabs(mass - 1.3568) < 1e-3, "SOL mass from the libnmm formula (body.yaml: 1.36 kg)", mass, 1.3568);
}

int main(void)
{
    rw_muscle_shape_prepare(&shape);
    rw_muscle_prepare(&sol);
    test_force_length();
    test_force_velocity();
    test_force_velocity_inverse_exact();
    test_tendon();
    test_quasi_static_stretch();
    test_equilibrium();
    test_delay_line();
    test_state_machine();
    test_loading_drive();
    test_metabolic_power_positive();
    printf("%d failure(s)\n", failures);
    return failures;
}
