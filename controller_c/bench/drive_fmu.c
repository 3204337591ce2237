/* Cross-platform driver: loads an FMU binary (dlopen, or LoadLibrary on Windows), steps it on a scripted
 * input sequence in 1 ms communication steps and prints the six joint torques of every step as the hex bit
 * patterns of the doubles, one step a line. Usage:
 *   rw_drive <NeuromuscularController.{so,dll,dylib}> [steps]
 * The same program built for another platform (win64 under wine, aarch64-linux under qemu-user) must print
 * the same lines as on linux64; tests/fmu/test_platforms.py compares them.
 *
 * The input script uses only +, -, *, / and comparisons (no libm), so the inputs themselves are bitwise
 * the same on every platform: a 1 s gait-like cycle in which each leg is in stance 60 % of the time (the
 * legs half a cycle apart), the ground force a trapezoid over stance and the joint angles triangle waves
 * around Geyer's stance posture, so the limb state machine and every reflex pathway are exercised. */
#ifndef _WIN32
#define _POSIX_C_SOURCE 200809L
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "rw_variables.h"

#ifdef _WIN32
#include <windows.h>
typedef HMODULE RwLibrary;
static RwLibrary rw_open(const char *path) { return LoadLibraryA(path); }
static void *rw_symbol(RwLibrary lib, const char *name)
{
    FARPROC f = GetProcAddress(lib, name);
    void *p;
    memcpy(&p, &f, sizeof p);
    return p;
}
static void rw_close(RwLibrary lib) { FreeLibrary(lib); }
#else
#include <dlfcn.h>
typedef void *RwLibrary;
static RwLibrary rw_open(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *rw_symbol(RwLibrary lib, const char *name) { return dlsym(lib, name); }
static void rw_close(RwLibrary lib) { dlclose(lib); }
#endif

#define RW_DEG (3.14159265358979323846 / 180.0)
#define RW_PERIOD_STEPS 1000 /* gait cycle of the script [steps of 1 ms] */
#define RW_BODY_WEIGHT 784.8 /* 80 kg * 9.81 m/s^2 [N] */

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    fprintf(stderr, "[%s] %d %s: %s\n", name, (int)status, category, message);
}

/* Triangle wave in [-1, 1] over phase p in [0, 1): -1 at 0, 1 at 0.5. */
static double triangle(double p)
{
    const double d = p < 0.5 ? p : 1.0 - p;
    return 4.0 * d - 1.0;
}

/* Vertical ground force of a leg at cycle phase p: 60 % stance with 5 % ramps at both ends [N]. */
static double ground_force(double p)
{
    if (p >= 0.6) {
        return 0.0;
    }
    if (p < 0.05) {
        return RW_BODY_WEIGHT * p / 0.05;
    }
    if (p > 0.55) {
        return RW_BODY_WEIGHT * (0.6 - p) / 0.05;
    }
    return RW_BODY_WEIGHT;
}

/* The 16 inputs of step n (order of vr_in below). */
static void script(int n, double in[16])
{
    int leg;
    for (leg = 0; leg < 2; leg++) {
        const int k = (n + leg * (RW_PERIOD_STEPS / 2)) % RW_PERIOD_STEPS;
        const double p = (double)k / RW_PERIOD_STEPS;
        const double w = triangle(p);
        double *x = in + 6 * leg;
        x[0] = (160.0 + 20.0 * w) * RW_DEG;  /* hip */
        x[1] = (165.0 - 10.0 * w) * RW_DEG;  /* knee */
        x[2] = (90.0 + 8.0 * w) * RW_DEG;    /* ankle */
        x[3] = (p < 0.5 ? 80.0 : -80.0) * RW_DEG; /* d/dt of the triangle waves [rad/s] */
        x[4] = (p < 0.5 ? -40.0 : 40.0) * RW_DEG;
        x[5] = (p < 0.5 ? 32.0 : -32.0) * RW_DEG;
        in[14 + leg] = ground_force(p);
    }
    in[12] = 0.1 + 0.02 * triangle((double)(n % RW_PERIOD_STEPS) / RW_PERIOD_STEPS); /* trunk pitch */
    in[13] = 0.0;
}

