/* replay.c - a minimal FMI 2.0 Co-Simulation master in plain C99 for NeuromuscularController.fmu.
 *
 * It loads the FMU's binary with dlopen, instantiates it, sets parameters, and steps it at the trace's
 * exchange step (1 ms for a reflexwalk trace) against the recorded sensor inputs of a trace CSV, printing
 * the six joint torques. docs/fmu_in_your_tool.md explains it; tests/fmu/test_fmu_in_your_tool.py runs it.
 *
 *   unzip build/NeuromuscularController.fmu -d /tmp/nmc
 *   cc -std=c99 -Wall -Wextra -Wpedantic -I .venv/lib/python3.11/site-packages/fmpy/c-code \
 *      docs/examples/fmu_driver/replay.c -o replay -ldl
 *   ./replay /tmp/nmc runs/walk/trace.csv [NAME=VALUE ...] > torques.csv
 *
 * FMU_DIR    the unzipped FMU (its modelDescription.xml and binaries/<platform>/)
 * TRACE.csv  a trace of `reflexwalk run`: a "time" column and one column per FMU input (other columns,
 *            such as the recorded outputs, are ignored; an input without a column keeps its start value)
 * NAME=VALUE FMU parameters by name, the names used in the params folder TOML files (`reflex.G_SOL=1.2`), set in
 *            initialisation mode; without any, every parameter keeps its default (its start value, the
 *            Geyer & Herr 2010 set of params/gh2010.toml)
 *
 * Output (stdout): "time" and the six torques [N m], one line per trace row, with %.17g (the doubles
 * exactly). How the rows line up: trace row k (time t_k) holds the inputs the master set before
 * fmi2DoStep(t_{k-1}, h) and the outputs after that step; row 0 holds the inputs set in initialisation
 * mode and the initial outputs. So this driver sets row 0's inputs in initialisation mode and prints the
 * initial torques, then for each row k >= 1 sets row k's inputs, calls fmi2DoStep(t_{k-1}, t_k - t_{k-1})
 * and prints the torques: they are row k's torques.
 *
 * The FMI headers (fmi2Functions.h, fmi2FunctionTypes.h, fmi2TypesPlatform.h) are the standard's
 * (github.com/modelica/fmi-standard, v2.0.x); fmpy ships them in its c-code folder. The model description
 * is read with a few string searches, enough for this FMU's generated XML (no entities in names). */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#if defined(__APPLE__)
#define PLATFORM "darwin64"
#define LIBRARY_SUFFIX ".dylib"
#else
#define PLATFORM "linux64"
#define LIBRARY_SUFFIX ".so"
#endif

#define N_TORQUES 6
static const char *const TORQUES[N_TORQUES] = {"left.hip.torque",  "left.knee.torque",  "left.ankle.torque",
                                                "right.hip.torque", "right.knee.torque", "right.ankle.torque"};

typedef struct {
    char name[128];
    fmi2ValueReference vr;
    char causality[16]; /* input, output, parameter, ... */
    char type[16];      /* Real, Integer, Enumeration, Boolean, String */
} Variable;

typedef struct {
    char guid[64];
    char model_identifier[64];
    Variable *vars;
    size_t n_vars;
} ModelDescription;

static void die(const char *what, const char *detail)
{
    fprintf(stderr, "replay: %s%s%s\n", what, detail[0] != '\0' ? ": " : "", detail);
    exit(1);
}

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    va_list args;
    (void)env;
    va_start(args, message);
    fprintf(stderr, "[%s] status %d, %s: ", instance, (int)status, category);
    vfprintf(stderr, message, args);
    fputc('\n', stderr);
    va_end(args);
}

static char *read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    char *text;
    long size;
    if (f == NULL || fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        die("cannot read", path);
    }
    text = malloc((size_t)size + 1);
    if (text == NULL || fread(text, 1, (size_t)size, f) != (size_t)size) {
        die("cannot read", path);
    }
    text[size] = '\0';
    fclose(f);
    return text;
}

/* Copies the value of attribute `key` of the tag [tag, end) into out; 0 if the tag has no such attribute.
 * A value never contains '"' (XML escapes it), so ` key="` can only match a real attribute. */
