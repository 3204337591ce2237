/* Benchmark harness: loads the FMU binary with dlopen and times fmi2SetReal (16 inputs) +
 * fmi2DoStep (1 ms) + fmi2GetReal (6 torques). Usage:
 *   rw_bench <NeuromuscularController.so> [steps] [repeats] [<baseline .so>]
 * Prints (JSON) the median cost per step in microseconds over the repeats, in wall-clock time and in the
 * CPU time of the thread, and a hash of the torques of every step. With a baseline (e.g. the binary of an
 * older commit), the two binaries run alternately, repeat by repeat (the order swapped every repeat), so
 * a loaded machine slows both alike; it then prints both, the medians of the per-repeat ratios and
 * whether both produced bitwise the same torques. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define RW_DEG (3.14159265358979323846 / 180.0)

#include "fmi2Functions.h"
#include "rw_variables.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    fprintf(stderr, "[%s] %d %s: %s\n", name, (int)status, category, message);
}

static double now_seconds(clockid_t clock)
{
    struct timespec ts;
    clock_gettime(clock, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int compare(const void *a, const void *b)
{
    const double x = *(const double *)a;
    const double y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *values, int n)
{
    qsort(values, (size_t)n, sizeof(double), compare);
    return values[n / 2];
}

/* FNV-1a over the bytes of the torques: equal hashes = bitwise equal outputs (with near certainty). */
static uint64_t hash_doubles(uint64_t h, const double *x, int n)
{
    const unsigned char *bytes = (const unsigned char *)x;
    size_t i;
    for (i = 0; i < sizeof(double) * (size_t)n; i++) {
        h = (h ^ bytes[i]) * 1099511628211ULL;
    }
    return h;
}

/* POSIX idiom for dlsym results: copy the object pointer into the function pointer. */
#define LOAD(b, name)                                                                              \
    {                                                                                              \
        void *symbol = dlsym((b)->lib, #name);                                                     \
        if (symbol == NULL) {                                                                      \
            fprintf(stderr, "%s: no symbol %s\n", (b)->path, #name);                               \
            return -1;                                                                             \
        }                                                                                          \
        memcpy(&(b)->name, &symbol, sizeof symbol);                                                \
    }

/* One loaded FMU binary with its instance and its timings. */
typedef struct {
    const char *path;
    void *lib;
    fmi2InstantiateTYPE *fmi2Instantiate;
    fmi2SetupExperimentTYPE *fmi2SetupExperiment;
    fmi2EnterInitializationModeTYPE *fmi2EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *fmi2ExitInitializationMode;
    fmi2SetRealTYPE *fmi2SetReal;
    fmi2GetRealTYPE *fmi2GetReal;
    fmi2DoStepTYPE *fmi2DoStep;
    fmi2ResetTYPE *fmi2Reset;
    fmi2FreeInstanceTYPE *fmi2FreeInstance;
    fmi2Component c;
    double *per_step; /* us per step of each repeat (wall clock) */
    double *cpu_per_step; /* the same in CPU time of this thread: not counting time the scheduler gave to
                           * other processes, so it varies less on a loaded machine */
    double checksum;  /* sum of the left ankle torque (as printed before the baseline option) */
    uint64_t hash;    /* of all torques of every step of the last repeat */
} Bench;

static const fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};

static int bench_open(Bench *b, const char *path, int repeats)
{
    memset(b, 0, sizeof *b);
    b->path = path;
    b->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (b->lib == NULL) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return -1;
    }
    LOAD(b, fmi2Instantiate);
    LOAD(b, fmi2SetupExperiment);
    LOAD(b, fmi2EnterInitializationMode);
    LOAD(b, fmi2ExitInitializationMode);
    LOAD(b, fmi2SetReal);
    LOAD(b, fmi2GetReal);
    LOAD(b, fmi2DoStep);
    LOAD(b, fmi2Reset);
    LOAD(b, fmi2FreeInstance);
    b->c = b->fmi2Instantiate("bench", fmi2CoSimulation, RW_GUID, "", &callbacks, fmi2False, fmi2False);
    b->per_step = (double *)malloc(sizeof(double) * (size_t)repeats);
    b->cpu_per_step = (double *)malloc(sizeof(double) * (size_t)repeats);
    return b->c == NULL || b->per_step == NULL || b->cpu_per_step == NULL ? -1 : 0;
}

