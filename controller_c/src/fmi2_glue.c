/* FMI 2.0 Co-Simulation interface of the controller: call-state masks, argument checks,
 * variable dispatch through the generated tables, FMU state copy/serialisation.
 * Only this file knows FMI; the model lives in model.c. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h"
#include "rw_variables.h"
#include "validate.h"

RW_HIDDEN_BEGIN

/* Call states as bit flags; each function lists the states it may be called in. */
enum {
    RW_INSTANTIATED = 1 << 0,
    RW_INITIALIZATION = 1 << 1,
    RW_STEP = 1 << 2,
    RW_TERMINATED = 1 << 3,
    /* FMI 2.0 "error": fmi2DoStep returned fmi2Error because an output became non-finite. Allowed then:
     * fmi2Reset, fmi2SetFMUstate (back to a good state), the getters (values for debugging only, returned
     * with fmi2Warning), the FMU-state and status functions, fmi2SetDebugLogging, fmi2FreeInstance. */
    RW_FAILED = 1 << 4
};
#define RW_ANY_STATE (RW_INSTANTIATED | RW_INITIALIZATION | RW_STEP | RW_TERMINATED | RW_FAILED)
#define RW_MASK_GET (RW_INITIALIZATION | RW_STEP | RW_TERMINATED | RW_FAILED)
#define RW_MASK_SET (RW_INSTANTIATED | RW_INITIALIZATION | RW_STEP)

#define RW_STATE_MAGIC 0x52574354u /* "RWCT" */
#define RW_STATE_VERSION 2u
#define RW_GUID_SIZE 40
#define RW_MESSAGE_SIZE 512

typedef struct {
    char *name;
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment environment;
    int log_events;
    int log_errors;
    int state;
    int outputs_stale; /* initialisation outputs need recomputing after a set */
    double start_time;
    int stop_time_defined;
    double stop_time;
    RwModel model;
} RwInstance;

/* What an FMU state holds: everything except the name, logger and environment, behind a header that
 * names the build (GUID) and a checksum over every byte after it (the same bytes as serialized). */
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
        return "failed (fmi2DoStep returned fmi2Error; fmi2Reset or fmi2SetFMUstate restore it)";
    default:
        return "unknown";
    }
}

/* Formats the message and hands it to the logger as its (format) string, with every '%'
 * doubled so that a printf-style logger prints it unchanged. Without a logger (functions->logger NULL
 * at instantiation) the message goes to stderr, so that no refusal is silent. */
static void rw_emit(fmi2CallbackLogger logger, fmi2ComponentEnvironment environment, const char *name,
                    fmi2Status status, const char *category, const char *fmt, va_list args)
{
    char message[RW_MESSAGE_SIZE];
    char escaped[2 * RW_MESSAGE_SIZE];
    size_t i;
    size_t j = 0;
    vsnprintf(message, sizeof message, fmt, args);
    if (logger == NULL) {
        (void)status;
        fprintf(stderr, "[%s] %s: %s\n", name, category, message);
        return;
    }
    for (i = 0; message[i] != '\0' && j + 2 < sizeof escaped; i++) {
        if (message[i] == '%') {
            escaped[j++] = '%';
        }
        escaped[j++] = message[i];
    }
    escaped[j] = '\0';
    logger(environment, name, status, category, escaped);
}

static void rw_log(const RwInstance *c, fmi2Status status, const char *category, const char *fmt, ...)
{
    va_list args;
    if (status == fmi2Error || status == fmi2Warning ? !c->log_errors : !c->log_events) {
        return;
    }
    va_start(args, fmt);
    rw_emit(c->logger, c->environment, c->name, status, category, fmt, args);
    va_end(args);
}

static void rw_log_instantiate(const fmi2CallbackFunctions *f, const char *name, const char *fmt, ...)
{
    va_list args;
    va_start(args, fmt);
    rw_emit(f->logger, f->componentEnvironment, name, fmi2Error, "logStatusError", fmt, args);
    va_end(args);
}

#define RW_ERROR(c, ...) (rw_log((c), fmi2Error, "logStatusError", __VA_ARGS__), fmi2Error)