#define LOAD(name)                                                                                   \
    name##TYPE *name;                                                                                \
    {                                                                                                \
        void *symbol = rw_symbol(lib, #name);                                                        \
        if (symbol == NULL) {                                                                        \
            fprintf(stderr, "%s: no symbol %s\n", argv[1], #name);                                   \
            return 3;                                                                                \
        }                                                                                            \
        memcpy(&name, &symbol, sizeof symbol);                                                       \
    }

int main(int argc, char **argv)
{
    static const fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};
    const fmi2ValueReference vr_in[16] = {
        RW_VR_LEFT_HIP_ANGLE, RW_VR_LEFT_KNEE_ANGLE, RW_VR_LEFT_ANKLE_ANGLE,
        RW_VR_LEFT_HIP_ANGULAR_VELOCITY, RW_VR_LEFT_KNEE_ANGULAR_VELOCITY, RW_VR_LEFT_ANKLE_ANGULAR_VELOCITY,
        RW_VR_RIGHT_HIP_ANGLE, RW_VR_RIGHT_KNEE_ANGLE, RW_VR_RIGHT_ANKLE_ANGLE,
        RW_VR_RIGHT_HIP_ANGULAR_VELOCITY, RW_VR_RIGHT_KNEE_ANGULAR_VELOCITY, RW_VR_RIGHT_ANKLE_ANGULAR_VELOCITY,
        RW_VR_TRUNK_PITCH, RW_VR_TRUNK_PITCH_RATE, RW_VR_LEFT_GROUND_FORCE, RW_VR_RIGHT_GROUND_FORCE};
    const fmi2ValueReference vr_out[6] = {RW_VR_LEFT_HIP_TORQUE, RW_VR_LEFT_KNEE_TORQUE, RW_VR_LEFT_ANKLE_TORQUE,
                                          RW_VR_RIGHT_HIP_TORQUE, RW_VR_RIGHT_KNEE_TORQUE, RW_VR_RIGHT_ANKLE_TORQUE};
    const int steps = argc > 2 ? atoi(argv[2]) : 3000;
    double in[16];
    double out[6];
    fmi2Component c;
    RwLibrary lib;
    int n;
    int i;
    if (argc < 2 || steps < 1) {
        fprintf(stderr, "usage: %s NeuromuscularController.{so,dll,dylib} [steps]\n", argv[0]);
        return 2;
    }
    lib = rw_open(argv[1]);
    if (lib == NULL) {
        fprintf(stderr, "%s: cannot load\n", argv[1]);
        return 3;
    }
    {
        LOAD(fmi2Instantiate)
        LOAD(fmi2SetupExperiment)
        LOAD(fmi2EnterInitializationMode)
        LOAD(fmi2ExitInitializationMode)
        LOAD(fmi2SetReal)
        LOAD(fmi2GetReal)
        LOAD(fmi2DoStep)
        LOAD(fmi2FreeInstance)
        c = fmi2Instantiate("drive", fmi2CoSimulation, RW_GUID, "", &callbacks, fmi2False, fmi2False);
        if (c == NULL) {
            fprintf(stderr, "fmi2Instantiate failed\n");
            return 4;
        }
        script(0, in);
        if (fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK
            || fmi2EnterInitializationMode(c) != fmi2OK || fmi2SetReal(c, vr_in, 16, in) != fmi2OK
            || fmi2ExitInitializationMode(c) != fmi2OK) {
            fprintf(stderr, "initialisation failed\n");
            return 4;
        }
        for (n = 0; n < steps; n++) {
            script(n, in);
            if (fmi2SetReal(c, vr_in, 16, in) != fmi2OK || fmi2DoStep(c, 0.001 * n, 0.001, fmi2True) != fmi2OK
                || fmi2GetReal(c, vr_out, 6, out) != fmi2OK) {
                fprintf(stderr, "step %d failed\n", n);
                return 5;
            }
            for (i = 0; i < 6; i++) {
                int b;
                /* big-endian hex of the IEEE bits, independent of the C library's printf of 64-bit ints */
                unsigned long long bits = 0;
                memcpy(&bits, &out[i], sizeof bits);
                for (b = 15; b >= 0; b--) {
                    putchar("0123456789abcdef"[(bits >> (4 * b)) & 0xF]);
                }
                putchar(i < 5 ? ' ' : '\n');
            }
        }
        fmi2FreeInstance(c);
    }
    rw_close(lib);
    return 0;
}
