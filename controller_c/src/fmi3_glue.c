/* FMI 3.0 Co-Simulation interface of the controller: the twin of fmi2_glue.c on the same model
 * (model.c: initialisation, communication steps on the internal grid; validate.c: value ranges, whole
 * model states, checksum) and the same variable table (rw_variables.c), reached through the FMI 3 value
 * references of the generated rw_fmi3_variables.c (a scalar, or an array of consecutive table entries).
 * Call states, argument checks, messages and FMU states behave as in FMI 2. Only this file knows FMI 3. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "model.h"
#include "rw_fmi3_variables.h"
#include "rw_variables.h"
#include "validate.h"

RW_HIDDEN_BEGIN

enum {
    RW_INSTANTIATED = 1 << 0,
    RW_INITIALIZATION = 1 << 1,
    RW_STEP = 1 << 2,
    RW_TERMINATED = 1 << 3,
    /* fmi3DoStep returned fmi3Error because an output became non-finite (as fmi2_glue.c): fmi3Reset or
     * fmi3SetFMUState restore the instance; the getters answer with fmi3Warning (values for debugging) */
    RW_FAILED = 1 << 4
};
#define RW_ANY_STATE (RW_INSTANTIATED | RW_INITIALIZATION | RW_STEP | RW_TERMINATED | RW_FAILED)
#define RW_MASK_GET (RW_INITIALIZATION | RW_STEP | RW_TERMINATED | RW_FAILED)
#define RW_MASK_SET (RW_INSTANTIATED | RW_INITIALIZATION | RW_STEP)

#define RW_STATE_MAGIC 0x33574352u /* "RCW3": an FMI 3 state, never confused with an FMI 2 one */
#define RW_STATE_VERSION 1u
#define RW_MESSAGE_SIZE 512
#define RW_GUID_SIZE 40

typedef struct {
    char *name;
    fmi3LogMessageCallback logger;
    fmi3InstanceEnvironment environment;
    int log_events;
    int log_errors;
    int state;
    int outputs_stale; /* initialisation outputs need recomputing after a set */
    double start_time;
    int stop_time_defined;
    double stop_time;
    RwModel model;
} RwInstance;

/* What an FMU state holds: everything except the name, logger and environment; the checksum covers
 * every byte from `state` on. */
typedef struct {
    unsigned magic;
    unsigned version;
    unsigned long long size;
    char guid[RW_GUID_SIZE];
    unsigned long long checksum;
    int state;
    int outputs_stale;
    double start_time;
    int stop_time_defined;
    double stop_time;
    RwModel model;
} RwSnapshot;

static const char *rw_state_name(int state)
{
    switch (state) {
    case RW_INSTANTIATED:
        return "instantiated";
    case RW_INITIALIZATION:
        return "initialization mode";
    case RW_STEP:
        return "step mode";
    case RW_TERMINATED:
        return "terminated";
    case RW_FAILED:
        return "failed (fmi3DoStep returned fmi3Error; fmi3Reset or fmi3SetFMUState restore it)";
    default:
        return "unknown";
    }
}

static void rw_emit(fmi3LogMessageCallback logger, fmi3InstanceEnvironment environment, fmi3Status status,
                    const char *category, const char *fmt, va_list args)
{
    char message[RW_MESSAGE_SIZE];
    if (logger == NULL) {
        return;
    }
    vsnprintf(message, sizeof message, fmt, args);
    logger(environment, status, category, message); /* FMI 3 messages are plain strings, not formats */
}

static void rw_log(const RwInstance *c, fmi3Status status, const char *category, const char *fmt, ...)
{
    va_list args;
    if (status == fmi3Error || status == fmi3Warning ? !c->log_errors : !c->log_events) {
        return;
    }
    va_start(args, fmt);
    rw_emit(c->logger, c->environment, status, category, fmt, args);
    va_end(args);
}

static void rw_log_instantiate(fmi3LogMessageCallback logger, fmi3InstanceEnvironment environment, const char *fmt,
                               ...)
{
    va_list args;
    va_start(args, fmt);
    rw_emit(logger, environment, fmi3Error, "logStatusError", fmt, args);
    va_end(args);
}

#define RW_ERROR(c, ...) (rw_log((c), fmi3Error, "logStatusError", __VA_ARGS__), fmi3Error)

/* NULL instance -> fmi3Error without logging (there is no logger to call). */
#define RW_BEGIN(function, mask)                                                                     \
    RwInstance *c = (RwInstance *)instance;                                                          \
    if (c == NULL) {                                                                                 \
        return fmi3Error;                                                                            \
    }                                                                                                \
    if (!(c->state & (mask))) {                                                                      \
        return RW_ERROR(c, "%s: illegal call sequence (the instance is %s)", function, rw_state_name(c->state)); \
    }

static void *rw_slot(RwModel *m, const RwVariable *v)
{
    return (void *)((char *)m + v->offset);
}

static const RwVariable *rw_table(int type)
{
    return type == RW3_FLOAT64 ? rw_real_variables : type == RW3_BOOLEAN ? rw_boolean_variables : rw_integer_variables;
}