/* One timed repeat of `steps` communication steps from a fresh initialisation. */
static int bench_repeat(Bench *b, int steps, int r)
{
    const fmi2ValueReference vr_in[16] = {
        RW_VR_LEFT_HIP_ANGLE, RW_VR_LEFT_KNEE_ANGLE, RW_VR_LEFT_ANKLE_ANGLE,
        RW_VR_LEFT_HIP_ANGULAR_VELOCITY, RW_VR_LEFT_KNEE_ANGULAR_VELOCITY, RW_VR_LEFT_ANKLE_ANGULAR_VELOCITY,
        RW_VR_RIGHT_HIP_ANGLE, RW_VR_RIGHT_KNEE_ANGLE, RW_VR_RIGHT_ANKLE_ANGLE,
        RW_VR_RIGHT_HIP_ANGULAR_VELOCITY, RW_VR_RIGHT_KNEE_ANGULAR_VELOCITY, RW_VR_RIGHT_ANKLE_ANGULAR_VELOCITY,
        RW_VR_TRUNK_PITCH, RW_VR_TRUNK_PITCH_RATE, RW_VR_LEFT_GROUND_FORCE, RW_VR_RIGHT_GROUND_FORCE};
    const fmi2ValueReference vr_out[6] = {RW_VR_LEFT_HIP_TORQUE, RW_VR_LEFT_KNEE_TORQUE, RW_VR_LEFT_ANKLE_TORQUE,
                                          RW_VR_RIGHT_HIP_TORQUE, RW_VR_RIGHT_KNEE_TORQUE, RW_VR_RIGHT_ANKLE_TORQUE};
    double in[16];
    double out[6];
    double t0;
    double cpu0;
    int n;
    b->fmi2Reset(b->c);
    b->fmi2SetupExperiment(b->c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    b->fmi2EnterInitializationMode(b->c);
    /* stance-like posture (Geyer's initial conditions, model.md 1.4) */
    in[0] = 175.0 * RW_DEG; in[1] = 175.0 * RW_DEG; in[2] = 85.0 * RW_DEG;
    in[3] = 0.0; in[4] = 0.0; in[5] = 0.0;
    in[6] = 140.0 * RW_DEG; in[7] = 175.0 * RW_DEG; in[8] = 90.0 * RW_DEG;
    in[9] = 0.0; in[10] = 0.0; in[11] = 0.0;
    in[12] = 0.1; in[13] = 0.0; in[14] = 784.8; in[15] = 0.0;
    b->fmi2SetReal(b->c, vr_in, 16, in);
    b->fmi2ExitInitializationMode(b->c);
    b->hash = 14695981039346656037ULL;
    t0 = now_seconds(CLOCK_MONOTONIC);
    cpu0 = now_seconds(CLOCK_THREAD_CPUTIME_ID);
    for (n = 0; n < steps; n++) {
        in[2] = (85.0 + 5.0 * sin(0.01 * n)) * RW_DEG;
        in[15] = (n / 300) % 2 ? 400.0 : 0.0;
        b->fmi2SetReal(b->c, vr_in, 16, in);
        if (b->fmi2DoStep(b->c, 0.001 * n, 0.001, fmi2True) != fmi2OK) {
            return -1;
        }
        b->fmi2GetReal(b->c, vr_out, 6, out);
        b->checksum += out[2];
        b->hash = hash_doubles(b->hash, out, 6);
    }
    b->per_step[r] = (now_seconds(CLOCK_MONOTONIC) - t0) / steps * 1e6;
    b->cpu_per_step[r] = (now_seconds(CLOCK_THREAD_CPUTIME_ID) - cpu0) / steps * 1e6;
    return 0;
}

/* The numbers of one binary as a JSON object (the medians sort the arrays). */
static void bench_print(Bench *b, int steps, int repeats)
{
    const double med = median(b->per_step, repeats);
    const double cpu_med = median(b->cpu_per_step, repeats);
    printf("{\"median_us_per_step\": %.4f, \"min_us_per_step\": %.4f, \"max_us_per_step\": %.4f, "
           "\"median_cpu_us_per_step\": %.4f, \"min_cpu_us_per_step\": %.4f, "
           "\"steps\": %d, \"repeats\": %d, \"checksum\": %.6g, \"torque_hash\": \"%016llx\"}",
           med, b->per_step[0], b->per_step[repeats - 1], cpu_med, b->cpu_per_step[0], steps, repeats,
           b->checksum, (unsigned long long)b->hash);
}

int main(int argc, char **argv)
{
    const int steps = argc > 2 ? atoi(argv[2]) : 2000;
    const int repeats = argc > 3 ? atoi(argv[3]) : 11;
    const int with_baseline = argc > 4;
    Bench bench[2];
    double *ratio;
    double *cpu_ratio;
    int r;
    if (argc < 2 || steps < 1 || repeats < 1) {
        fprintf(stderr, "usage: %s NeuromuscularController.so [steps] [repeats] [baseline.so]\n", argv[0]);
        return 2;
    }
    if (bench_open(&bench[0], argv[1], repeats) != 0
        || (with_baseline && bench_open(&bench[1], argv[4], repeats) != 0)) {
        return 3;
    }
    ratio = (double *)malloc(sizeof(double) * (size_t)repeats);
    cpu_ratio = (double *)malloc(sizeof(double) * (size_t)repeats);
    for (r = 0; r < repeats; r++) {
        if (with_baseline) {
            const int first = r % 2; /* alternate which binary runs first */
            if (bench_repeat(&bench[first], steps, r) != 0 || bench_repeat(&bench[1 - first], steps, r) != 0) {
                return 4;
            }
            ratio[r] = bench[0].per_step[r] / bench[1].per_step[r];
            cpu_ratio[r] = bench[0].cpu_per_step[r] / bench[1].cpu_per_step[r];
        } else if (bench_repeat(&bench[0], steps, r) != 0) {
            return 4;
        }
    }
    if (!with_baseline) {
        bench_print(&bench[0], steps, repeats);
        printf("\n");
    } else {
        printf("{\"current\": ");
        bench_print(&bench[0], steps, repeats);
        printf(", \"baseline\": ");
        bench_print(&bench[1], steps, repeats);
        printf(", \"ratio_current_over_baseline\": %.4f, \"cpu_ratio_current_over_baseline\": %.4f, "
               "\"torques_bitwise_identical\": %s}\n",
               median(ratio, repeats), median(cpu_ratio, repeats), bench[0].hash == bench[1].hash ? "true" : "false");
    }
    free(cpu_ratio);
    free(ratio);
    for (r = 0; r < (with_baseline ? 2 : 1); r++) {
        bench[r].fmi2FreeInstance(bench[r].c);
        free(bench[r].per_step);
        free(bench[r].cpu_per_step);
        dlclose(bench[r].lib);
    }
    return 0;
}