static int attribute(const char *tag, const char *end, const char *key, char *out, size_t size)
{
    char pattern[64];
    const char *p;
    const char *q;
    snprintf(pattern, sizeof pattern, " %s=\"", key);
    p = strstr(tag, pattern);
    if (p == NULL || p >= end) {
        return 0;
    }
    p += strlen(pattern);
    q = strchr(p, '"');
    if (q == NULL || (size_t)(q - p) >= size) {
        die("model description: attribute too long or unterminated", key);
    }
    memcpy(out, p, (size_t)(q - p));
    out[q - p] = '\0';
    return 1;
}

/* The end ('>') of the tag that starts at p, skipping quoted attribute values. */
static const char *tag_end(const char *p)
{
    int quoted = 0;
    for (; *p != '\0'; p++) {
        if (*p == '"') {
            quoted = !quoted;
        } else if (*p == '>' && !quoted) {
            return p;
        }
    }
    die("model description", "unterminated tag");
    return NULL;
}

static ModelDescription read_model_description(const char *fmu_dir)
{
    ModelDescription md = {{0}, {0}, NULL, 0};
    char path[4096];
    char *xml;
    const char *p;
    const char *end;
    size_t capacity = 0;
    snprintf(path, sizeof path, "%s/modelDescription.xml", fmu_dir);
    xml = read_file(path);
    p = strstr(xml, "<fmiModelDescription");
    if (p == NULL || !attribute(p, tag_end(p), "guid", md.guid, sizeof md.guid)) {
        die("no guid in", path);
    }
    p = strstr(xml, "<CoSimulation");
    if (p == NULL || !attribute(p, tag_end(p), "modelIdentifier", md.model_identifier, sizeof md.model_identifier)) {
        die("no CoSimulation modelIdentifier in", path);
    }
    for (p = strstr(xml, "<ScalarVariable"); p != NULL; p = strstr(end, "<ScalarVariable")) {
        Variable v;
        char vr[32];
        size_t n = 0;
        end = tag_end(p);
        memset(&v, 0, sizeof v);
        if (!attribute(p, end, "name", v.name, sizeof v.name)
            || !attribute(p, end, "valueReference", vr, sizeof vr)) {
            die("a ScalarVariable without name or valueReference in", path);
        }
        if (!attribute(p, end, "causality", v.causality, sizeof v.causality)) {
            strcpy(v.causality, "local");
        }
        v.vr = (fmi2ValueReference)strtoul(vr, NULL, 10);
        {
            const char *t = strchr(end, '<'); /* the type element: <Real .../>, <Integer .../>, ... */
            if (t == NULL) {
                die("a ScalarVariable without type in", path);
            }
            for (t++; (*t >= 'A' && *t <= 'Z') || (*t >= 'a' && *t <= 'z'); t++) {
                if (n + 1 < sizeof v.type) {
                    v.type[n++] = *t;
                }
            }
        }
        if (md.n_vars == capacity) {
            capacity = capacity == 0 ? 1024 : 2 * capacity;
            md.vars = realloc(md.vars, capacity * sizeof *md.vars);
            if (md.vars == NULL) {
                die("out of memory", "");
            }
        }
        md.vars[md.n_vars++] = v;
    }
    free(xml);
    return md;
}

static const Variable *find(const ModelDescription *md, const char *name)
{
    size_t i;
    for (i = 0; i < md->n_vars; i++) {
        if (strcmp(md->vars[i].name, name) == 0) {
            return &md->vars[i];
        }
    }
    return NULL;
}

/* One line of f without its line end into *buf (grown as needed); NULL at the end of the file. */
static char *read_line(FILE *f, char **buf, size_t *capacity)
{
    size_t n = 0;
    int c;
    while ((c = fgetc(f)) != EOF && c != '\n') {
        if (n + 2 > *capacity) {
            *capacity = *capacity == 0 ? 4096 : 2 * *capacity;
            *buf = realloc(*buf, *capacity);
            if (*buf == NULL) {
                die("out of memory", "");
            }
        }
        (*buf)[n++] = (char)c;
    }
    if (c == EOF && n == 0) {
        return NULL;
    }
    if (n > 0 && (*buf)[n - 1] == '\r') {
        n--;
    }
    (*buf)[n] = '\0';
    return *buf;
}

