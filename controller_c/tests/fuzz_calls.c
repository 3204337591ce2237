/* Seeded, bounded FMI 2.0 call-sequence fuzzer (issue 28; docs/controller.md "FMU behaviour"). Links the
 * FMU sources directly and drives instances through random call sequences: legal and illegal call orders,
 * parameters anywhere in their declared ranges (often at the ends, where the model is most extreme), inputs
 * in and out of range, non-finite values, communication steps of any size (1 ms, 0.3 ms, 2e-13 s, up to
 * 50 ms, negative, off the grid, huge), wrong value references and NULL arrays, FMU state get / set /
 * serialize / deserialize, fmi2Reset, fmi2Terminate and the status functions.
 * Invariants checked after every call (a violation is a failure):
 *   - every call returns (a hang is caught by alarm());
 *   - a status other than fmi2OK (fmi2Warning, fmi2Error) comes with a log message in that call;
 *   - fmi2DoStep returns fmi2OK only if every Real output is then finite, and fmi2GetReal never returns
 *     fmi2OK with a non-finite output (issue 28, item 1); with fmi2OK, activations are in [0, 1] and fibre
 *     lengths positive; fmi2GetInteger fmi2OK gives limb states in 0..2;
 *   - a state taken with fmi2GetFMUstate is accepted back by fmi2SetFMUstate and by its deserialization.
 * Usage: rw_call_fuzz <seed> <sequences> [max calls per sequence]. Prints one line of counts and exits 0 only
 * without failures. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fmi2Functions.h"
#include "model.h"
#include "rw_variables.h"

static unsigned long long g_rng = 0x9E3779B97F4A7C15ULL;
static unsigned long long g_calls;
static unsigned long long g_messages;
static unsigned long long g_failures;
static unsigned long long g_sequence;
static char g_last_message[1024];

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    (void)name;
    (void)status;
    (void)category;
    g_messages++;
    strncpy(g_last_message, message, sizeof g_last_message - 1);
    g_last_message[sizeof g_last_message - 1] = '\0';
}

static const fmi2CallbackFunctions g_callbacks = {logger, NULL, NULL, NULL, NULL};

static unsigned long long next_random(void) /* xorshift64* */
{
    g_rng ^= g_rng >> 12;
    g_rng ^= g_rng << 25;
    g_rng ^= g_rng >> 27;
    return g_rng * 2685821657736338717ULL;
}

static size_t below(size_t n)
{
    return n == 0 ? 0 : (size_t)(next_random() % n);
}

static double uniform(void)
{
    return (double)(next_random() >> 11) * (1.0 / 9007199254740992.0);
}

static void fail(const char *what, const char *detail)
{
    g_failures++;
    if (g_failures <= 20) {
        fprintf(stderr, "FAIL sequence %llu: %s%s%s\n", g_sequence, what, detail[0] ? ": " : "", detail);
    }
}

/* Every call goes through here: counts it and checks that a non-OK status was logged. */
static unsigned long long g_messages_before;
#define BEGIN_CALL() (g_calls++, g_messages_before = g_messages)
static fmi2Status checked(fmi2Status s, const char *function)
{
    if (s != fmi2OK && s != fmi2Discard && g_messages == g_messages_before) { /* Discard: documented answers */
        char detail[120];
        snprintf(detail, sizeof detail, "%s returned %d without a log message", function, (int)s);
        fail("a silent refusal", detail);
    }
    return s;
}
#define CALL(function, ...) (BEGIN_CALL(), checked(function(__VA_ARGS__), #function))

static unsigned long long g_steps_ok;
static unsigned long long g_steps_refused;
static unsigned long long g_steps_non_finite;
static unsigned long long g_states_restored;

/* A value for variable v: inside its range (often at an end), or outside, or not finite. */
static double value_for(const RwVariable *v, int is_integer)
{
    const double lo = v->min;
    const double hi = v->max;
    const size_t kind = below(20);
    double x;
    if (kind == 0) {
        return below(2) ? NAN : (below(2) ? HUGE_VAL : -HUGE_VAL);
    }
    if (kind == 1) {
        return below(2) ? hi + 1.0 + fabs(hi) : lo - 1.0 - fabs(lo);
    }
    if (kind < 6) {
        x = below(2) ? lo : hi;
    } else if (kind < 9 && lo > 0.0 && hi / lo > 100.0) {
        x = lo * pow(hi / lo, uniform()); /* log-uniform over a wide range */
    } else if (kind < 12 && v->has_start) {
        x = v->start;
    } else {
        x = lo + (hi - lo) * uniform();
    }
    return is_integer ? floor(x + 0.5) : x;
}