/* NULL instance -> fmi2Error without logging (there is no logger to call). */
#define RW_BEGIN(function, mask)                                                                     \
    RwInstance *c = (RwInstance *)component;                                                         \
    if (c == NULL) {                                                                                 \
        return fmi2Error;                                                                            \
    }                                                                                                \
    if (!(c->state & (mask))) {                                                                      \
        return RW_ERROR(c, "%s: illegal call sequence (the instance is %s)", function, rw_state_name(c->state)); \
    }

static double *rw_real_slot(RwInstance *c, const RwVariable *v)
{
    return (double *)(void *)((char *)&c->model + v->offset);
}

static int *rw_int_slot(RwInstance *c, const RwVariable *v)
{
    return (int *)(void *)((char *)&c->model + v->offset);
}

static void rw_reset(RwInstance *c)
{
    rw_set_start_values(&c->model);
    c->state = RW_INSTANTIATED;
    c->outputs_stale = 1;
    c->start_time = 0.0;
    c->stop_time_defined = 0;
    c->stop_time = 0.0;
}

/* Initialisation-mode outputs are computed on demand from the current inputs and parameters. */
static fmi2Status rw_refresh_outputs(RwInstance *c, const char *function)
{
    char message[RW_MESSAGE_SIZE];
    if (c->state != RW_INITIALIZATION || !c->outputs_stale) {
        return fmi2OK;
    }
    if (rw_model_initialize(&c->model, c->start_time, message, sizeof message) != 0
        || rw_check_outputs(&c->model, message, sizeof message) != 0) {
        return RW_ERROR(c, "%s: %s", function, message);
    }
    c->outputs_stale = 0;
    return fmi2OK;
}

/* In the failed state the getters still answer (FMI 2.0: values for debugging only), with fmi2Warning. */
static fmi2Status rw_get_status(const RwInstance *c, const char *function)
{
    if (c->state != RW_FAILED) {
        return fmi2OK;
    }
    if (c->log_errors) {
        rw_log(c, fmi2Warning, "logStatusError", "%s: the instance failed in fmi2DoStep; values are for debugging only",
               function);
    }
    return fmi2Warning;
}

/* May variable v be set in the current state? */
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

static fmi2Status rw_check_set(RwInstance *c, const char *function, const RwVariable *v, double value)
{
    char message[RW_MESSAGE_SIZE];
    if (!rw_settable(c, v)) {
        return RW_ERROR(c, "%s: variable %s (%s) cannot be set in %s", function, v->name,
                        v->causality == RW_CAUSALITY_OUTPUT ? "an output" : "a fixed parameter",
                        rw_state_name(c->state));
    }
    if (rw_check_variable_value(v, 0, value, message, sizeof message) != 0) {
        return RW_ERROR(c, "%s: %s", function, message);
    }
    return fmi2OK;
}

static fmi2Status rw_check_vrs(RwInstance *c, const char *function, const fmi2ValueReference vr[], size_t nvr,
                               const void *values, int n_variables)
{
    size_t i;
    if (nvr > 0 && (vr == NULL || values == NULL)) {
        return RW_ERROR(c, "%s: NULL value-reference or value array for %lu values", function, (unsigned long)nvr);
    }
    for (i = 0; i < nvr; i++) {
        if (vr[i] >= (fmi2ValueReference)n_variables) {
            return RW_ERROR(c, "%s: unknown value reference %u", function, (unsigned)vr[i]);
        }
    }
    return fmi2OK;
}

RW_HIDDEN_END

