/* Fuzz test of FMU state validation (docs/controller.md "FMU states"). Links the FMU sources directly and
 * feeds fmi2DeSerializeFMUstate and fmi2SetFMUstate with byte strings made from real states of a 3FBL
 * instance (CPG pathways osc and cst, synchronised oscillators):
 *   random bytes, truncated and extended strings, bit flips, another build's header (GUID, version,
 *   magic), and crafted states whose checksum is recomputed after writing extreme values (1e300, NaN,
 *   inf, -1, INT_MIN, ...) or random bits into random fields, so that the range checks are what stops them.
 * Every call must return; every refusal must be logged and leave the instance unchanged (its serialized
 * bytes equal); a state that is accepted is stepped; after every sequence the instance restores a good state
 * and must step bitwise as the reference. Usage: rw_state_fuzz <seed> <sequences>. Prints one line of counts
 * and exits 0 only without failures. A hang is caught by alarm() (the process dies, the caller sees it). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fmi2Functions.h"
#include "rw_variables.h"
#include "model.h"
#include "validate.h"

#include <stddef.h>

/* Layout of a serialized state's header (fmi2_glue.c RwSnapshot); checked against a real state at start. */
#define HDR_GUID 16
#define HDR_CHECKSUM 56
#define HDR_END 64

static unsigned long long g_calls;
static unsigned long long g_messages;
static unsigned long long g_failures;
static unsigned long long g_rng = 0x9E3779B97F4A7C15ULL;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    (void)name;
    (void)status;
    (void)category;
    (void)message;
    g_messages++;
}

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

static void fail(unsigned long long sequence, const char *what)
{
    g_failures++;
    fprintf(stderr, "FAIL sequence %llu: %s\n", sequence, what);
}

#define CALL(expr) (g_calls++, (expr))

static const fmi2CallbackFunctions g_callbacks = {logger, NULL, NULL, NULL, NULL};

static void inputs_at(int n, double u[16])
{
    const double t = 1e-3 * n;
    int leg;
    for (leg = 0; leg < 2; leg++) {
        const double s = sin(2.0 * 3.141592653589793 * t / 0.6 + 3.141592653589793 * leg);
        u[leg * 6 + 0] = 2.97 + 0.35 * s; /* hip, knee, ankle angles [rad] */
        u[leg * 6 + 1] = 2.8 + 0.26 * s;
        u[leg * 6 + 2] = 1.57 + 0.17 * s;
        u[leg * 6 + 3] = 1.2 * s; /* angular velocities [rad/s] */
        u[leg * 6 + 4] = -0.9 * s;
        u[leg * 6 + 5] = 0.6 * s;
        u[14 + leg] = s > -0.2 ? 800.0 * (s + 0.2) : 0.0;
    }
    u[12] = 0.1 + 0.05 * sin(2.0 * 3.141592653589793 * t / 0.3);
    u[13] = 0.0;
}

static const fmi2ValueReference g_inputs[16] = {
    RW_VR_LEFT_HIP_ANGLE, RW_VR_LEFT_KNEE_ANGLE, RW_VR_LEFT_ANKLE_ANGLE,
    RW_VR_LEFT_HIP_ANGULAR_VELOCITY, RW_VR_LEFT_KNEE_ANGULAR_VELOCITY, RW_VR_LEFT_ANKLE_ANGULAR_VELOCITY,
    RW_VR_RIGHT_HIP_ANGLE, RW_VR_RIGHT_KNEE_ANGLE, RW_VR_RIGHT_ANKLE_ANGLE,
    RW_VR_RIGHT_HIP_ANGULAR_VELOCITY, RW_VR_RIGHT_KNEE_ANGULAR_VELOCITY, RW_VR_RIGHT_ANKLE_ANGULAR_VELOCITY,
    RW_VR_TRUNK_PITCH, RW_VR_TRUNK_PITCH_RATE, RW_VR_LEFT_GROUND_FORCE, RW_VR_RIGHT_GROUND_FORCE,
};