static fmi2Status get_all_real(fmi2Component c, double y[RW_N_REAL])
{
    fmi2ValueReference vr[RW_N_REAL];
    int i;
    for (i = 0; i < RW_N_REAL; i++) {
        vr[i] = (fmi2ValueReference)i;
    }
    return CALL(fmi2GetReal, c, vr, RW_N_REAL, y);
}

/* fmi2OK must not come with a non-finite output. */
static void check_outputs(fmi2Component c, fmi2Status status, const char *after)
{
    double y[RW_N_REAL];
    fmi2Status got = get_all_real(c, y);
    int i;
    for (i = 0; i < RW_N_REAL; i++) {
        const char *name = rw_real_variables[i].name;
        const size_t len = strlen(name);
        /* a muscle's activation output must stay in [0, 1] and its fibre length positive */
        const int activation = len > 11 && strcmp(name + len - 11, ".activation") == 0;
        const int fiber = len > 13 && strcmp(name + len - 13, ".fiber_length") == 0;
        if (status == fmi2OK && got == fmi2OK
            && ((activation && !(y[i] >= 0.0 && y[i] <= 1.0)) || (fiber && !(y[i] > 0.0)))) {
            char detail[200];
            snprintf(detail, sizeof detail, "%s = %g after %s", name, y[i], after);
            fail("fmi2OK with an output outside its physical range", detail);
            return;
        }
        if (rw_real_variables[i].causality == RW_CAUSALITY_OUTPUT && !isfinite(y[i])
            && (status == fmi2OK || got == fmi2OK) && got != fmi2Error) {
            char detail[200];
            snprintf(detail, sizeof detail, "%s = %g after %s (status %d, fmi2GetReal %d)", rw_real_variables[i].name,
                     y[i], after, (int)status, (int)got);
            fail("fmi2OK with a non-finite output", detail);
            return;
        }
    }
}

static void check_integers(fmi2Component c)
{
    fmi2ValueReference vr[RW_N_INTEGER];
    fmi2Integer y[RW_N_INTEGER];
    int i;
    for (i = 0; i < RW_N_INTEGER; i++) {
        vr[i] = (fmi2ValueReference)i;
    }
    if (CALL(fmi2GetInteger, c, vr, RW_N_INTEGER, y) != fmi2OK) {
        return;
    }
    for (i = 0; i < RW_N_INTEGER; i++) {
        const RwVariable *v = &rw_integer_variables[i];
        if (v->causality == RW_CAUSALITY_OUTPUT && ((double)y[i] < v->min || (double)y[i] > v->max)) {
            fail("fmi2GetInteger fmi2OK with an output out of its range", v->name);
        }
    }
}

static double step_size(void)
{
    switch (below(12)) {
    case 0:
        return 3e-4;
    case 1:
        return 2e-13;
    case 2:
        return 0.05 * uniform();
    case 3:
        return below(2) ? -1e-3 : 0.0;
    case 4:
        return below(2) ? 1e14 : NAN;
    case 5:
        return 5e-3;
    default:
        return 1e-3;
    }
}

/* Known and reported (docs/controller.md "FMU states"): a state taken before fmi2ExitInitializationMode whose
 * parameters are each in range but fail a structural check (sub-steps per neural step, whole delays) is
 * refused on restore, although fmi2ExitInitializationMode would refuse them anyway. Counted, not failed. */
static unsigned long long g_known_refusals;
static int known_refusal(void)
{
    if (strstr(g_last_message, "is not a whole number of internal neural steps") != NULL
        || strstr(g_last_message, "muscle sub-steps per neural step") != NULL
        || strstr(g_last_message, "neural steps; at most") != NULL) {
        g_known_refusals++;
        return 1;
    }
    return 0;
}