static void check(fmi2Status status, const char *call)
{
    if (status != fmi2OK && status != fmi2Warning) {
        fprintf(stderr, "replay: %s returned status %d\n", call, (int)status);
        exit(1);
    }
}

#define LOAD(name)                                                                                           \
    do {                                                                                                     \
        void *symbol = dlsym(library, #name);                                                                \
        if (symbol == NULL) {                                                                                \
            die("no symbol", #name);                                                                         \
        }                                                                                                    \
        memcpy(&name, &symbol, sizeof symbol); /* ISO C has no cast from object to function pointer */      \
    } while (0)

int main(int argc, char **argv)
{
    static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2InstantiateTYPE *fmi2Instantiate;
    fmi2SetupExperimentTYPE *fmi2SetupExperiment;
    fmi2EnterInitializationModeTYPE *fmi2EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *fmi2ExitInitializationMode;
    fmi2SetRealTYPE *fmi2SetReal;
    fmi2SetIntegerTYPE *fmi2SetInteger;
    fmi2SetBooleanTYPE *fmi2SetBoolean;
    fmi2GetRealTYPE *fmi2GetReal;
    fmi2DoStepTYPE *fmi2DoStep;
    fmi2TerminateTYPE *fmi2Terminate;
    fmi2FreeInstanceTYPE *fmi2FreeInstance;
    ModelDescription md;
    fmi2ValueReference torque_vr[N_TORQUES];
    fmi2ValueReference *input_vr;
    int *input_column; /* per trace column: index into input_vr, or -1 (time or not an input) */
    fmi2Real *inputs;
    fmi2Real torques[N_TORQUES];
    size_t n_inputs = 0;
    size_t n_columns = 0;
    char path[4096];
    char *line = NULL;
    size_t line_capacity = 0;
    void *library;
    fmi2Component c;
    FILE *trace;
    double t_previous = 0.0;
    long row = 0;
    int i;

    if (argc < 3) {
        fprintf(stderr, "usage: %s FMU_DIR TRACE.csv [NAME=VALUE ...]\n", argv[0]);
        return 2;
    }
    md = read_model_description(argv[1]);
    for (i = 0; i < N_TORQUES; i++) {
        const Variable *v = find(&md, TORQUES[i]);
        if (v == NULL) {
            die("the FMU has no output", TORQUES[i]);
        }
        torque_vr[i] = v->vr;
    }

    snprintf(path, sizeof path, "%s/binaries/%s/%s%s", argv[1], PLATFORM, md.model_identifier, LIBRARY_SUFFIX);
    library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) {
        die("cannot load", dlerror());
    }
    LOAD(fmi2Instantiate);
    LOAD(fmi2SetupExperiment);
    LOAD(fmi2EnterInitializationMode);
    LOAD(fmi2ExitInitializationMode);
    LOAD(fmi2SetReal);
    LOAD(fmi2SetInteger);
    LOAD(fmi2SetBoolean);
    LOAD(fmi2GetReal);
    LOAD(fmi2DoStep);
    LOAD(fmi2Terminate);
    LOAD(fmi2FreeInstance);

    /* The trace's header: which columns are FMU inputs. */
    trace = fopen(argv[2], "r");
    if (trace == NULL || read_line(trace, &line, &line_capacity) == NULL) {
        die("cannot read", argv[2]);
    }
    {
        char *cell;
        size_t capacity = strlen(line) / 2 + 1; /* at least two characters ("," and a name) per column */
        input_column = malloc(capacity * sizeof *input_column);
        input_vr = malloc(capacity * sizeof *input_vr);
        inputs = malloc(capacity * sizeof *inputs);
        if (input_column == NULL || input_vr == NULL || inputs == NULL) {
            die("out of memory", "");
        }
        for (cell = strtok(line, ","); cell != NULL; cell = strtok(NULL, ",")) {
            const Variable *v;
            size_t n = strlen(cell);
            if (n >= 2 && cell[0] == '"' && cell[n - 1] == '"') {
                cell[n - 1] = '\0';
                cell++;
            }
            v = find(&md, cell);
            input_column[n_columns] = -1;
            if (n_columns > 0 && v != NULL && strcmp(v->causality, "input") == 0 && strcmp(v->type, "Real") == 0) {
                input_column[n_columns] = (int)n_inputs;
                input_vr[n_inputs++] = v->vr;
            } else if (n_columns == 0 && strcmp(cell, "time") != 0) {
                die("the first column is not time in", argv[2]);
            }
            n_columns++;
        }
    }
    fprintf(stderr, "replay: %lu of the trace's %lu columns are FMU inputs\n", (unsigned long)n_inputs,
            (unsigned long)n_columns - 1);

    c = fmi2Instantiate("replay", fmi2CoSimulation, md.guid, "", &callbacks, fmi2False, fmi2False);
    if (c == NULL) {
        die("fmi2Instantiate failed", "");
    }

    printf("\"time\"");
    for (i = 0; i < N_TORQUES; i++) {
        printf(",\"%s\"", TORQUES[i]);
    }
    printf("\n");
    while (read_line(trace, &line, &line_capacity) != NULL) {
        char *cell = line;
        char *rest;
        double t = strtod(cell, &rest);
        size_t column;
        if (rest == cell) {
            die("a row without time in", argv[2]);
        }
        for (column = 1; column < n_columns; column++) {
            double value;
            if (*rest != ',') {
                die("a short row in", argv[2]);
            }
            cell = rest + 1;
            value = strtod(cell, &rest);
            if (rest == cell) {
                die("a cell that is no number in", argv[2]);
            }
            if (input_column[column] >= 0) {
                inputs[input_column[column]] = value;
            }
        }
        if (row == 0) {
            /* Parameters and the first inputs in initialisation mode: the FMU computes its initial muscle
             * equilibrium from the joint angles set here. */
            check(fmi2SetupExperiment(c, fmi2False, 0.0, t, fmi2False, 0.0), "fmi2SetupExperiment");
            check(fmi2EnterInitializationMode(c), "fmi2EnterInitializationMode");
            for (i = 3; i < argc; i++) {
                char name[128];
                const char *eq = strchr(argv[i], '=');
                const Variable *v;
                if (eq == NULL || (size_t)(eq - argv[i]) >= sizeof name) {
                    die("expected NAME=VALUE, got", argv[i]);
                }
                memcpy(name, argv[i], (size_t)(eq - argv[i]));
                name[eq - argv[i]] = '\0';
                v = find(&md, name);
                if (v == NULL || strcmp(v->causality, "parameter") != 0) {
                    die("no FMU parameter", name);
                }
                if (strcmp(v->type, "Real") == 0) {
                    const fmi2Real x = strtod(eq + 1, NULL);
                    check(fmi2SetReal(c, &v->vr, 1, &x), argv[i]);
                } else if (strcmp(v->type, "Boolean") == 0) {
                    const fmi2Boolean x = strcmp(eq + 1, "true") == 0 || strcmp(eq + 1, "1") == 0;
                    check(fmi2SetBoolean(c, &v->vr, 1, &x), argv[i]);
                } else { /* Integer and Enumeration (item values) */
                    const fmi2Integer x = (fmi2Integer)strtol(eq + 1, NULL, 10);
                    check(fmi2SetInteger(c, &v->vr, 1, &x), argv[i]);
                }
            }
            check(fmi2SetReal(c, input_vr, n_inputs, inputs), "fmi2SetReal(inputs)");
            check(fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode");
        } else {
            check(fmi2SetReal(c, input_vr, n_inputs, inputs), "fmi2SetReal(inputs)");
            check(fmi2DoStep(c, t_previous, t - t_previous, fmi2True), "fmi2DoStep");
        }
        check(fmi2GetReal(c, torque_vr, N_TORQUES, torques), "fmi2GetReal(torques)");
        printf("%.17g", t);
        for (i = 0; i < N_TORQUES; i++) {
            printf(",%.17g", torques[i]);
        }
        printf("\n");
        t_previous = t;
        row++;
    }
    if (row == 0) {
        die("no rows in", argv[2]);
    }
    check(fmi2Terminate(c), "fmi2Terminate");
    fmi2FreeInstance(c);
    dlclose(library);
    fclose(trace);
    free(line);
    free(input_column);
    free(input_vr);
    free(inputs);
    free(md.vars);
    fprintf(stderr, "replay: %ld rows\n", row);
    return 0;
}