static fmi2Component make_instance(const char *name)
{
    fmi2Component c = CALL(fmi2Instantiate(name, fmi2CoSimulation, RW_GUID, "", &g_callbacks, fmi2False, fmi2False));
    const fmi2ValueReference types[3] = {RW_VR_CPG_SOL_FROM_SOL_FORCE_TYPE, RW_VR_CPG_HF_FROM_HF_LENGTH_TYPE,
                                         RW_VR_CPG_TA_FROM_TA_LENGTH_TYPE};
    const fmi2Integer type_values[3] = {1, 1, 2}; /* osc (touchdown), osc (take-off), cst */
    const fmi2ValueReference alphas[2] = {RW_VR_CPG_SOL_FROM_SOL_FORCE_ALPHA, RW_VR_CPG_HF_FROM_HF_LENGTH_ALPHA};
    const fmi2Real alpha_values[2] = {0.5, 0.5};
    double u[16];
    if (c == NULL) {
        fprintf(stderr, "fmi2Instantiate failed\n");
        exit(2);
    }
    inputs_at(0, u);
    if (CALL(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0)) != fmi2OK
        || CALL(fmi2EnterInitializationMode(c)) != fmi2OK || CALL(fmi2SetInteger(c, types, 3, type_values)) != fmi2OK
        || CALL(fmi2SetReal(c, alphas, 2, alpha_values)) != fmi2OK || CALL(fmi2SetReal(c, g_inputs, 16, u)) != fmi2OK
        || CALL(fmi2ExitInitializationMode(c)) != fmi2OK) {
        fprintf(stderr, "setting up the instance failed\n");
        exit(2);
    }
    return c;
}

/* Steps with the scripted inputs from step n0 (1 ms each); returns the first status that is not fmi2OK. */
static fmi2Status run(fmi2Component c, int n0, int count)
{
    int n;
    for (n = n0; n < n0 + count; n++) {
        double u[16];
        fmi2Status s;
        inputs_at(n, u);
        CALL(fmi2SetReal(c, g_inputs, 16, u));
        s = CALL(fmi2DoStep(c, 1e-3 * n, 1e-3, fmi2True));
        if (s != fmi2OK) {
            return s;
        }
    }
    return fmi2OK;
}

static fmi2Status outputs(fmi2Component c, double y[RW_N_REAL])
{
    fmi2ValueReference vr[RW_N_REAL];
    int i;
    for (i = 0; i < RW_N_REAL; i++) {
        vr[i] = (fmi2ValueReference)i;
    }
    return CALL(fmi2GetReal(c, vr, RW_N_REAL, y));
}

/* Index of the first non-finite output in y, or -1 (issue 28: no fmi2OK with a non-finite output). */
static int non_finite_output(const double y[RW_N_REAL])
{
    int i;
    for (i = 0; i < RW_N_REAL; i++) {
        if (rw_real_variables[i].causality == RW_CAUSALITY_OUTPUT && !isfinite(y[i])) {
            return i;
        }
    }
    return -1;
}

static unsigned long long g_non_finite_refused; /* steps refused for a non-finite output */

static void check_finite(unsigned long long sequence, fmi2Status status, const double y[RW_N_REAL], const char *after)
{
    const int i = non_finite_output(y);
    if (status == fmi2OK && i >= 0) {
        char what[200];
        snprintf(what, sizeof what, "fmi2OK with the non-finite output %s = %g after %s", rw_real_variables[i].name,
                 y[i], after);
        fail(sequence, what);
    }
}

static unsigned char *serialize(fmi2Component c, fmi2FMUstate s, size_t size)
{
    unsigned char *blob = (unsigned char *)malloc(size);
    if (blob == NULL || CALL(fmi2SerializeFMUstate(c, s, (fmi2Byte *)blob, size)) != fmi2OK) {
        fprintf(stderr, "serialize failed\n");
        exit(2);
    }
    return blob;
}

static unsigned char *snapshot(fmi2Component c, size_t size)
{
    fmi2FMUstate s = NULL;
    unsigned char *blob;
    if (CALL(fmi2GetFMUstate(c, &s)) != fmi2OK) {
        fprintf(stderr, "fmi2GetFMUstate failed\n");
        exit(2);
    }
    blob = serialize(c, s, size);
    CALL(fmi2FreeFMUstate(c, &s));
    return blob;
}

static void fix_checksum(unsigned char *blob, size_t size)
{
    const unsigned long long sum = rw_checksum(blob + HDR_END, size - HDR_END);
    memcpy(blob + HDR_CHECKSUM, &sum, sizeof sum);
}

/* Fields that index arrays, count loops or select code paths (offsets in the serialized bytes, and whether
 * they are int (1), long long (2) or double (0)): where a crafted value does harm if it is not checked. */
typedef struct {
    size_t offset;
    int kind;
} Field;

#define MAX_FIELDS 256
static Field g_fields[MAX_FIELDS];
static int g_n_fields;

static void add_field(size_t offset, int kind)
{
    if (g_n_fields < MAX_FIELDS) {
        g_fields[g_n_fields].offset = offset;
        g_fields[g_n_fields].kind = kind;
        g_n_fields++;
    }
}