static void state_round_trip(fmi2Component c)
{
    fmi2FMUstate s = NULL;
    fmi2FMUstate back = NULL;
    size_t size = 0;
    unsigned char *bytes;
    if (CALL(fmi2GetFMUstate, c, &s) != fmi2OK) {
        return;
    }
    if (CALL(fmi2SerializedFMUstateSize, c, s, &size) == fmi2OK && (bytes = (unsigned char *)malloc(size)) != NULL) {
        if (CALL(fmi2SerializeFMUstate, c, s, (fmi2Byte *)bytes, size) == fmi2OK) {
            if (below(4) == 0) { /* a wrong size must be refused, not read */
                CALL(fmi2DeSerializeFMUstate, c, (const fmi2Byte *)bytes, size - 1 - below(size - 1), &back);
            }
            if (CALL(fmi2DeSerializeFMUstate, c, (const fmi2Byte *)bytes, size, &back) != fmi2OK
                && !known_refusal()) {
                fail("a state of this instance is refused by fmi2DeSerializeFMUstate", g_last_message);
            }
        }
        free(bytes);
    }
    if (CALL(fmi2SetFMUstate, c, back != NULL && below(2) ? back : s) != fmi2OK) {
        if (!known_refusal()) {
            fail("a state of this instance is refused by fmi2SetFMUstate", g_last_message);
        }
    } else {
        g_states_restored++;
    }
    CALL(fmi2FreeFMUstate, c, &s);
    CALL(fmi2FreeFMUstate, c, &back);
}

static void random_set(fmi2Component c)
{
    const size_t type = below(10);
    fmi2ValueReference vr[4];
    const size_t n = 1 + below(4);
    size_t i;
    if (type < 7) {
        fmi2Real x[4];
        for (i = 0; i < n; i++) {
            vr[i] = (fmi2ValueReference)below(RW_N_REAL + (below(50) == 0));
            x[i] = vr[i] < RW_N_REAL ? value_for(&rw_real_variables[vr[i]], 0) : 0.0;
        }
        CALL(fmi2SetReal, c, vr, n, x);
    } else if (type < 9) {
        fmi2Integer x[4];
        for (i = 0; i < n; i++) {
            double d;
            vr[i] = (fmi2ValueReference)below(RW_N_INTEGER);
            d = value_for(&rw_integer_variables[vr[i]], 1);
            x[i] = isfinite(d) && fabs(d) < 2e9 ? (fmi2Integer)d : -1;
        }
        CALL(fmi2SetInteger, c, vr, n, x);
    } else {
        fmi2Boolean x[4];
        for (i = 0; i < n; i++) {
            vr[i] = (fmi2ValueReference)below(RW_N_BOOLEAN);
            x[i] = (fmi2Boolean)below(3); /* 2: not a Boolean */
        }
        CALL(fmi2SetBoolean, c, vr, n, x);
    }
}

/* Sets 1 to 8 muscle and delay parameters (muscle.*, delay.*): where extreme legal values make the
 * integration extreme (a stiff activation, a tiny l_opt, a huge F_max) and outputs could leave the finite. */
static void stiff_parameters(fmi2Component c)
{
    size_t n = 1 + below(8);
    if (below(4) == 0) { /* the corner of issue 28: a time constant at its minimum with few sub-steps */
        const fmi2ValueReference tau = RW_VR_MUSCLE_TAU_ACTIVATION;
        const fmi2ValueReference substeps = RW_VR_MUSCLE_SUBSTEPS;
        const fmi2Real tau_value = below(2) ? 1e-4 : 1e-4 * (1.0 + 20.0 * uniform());
        const fmi2Integer substep_values[4] = {2, 4, 6, 20};
        const fmi2Integer k = substep_values[below(4)];
        CALL(fmi2SetReal, c, &tau, 1, &tau_value);
        CALL(fmi2SetInteger, c, &substeps, 1, &k);
    }
    while (n-- > 0) {
        const int integer = below(8) == 0;
        const int count = integer ? RW_N_INTEGER : RW_N_REAL;
        const RwVariable *table = integer ? rw_integer_variables : rw_real_variables;
        int tries;
        for (tries = 0; tries < 200; tries++) {
            const fmi2ValueReference vr = (fmi2ValueReference)below((size_t)count);
            const RwVariable *v = &table[vr];
            if (v->causality == RW_CAUSALITY_PARAMETER
                && (strncmp(v->name, "muscle.", 7) == 0 || strncmp(v->name, "delay.", 6) == 0)) {
                const double x = value_for(v, integer);
                if (integer) {
                    const fmi2Integer k = isfinite(x) && fabs(x) < 2e9 ? (fmi2Integer)x : -1;
                    CALL(fmi2SetInteger, c, &vr, 1, &k);
                } else {
                    CALL(fmi2SetReal, c, &vr, 1, &x);
                }
                break;
            }
        }
    }
}

