/*
 * status_gate: the binaries/linux64/<modelIdentifier>.so of rotorfmu's FMUs.
 *
 * pythonfmu 0.7.0's wrapper ignores what the Python methods return (except doStep's
 * bool) and turns every Python exception into fmi2Fatal, after which it has already
 * released the Python object that fmi2FreeInstance releases again. So a Python FMU
 * cannot report fmi2Error, and a fatal one may crash its host at fmi2FreeInstance.
 *
 * This gate loads the unchanged pythonfmu wrapper (pythonfmu-export.so, next to it)
 * and forwards every FMI 2.0 Co-Simulation call, with two changes:
 *   1. a call returns the worst status the FMU logged during that call, if that is
 *      worse than the wrapper's own (the Python side logs with Fmi2Status.error and
 *      returns normally; the importer sees fmi2Error);
 *   2. after fmi2Fatal, fmi2FreeInstance does not call into the wrapper again.
 * The inner wrapper always logs to the gate; the gate forwards to the importer's
 * logger only what the importer asked for (loggingOn, categories).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);

typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))
#define INNER_LIBRARY "pythonfmu-export.so"

/* The inner wrapper's functions, resolved once. */
static struct {
    void *handle;
    fmi2Component (*instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *,
                                 fmi2Boolean, fmi2Boolean);
    void (*freeInstance)(fmi2Component);
    fmi2Status (*setupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
    fmi2Status (*enterInitializationMode)(fmi2Component);
    fmi2Status (*exitInitializationMode)(fmi2Component);
    fmi2Status (*terminate)(fmi2Component);
    fmi2Status (*reset)(fmi2Component);
    fmi2Status (*getReal)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    fmi2Status (*getInteger)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[]);
    fmi2Status (*getBoolean)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Boolean[]);
    fmi2Status (*getString)(fmi2Component, const fmi2ValueReference[], size_t, fmi2String[]);
    fmi2Status (*setReal)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
    fmi2Status (*setInteger)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[]);
    fmi2Status (*setBoolean)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Boolean[]);
    fmi2Status (*setString)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2String[]);
    fmi2Status (*getFMUstate)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*setFMUstate)(fmi2Component, fmi2FMUstate);
    fmi2Status (*freeFMUstate)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*serializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
    fmi2Status (*serializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t);
    fmi2Status (*deSerializeFMUstate)(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate *);
    fmi2Status (*getDirectionalDerivative)(fmi2Component, const fmi2ValueReference[], size_t,
                                           const fmi2ValueReference[], size_t, const fmi2Real[], fmi2Real[]);
    fmi2Status (*setRealInputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[],
                                          const fmi2Real[]);
    fmi2Status (*getRealOutputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[],
                                           fmi2Real[]);
    fmi2Status (*doStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*cancelStep)(fmi2Component);
    fmi2Status (*getStatus)(fmi2Component, const fmi2StatusKind, fmi2Status *);
    fmi2Status (*getRealStatus)(fmi2Component, const fmi2StatusKind, fmi2Real *);
    fmi2Status (*getIntegerStatus)(fmi2Component, const fmi2StatusKind, fmi2Integer *);
    fmi2Status (*getBooleanStatus)(fmi2Component, const fmi2StatusKind, fmi2Boolean *);
    fmi2Status (*getStringStatus)(fmi2Component, const fmi2StatusKind, fmi2String *);
    void (*releaseGlobalState)(void);
} inner;

typedef struct {
    fmi2Component component;             /* the inner wrapper's instance */
    fmi2CallbackFunctions callbacks;     /* what the inner wrapper calls */
    fmi2CallbackFunctions host;          /* what the importer gave us */
    char *instanceName;
    int loggingOn;
    size_t nCategories;
    char **categories;
    fmi2Status worst;                    /* worst status logged during the current call */
    int fatal;
} Gate;

/* The message goes as the format (importers such as fmpy do not format), with any '%'
 * doubled so that importers which do format print it unchanged. */
static void host_log(const fmi2CallbackFunctions *host, fmi2ComponentEnvironment env, fmi2String name,
                     fmi2Status status, fmi2String category, fmi2String message) {
    if (!host || !host->logger) return;
    if (!message || !strchr(message, '%')) {
        host->logger(env, name, status, category, message ? message : "");
        return;
    }
    size_t n = 0;
    for (const char *p = message; *p; p++) n += (*p == '%') ? 2 : 1;
    char *escaped = malloc(n + 1);
    if (!escaped) return;
    char *q = escaped;
    for (const char *p = message; *p; p++) {
        *q++ = *p;
        if (*p == '%') *q++ = '%';
    }
    *q = 0;
    host->logger(env, name, status, category, escaped);
    free(escaped);
}