/* ---------------------------------------------------------------- common functions */

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component component, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    size_t i;
    RW_BEGIN("fmi2SetDebugLogging", RW_ANY_STATE)
    if (nCategories == 0) {
        c->log_events = loggingOn != fmi2False;
        c->log_errors = loggingOn != fmi2False;
        return fmi2OK;
    }
    if (categories == NULL) {
        return RW_ERROR(c, "fmi2SetDebugLogging: categories is NULL for nCategories = %lu", (unsigned long)nCategories);
    }
    for (i = 0; i < nCategories; i++) {
        if (categories[i] == NULL || (strcmp(categories[i], "logEvents") != 0 && strcmp(categories[i], "logStatusError") != 0)) {
            return RW_ERROR(c, "fmi2SetDebugLogging: unknown log category \"%s\" (declared: logEvents, logStatusError)",
                            categories[i] == NULL ? "(NULL)" : categories[i]);
        }
    }
    for (i = 0; i < nCategories; i++) {
        if (strcmp(categories[i], "logEvents") == 0) {
            c->log_events = loggingOn != fmi2False;
        } else {
            c->log_errors = loggingOn != fmi2False;
        }
    }
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    RwInstance *c;
    (void)fmuResourceLocation;
    (void)visible;
    if (functions == NULL) {
        fprintf(stderr, "[%s] logStatusError: fmi2Instantiate: functions is NULL (the callback structure is "
                "required)\n", instanceName == NULL ? "?" : instanceName);
        return NULL;
    }
    if (instanceName == NULL || instanceName[0] == '\0') {
        rw_log_instantiate(functions, "?", "fmi2Instantiate: instanceName must be a non-empty string");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        rw_log_instantiate(functions, instanceName,
                           "fmi2Instantiate: fmuType = %d, but this FMU supports only fmi2CoSimulation", (int)fmuType);
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, RW_GUID) != 0) {
        rw_log_instantiate(functions, instanceName, "fmi2Instantiate: fmuGUID = %s does not match %s",
                           fmuGUID == NULL ? "(NULL)" : fmuGUID, RW_GUID);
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
    c->logger = functions->logger;
    c->environment = functions->componentEnvironment;
    c->log_errors = 1;
    c->log_events = loggingOn != fmi2False;
    rw_reset(c);
    return c;
}

void fmi2FreeInstance(fmi2Component component)
{
    RwInstance *c = (RwInstance *)component;
    if (c == NULL) {
        return;
    }
    free(c->name);
    free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component component, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    RW_BEGIN("fmi2SetupExperiment", RW_INSTANTIATED)
    (void)toleranceDefined;
    (void)tolerance;
    if (!isfinite(startTime)) {
        return RW_ERROR(c, "fmi2SetupExperiment: startTime = %g is not finite", startTime);
    }
    if (stopTimeDefined && !(stopTime >= startTime)) {
        return RW_ERROR(c, "fmi2SetupExperiment: stopTime = %g is before startTime = %g", stopTime, startTime);
    }
    c->start_time = startTime;
    c->stop_time_defined = stopTimeDefined != fmi2False;
    c->stop_time = stopTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component component)
{
    RW_BEGIN("fmi2EnterInitializationMode", RW_INSTANTIATED)
    c->state = RW_INITIALIZATION;
    c->outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component component)
{
    char message[RW_MESSAGE_SIZE];
    int leg;
    RW_BEGIN("fmi2ExitInitializationMode", RW_INITIALIZATION)
    if (rw_model_check(&c->model, message, sizeof message) == 0
        && rw_check_integration(&c->model, message, sizeof message) != 0) {
        return RW_ERROR(c, "fmi2ExitInitializationMode: %s", message);
    }
    if (rw_model_initialize(&c->model, c->start_time, message, sizeof message) != 0) {
        return RW_ERROR(c, "fmi2ExitInitializationMode: %s", message);
    }
    if (rw_check_outputs(&c->model, message, sizeof message) != 0) {
        c->outputs_stale = 1;
        return RW_ERROR(c, "fmi2ExitInitializationMode: %s at initialisation", message);
    }
    c->outputs_stale = 0;
    c->state = RW_STEP;
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        rw_log(c, fmi2OK, "logEvents", "initial %s limb state %d, hip/knee/ankle torque %g %g %g N m",
               leg == RW_LEFT ? "left" : "right", c->model.out.limb_state[leg], c->model.out.torque[leg][RW_HIP],
               c->model.out.torque[leg][RW_KNEE], c->model.out.torque[leg][RW_ANKLE]);
    }
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component component)
{
    RW_BEGIN("fmi2Terminate", RW_STEP)
    c->state = RW_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component component)
{
    RW_BEGIN("fmi2Reset", RW_ANY_STATE)
    rw_reset(c);
    return fmi2OK;
}

/* ---------------------------------------------------------------- get / set */

fmi2Status fmi2GetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    size_t i;
    RW_BEGIN("fmi2GetReal", RW_MASK_GET)
    if (rw_check_vrs(c, "fmi2GetReal", vr, nvr, value, RW_N_REAL) != fmi2OK
        || rw_refresh_outputs(c, "fmi2GetReal") != fmi2OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        value[i] = *rw_real_slot(c, &rw_real_variables[vr[i]]);
    }
    return rw_get_status(c, "fmi2GetReal");
}