/* Inputs near a walking posture with noise, so that steps mostly run (and sometimes fall over). */
static void walking_inputs(fmi2Component c, double t)
{
    static const fmi2ValueReference vr[16] = {
        RW_VR_LEFT_HIP_ANGLE, RW_VR_LEFT_KNEE_ANGLE, RW_VR_LEFT_ANKLE_ANGLE,
        RW_VR_LEFT_HIP_ANGULAR_VELOCITY, RW_VR_LEFT_KNEE_ANGULAR_VELOCITY, RW_VR_LEFT_ANKLE_ANGULAR_VELOCITY,
        RW_VR_RIGHT_HIP_ANGLE, RW_VR_RIGHT_KNEE_ANGLE, RW_VR_RIGHT_ANKLE_ANGLE,
        RW_VR_RIGHT_HIP_ANGULAR_VELOCITY, RW_VR_RIGHT_KNEE_ANGULAR_VELOCITY, RW_VR_RIGHT_ANKLE_ANGULAR_VELOCITY,
        RW_VR_TRUNK_PITCH, RW_VR_TRUNK_PITCH_RATE, RW_VR_LEFT_GROUND_FORCE, RW_VR_RIGHT_GROUND_FORCE,
    };
    double u[16];
    int leg;
    for (leg = 0; leg < 2; leg++) {
        const double s = sin(2.0 * 3.141592653589793 * t / 0.6 + 3.141592653589793 * leg) + 0.3 * (uniform() - 0.5);
        u[leg * 6 + 0] = 2.97 + 0.35 * s;
        u[leg * 6 + 1] = 2.8 + 0.26 * s;
        u[leg * 6 + 2] = 1.57 + 0.17 * s;
        u[leg * 6 + 3] = 1.2 * s;
        u[leg * 6 + 4] = -0.9 * s;
        u[leg * 6 + 5] = 0.6 * s;
        u[14 + leg] = s > -0.2 ? 800.0 * (s + 0.2) : 0.0;
    }
    u[12] = 0.1 + 0.05 * sin(2.0 * 3.141592653589793 * t / 0.3);
    u[13] = 0.0;
    CALL(fmi2SetReal, c, vr, 16, u);
}

static void do_step(fmi2Component c)
{
    double t = 0.0;
    double h = step_size();
    fmi2Status s;
    if (CALL(fmi2GetRealStatus, c, fmi2LastSuccessfulTime, &t) != fmi2OK) {
        t = 0.0;
    }
    if (below(20) == 0) {
        t += below(2) ? 1e-3 : -0.37e-3; /* not the end of the previous step */
    }
    if (below(3) != 0) {
        walking_inputs(c, t);
    }
    s = CALL(fmi2DoStep, c, t, h, fmi2True);
    if (s == fmi2OK) {
        g_steps_ok++;
    } else {
        g_steps_refused++;
        if (getenv("RW_FUZZ_VERBOSE") != NULL) {
            fprintf(stderr, "refused: %.150s\n", g_last_message);
        }
        if (strstr(g_last_message, "not a finite number") != NULL) {
            g_steps_non_finite++;
        }
    }
    check_outputs(c, s, "fmi2DoStep");
}