static const char *rw_type_name(int type)
{
    return type == RW3_FLOAT64 ? "Float64" : type == RW3_INT32 ? "Int32" : type == RW3_BOOLEAN ? "Boolean"
                                                                                     : "Enumeration (Int64)";
}

/* Start values of the variable table, as fmi2_glue.c sets them (same table, same order). */
static void rw_reset(RwInstance *c)
{
    rw_set_start_values(&c->model);
    c->state = RW_INSTANTIATED;
    c->outputs_stale = 1;
    c->start_time = 0.0;
    c->stop_time_defined = 0;
    c->stop_time = 0.0;
}

static fmi3Status rw_refresh_outputs(RwInstance *c, const char *function)
{
    char message[RW_MESSAGE_SIZE];
    if (c->state != RW_INITIALIZATION || !c->outputs_stale) {
        return fmi3OK;
    }
    if (rw_model_initialize(&c->model, c->start_time, message, sizeof message) != 0
        || rw_check_outputs(&c->model, message, sizeof message) != 0) {
        return RW_ERROR(c, "%s: %s", function, message);
    }
    c->outputs_stale = 0;
    return fmi3OK;
}

/* In the failed state the getters still answer (values for debugging only), with fmi3Warning. */
static fmi3Status rw_get_status(const RwInstance *c, const char *function)
{
    if (c->state != RW_FAILED) {
        return fmi3OK;
    }
    rw_log(c, fmi3Warning, "logStatusError", "%s: the instance failed in fmi3DoStep; values are for debugging only",
           function);
    return fmi3Warning;
}

static int rw_settable(const RwInstance *c, const RwVariable *v)
{
    if (v->causality == RW_CAUSALITY_INPUT) {
        return 1;
    }
    if (v->causality == RW_CAUSALITY_PARAMETER) {
        return c->state != RW_STEP || v->variability == RW_VARIABILITY_TUNABLE;
    }
    return 0;
}

/* Checks the value references (known, of the function's type) and that nValues is their element count. */
static fmi3Status rw_check_vrs(RwInstance *c, const char *function, int type, const fmi3ValueReference vr[],
                               size_t nvr, const void *values, size_t n_values, int allow_time)
{
    size_t i;
    size_t total = 0;
    if (nvr > 0 && (vr == NULL || values == NULL)) {
        return RW_ERROR(c, "%s: NULL value-reference or value array for %lu values", function, (unsigned long)nvr);
    }
    for (i = 0; i < nvr; i++) {
        if (vr[i] > (fmi3ValueReference)RW3_N_VARIABLES) {
            return RW_ERROR(c, "%s: unknown value reference %u", function, (unsigned)vr[i]);
        }
        if (vr[i] == 0 && !(allow_time && type == RW3_FLOAT64)) {
            return RW_ERROR(c, "%s: value reference 0 is the independent variable time, which cannot be set",
                            function);
        }
        if (rw3_variables[vr[i]].type != type) {
            return RW_ERROR(c, "%s: value reference %u is a %s variable, not %s", function, (unsigned)vr[i],
                            rw_type_name(rw3_variables[vr[i]].type), rw_type_name(type));
        }
        total += (size_t)rw3_variables[vr[i]].count;
    }
    if (total != n_values) {
        return RW_ERROR(c, "%s: nValues = %lu, but the value references have %lu elements", function,
                        (unsigned long)n_values, (unsigned long)total);
    }
    return fmi3OK;
}

/* Every element is checked before any is set, so a refused call changes nothing. */
static fmi3Status rw_check_set(RwInstance *c, const char *function, int type, const fmi3ValueReference vr[],
                               size_t nvr, const double *values)
{
    char message[RW_MESSAGE_SIZE];
    size_t i;
    size_t n = 0;
    int k;
    for (i = 0; i < nvr; i++) {
        const Rw3Variable *w = &rw3_variables[vr[i]];
        for (k = 0; k < w->count; k++, n++) {
            const RwVariable *v = &rw_table(type)[w->first + k];
            if (!rw_settable(c, v)) {
                return RW_ERROR(c, "%s: variable %s (%s) cannot be set in %s", function, v->name,
                                v->causality == RW_CAUSALITY_OUTPUT ? "an output" : "a fixed parameter",
                                rw_state_name(c->state));
            }
            if (rw_check_variable_value(v, 0, values[n], message, sizeof message) != 0) {
                return RW_ERROR(c, "%s: %s", function, message);
            }
        }
    }
    return fmi3OK;
}

RW_HIDDEN_END

/* ---------------------------------------------------------------- inquire, logging, instantiation */