fmi2Status fmi2GetInteger(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    size_t i;
    RW_BEGIN("fmi2GetInteger", RW_MASK_GET)
    if (rw_check_vrs(c, "fmi2GetInteger", vr, nvr, value, RW_N_INTEGER) != fmi2OK
        || rw_refresh_outputs(c, "fmi2GetInteger") != fmi2OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        value[i] = *rw_int_slot(c, &rw_integer_variables[vr[i]]);
    }
    return rw_get_status(c, "fmi2GetInteger");
}

fmi2Status fmi2GetBoolean(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    size_t i;
    RW_BEGIN("fmi2GetBoolean", RW_MASK_GET)
    if (rw_check_vrs(c, "fmi2GetBoolean", vr, nvr, value, RW_N_BOOLEAN) != fmi2OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        value[i] = *rw_int_slot(c, &rw_boolean_variables[vr[i]]) ? fmi2True : fmi2False;
    }
    return rw_get_status(c, "fmi2GetBoolean");
}

fmi2Status fmi2GetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    RW_BEGIN("fmi2GetString", RW_MASK_GET)
    (void)vr;
    (void)value;
    if (nvr > 0) {
        return RW_ERROR(c, "fmi2GetString: the FMU has no String variables (asked for %lu)", (unsigned long)nvr);
    }
    return fmi2OK;
}

/* Setters check every value first and apply none if one is refused. */
fmi2Status fmi2SetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    size_t i;
    RW_BEGIN("fmi2SetReal", RW_MASK_SET)
    if (rw_check_vrs(c, "fmi2SetReal", vr, nvr, value, RW_N_REAL) != fmi2OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        if (rw_check_set(c, "fmi2SetReal", &rw_real_variables[vr[i]], value[i]) != fmi2OK) {
            return fmi2Error;
        }
    }
    for (i = 0; i < nvr; i++) {
        *rw_real_slot(c, &rw_real_variables[vr[i]]) = value[i];
    }
    c->outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    size_t i;
    RW_BEGIN("fmi2SetInteger", RW_MASK_SET)
    if (rw_check_vrs(c, "fmi2SetInteger", vr, nvr, value, RW_N_INTEGER) != fmi2OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        if (rw_check_set(c, "fmi2SetInteger", &rw_integer_variables[vr[i]], (double)value[i]) != fmi2OK) {
            return fmi2Error;
        }
    }
    for (i = 0; i < nvr; i++) {
        *rw_int_slot(c, &rw_integer_variables[vr[i]]) = value[i];
    }
    c->outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    size_t i;
    RW_BEGIN("fmi2SetBoolean", RW_MASK_SET)
    if (rw_check_vrs(c, "fmi2SetBoolean", vr, nvr, value, RW_N_BOOLEAN) != fmi2OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        if (rw_check_set(c, "fmi2SetBoolean", &rw_boolean_variables[vr[i]], value[i] ? 1.0 : 0.0) != fmi2OK) {
            return fmi2Error;
        }
    }
    for (i = 0; i < nvr; i++) {
        *rw_int_slot(c, &rw_boolean_variables[vr[i]]) = value[i] != fmi2False;
    }
    c->outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    RW_BEGIN("fmi2SetString", RW_MASK_SET)
    (void)vr;
    (void)value;
    if (nvr > 0) {
        return RW_ERROR(c, "fmi2SetString: the FMU has no String variables (asked to set %lu)", (unsigned long)nvr);
    }
    return fmi2OK;
}

/* ---------------------------------------------------------------- FMU state */

static const size_t rw_checked_offset = offsetof(RwSnapshot, state);

static unsigned long long rw_snapshot_checksum(const RwSnapshot *s)
{
    return rw_checksum((const char *)s + rw_checked_offset, sizeof *s - rw_checked_offset);
}

