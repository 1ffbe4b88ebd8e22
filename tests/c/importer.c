/*
 * A minimal FMI 2.0 Co-Simulation importer, independent of fmpy and pythonfmu.
 *
 *   importer <unzipped FMU dir> <modelIdentifier> <steps> [options]
 *     -s VR=VALUE   set a Real before initialisation (repeatable)
 *     -p VR         print this Real after the last step (repeatable)
 *     -e            expect fmi2ExitInitializationMode to fail with fmi2Error
 *     -l            instantiate with loggingOn = fmi2True (default: logging off)
 *     -b            bad calls: after initialisation, expect fmi2Error from doStep with
 *                   h = -0.01, 0, NaN, inf and from a step that does not start at the
 *                   FMU's time, from freeing an FMU state twice, from deserialising
 *                   garbage and from fmi2GetString of an unknown value reference
 *     -c N          before the run, N cycles of instantiate, initialise, free; print
 *                   the resident set size after the first 10% and after all of them
 *
 * dlopens binaries/linux64/<id>.so, instantiates with a logger and the resource
 * URI (percent-encoded as RFC 3986 asks), initialises, takes <steps> steps of 0.01 s,
 * terminates and frees. Exit code 0 on success, 1 on a failed call, 2 on bad usage,
 * 3 if loading fails. Messages go to stderr as "[instance] status N category: text".
 */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static void logger(void *env, const char *name, fmi2Status status, const char *category, const char *message, ...) {
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%s] status %d %s: ", name, (int)status, category ? category : "");
    vfprintf(stderr, message, args);
    fprintf(stderr, "\n");
    va_end(args);
}