const char *fmi3GetVersion(void)
{
    return fmi3Version;
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    size_t i;
    RW_BEGIN("fmi3SetDebugLogging", RW_ANY_STATE)
    if (nCategories == 0) {
        c->log_events = loggingOn;
        c->log_errors = loggingOn;
        return fmi3OK;
    }
    if (categories == NULL) {
        return RW_ERROR(c, "fmi3SetDebugLogging: categories is NULL for nCategories = %lu", (unsigned long)nCategories);
    }
    for (i = 0; i < nCategories; i++) {
        if (categories[i] == NULL || (strcmp(categories[i], "logEvents") != 0 && strcmp(categories[i], "logStatusError") != 0)) {
            return RW_ERROR(c, "fmi3SetDebugLogging: unknown log category \"%s\" (declared: logEvents, logStatusError)",
                            categories[i] == NULL ? "(NULL)" : categories[i]);
        }
    }
    for (i = 0; i < nCategories; i++) {
        if (strcmp(categories[i], "logEvents") == 0) {
            c->log_events = loggingOn;
        } else {
            c->log_errors = loggingOn;
        }
    }
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    rw_log_instantiate(logMessage, instanceEnvironment,
                       "fmi3InstantiateModelExchange: this FMU is Co-Simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    RwInstance *c;
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed; /* the FMU never returns early */
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    if (logMessage == NULL) {
        fprintf(stderr, "[%s] logStatusError: fmi3InstantiateCoSimulation: logMessage is NULL (a logger is "
                "required)\n", instanceName == NULL ? "?" : instanceName);
        return NULL;
    }
    if (instanceName == NULL || instanceName[0] == '\0') {
        rw_log_instantiate(logMessage, instanceEnvironment,
                           "fmi3InstantiateCoSimulation: instanceName must be a non-empty string");
        return NULL;
    }
    if (instantiationToken == NULL || strcmp(instantiationToken, RW_GUID) != 0) {
        rw_log_instantiate(logMessage, instanceEnvironment,
                           "fmi3InstantiateCoSimulation: instantiationToken = %s does not match %s",
                           instantiationToken == NULL ? "(NULL)" : instantiationToken, RW_GUID);
        return NULL;
    }
    if (eventModeUsed) {
        rw_log_instantiate(logMessage, instanceEnvironment,
                           "fmi3InstantiateCoSimulation: eventModeUsed = true, but hasEventMode is false");
        return NULL;
    }
    if (nRequiredIntermediateVariables > 0) {
        rw_log_instantiate(logMessage, instanceEnvironment,
                           "fmi3InstantiateCoSimulation: %lu intermediate variables required, but "
                           "providesIntermediateUpdate is false", (unsigned long)nRequiredIntermediateVariables);
        return NULL;
    }
    c = (RwInstance *)calloc(1, sizeof *c);
    if (c == NULL) {
        return NULL;
    }
    c->name = (char *)malloc(strlen(instanceName) + 1);
    if (c->name == NULL) {
        free(c);
        return NULL;
    }
    strcpy(c->name, instanceName);
    c->logger = logMessage;
    c->environment = instanceEnvironment;
    c->log_errors = 1;
    c->log_events = loggingOn;
    rw_reset(c);
    return c;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    rw_log_instantiate(logMessage, instanceEnvironment,
                       "fmi3InstantiateScheduledExecution: this FMU is Co-Simulation only");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    RwInstance *c = (RwInstance *)instance;
    if (c == NULL) {
        return;
    }
    free(c->name);
    free(c);
}

/* ---------------------------------------------------------------- modes */

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    char message[RW_MESSAGE_SIZE];
    RW_BEGIN("fmi3EnterInitializationMode", RW_INSTANTIATED)
    (void)toleranceDefined;
    (void)tolerance;
    if (rw_model_check_time(&c->model, startTime, "startTime", message, sizeof message) != 0) {
        return RW_ERROR(c, "fmi3EnterInitializationMode: %s", message);
    }
    if (stopTimeDefined && !(stopTime >= startTime)) {
        return RW_ERROR(c, "fmi3EnterInitializationMode: stopTime = %g is before startTime = %g", stopTime, startTime);
    }
    c->start_time = startTime;
    c->stop_time_defined = stopTimeDefined;
    c->stop_time = stopTime;
    c->state = RW_INITIALIZATION;
    c->outputs_stale = 1;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    char message[RW_MESSAGE_SIZE];
    int leg;
    RW_BEGIN("fmi3ExitInitializationMode", RW_INITIALIZATION)
    if (rw_model_check(&c->model, message, sizeof message) == 0
        && rw_check_integration(&c->model, message, sizeof message) != 0) {
        return RW_ERROR(c, "fmi3ExitInitializationMode: %s", message);
    }
    if (rw_model_initialize(&c->model, c->start_time, message, sizeof message) != 0) {
        return RW_ERROR(c, "fmi3ExitInitializationMode: %s", message);
    }
    if (rw_check_outputs(&c->model, message, sizeof message) != 0) {
        c->outputs_stale = 1;
        return RW_ERROR(c, "fmi3ExitInitializationMode: %s at initialisation", message);
    }
    c->outputs_stale = 0;
    c->state = RW_STEP;
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        rw_log(c, fmi3OK, "logEvents", "initial %s limb state %d, hip/knee/ankle torque %g %g %g N m",
               leg == RW_LEFT ? "left" : "right", c->model.out.limb_state[leg], c->model.out.torque[leg][RW_HIP],
               c->model.out.torque[leg][RW_KNEE], c->model.out.torque[leg][RW_ANKLE]);
    }
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    RW_BEGIN("fmi3EnterEventMode", RW_ANY_STATE)
    return RW_ERROR(c, "fmi3EnterEventMode: hasEventMode is false");
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    RW_BEGIN("fmi3Terminate", RW_STEP)
    c->state = RW_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    RW_BEGIN("fmi3Reset", RW_ANY_STATE)
    rw_reset(c);
    return fmi3OK;
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    RW_BEGIN("fmi3EnterStepMode", RW_ANY_STATE)
    return RW_ERROR(c, "fmi3EnterStepMode: only after event mode, and hasEventMode is false");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    RW_BEGIN("fmi3EnterConfigurationMode", RW_ANY_STATE)
    return RW_ERROR(c, "fmi3EnterConfigurationMode: the FMU has no structural parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    RW_BEGIN("fmi3ExitConfigurationMode", RW_ANY_STATE)
    return RW_ERROR(c, "fmi3ExitConfigurationMode: the FMU has no structural parameters");
}