static int load_inner(const fmi2CallbackFunctions *host, fmi2String instanceName) {
    if (inner.handle) return 1;
    Dl_info info;
    if (!dladdr((void *)&load_inner, &info) || !info.dli_fname) {
        host_log(host, host ? host->componentEnvironment : NULL, instanceName, fmi2Fatal, "logStatusFatal",
                 "status_gate: cannot find its own path");
        return 0;
    }
    size_t length = strlen(info.dli_fname);
    char *path = malloc(length + sizeof(INNER_LIBRARY) + 1);
    strcpy(path, info.dli_fname);
    char *slash = strrchr(path, '/');
    strcpy(slash ? slash + 1 : path, INNER_LIBRARY);
    void *handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        char message[1024];
        snprintf(message, sizeof message, "status_gate: cannot load %s: %s", path, dlerror());
        host_log(host, host ? host->componentEnvironment : NULL, instanceName, fmi2Fatal, "logStatusFatal", message);
        free(path);
        return 0;
    }
    free(path);
#define RESOLVE(field, symbol) *(void **)(&inner.field) = dlsym(handle, #symbol)
    RESOLVE(instantiate, fmi2Instantiate);
    RESOLVE(freeInstance, fmi2FreeInstance);
    RESOLVE(setupExperiment, fmi2SetupExperiment);
    RESOLVE(enterInitializationMode, fmi2EnterInitializationMode);
    RESOLVE(exitInitializationMode, fmi2ExitInitializationMode);
    RESOLVE(terminate, fmi2Terminate);
    RESOLVE(reset, fmi2Reset);
    RESOLVE(getReal, fmi2GetReal);
    RESOLVE(getInteger, fmi2GetInteger);
    RESOLVE(getBoolean, fmi2GetBoolean);
    RESOLVE(getString, fmi2GetString);
    RESOLVE(setReal, fmi2SetReal);
    RESOLVE(setInteger, fmi2SetInteger);
    RESOLVE(setBoolean, fmi2SetBoolean);
    RESOLVE(setString, fmi2SetString);
    RESOLVE(getFMUstate, fmi2GetFMUstate);
    RESOLVE(setFMUstate, fmi2SetFMUstate);
    RESOLVE(freeFMUstate, fmi2FreeFMUstate);
    RESOLVE(serializedFMUstateSize, fmi2SerializedFMUstateSize);
    RESOLVE(serializeFMUstate, fmi2SerializeFMUstate);
    RESOLVE(deSerializeFMUstate, fmi2DeSerializeFMUstate);
    RESOLVE(getDirectionalDerivative, fmi2GetDirectionalDerivative);
    RESOLVE(setRealInputDerivatives, fmi2SetRealInputDerivatives);
    RESOLVE(getRealOutputDerivatives, fmi2GetRealOutputDerivatives);
    RESOLVE(doStep, fmi2DoStep);
    RESOLVE(cancelStep, fmi2CancelStep);
    RESOLVE(getStatus, fmi2GetStatus);
    RESOLVE(getRealStatus, fmi2GetRealStatus);
    RESOLVE(getIntegerStatus, fmi2GetIntegerStatus);
    RESOLVE(getBooleanStatus, fmi2GetBooleanStatus);
    RESOLVE(getStringStatus, fmi2GetStringStatus);
    RESOLVE(releaseGlobalState, finalizePythonInterpreter);
#undef RESOLVE
    inner.handle = handle;
    return 1;
}

__attribute__((destructor)) static void unload_inner(void) {
    if (inner.handle) dlclose(inner.handle);
}

static void gate_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                        fmi2String message, ...) {
    Gate *gate = (Gate *)env;
    if (status > gate->worst && status <= fmi2Fatal) gate->worst = status;
    if (!gate->loggingOn) return;
    if (gate->nCategories > 0) {
        size_t i;
        for (i = 0; i < gate->nCategories; i++)
            if (category && strcmp(category, gate->categories[i]) == 0) break;
        if (i == gate->nCategories) return;
    }
    host_log(&gate->host, gate->host.componentEnvironment, name, status, category, message);
}

static fmi2Status gated(Gate *gate, fmi2Status status) {
    if (gate->worst > status) status = gate->worst;
    if (status == fmi2Fatal) gate->fatal = 1;
    return status;
}

#define GATE(c) Gate *gate = (Gate *)(c); if (!gate) return fmi2Error; \
    if (gate->fatal) return fmi2Fatal; gate->worst = fmi2OK
#define FORWARD(call) return gated(gate, inner.call)