#define MODEL_FIELD(member, kind) add_field(model + offsetof(RwModel, member), kind)

static void collect_fields(size_t size)
{
    const size_t model = size - sizeof(RwModel); /* the model is the last member of the snapshot */
    int leg;
    int i;
    add_field(HDR_END, 1);      /* call state */
    add_field(HDR_END + 4, 1);  /* outputs_stale */
    add_field(HDR_END + 8, 0);  /* start_time */
    add_field(HDR_END + 16, 1); /* stop_time_defined */
    add_field(HDR_END + 24, 0); /* stop_time */
    MODEL_FIELD(st.k, 2);
    MODEL_FIELD(st.comm_time, 0);
    MODEL_FIELD(start_time, 0);
    MODEL_FIELD(substeps_per_neural_step, 1);
    MODEL_FIELD(muscle_dt, 0);
    MODEL_FIELD(cpg_decay, 0);
    MODEL_FIELD(par.substeps, 1);
    MODEL_FIELD(par.neural_step, 0);
    MODEL_FIELD(par.tau_activation, 0);
    MODEL_FIELD(par.cpg.gamma, 0);
    MODEL_FIELD(par.cpg.slowdown_onset, 0);
    for (i = 0; i < RW_N_DELAY_CLASSES; i++) {
        MODEL_FIELD(delay_steps[i], 1);
        MODEL_FIELD(par.delay[i], 0);
    }
    for (i = 0; i < RW_N_CPG; i++) {
        MODEL_FIELD(par.cpg.pathway[i].type, 1);
    }
    for (i = 0; i < RW_N_PAIRS; i++) {
        MODEL_FIELD(par.pair[i].arm_model, 1);
    }
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        MODEL_FIELD(in.angle[leg][RW_KNEE], 0);
        MODEL_FIELD(in.ground_force[leg], 0);
        MODEL_FIELD(out.limb_state[leg], 1);
        MODEL_FIELD(st.limbs.state[leg], 1);
        MODEL_FIELD(st.limbs.touchdown_step[leg], 2);
        MODEL_FIELD(st.theta_to[leg], 0);
        MODEL_FIELD(st.stimulation[leg][RW_SOL], 0);
        MODEL_FIELD(st.muscle[leg][RW_VAS].l_ce, 0);
        /* issue 28: the physical ranges (l_CE > 0 and bounded, activation in [0, 1]) and the outputs */
        for (i = 0; i < RW_N_MUSCLES; i++) {
            MODEL_FIELD(st.muscle[leg][i].l_ce, 0);
            MODEL_FIELD(st.muscle[leg][i].activation, 0);
            MODEL_FIELD(out.force[leg][i], 0);
            MODEL_FIELD(st.energy[leg][i], 0);
        }
        MODEL_FIELD(out.torque[leg][RW_KNEE], 0);
        MODEL_FIELD(st.delays[leg].sensor[0].buffer[0], 0);
        for (i = 0; i < RW_N_OSC; i++) {
            MODEL_FIELD(st.cpg[leg].phase[i], 0);
            MODEL_FIELD(st.cpg[leg].theta_g[i], 0);
            MODEL_FIELD(st.cpg[leg].mixed_phase[i], 0);
            MODEL_FIELD(st.cpg[leg].synced[i], 1);
        }
        MODEL_FIELD(st.delays[leg].sensor[0].steps, 1);
        MODEL_FIELD(st.delays[leg].pathway[RW_IN_HF_TRUNK].steps, 1);
        MODEL_FIELD(st.delays[leg].basal[RW_TA].steps, 1);
        MODEL_FIELD(st.alpha[leg][RW_IN_SOL_SOL_FORCE], 0);
    }
}

static void write_extreme(unsigned char *blob, size_t size)
{
    static const double doubles[] = {1e300, -1e300, 1e15, -1.0, 0.0, 0.5, 2.0, 1e-300, 4.6e15};
    static const int ints[] = {-1, 2, 3, 7, 1000, 2147483647, -2147483647 - 1};
    size_t offset = HDR_END + below((size - HDR_END) / 4) * 4;
    int kind = (int)below(5);
    if (below(2)) { /* half of the writes hit a field that matters */
        const Field *f = &g_fields[below((size_t)g_n_fields)];
        offset = f->offset;
        if (f->kind == 0) {
            kind = below(3) ? 0 : 1;
        } else if (f->kind == 1) {
            kind = 2;
        } else {
            long long x = below(2) ? -1 - (long long)below(1000) : (long long)(next_random() >> 1);
            memcpy(blob + offset, &x, sizeof x);
            return;
        }
    }
    if (kind == 0 && offset + 8 <= size) {
        double x = doubles[below(sizeof doubles / sizeof doubles[0])];
        memcpy(blob + offset, &x, sizeof x);
    } else if (kind == 1 && offset + 8 <= size) {
        double x = below(2) ? NAN : (below(2) ? HUGE_VAL : -HUGE_VAL);
        memcpy(blob + offset, &x, sizeof x);
    } else if (kind == 2) {
        int x = ints[below(sizeof ints / sizeof ints[0])];
        memcpy(blob + offset, &x, sizeof x);
    } else if (kind == 3 && offset + 8 <= size) {
        unsigned long long x = next_random();
        memcpy(blob + offset, &x, sizeof x);
    } else {
        blob[offset] ^= (unsigned char)(1u << below(8));
    }
}