/* ---------------------------------------------------------------- get / set of the declared types */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          fmi3Float64 values[], size_t nValues)
{
    size_t i;
    size_t n = 0;
    int k;
    RW_BEGIN("fmi3GetFloat64", RW_MASK_GET)
    if (rw_check_vrs(c, "fmi3GetFloat64", RW3_FLOAT64, valueReferences, nValueReferences, values, nValues, 1) != fmi3OK
        || rw_refresh_outputs(c, "fmi3GetFloat64") != fmi3OK) {
        return fmi3Error;
    }
    for (i = 0; i < nValueReferences; i++) {
        const Rw3Variable *w = &rw3_variables[valueReferences[i]];
        if (valueReferences[i] == 0) {
            values[n++] = c->state == RW_INITIALIZATION ? c->start_time : c->model.st.comm_time;
            continue;
        }
        for (k = 0; k < w->count; k++) {
            values[n++] = *(const double *)rw_slot(&c->model, &rw_real_variables[w->first + k]);
        }
    }
    return rw_get_status(c, "fmi3GetFloat64");
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Int32 values[], size_t nValues)
{
    size_t i;
    size_t n = 0;
    int k;
    RW_BEGIN("fmi3GetInt32", RW_MASK_GET)
    if (rw_check_vrs(c, "fmi3GetInt32", RW3_INT32, valueReferences, nValueReferences, values, nValues, 0) != fmi3OK
        || rw_refresh_outputs(c, "fmi3GetInt32") != fmi3OK) {
        return fmi3Error;
    }
    for (i = 0; i < nValueReferences; i++) {
        const Rw3Variable *w = &rw3_variables[valueReferences[i]];
        for (k = 0; k < w->count; k++) {
            values[n++] = *(const int *)rw_slot(&c->model, &rw_integer_variables[w->first + k]);
        }
    }
    return rw_get_status(c, "fmi3GetInt32");
}

/* Enumerations (limb states, CPG types, moment-arm models) travel as Int64 in FMI 3. */
fmi3Status fmi3GetInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Int64 values[], size_t nValues)
{
    size_t i;
    size_t n = 0;
    int k;
    RW_BEGIN("fmi3GetInt64", RW_MASK_GET)
    if (rw_check_vrs(c, "fmi3GetInt64", RW3_ENUMERATION, valueReferences, nValueReferences, values, nValues, 0)
            != fmi3OK
        || rw_refresh_outputs(c, "fmi3GetInt64") != fmi3OK) {
        return fmi3Error;
    }
    for (i = 0; i < nValueReferences; i++) {
        const Rw3Variable *w = &rw3_variables[valueReferences[i]];
        for (k = 0; k < w->count; k++) {
            values[n++] = *(const int *)rw_slot(&c->model, &rw_integer_variables[w->first + k]);
        }
    }
    return rw_get_status(c, "fmi3GetInt64");
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          fmi3Boolean values[], size_t nValues)
{
    size_t i;
    size_t n = 0;
    int k;
    RW_BEGIN("fmi3GetBoolean", RW_MASK_GET)
    if (rw_check_vrs(c, "fmi3GetBoolean", RW3_BOOLEAN, valueReferences, nValueReferences, values, nValues, 0)
        != fmi3OK) {
        return fmi3Error;
    }
    for (i = 0; i < nValueReferences; i++) {
        const Rw3Variable *w = &rw3_variables[valueReferences[i]];
        for (k = 0; k < w->count; k++) {
            values[n++] = *(const int *)rw_slot(&c->model, &rw_boolean_variables[w->first + k]) != 0;
        }
    }
    return rw_get_status(c, "fmi3GetBoolean");
}