fmi2Status fmi2GetFMUstate(fmi2Component component, fmi2FMUstate *FMUstate)
{
    RwSnapshot *s;
    RW_BEGIN("fmi2GetFMUstate", RW_ANY_STATE & ~RW_FAILED)
    if (FMUstate == NULL) {
        return RW_ERROR(c, "fmi2GetFMUstate: FMUstate is NULL");
    }
    s = (RwSnapshot *)*FMUstate;
    if (s == NULL) {
        s = (RwSnapshot *)calloc(1, sizeof *s);
        if (s == NULL) {
            return RW_ERROR(c, "fmi2GetFMUstate: out of memory (%lu bytes)", (unsigned long)sizeof *s);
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
    *FMUstate = s;
    return fmi2OK;
}

/* Every check a state must pass before it may replace the instance's data (docs/controller.md
 * "FMU states"); returns 0, or -1 with the reason in msg. */
static int rw_snapshot_check(const RwSnapshot *s, char *msg, size_t msg_size)
{
    if (s->magic != RW_STATE_MAGIC || s->version != RW_STATE_VERSION || s->size != (unsigned long long)sizeof *s) {
        snprintf(msg, msg_size, "not a state of this FMU build (magic %x, version %u, size %llu; expected %x, %u, %lu)",
                 s->magic, s->version, s->size, RW_STATE_MAGIC, RW_STATE_VERSION, (unsigned long)sizeof *s);
        return -1;
    }
    if (memchr(s->guid, '\0', sizeof s->guid) == NULL || strcmp(s->guid, RW_GUID) != 0) {
        snprintf(msg, msg_size, "state of another FMU build (GUID %.40s, expected %s)", s->guid, RW_GUID);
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

fmi2Status fmi2SetFMUstate(fmi2Component component, fmi2FMUstate FMUstate)
{
    char message[RW_MESSAGE_SIZE];
    const RwSnapshot *s = (const RwSnapshot *)FMUstate;
    RW_BEGIN("fmi2SetFMUstate", RW_ANY_STATE)
    if (s == NULL) {
        return RW_ERROR(c, "fmi2SetFMUstate: FMUstate is NULL");
    }
    if (rw_snapshot_check(s, message, sizeof message) != 0) {
        return RW_ERROR(c, "fmi2SetFMUstate: %s; the instance is unchanged", message);
    }
    c->state = s->state;
    c->outputs_stale = s->outputs_stale;
    c->start_time = s->start_time;
    c->stop_time_defined = s->stop_time_defined;
    c->stop_time = s->stop_time;
    c->model = s->model;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component component, fmi2FMUstate *FMUstate)
{
    RW_BEGIN("fmi2FreeFMUstate", RW_ANY_STATE)
    if (FMUstate != NULL) {
        free(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component component, fmi2FMUstate FMUstate, size_t *size)
{
    RW_BEGIN("fmi2SerializedFMUstateSize", RW_ANY_STATE)
    (void)FMUstate;
    if (size == NULL) {
        return RW_ERROR(c, "fmi2SerializedFMUstateSize: size is NULL");
    }
    *size = sizeof(RwSnapshot);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component component, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size)
{
    RW_BEGIN("fmi2SerializeFMUstate", RW_ANY_STATE)
    if (FMUstate == NULL || serializedState == NULL) {
        return RW_ERROR(c, "fmi2SerializeFMUstate: FMUstate or serializedState is NULL");
    }
    if (size < sizeof(RwSnapshot)) {
        return RW_ERROR(c, "fmi2SerializeFMUstate: size = %lu, at least %lu bytes are needed", (unsigned long)size,
                        (unsigned long)sizeof(RwSnapshot));
    }
    memcpy(serializedState, FMUstate, sizeof(RwSnapshot));
    return fmi2OK;
}

/* The bytes are checked as fmi2SetFMUstate checks a state, so a refused byte string never becomes an
 * FMUstate; *FMUstate is left as it was on refusal. */
fmi2Status fmi2DeSerializeFMUstate(fmi2Component component, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    char message[RW_MESSAGE_SIZE];
    RwSnapshot *probe;
    RW_BEGIN("fmi2DeSerializeFMUstate", RW_ANY_STATE)
    if (serializedState == NULL || FMUstate == NULL) {
        return RW_ERROR(c, "fmi2DeSerializeFMUstate: serializedState or FMUstate is NULL");
    }
    if (size != sizeof(RwSnapshot)) {
        return RW_ERROR(c, "fmi2DeSerializeFMUstate: size = %lu, expected %lu bytes (a state of this FMU build)",
                        (unsigned long)size, (unsigned long)sizeof(RwSnapshot));
    }
    probe = (RwSnapshot *)malloc(sizeof *probe);
    if (probe == NULL) {
        return RW_ERROR(c, "fmi2DeSerializeFMUstate: out of memory");
    }
    memcpy(probe, serializedState, sizeof *probe);
    if (rw_snapshot_check(probe, message, sizeof message) != 0) {
        free(probe);
        return RW_ERROR(c, "fmi2DeSerializeFMUstate: %s", message);
    }
    if (*FMUstate != NULL) {
        memcpy(*FMUstate, probe, sizeof *probe);
        free(probe);
    } else {
        *FMUstate = probe;
    }
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component component, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    RW_BEGIN("fmi2GetDirectionalDerivative", RW_ANY_STATE)
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return RW_ERROR(c, "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative is false)");
}

/* ---------------------------------------------------------------- co-simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    RW_BEGIN("fmi2SetRealInputDerivatives", RW_ANY_STATE)
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return RW_ERROR(c, "fmi2SetRealInputDerivatives: inputs are held over a step (canInterpolateInputs is false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    RW_BEGIN("fmi2GetRealOutputDerivatives", RW_ANY_STATE)
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return RW_ERROR(c, "fmi2GetRealOutputDerivatives: not provided (maxOutputDerivativeOrder is 0)");
}

fmi2Status fmi2DoStep(fmi2Component component, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    char message[RW_MESSAGE_SIZE];
    int before[RW_N_LEGS];
    int leg;
    double previous;
    RW_BEGIN("fmi2DoStep", RW_STEP)
    (void)noSetFMUStatePriorToCurrentPoint;
    previous = c->model.st.comm_time;
    for (leg = 0; leg < RW_N_LEGS; leg++) {
        before[leg] = c->model.st.limbs.state[leg];
    }
    if (rw_model_do_step(&c->model, currentCommunicationPoint, communicationStepSize, c->stop_time_defined,
                         c->stop_time, message, sizeof message) != 0) {
        return RW_ERROR(c, "fmi2DoStep: %s", message);
    }
    /* never fmi2OK with a non-finite output: the step is not successful (the last successful time stays
     * the step's start) and the instance cannot go on until fmi2Reset or fmi2SetFMUstate */
    if (rw_check_outputs(&c->model, message, sizeof message) != 0) {
        c->model.st.comm_time = previous;
        c->state = RW_FAILED;
        return RW_ERROR(c, "fmi2DoStep: %s after the step from t = %.17g s by %g s; the instance has failed "
                        "(fmi2Reset or fmi2SetFMUstate restore it)", message, currentCommunicationPoint,
                        communicationStepSize);
    }
    if (c->log_events) {
        for (leg = 0; leg < RW_N_LEGS; leg++) {
            if (c->model.st.limbs.state[leg] != before[leg]) {
                rw_log(c, fmi2OK, "logEvents", "%s limb state %d -> %d before t = %.6f s",
                       leg == RW_LEFT ? "left" : "right", before[leg], c->model.st.limbs.state[leg],
                       rw_model_time(&c->model));
            }
        }
    }
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component component)
{
    RW_BEGIN("fmi2CancelStep", RW_ANY_STATE)
    return RW_ERROR(c, "fmi2CancelStep: fmi2DoStep always completes synchronously, there is nothing to cancel");
}

/* Status information (FMI 2.0, "Retrieving Status Information from the Slave"). Steps are synchronous
 * and never return fmi2Pending or fmi2Discard, so: fmi2DoStepStatus and fmi2PendingStatus have nothing to
 * report (fmi2Discard); fmi2LastSuccessfulTime is the end of the last completed step; fmi2Terminated is
 * false (the FMU never asks to end). A kind that the standard defines for another type is not available
 * (fmi2Discard); a value that is no fmi2StatusKind, or a NULL value pointer, is fmi2Error. */
#define RW_MASK_STATUS (RW_STEP | RW_TERMINATED | RW_FAILED)

static fmi2Status rw_check_status_kind(RwInstance *c, const char *function, fmi2StatusKind s, const void *value)
{
    if ((int)s < (int)fmi2DoStepStatus || (int)s > (int)fmi2Terminated) {
        return RW_ERROR(c, "%s: status kind %d is not an fmi2StatusKind (0 to 3)", function, (int)s);
    }
    if (value == NULL) {
        return RW_ERROR(c, "%s: value is NULL", function);
    }
    return fmi2OK;
}

fmi2Status fmi2GetStatus(fmi2Component component, const fmi2StatusKind s, fmi2Status *value)
{
    RW_BEGIN("fmi2GetStatus", RW_MASK_STATUS)
    if (rw_check_status_kind(c, "fmi2GetStatus", s, value) != fmi2OK) {
        return fmi2Error;
    }
    return fmi2Discard; /* fmi2DoStepStatus: no asynchronous step (fmi2DoStep never returns fmi2Pending) */
}

fmi2Status fmi2GetRealStatus(fmi2Component component, const fmi2StatusKind s, fmi2Real *value)
{
    RW_BEGIN("fmi2GetRealStatus", RW_MASK_STATUS)
    if (rw_check_status_kind(c, "fmi2GetRealStatus", s, value) != fmi2OK) {
        return fmi2Error;
    }
    if (s == fmi2LastSuccessfulTime) {
        *value = c->model.st.comm_time;
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component component, const fmi2StatusKind s, fmi2Integer *value)
{
    RW_BEGIN("fmi2GetIntegerStatus", RW_MASK_STATUS)
    if (rw_check_status_kind(c, "fmi2GetIntegerStatus", s, value) != fmi2OK) {
        return fmi2Error;
    }
    return fmi2Discard; /* FMI 2.0 defines no Integer status */
}

fmi2Status fmi2GetBooleanStatus(fmi2Component component, const fmi2StatusKind s, fmi2Boolean *value)
{
    RW_BEGIN("fmi2GetBooleanStatus", RW_MASK_STATUS)
    if (rw_check_status_kind(c, "fmi2GetBooleanStatus", s, value) != fmi2OK) {
        return fmi2Error;
    }
    if (s == fmi2Terminated) {
        *value = fmi2False; /* the FMU never asks to end the simulation */
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component component, const fmi2StatusKind s, fmi2String *value)
{
    RW_BEGIN("fmi2GetStringStatus", RW_MASK_STATUS)
    if (rw_check_status_kind(c, "fmi2GetStringStatus", s, value) != fmi2OK) {
        return fmi2Error;
    }
    return fmi2Discard; /* fmi2PendingStatus: no step is pending */
}

/* ---------------------------------------------------------------- model exchange (not provided) */

#define RW_NOT_ME(function)                                                                          \
    RW_BEGIN(function, RW_ANY_STATE)                                                                 \
    return RW_ERROR(c, "%s: this FMU is Co-Simulation only", function);

fmi2Status fmi2EnterEventMode(fmi2Component component)
{
    RW_NOT_ME("fmi2EnterEventMode")
}

fmi2Status fmi2NewDiscreteStates(fmi2Component component, fmi2EventInfo *fmi2eventInfo)
{
    (void)fmi2eventInfo;
    {
        RW_NOT_ME("fmi2NewDiscreteStates")
    }
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component component)
{
    RW_NOT_ME("fmi2EnterContinuousTimeMode")
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component component, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    {
        RW_NOT_ME("fmi2CompletedIntegratorStep")
    }
}

fmi2Status fmi2SetTime(fmi2Component component, fmi2Real time)
{
    (void)time;
    {
        RW_NOT_ME("fmi2SetTime")
    }
}

fmi2Status fmi2SetContinuousStates(fmi2Component component, const fmi2Real x[], size_t nx)
{
    (void)x;
    (void)nx;
    {
        RW_NOT_ME("fmi2SetContinuousStates")
    }
}

fmi2Status fmi2GetDerivatives(fmi2Component component, fmi2Real derivatives[], size_t nx)
{
    (void)derivatives;
    (void)nx;
    {
        RW_NOT_ME("fmi2GetDerivatives")
    }
}

fmi2Status fmi2GetEventIndicators(fmi2Component component, fmi2Real eventIndicators[], size_t ni)
{
    (void)eventIndicators;
    (void)ni;
    {
        RW_NOT_ME("fmi2GetEventIndicators")
    }
}

fmi2Status fmi2GetContinuousStates(fmi2Component component, fmi2Real x[], size_t nx)
{
    (void)x;
    (void)nx;
    {
        RW_NOT_ME("fmi2GetContinuousStates")
    }
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component component, fmi2Real x_nominal[], size_t nx)
{
    (void)x_nominal;
    (void)nx;
    {
        RW_NOT_ME("fmi2GetNominalsOfContinuousStates")
    }
}