/* file:// URI of a path: unreserved characters and '/' as they are, all else %XX */
static void file_uri(const char *path, char *uri, size_t size) {
    size_t n = (size_t)snprintf(uri, size, "file://");
    for (const unsigned char *p = (const unsigned char *)path; *p && n + 4 < size; p++) {
        if ((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') || strchr("-._~/", *p))
            uri[n++] = (char)*p;
        else
            n += (size_t)snprintf(uri + n, size - n, "%%%02X", *p);
    }
    uri[n] = 0;
}

static long rss_kb(void) {
    long pages = 0, resident = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f) return -1;
    if (fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = -1;
    fclose(f);
    return resident * 4;
}

#define LOAD(var, name) \
    var = dlsym(lib, name); \
    if (!var) { fprintf(stderr, "missing %s\n", name); return 3; }
#define CHECK(call, what) \
    if ((status = (call)) > fmi2Warning) { fprintf(stderr, "%s failed: %d\n", what, (int)status); return 1; }

int main(int argc, char **argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: importer DIR ID STEPS [-s VR=VALUE] [-p VR] [-e]\n");
        return 2;
    }
    const char *dir = argv[1], *id = argv[2];
    int steps = atoi(argv[3]), expect_error = 0, nset = 0, nprint = 0, logging = 0, bad_calls = 0, cycles = 0;
    fmi2ValueReference set_vr[64], print_vr[64];
    double set_value[64];
    for (int i = 4; i < argc; i++) {
        if (!strcmp(argv[i], "-e")) expect_error = 1;
        else if (!strcmp(argv[i], "-l")) logging = 1;
        else if (!strcmp(argv[i], "-b")) bad_calls = 1;
        else if (!strcmp(argv[i], "-c") && i + 1 < argc) cycles = atoi(argv[++i]);
        else if (!strcmp(argv[i], "-s") && i + 1 < argc && nset < 64) {
            char *eq = strchr(argv[++i], '=');
            if (!eq) return 2;
            set_vr[nset] = (fmi2ValueReference)strtoul(argv[i], NULL, 10);
            set_value[nset++] = strtod(eq + 1, NULL);
        } else if (!strcmp(argv[i], "-p") && i + 1 < argc && nprint < 64)
            print_vr[nprint++] = (fmi2ValueReference)strtoul(argv[++i], NULL, 10);
        else return 2;
    }

    char path[4096], resources[4096], uri[12288];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    snprintf(resources, sizeof resources, "%s/resources", dir);
    file_uri(resources, uri, sizeof uri);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 3; }

    fmi2Component (*instantiate)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int, int);
    fmi2Status (*setup)(fmi2Component, int, double, double, int, double);
    fmi2Status (*enter)(fmi2Component), (*exit_)(fmi2Component), (*terminate)(fmi2Component);
    fmi2Status (*setReal)(fmi2Component, const fmi2ValueReference *, size_t, const double *);
    fmi2Status (*getReal)(fmi2Component, const fmi2ValueReference *, size_t, double *);
    fmi2Status (*doStep)(fmi2Component, double, double, int);
    void (*freeInstance)(fmi2Component);
    fmi2Status (*getState)(fmi2Component, void **), (*freeState)(fmi2Component, void **);
    fmi2Status (*deserialize)(fmi2Component, const char *, size_t, void **);
    fmi2Status (*getString)(fmi2Component, const fmi2ValueReference *, size_t, const char **);
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(setup, "fmi2SetupExperiment");
    LOAD(enter, "fmi2EnterInitializationMode");
    LOAD(exit_, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(setReal, "fmi2SetReal");
    LOAD(getReal, "fmi2GetReal");
    LOAD(doStep, "fmi2DoStep");
    LOAD(freeInstance, "fmi2FreeInstance");
    LOAD(getState, "fmi2GetFMUstate");
    LOAD(freeState, "fmi2FreeFMUstate");
    LOAD(deserialize, "fmi2DeSerializeFMUstate");
    LOAD(getString, "fmi2GetString");

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    for (int k = 0; k < cycles; k++) {
        fmi2Component d = instantiate("cycle", 1, "", uri, &callbacks, 0, 0);
        if (!d) { fprintf(stderr, "fmi2Instantiate returned NULL in cycle %d\n", k); return 1; }
        fmi2Status status;
        CHECK(setup(d, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
        CHECK(enter(d), "fmi2EnterInitializationMode");
        CHECK(exit_(d), "fmi2ExitInitializationMode");
        CHECK(terminate(d), "fmi2Terminate");
        freeInstance(d);
        if (k + 1 == cycles / 10 || k + 1 == cycles) printf("rss after %d cycles: %ld kB\n", k + 1, rss_kb());
    }
    fmi2Component c = instantiate("c_importer", 1, "", uri, &callbacks, 0, logging);
    if (!c) { fprintf(stderr, "fmi2Instantiate returned NULL\n"); return 1; }
    fmi2Status status;
    CHECK(setup(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
    CHECK(enter(c), "fmi2EnterInitializationMode");
    if (nset) CHECK(setReal(c, set_vr, nset, set_value), "fmi2SetReal");
    status = exit_(c);
    if (expect_error) {
        freeInstance(c);
        if (status == fmi2Error) { printf("exitInitializationMode: fmi2Error\n"); return 0; }
        fprintf(stderr, "expected fmi2Error, got %d\n", (int)status);
        return 1;
    }
    if (status > fmi2Warning) { fprintf(stderr, "fmi2ExitInitializationMode failed: %d\n", (int)status); return 1; }
    if (bad_calls) {
        const double bad[] = {-0.01, 0.0, NAN, INFINITY};
        for (int i = 0; i < 4; i++)
            if ((status = doStep(c, 0.0, bad[i], 1)) != fmi2Error) {
                fprintf(stderr, "doStep(h = %g) gave %d, not fmi2Error\n", bad[i], (int)status);
                return 1;
            }
        if ((status = doStep(c, 0.5, 0.01, 1)) != fmi2Error) {
            fprintf(stderr, "doStep from t = 0.5 at time 0 gave %d, not fmi2Error\n", (int)status);
            return 1;
        }
        void *state = NULL, *copy;
        CHECK(getState(c, &state), "fmi2GetFMUstate");
        copy = state;
        CHECK(freeState(c, &state), "fmi2FreeFMUstate");
        if ((status = freeState(c, &copy)) != fmi2Error) {
            fprintf(stderr, "freeing an FMU state twice gave %d, not fmi2Error\n", (int)status);
            return 1;
        }
        const char garbage[] = "\x01\x02 not a state \xff";
        void *restored = NULL;
        if ((status = deserialize(c, garbage, sizeof garbage, &restored)) != fmi2Error) {
            fprintf(stderr, "deserialising garbage gave %d, not fmi2Error\n", (int)status);
            return 1;
        }
        const char *text = NULL;
        fmi2ValueReference unknown = 99999;
        if ((status = getString(c, &unknown, 1, &text)) != fmi2Error) {
            fprintf(stderr, "fmi2GetString of an unknown value reference gave %d, not fmi2Error\n", (int)status);
            return 1;
        }
        printf("bad calls: fmi2Error\n");
    }
    for (int k = 0; k < steps; k++) CHECK(doStep(c, k * 0.01, 0.01, 1), "fmi2DoStep");
    for (int i = 0; i < nprint; i++) {
        double value;
        CHECK(getReal(c, &print_vr[i], 1, &value), "fmi2GetReal");
        printf("%u %.17g\n", print_vr[i], value);
    }
    CHECK(terminate(c), "fmi2Terminate");
    freeInstance(c);
    return 0;
}