/* The setters convert to double only to check ranges (Int32 and Boolean values are exact in a double). */
#define RW_SET_BODY(function, type, c_type, convert)                                                 \
    size_t i;                                                                                        \
    size_t n;                                                                                        \
    int k;                                                                                           \
    double *checked;                                                                                 \
    RW_BEGIN(function, RW_MASK_SET)                                                                  \
    if (rw_check_vrs(c, function, type, valueReferences, nValueReferences, values, nValues, 0) != fmi3OK) { \
        return fmi3Error;                                                                            \
    }                                                                                                \
    checked = (double *)malloc(sizeof(double) * (nValues > 0 ? nValues : 1));                        \
    if (checked == NULL) {                                                                           \
        return RW_ERROR(c, "%s: out of memory", function);                                           \
    }                                                                                                \
    for (n = 0; n < nValues; n++) {                                                                  \
        checked[n] = convert(values[n]);                                                             \
    }                                                                                                \
    if (rw_check_set(c, function, type, valueReferences, nValueReferences, checked) != fmi3OK) {     \
        free(checked);                                                                               \
        return fmi3Error;                                                                            \
    }                                                                                                \
    free(checked);                                                                                   \
    for (i = 0, n = 0; i < nValueReferences; i++) {                                                  \
        const Rw3Variable *w = &rw3_variables[valueReferences[i]];                                   \
        for (k = 0; k < w->count; k++, n++) {                                                        \
            *(c_type *)rw_slot(&c->model, &rw_table(type)[w->first + k]) = (c_type)values[n];         \
        }                                                                                            \
    }                                                                                                \
    c->outputs_stale = 1;                                                                            \
    return fmi3OK;

#define RW_AS_DOUBLE(x) ((double)(x))
#define RW_BOOL_AS_DOUBLE(x) ((x) ? 1.0 : 0.0)

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          const fmi3Float64 values[], size_t nValues)
{
    RW_SET_BODY("fmi3SetFloat64", RW3_FLOAT64, double, RW_AS_DOUBLE)
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Int32 values[], size_t nValues)
{
    RW_SET_BODY("fmi3SetInt32", RW3_INT32, int, RW_AS_DOUBLE)
}

/* An Int64 beyond the double's exact range fails the range check anyway (declared max 2). */
fmi3Status fmi3SetInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Int64 values[], size_t nValues)
{
    RW_SET_BODY("fmi3SetInt64", RW3_ENUMERATION, int, RW_AS_DOUBLE)
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          const fmi3Boolean values[], size_t nValues)
{
    RW_SET_BODY("fmi3SetBoolean", RW3_BOOLEAN, int, RW_BOOL_AS_DOUBLE)
}

/* ---------------------------------------------------------------- types the FMU does not declare */

/* A call with no value references is a legal no-op; any value reference is unknown for these types. */
#define RW_NO_VARIABLES(function, mask)                                                              \
    RW_BEGIN(function, mask)                                                                         \
    (void)valueReferences;                                                                           \
    (void)values;                                                                                    \
    if (nValueReferences > 0) {                                                                      \
        return RW_ERROR(c, "%s: the FMU has no variables of this type (value reference %u)", function, \
                        valueReferences == NULL ? 0u : (unsigned)valueReferences[0]);                \
    }                                                                                                \
    return fmi3OK;