static void one_call(fmi2Component c)
{
    const size_t k = below(100);
    if (k < 40) {
        do_step(c);
    } else if (k < 58) {
        random_set(c);
    } else if (k < 62) {
        check_outputs(c, fmi2OK, "fmi2GetReal");
        check_integers(c);
    } else if (k < 63) {
        CALL(fmi2SetupExperiment, c, fmi2False, 0.0, below(4) ? 0.0 : uniform() * 10.0 - 2.0, (fmi2Boolean)below(2),
             below(2) ? 0.5 + 5.0 * uniform() : -1.0);
    } else if (k < 65) {
        CALL(fmi2EnterInitializationMode, c);
    } else if (k < 70) {
        if (CALL(fmi2ExitInitializationMode, c) == fmi2OK) {
            check_outputs(c, fmi2OK, "fmi2ExitInitializationMode");
        }
    } else if (k < 78) {
        state_round_trip(c);
        check_outputs(c, fmi2OK, "fmi2SetFMUstate");
    } else if (k < 79) {
        CALL(fmi2Reset, c);
    } else if (k < 80) {
        CALL(fmi2Terminate, c);
    } else if (k < 88) {
        fmi2Status status;
        fmi2Boolean b;
        CALL(fmi2GetStatus, c, (fmi2StatusKind)below(5), &status);
        CALL(fmi2GetBooleanStatus, c, fmi2Terminated, &b);
    } else if (k < 91) {
        /* logStatusError stays on (the check of logged refusals needs it); an unknown category is refused */
        const fmi2String categories[2] = {"logEvents", below(4) ? "logEvents" : "noSuchCategory"};
        const size_t n = below(3);
        CALL(fmi2SetDebugLogging, c, (fmi2Boolean)(n == 0 || below(2)), n, categories);
    } else if (k < 95) { /* NULL arrays and unknown value references */
        fmi2ValueReference vr = (fmi2ValueReference)(RW_N_REAL + below(10));
        fmi2Real x = 0.0;
        CALL(fmi2GetReal, c, NULL, 1 + below(3), &x);
        CALL(fmi2SetReal, c, &vr, 1, &x);
        CALL(fmi2GetReal, c, &vr, 1, &x);
    } else if (k < 97) {
        CALL(fmi2CancelStep, c);
    } else {
        CALL(fmi2GetFMUstate, c, NULL);
        CALL(fmi2SetFMUstate, c, NULL);
    }
}

int main(int argc, char **argv)
{
    const unsigned long long sequences = argc > 2 ? strtoull(argv[2], NULL, 10) : 200;
    const size_t max_calls = argc > 3 ? (size_t)strtoull(argv[3], NULL, 10) : 120;
    g_rng ^= argc > 1 ? strtoull(argv[1], NULL, 10) * 0x2545F4914F6CDD1DULL : 0;
    next_random();
    for (g_sequence = 0; g_sequence < sequences; g_sequence++) {
        fmi2Component c;
        size_t n = 1 + below(max_calls);
        size_t i;
        alarm(60);
        BEGIN_CALL();
        c = fmi2Instantiate("fuzz", fmi2CoSimulation, RW_GUID, "", &g_callbacks, fmi2False, (fmi2Boolean)below(2));
        if (c == NULL) {
            fail("fmi2Instantiate returned NULL", "");
            continue;
        }
        if (below(8) != 0) { /* most sequences go to step mode first, with a few random parameters */
            CALL(fmi2SetupExperiment, c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
            CALL(fmi2EnterInitializationMode, c);
            for (i = below(4) ? below(8) : below(60); i > 0; i--) {
                random_set(c);
            }
            if (below(2)) {
                stiff_parameters(c);
            }
            walking_inputs(c, 0.0);
            if (CALL(fmi2ExitInitializationMode, c) == fmi2OK) {
                check_outputs(c, fmi2OK, "fmi2ExitInitializationMode");
            }
        }
        for (i = 0; i < n; i++) {
            one_call(c);
        }
        g_calls++;
        fmi2FreeInstance(c);
    }
    alarm(0);
    printf("sequences %llu calls %llu failures %llu steps ok %llu refused %llu non-finite refused %llu "
           "states restored %llu known refusals %llu\n", sequences, g_calls, g_failures, g_steps_ok, g_steps_refused,
           g_steps_non_finite, g_states_restored, g_known_refusals);
    return g_failures == 0 ? 0 : 1;
}