static void free_categories(Gate *gate) {
    for (size_t i = 0; i < gate->nCategories; i++) free(gate->categories[i]);
    free(gate->categories);
    gate->categories = NULL;
    gate->nCategories = 0;
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                     fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                     fmi2Boolean visible, fmi2Boolean loggingOn) {
    if (!load_inner(functions, instanceName)) return NULL;
    int (*is_initialized)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    int host_python_running = is_initialized && is_initialized();
    Gate *gate = calloc(1, sizeof(Gate));
    if (!gate) return NULL;
    if (functions) gate->host = *functions;
    gate->callbacks = gate->host;
    gate->callbacks.logger = gate_logger;
    gate->callbacks.componentEnvironment = gate;
    gate->instanceName = strdup(instanceName ? instanceName : "");
    gate->loggingOn = loggingOn;
    gate->component = inner.instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, &gate->callbacks,
                                        visible, 1);
    /* The wrapper keeps its interpreter state in a global shared_ptr that is destroyed
       twice at process exit (its static destructor, then its fini function reading the
       freed block): a heap corruption that aborts some hosts at exit. When the host
       runs Python already, that state owns nothing (its destructor does not finalize),
       so it is let go right away and both exit paths find it empty. When the wrapper
       started Python itself, the state must live on. */
    if (gate->component && inner.releaseGlobalState && host_python_running) inner.releaseGlobalState();
    if (!gate->component) {
        free(gate->instanceName);
        free(gate);
        return NULL;
    }
    return gate;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    Gate *gate = (Gate *)c;
    if (!gate) return;
    /* after fmi2Fatal the wrapper has already released its Python object */
    if (!gate->fatal) inner.freeInstance(gate->component);
    free_categories(gate);
    free(gate->instanceName);
    free(gate);
}

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                                      const fmi2String categories[]) {
    Gate *gate = (Gate *)c;
    if (!gate) return fmi2Error;
    gate->loggingOn = loggingOn;
    free_categories(gate);
    if (loggingOn && nCategories > 0 && categories) {
        gate->categories = calloc(nCategories, sizeof(char *));
        for (size_t i = 0; i < nCategories; i++) gate->categories[i] = strdup(categories[i] ? categories[i] : "");
        gate->nCategories = nCategories;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                      fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    GATE(c);
    FORWARD(setupExperiment(gate->component, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime));
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { GATE(c); FORWARD(enterInitializationMode(gate->component)); }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { GATE(c); FORWARD(exitInitializationMode(gate->component)); }
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { GATE(c); FORWARD(terminate(gate->component)); }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { GATE(c); FORWARD(reset(gate->component)); }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    GATE(c); FORWARD(getReal(gate->component, vr, nvr, value));
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    GATE(c); FORWARD(getInteger(gate->component, vr, nvr, value));
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    GATE(c); FORWARD(getBoolean(gate->component, vr, nvr, value));
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    GATE(c); FORWARD(getString(gate->component, vr, nvr, value));
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    GATE(c); FORWARD(setReal(gate->component, vr, nvr, value));
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 const fmi2Integer value[]) {
    GATE(c); FORWARD(setInteger(gate->component, vr, nvr, value));
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 const fmi2Boolean value[]) {
    GATE(c); FORWARD(setBoolean(gate->component, vr, nvr, value));
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                const fmi2String value[]) {
    GATE(c); FORWARD(setString(gate->component, vr, nvr, value));
}

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) { GATE(c); FORWARD(getFMUstate(gate->component, state)); }
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) { GATE(c); FORWARD(setFMUstate(gate->component, state)); }
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) { GATE(c); FORWARD(freeFMUstate(gate->component, state)); }
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    GATE(c); FORWARD(serializedFMUstateSize(gate->component, state, size));
}
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    GATE(c); FORWARD(serializeFMUstate(gate->component, state, bytes, size));
}
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    GATE(c); FORWARD(deSerializeFMUstate(gate->component, bytes, size, state));
}
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown[], size_t nUnknown,
                                               const fmi2ValueReference vKnown[], size_t nKnown,
                                               const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    GATE(c); FORWARD(getDirectionalDerivative(gate->component, vUnknown, nUnknown, vKnown, nKnown, dvKnown, dvUnknown));
}
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                              const fmi2Integer order[], const fmi2Real value[]) {
    GATE(c); FORWARD(setRealInputDerivatives(gate->component, vr, nvr, order, value));
}
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                               const fmi2Integer order[], fmi2Real value[]) {
    GATE(c); FORWARD(getRealOutputDerivatives(gate->component, vr, nvr, order, value));
}
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    GATE(c); FORWARD(doStep(gate->component, t, h, noSetFMUStatePriorToCurrentPoint));
}
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { GATE(c); FORWARD(cancelStep(gate->component)); }
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    GATE(c); FORWARD(getStatus(gate->component, s, value));
}
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    GATE(c); FORWARD(getRealStatus(gate->component, s, value));
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    GATE(c); FORWARD(getIntegerStatus(gate->component, s, value));
}
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    GATE(c); FORWARD(getBooleanStatus(gate->component, s, value));
}
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    GATE(c); FORWARD(getStringStatus(gate->component, s, value));
}