#define RW_GETTER(name, c_type)                                                                      \
    fmi3Status name(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, \
                    c_type values[], size_t nValues)                                                 \
    {                                                                                                \
        (void)nValues;                                                                               \
        {                                                                                            \
            RW_NO_VARIABLES(#name, RW_MASK_GET)                                                      \
        }                                                                                            \
    }
#define RW_SETTER(name, c_type)                                                                      \
    fmi3Status name(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, \
                    const c_type values[], size_t nValues)                                           \
    {                                                                                                \
        (void)nValues;                                                                               \
        {                                                                                            \
            RW_NO_VARIABLES(#name, RW_MASK_SET)                                                      \
        }                                                                                            \
    }

RW_GETTER(fmi3GetFloat32, fmi3Float32)
RW_GETTER(fmi3GetInt8, fmi3Int8)
RW_GETTER(fmi3GetUInt8, fmi3UInt8)
RW_GETTER(fmi3GetInt16, fmi3Int16)
RW_GETTER(fmi3GetUInt16, fmi3UInt16)
RW_GETTER(fmi3GetUInt32, fmi3UInt32)
RW_GETTER(fmi3GetUInt64, fmi3UInt64)
RW_GETTER(fmi3GetString, fmi3String)
RW_SETTER(fmi3SetFloat32, fmi3Float32)
RW_SETTER(fmi3SetInt8, fmi3Int8)
RW_SETTER(fmi3SetUInt8, fmi3UInt8)
RW_SETTER(fmi3SetInt16, fmi3Int16)
RW_SETTER(fmi3SetUInt16, fmi3UInt16)
RW_SETTER(fmi3SetUInt32, fmi3UInt32)
RW_SETTER(fmi3SetUInt64, fmi3UInt64)
RW_SETTER(fmi3SetString, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues)
{
    (void)valueSizes;
    (void)nValues;
    {
        RW_NO_VARIABLES("fmi3GetBinary", RW_MASK_GET)
    }
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues)
{
    (void)valueSizes;
    (void)nValues;
    {
        RW_NO_VARIABLES("fmi3SetBinary", RW_MASK_SET)
    }
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Clock values[])
{
    RW_NO_VARIABLES("fmi3GetClock", RW_ANY_STATE)
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Clock values[])
{
    RW_NO_VARIABLES("fmi3SetClock", RW_ANY_STATE)
}

/* ---------------------------------------------------------------- dependencies */

/* No variable has direct dependencies in step mode (the outputs hold between steps). */
fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    RW_BEGIN("fmi3GetNumberOfVariableDependencies", RW_ANY_STATE)
    if (valueReference > (fmi3ValueReference)RW3_N_VARIABLES || nDependencies == NULL) {
        return RW_ERROR(c, "fmi3GetNumberOfVariableDependencies: unknown value reference %u or NULL result",
                        (unsigned)valueReference);
    }
    *nDependencies = 0;
    return fmi3OK;
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies)
{
    RW_BEGIN("fmi3GetVariableDependencies", RW_ANY_STATE)
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    if (dependent > (fmi3ValueReference)RW3_N_VARIABLES || nDependencies != 0) {
        return RW_ERROR(c, "fmi3GetVariableDependencies: value reference %u has no dependencies (asked for %lu)",
                        (unsigned)dependent, (unsigned long)nDependencies);
    }
    return fmi3OK;
}

/* ---------------------------------------------------------------- FMU state */

static const size_t rw_checked_offset = offsetof(RwSnapshot, state);

static unsigned long long rw_snapshot_checksum(const RwSnapshot *s)
{
    return rw_checksum((const char *)s + rw_checked_offset, sizeof *s - rw_checked_offset);
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    RwSnapshot *s;
    RW_BEGIN("fmi3GetFMUState", RW_ANY_STATE & ~RW_FAILED)
    if (FMUState == NULL) {
        return RW_ERROR(c, "fmi3GetFMUState: FMUState is NULL");
    }
    s = (RwSnapshot *)*FMUState;
    if (s == NULL) {
        s = (RwSnapshot *)calloc(1, sizeof *s);
        if (s == NULL) {
            return RW_ERROR(c, "fmi3GetFMUState: out of memory (%lu bytes)", (unsigned long)sizeof *s);
        }
    }
    s->magic = RW_STATE_MAGIC;
    s->version = RW_STATE_VERSION;
    s->size = (unsigned long long)sizeof *s;
    memset(s->guid, 0, sizeof s->guid);
    strncpy(s->guid, RW_GUID, sizeof s->guid - 1);
    s->state = c->state;
    s->outputs_stale = c->outputs_stale;
    s->start_time = c->start_time;
    s->stop_time_defined = c->stop_time_defined;
    s->stop_time = c->stop_time;
    s->model = c->model;
    s->checksum = rw_snapshot_checksum(s);
    *FMUState = s;
    return fmi3OK;
}

/* The checks of fmi2_glue.c's rw_snapshot_check: header, GUID, checksum, call state and flags, times,
 * then the whole model (validate.c). Returns 0, or -1 with the reason in msg. */
static int rw_snapshot_check(const RwSnapshot *s, char *msg, size_t msg_size)
{
    if (s->magic != RW_STATE_MAGIC || s->version != RW_STATE_VERSION || s->size != (unsigned long long)sizeof *s) {
        snprintf(msg, msg_size, "not an FMI 3 state of this FMU build (magic %x, version %u, size %llu; expected %x, "
                 "%u, %lu)", s->magic, s->version, s->size, RW_STATE_MAGIC, RW_STATE_VERSION, (unsigned long)sizeof *s);
        return -1;
    }
    if (memchr(s->guid, '\0', sizeof s->guid) == NULL || strcmp(s->guid, RW_GUID) != 0) {
        snprintf(msg, msg_size, "state of another FMU build (token %.40s, expected %s)", s->guid, RW_GUID);
        return -1;
    }
    if (s->checksum != rw_snapshot_checksum(s)) {
        snprintf(msg, msg_size, "state checksum %016llx does not match its contents (%016llx): corrupted", s->checksum,
                 rw_snapshot_checksum(s));
        return -1;
    }
    if (s->state != RW_INSTANTIATED && s->state != RW_INITIALIZATION && s->state != RW_STEP
        && s->state != RW_TERMINATED) {
        snprintf(msg, msg_size, "state field state = %d is not a call state", s->state);
        return -1;
    }
    if ((s->outputs_stale != 0 && s->outputs_stale != 1) || (s->stop_time_defined != 0 && s->stop_time_defined != 1)) {
        snprintf(msg, msg_size, "state flags outputs_stale = %d, stop_time_defined = %d are not 0 or 1", s->outputs_stale,
                 s->stop_time_defined);
        return -1;
    }
    if (!isfinite(s->start_time) || (s->stop_time_defined && !(isfinite(s->stop_time) && s->stop_time >= s->start_time))) {
        snprintf(msg, msg_size, "state times start %g, stop %g (defined %d) are not finite or out of order", s->start_time,
                 s->stop_time, s->stop_time_defined);
        return -1;
    }
    if ((s->state == RW_STEP || s->state == RW_TERMINATED) && s->model.start_time != s->start_time) {
        snprintf(msg, msg_size, "state start times %g and %g differ", s->model.start_time, s->start_time);
        return -1;
    }
    if (s->state == RW_INITIALIZATION && !s->outputs_stale && rw_check_outputs(&s->model, msg, msg_size) != 0) {
        return -1; /* the getters return these outputs as they are */
    }
    return rw_model_validate(&s->model, s->state == RW_STEP || s->state == RW_TERMINATED, msg, msg_size);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    char message[RW_MESSAGE_SIZE];
    const RwSnapshot *s = (const RwSnapshot *)FMUState;
    RW_BEGIN("fmi3SetFMUState", RW_ANY_STATE)
    if (s == NULL) {
        return RW_ERROR(c, "fmi3SetFMUState: FMUState is NULL");
    }
    if (rw_snapshot_check(s, message, sizeof message) != 0) {
        return RW_ERROR(c, "fmi3SetFMUState: %s; the instance is unchanged", message);
    }
    c->state = s->state;
    c->outputs_stale = s->outputs_stale;
    c->start_time = s->start_time;
    c->stop_time_defined = s->stop_time_defined;
    c->stop_time = s->stop_time;
    c->model = s->model;
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    RW_BEGIN("fmi3FreeFMUState", RW_ANY_STATE)
    if (FMUState != NULL) {
        free(*FMUState);
        *FMUState = NULL;
    }
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    RW_BEGIN("fmi3SerializedFMUStateSize", RW_ANY_STATE)
    (void)FMUState;
    if (size == NULL) {
        return RW_ERROR(c, "fmi3SerializedFMUStateSize: size is NULL");
    }
    *size = sizeof(RwSnapshot);
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size)
{
    RW_BEGIN("fmi3SerializeFMUState", RW_ANY_STATE)
    if (FMUState == NULL || serializedState == NULL) {
        return RW_ERROR(c, "fmi3SerializeFMUState: FMUState or serializedState is NULL");
    }
    if (size < sizeof(RwSnapshot)) {
        return RW_ERROR(c, "fmi3SerializeFMUState: size = %lu, at least %lu bytes are needed", (unsigned long)size,
                        (unsigned long)sizeof(RwSnapshot));
    }
    memcpy(serializedState, FMUState, sizeof(RwSnapshot));
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState)
{
    char message[RW_MESSAGE_SIZE];
    RwSnapshot *probe;
    RW_BEGIN("fmi3DeserializeFMUState", RW_ANY_STATE)
    if (serializedState == NULL || FMUState == NULL) {
        return RW_ERROR(c, "fmi3DeserializeFMUState: serializedState or FMUState is NULL");
    }
    if (size != sizeof(RwSnapshot)) {
        return RW_ERROR(c, "fmi3DeserializeFMUState: size = %lu, expected %lu bytes (a state of this FMU build)",
                        (unsigned long)size, (unsigned long)sizeof(RwSnapshot));
    }
    probe = (RwSnapshot *)malloc(sizeof *probe);
    if (probe == NULL) {
        return RW_ERROR(c, "fmi3DeserializeFMUState: out of memory");
    }
    memcpy(probe, serializedState, sizeof *probe);
    if (rw_snapshot_check(probe, message, sizeof message) != 0) {
        free(probe);
        return RW_ERROR(c, "fmi3DeserializeFMUState: %s", message);
    }
    if (*FMUState != NULL) {
        memcpy(*FMUState, probe, sizeof *probe);
        free(probe);
    } else {
        *FMUState = probe;
    }
    return fmi3OK;
}

/* ---------------------------------------------------------------- co-simulation */

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    char message[RW_MESSAGE_SIZE];
    int before[RW_N_LEGS];
    int leg;
    double previous;
    RW_BEGIN("fmi3DoStep", RW_STEP)
    (void)noSetFMUStatePriorToCurrentPoint;
    if (eventHandlingNeeded == NULL || terminateSimulation == NULL || earlyReturn == NULL
        || lastSuccessfulTime == NULL) {
        return RW_ERROR(c, "fmi3DoStep: an output argument (eventHandlingNeeded, terminateSimulation, earlyReturn, "
                        "lastSuccessfulTime) is NULL");
    }
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        before[leg] = c->model.st.limbs.state[leg];
    }
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    previous = c->model.st.comm_time;
    if (rw_model_do_step(&c->model, currentCommunicationPoint, communicationStepSize, c->stop_time_defined,
                         c->stop_time, message, sizeof message) != 0) {
        *lastSuccessfulTime = c->model.st.comm_time;
        return RW_ERROR(c, "fmi3DoStep: %s", message);
    }
    /* never fmi3OK with a non-finite output (as fmi2DoStep) */
    if (rw_check_outputs(&c->model, message, sizeof message) != 0) {
        c->model.st.comm_time = previous;
        *lastSuccessfulTime = previous;
        c->state = RW_FAILED;
        return RW_ERROR(c, "fmi3DoStep: %s after the step from t = %.17g s by %g s; the instance has failed "
                        "(fmi3Reset or fmi3SetFMUState restore it)", message, currentCommunicationPoint,
                        communicationStepSize);
    }
    *lastSuccessfulTime = c->model.st.comm_time;
    if (c->log_events) {
        for (leg = 0; leg < RW_N_LEGS; leg++) {
            if (c->model.st.limbs.state[leg] != before[leg]) {
                rw_log(c, fmi3OK, "logEvents", "%s limb state %d -> %d before t = %.6f s",
                       leg == RW_LEFT ? "left" : "right", before[leg], c->model.st.limbs.state[leg],
                       rw_model_time(&c->model));
            }
        }
    }
    return fmi3OK;
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues)
{
    RW_BEGIN("fmi3GetOutputDerivatives", RW_ANY_STATE)
    (void)valueReferences;
    (void)nValueReferences;
    (void)orders;
    (void)values;
    (void)nValues;
    return RW_ERROR(c, "fmi3GetOutputDerivatives: not provided (maxOutputDerivativeOrder is 0)");
}

