/* Benchmark harness: loads the FMU binary with dlopen and times fmi2SetReal (16 inputs) +
 * fmi2DoStep (1 ms) + fmi2GetReal (6 torques). Usage: rw_bench <path/to/NeuromuscularController.so>
 * [steps] [repeats]. Prints the median cost per step in microseconds over the repeats. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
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

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int compare(const void *a, const void *b)
{
    const double x = *(const double *)a;
    const double y = *(const double *)b;
    return (x > y) - (x < y);
}

/* POSIX idiom for dlsym results: copy the object pointer into the function pointer. */
#define LOAD(name)                                                                                 \
    name##TYPE *name;                                                                              \
    {                                                                                              \
        void *symbol = dlsym(lib, #name);                                                          \
        memcpy(&name, &symbol, sizeof symbol);                                                     \
    }

int main(int argc, char **argv)
{
    const fmi2ValueReference vr_in[16] = {
        RW_VR_LEFT_HIP_ANGLE, RW_VR_LEFT_KNEE_ANGLE, RW_VR_LEFT_ANKLE_ANGLE,
        RW_VR_LEFT_HIP_ANGULAR_VELOCITY, RW_VR_LEFT_KNEE_ANGULAR_VELOCITY, RW_VR_LEFT_ANKLE_ANGULAR_VELOCITY,
        RW_VR_RIGHT_HIP_ANGLE, RW_VR_RIGHT_KNEE_ANGLE, RW_VR_RIGHT_ANKLE_ANGLE,
        RW_VR_RIGHT_HIP_ANGULAR_VELOCITY, RW_VR_RIGHT_KNEE_ANGULAR_VELOCITY, RW_VR_RIGHT_ANKLE_ANGULAR_VELOCITY,
        RW_VR_TRUNK_PITCH, RW_VR_TRUNK_PITCH_RATE, RW_VR_LEFT_GROUND_FORCE, RW_VR_RIGHT_GROUND_FORCE};
    const fmi2ValueReference vr_out[6] = {RW_VR_LEFT_HIP_TORQUE, RW_VR_LEFT_KNEE_TORQUE, RW_VR_LEFT_ANKLE_TORQUE,
                                          RW_VR_RIGHT_HIP_TORQUE, RW_VR_RIGHT_KNEE_TORQUE, RW_VR_RIGHT_ANKLE_TORQUE};
    const fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};
    const int steps = argc > 2 ? atoi(argv[2]) : 2000;
    const int repeats = argc > 3 ? atoi(argv[3]) : 11;
    double *per_step;
    double in[16];
    double out[6];
    double checksum = 0.0;
    void *lib;
    int r;
    if (argc < 2) {
        fprintf(stderr, "usage: %s NeuromuscularController.so [steps] [repeats]\n", argv[0]);
        return 2;
    }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (lib == NULL) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    {
        LOAD(fmi2Instantiate);
        LOAD(fmi2SetupExperiment);
        LOAD(fmi2EnterInitializationMode);
        LOAD(fmi2ExitInitializationMode);
        LOAD(fmi2SetReal);
        LOAD(fmi2GetReal);
        LOAD(fmi2DoStep);
        LOAD(fmi2Reset);
        LOAD(fmi2FreeInstance);
        fmi2Component c = fmi2Instantiate("bench", fmi2CoSimulation, RW_GUID, "", &callbacks, fmi2False, fmi2False);
        if (c == NULL) {
            return 3;
        }
        per_step = (double *)malloc(sizeof(double) * (size_t)repeats);
        for (r = 0; r < repeats; r++) {
            double t0;
            int n;
            fmi2Reset(c);
            fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
            fmi2EnterInitializationMode(c);
            /* stance-like posture (Geyer's initial conditions, model_facts 1.4) */
            in[0] = 175.0 * RW_DEG; in[1] = 175.0 * RW_DEG; in[2] = 85.0 * RW_DEG;
            in[3] = 0.0; in[4] = 0.0; in[5] = 0.0;
            in[6] = 140.0 * RW_DEG; in[7] = 175.0 * RW_DEG; in[8] = 90.0 * RW_DEG;
            in[9] = 0.0; in[10] = 0.0; in[11] = 0.0;
            in[12] = 0.1; in[13] = 0.0; in[14] = 784.8; in[15] = 0.0;
            fmi2SetReal(c, vr_in, 16, in);
            fmi2ExitInitializationMode(c);
            t0 = now_seconds();
            for (n = 0; n < steps; n++) {
                in[2] = (85.0 + 5.0 * sin(0.01 * n)) * RW_DEG;
                in[15] = (n / 300) % 2 ? 400.0 : 0.0;
                fmi2SetReal(c, vr_in, 16, in);
                if (fmi2DoStep(c, 0.001 * n, 0.001, fmi2True) != fmi2OK) {
                    return 4;
                }
                fmi2GetReal(c, vr_out, 6, out);
                checksum += out[2];
            }
            per_step[r] = (now_seconds() - t0) / steps * 1e6;
        }
        qsort(per_step, (size_t)repeats, sizeof(double), compare);
        printf("{\"median_us_per_step\": %.4f, \"min_us_per_step\": %.4f, \"max_us_per_step\": %.4f, "
               "\"steps\": %d, \"repeats\": %d, \"checksum\": %.6g}\n",
               per_step[repeats / 2], per_step[0], per_step[repeats - 1], steps, repeats, checksum);
        free(per_step);
        fmi2FreeInstance(c);
    }
    dlclose(lib);
    return 0;
}
