/*
 * A minimal FMI 2.0 Co-Simulation importer, independent of fmpy and pythonfmu.
 *
 *   importer <unzipped FMU dir> <modelIdentifier> <steps> [options]
 *     -s VR=VALUE   set a Real before initialisation (repeatable)
 *     -p VR         print this Real after the last step (repeatable)
 *     -e            expect fmi2ExitInitializationMode to fail with fmi2Error
 *
 * dlopens binaries/linux64/<id>.so, instantiates with a logger and the resource
 * URI, initialises, takes <steps> steps of 0.01 s, terminates and frees. Exit code 0
 * on success, 1 on a failed call, 2 on bad usage, 3 if loading fails.
 */
#include <dlfcn.h>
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
    int steps = atoi(argv[3]), expect_error = 0, nset = 0, nprint = 0;
    fmi2ValueReference set_vr[64], print_vr[64];
    double set_value[64];
    for (int i = 4; i < argc; i++) {
        if (!strcmp(argv[i], "-e")) expect_error = 1;
        else if (!strcmp(argv[i], "-s") && i + 1 < argc && nset < 64) {
            char *eq = strchr(argv[++i], '=');
            if (!eq) return 2;
            set_vr[nset] = (fmi2ValueReference)strtoul(argv[i], NULL, 10);
            set_value[nset++] = strtod(eq + 1, NULL);
        } else if (!strcmp(argv[i], "-p") && i + 1 < argc && nprint < 64)
            print_vr[nprint++] = (fmi2ValueReference)strtoul(argv[++i], NULL, 10);
        else return 2;
    }

    char path[4096], uri[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 3; }

    fmi2Component (*instantiate)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int, int);
    fmi2Status (*setup)(fmi2Component, int, double, double, int, double);
    fmi2Status (*enter)(fmi2Component), (*exit_)(fmi2Component), (*terminate)(fmi2Component);
    fmi2Status (*setReal)(fmi2Component, const fmi2ValueReference *, size_t, const double *);
    fmi2Status (*getReal)(fmi2Component, const fmi2ValueReference *, size_t, double *);
    fmi2Status (*doStep)(fmi2Component, double, double, int);
    void (*freeInstance)(fmi2Component);
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(setup, "fmi2SetupExperiment");
    LOAD(enter, "fmi2EnterInitializationMode");
    LOAD(exit_, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(setReal, "fmi2SetReal");
    LOAD(getReal, "fmi2GetReal");
    LOAD(doStep, "fmi2DoStep");
    LOAD(freeInstance, "fmi2FreeInstance");

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = instantiate("c_importer", 1, "", uri, &callbacks, 0, 1);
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