/* ---------------------------------------------------------------- not provided */

#define RW_NOT_PROVIDED(function, why)                                                               \
    RW_BEGIN(function, RW_ANY_STATE)                                                                 \
    return RW_ERROR(c, "%s: %s", function, why);

#define RW_CS_ONLY "this FMU is Co-Simulation only"
#define RW_NO_CLOCKS "the FMU has no clocks"

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed;
    (void)sensitivity; (void)nSensitivity;
    {
        RW_NOT_PROVIDED("fmi3GetDirectionalDerivative", "not provided (providesDirectionalDerivatives is false)")
    }
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed;
    (void)sensitivity; (void)nSensitivity;
    {
        RW_NOT_PROVIDED("fmi3GetAdjointDerivative", "not provided (providesAdjointDerivatives is false)")
    }
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences; (void)nValueReferences; (void)intervals; (void)qualifiers;
    {
        RW_NOT_PROVIDED("fmi3GetIntervalDecimal", RW_NO_CLOCKS)
    }
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions; (void)qualifiers;
    {
        RW_NOT_PROVIDED("fmi3GetIntervalFraction", RW_NO_CLOCKS)
    }
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[])
{
    (void)valueReferences; (void)nValueReferences; (void)shifts;
    {
        RW_NOT_PROVIDED("fmi3GetShiftDecimal", RW_NO_CLOCKS)
    }
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[])
{
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    {
        RW_NOT_PROVIDED("fmi3GetShiftFraction", RW_NO_CLOCKS)
    }
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[])
{
    (void)valueReferences; (void)nValueReferences; (void)intervals;
    {
        RW_NOT_PROVIDED("fmi3SetIntervalDecimal", RW_NO_CLOCKS)
    }
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[])
{
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    {
        RW_NOT_PROVIDED("fmi3SetIntervalFraction", RW_NO_CLOCKS)
    }
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[])
{
    (void)valueReferences; (void)nValueReferences; (void)shifts;
    {
        RW_NOT_PROVIDED("fmi3SetShiftDecimal", RW_NO_CLOCKS)
    }
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    {
        RW_NOT_PROVIDED("fmi3SetShiftFraction", RW_NO_CLOCKS)
    }
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    RW_NOT_PROVIDED("fmi3EvaluateDiscreteStates", "hasEventMode is false")
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime)
{
    (void)discreteStatesNeedUpdate; (void)terminateSimulation; (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged; (void)nextEventTimeDefined; (void)nextEventTime;
    {
        RW_NOT_PROVIDED("fmi3UpdateDiscreteStates", "hasEventMode is false")
    }
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    RW_NOT_PROVIDED("fmi3EnterContinuousTimeMode", RW_CS_ONLY)
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint; (void)enterEventMode; (void)terminateSimulation;
    {
        RW_NOT_PROVIDED("fmi3CompletedIntegratorStep", RW_CS_ONLY)
    }
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    (void)time;
    {
        RW_NOT_PROVIDED("fmi3SetTime", RW_CS_ONLY)
    }
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    (void)continuousStates; (void)nContinuousStates;
    {
        RW_NOT_PROVIDED("fmi3SetContinuousStates", RW_CS_ONLY)
    }
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    (void)derivatives; (void)nContinuousStates;
    {
        RW_NOT_PROVIDED("fmi3GetContinuousStateDerivatives", RW_CS_ONLY)
    }
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators)
{
    (void)eventIndicators; (void)nEventIndicators;
    {
        RW_NOT_PROVIDED("fmi3GetEventIndicators", RW_CS_ONLY)
    }
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates)
{
    (void)continuousStates; (void)nContinuousStates;
    {
        RW_NOT_PROVIDED("fmi3GetContinuousStates", RW_CS_ONLY)
    }
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates)
{
    (void)nominals; (void)nContinuousStates;
    {
        RW_NOT_PROVIDED("fmi3GetNominalsOfContinuousStates", RW_CS_ONLY)
    }
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    (void)nEventIndicators;
    {
        RW_NOT_PROVIDED("fmi3GetNumberOfEventIndicators", RW_CS_ONLY)
    }
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    (void)nContinuousStates;
    {
        RW_NOT_PROVIDED("fmi3GetNumberOfContinuousStates", RW_CS_ONLY)
    }
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference; (void)activationTime;
    {
        RW_NOT_PROVIDED("fmi3ActivateModelPartition", RW_CS_ONLY)
    }
}