enum { M_RANDOM, M_TRUNCATED, M_EXTENDED, M_FLIPS, M_GUID, M_VERSION, M_CRAFTED, M_RANDOM_BODY, M_N };
static const char *const g_mutation_names[M_N] = {"random", "truncated", "extended", "bit flips",
                                                  "other build (GUID)", "other build (version)", "crafted",
                                                  "random body"};

int main(int argc, char **argv)
{
    enum { N_POOL = 5 };
    const unsigned long long sequences = argc > 2 ? strtoull(argv[2], NULL, 10) : 200;
    unsigned long long accepted[M_N] = {0};
    unsigned long long tried[M_N] = {0};
    unsigned char *pool[N_POOL];
    int pool_step[N_POOL]; /* step index of the state (-1: not in step mode) */
    double reference[RW_N_REAL];
    size_t size;
    fmi2Component target;
    fmi2Component maker;
    fmi2FMUstate good = NULL;
    fmi2FMUstate scratch = NULL;
    unsigned long long q;
    int i;
    g_rng ^= argc > 1 ? strtoull(argv[1], NULL, 10) * 0x2545F4914F6CDD1DULL : 0;
    next_random();

    /* the pool of real states: instantiated, initialisation mode, step mode at 0.4 s and 1.3 s, terminated */
    maker = CALL(fmi2Instantiate("maker", fmi2CoSimulation, RW_GUID, "", &g_callbacks, fmi2False, fmi2False));
    CALL(fmi2SerializedFMUstateSize(maker, NULL, &size));
    collect_fields(size);
    pool[0] = snapshot(maker, size);
    pool_step[0] = -1;
    CALL(fmi2EnterInitializationMode(maker));
    pool[1] = snapshot(maker, size);
    pool_step[1] = -1;
    fmi2FreeInstance(maker);
    maker = make_instance("maker");
    run(maker, 0, 400);
    pool[2] = snapshot(maker, size);
    pool_step[2] = 400;
    run(maker, 400, 900);
    pool[3] = snapshot(maker, size);
    pool_step[3] = 1300;
    CALL(fmi2Terminate(maker));
    pool[4] = snapshot(maker, size);
    pool_step[4] = -1;
    fmi2FreeInstance(maker);
    {
        unsigned long long stored;
        memcpy(&stored, pool[2] + HDR_CHECKSUM, sizeof stored);
        if (stored != rw_checksum(pool[2] + HDR_END, size - HDR_END)
            || strcmp((const char *)pool[2] + HDR_GUID, RW_GUID) != 0) {
            fprintf(stderr, "the harness's state header layout does not match fmi2_glue.c\n");
            return 2;
        }
    }

    target = make_instance("target");
    if (CALL(fmi2DeSerializeFMUstate(target, (const fmi2Byte *)pool[2], size, &good)) != fmi2OK
        || CALL(fmi2SetFMUstate(target, good)) != fmi2OK || run(target, 400, 5) != fmi2OK) {
        fprintf(stderr, "a good state is refused\n");
        return 2;
    }
    outputs(target, reference);
    CALL(fmi2GetFMUstate(target, &scratch));

    for (q = 0; q < sequences; q++) {
        const int p = (int)below(N_POOL);
        const int mutation = (int)below(M_N);
        size_t n = size;
        unsigned char *buf = (unsigned char *)malloc(size + 64);
        unsigned char *before;
        unsigned char *after;
        fmi2FMUstate loaded = NULL;
        fmi2Status status;
        unsigned long long messages;
        int must_refuse = 1;
        int direct = (int)below(2); /* corrupt an FMUstate in memory and fmi2SetFMUstate it directly */
        alarm(60);
        memcpy(buf, pool[p], size);
        tried[mutation]++;
        switch (mutation) {
        case M_RANDOM:
            for (i = 0; i < (int)size; i++) {
                buf[i] = (unsigned char)next_random();
            }
            break;
        case M_TRUNCATED:
            n = below(size);
            direct = 0;
            break;
        case M_EXTENDED:
            n = size + 1 + below(63);
            direct = 0;
            break;
        case M_FLIPS: {
            const int k = 1 + (int)below(8);
            for (i = 0; i < k; i++) {
                buf[below(size)] ^= (unsigned char)(1u << below(8));
            }
            break;
        }
        case M_GUID:
            buf[HDR_GUID + 1 + below(36)] ^= 0x01;
            fix_checksum(buf, size);
            break;
        case M_VERSION:
            buf[below(2) ? 0 : 4] ^= (unsigned char)(1u << below(8));
            fix_checksum(buf, size);
            break;
        case M_CRAFTED: {
            const int k = 1 + (int)below(4);
            for (i = 0; i < k; i++) {
                write_extreme(buf, size);
            }
            fix_checksum(buf, size);
            must_refuse = 0;
            break;
        }
        default: /* M_RANDOM_BODY: a valid header, random contents */
            for (i = HDR_END; i < (int)size; i++) {
                buf[i] = (unsigned char)next_random();
            }
            fix_checksum(buf, size);
            must_refuse = 0;
            break;
        }
        before = snapshot(target, size);
        messages = g_messages;
        if (direct) {
            memcpy(scratch, buf, size); /* an FMUstate is the serialized bytes in memory */
            status = CALL(fmi2SetFMUstate(target, scratch));
        } else {
            status = CALL(fmi2DeSerializeFMUstate(target, (const fmi2Byte *)buf, n, &loaded));
            if (status == fmi2OK) {
                status = CALL(fmi2SetFMUstate(target, loaded));
            }
        }
        if (status == fmi2OK) {
            double t;
            accepted[mutation]++;
            if (must_refuse) {
                fail(q, g_mutation_names[mutation]);
            }
            {
                double y[RW_N_REAL];
                const fmi2Status got = outputs(target, y);
                if (got != fmi2Error) { /* instantiated: no outputs yet */
                    check_finite(q, got, y, "an accepted state");
                }
            }
            if (CALL(fmi2GetRealStatus(target, fmi2LastSuccessfulTime, &t)) == fmi2OK) {
                for (i = 0; i < 3; i++) { /* step the accepted state: it must return */
                    double y[RW_N_REAL];
                    const fmi2Status stepped = CALL(fmi2DoStep(target, t, 1e-3, fmi2True));
                    const fmi2Status got = outputs(target, y);
                    CALL(fmi2GetRealStatus(target, fmi2LastSuccessfulTime, &t));
                    check_finite(q, stepped, y, "fmi2DoStep");
                    check_finite(q, got, y, "fmi2DoStep (fmi2GetReal)");
                    if (stepped == fmi2Error && non_finite_output(y) >= 0) {
                        g_non_finite_refused++;
                    }
                }
            }
            if (below(4) == 0 && CALL(fmi2Reset(target)) != fmi2OK) {
                fail(q, "fmi2Reset after an accepted state");
            }
        } else {
            if (g_messages == messages) {
                fail(q, "a refusal without a log message");
            }
            after = snapshot(target, size);
            if (memcmp(before, after, size) != 0) {
                fail(q, "a refused state changed the instance");
            }
            free(after);
        }
        if (loaded != NULL) {
            CALL(fmi2FreeFMUstate(target, &loaded));
        }
        free(before);
        free(buf);
        /* the instance must still step: back to the good state, bitwise the reference */
        {
            double y[RW_N_REAL];
            if (CALL(fmi2SetFMUstate(target, good)) != fmi2OK || run(target, 400, 5) != fmi2OK) {
                fail(q, "the instance does not step after the sequence");
            } else {
                outputs(target, y);
                if (memcmp(y, reference, sizeof y) != 0) {
                    fail(q, "the instance steps differently after the sequence");
                }
            }
        }
        (void)pool_step;
    }
    alarm(0);
    printf("sequences %llu calls %llu failures %llu non-finite steps refused %llu accepted", sequences, g_calls,
           g_failures, g_non_finite_refused);
    for (i = 0; i < M_N; i++) {
        printf(" %s=%llu/%llu", g_mutation_names[i], accepted[i], tried[i]);
    }
    printf("\n");
    CALL(fmi2FreeFMUstate(target, &good));
    CALL(fmi2FreeFMUstate(target, &scratch));
    fmi2FreeInstance(target);
    for (i = 0; i < N_POOL; i++) {
        free(pool[i]);
    }
    return g_failures == 0 ? 0 : 1;
}
