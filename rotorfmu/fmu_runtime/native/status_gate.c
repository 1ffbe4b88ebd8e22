/*
 * status_gate: the binaries/linux64/<modelIdentifier>.so of rotorfmu's FMUs.
 *
 * It sits in front of pythonfmu 0.7.0's unchanged wrapper (pythonfmu-export.so, next
 * to it) and forwards every FMI 2.0 Co-Simulation call, adding what the wrapper lacks:
 *
 *   1. Python itself. A host that is not Python has no libpython loaded, and the
 *      wrapper does not link one (without LD_PRELOAD it fails with "undefined symbol:
 *      _Py_NoneStruct"). The gate loads the libpython the FMU was built with, named in
 *      resources/rotorfmu_python.txt (ROTORFMU_LIBPYTHON overrides it), with
 *      RTLD_GLOBAL, and starts the interpreter with its home set from that library
 *      (ROTORFMU_PYTHONHOME or PYTHONHOME override it), so the Python first on PATH
 *      does not matter. A host that runs Python already (fmpy) keeps its own. If
 *      Python or the wrapper cannot be loaded, fmi2Instantiate logs why and returns
 *      NULL.
 *   2. fmi2Error. The wrapper turns every Python exception into fmi2Fatal and ignores
 *      what the Python methods return, so the Python side logs errors and returns
 *      normally; a call returns the worst status logged during it.
 *   3. Messages. Warnings, errors and fatal messages always reach the host's logger;
 *      loggingOn and the categories of fmi2SetDebugLogging govern the others.
 *   4. Resource locations. The wrapper only strips "file://" and turns "%20" into a
 *      space; the gate decodes the whole URI (any percent escape, file:/, file:///,
 *      file://localhost/), so paths like "/home/josé/#1%" work.
 *   5. Robust calls: a freed or foreign instance or FMU state is refused with
 *      fmi2Error (never dereferenced into a crash); a garbage serialised state is
 *      fmi2Error, not fmi2Fatal; after fmi2Fatal the wrapper is not called again (it
 *      has already released its Python object).
 *   6. Memory. The wrapper re-executes the FMU script at every fmi2Instantiate and
 *      leaks the classes that makes (about 48 KB per instance). The gate keeps the
 *      wrapper instances the host frees and hands them out again, renewed with the
 *      wrapper's fmi2Reset (a fresh Python object of the same class), so a host that
 *      instantiates and frees in a loop stays flat.
 *   7. Process exit. The wrapper's global interpreter state is destroyed twice at
 *      exit; since Python always runs before the wrapper starts (the host's or the
 *      gate's), that state owns nothing and is let go at once.
 *
 * Build: cc -shared -fPIC -O2 -o <modelIdentifier>.so status_gate.c -ldl
 * (see fmus/README.md for Windows and macOS).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <wchar.h>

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
    unsigned magic;
    void *inner;                         /* the wrapper's state (a Python object) */
} State;

#define GATE_MAGIC 0x52464d55u          /* "RFMU" */
#define STATE_MAGIC 0x53544154u         /* "STAT" */

/* A wrapper instance; kept for reuse after fmi2FreeInstance (see 6. above). */
typedef struct Slot {
    fmi2Component component;             /* the inner wrapper's instance */
    fmi2CallbackFunctions callbacks;     /* what it calls back; componentEnvironment: the Gate using it */
    char *location;                      /* its resource location, as the wrapper was given it */
    int visible;
    struct Slot *next;                   /* in the list of idle slots */
} Slot;

static Slot *idle_slots;

typedef struct {
    unsigned magic;                      /* GATE_MAGIC while alive */
    fmi2Component component;             /* the inner wrapper's instance (slot->component) */
    Slot *slot;
    fmi2CallbackFunctions host;          /* what the importer gave us */
    char *instanceName;
    int loggingOn;
    size_t nCategories;
    char **categories;
    fmi2Status worst;                    /* worst status logged during the current call */
    int fatal;
    State **states;                      /* the FMU states handed out, not yet freed */
    size_t nStates, capStates;
} Gate;

/* The message goes as the format (importers such as fmpy do not format), with any '%'
 * doubled so that importers which do format print it unchanged. */
static void host_log(const fmi2CallbackFunctions *host, fmi2String name, fmi2Status status, fmi2String category,
                     fmi2String message) {
    if (!host || !host->logger) return;
    if (!message || !strchr(message, '%')) {
        host->logger(host->componentEnvironment, name, status, category, message ? message : "");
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
    host->logger(host->componentEnvironment, name, status, category, escaped);
    free(escaped);
}

static void host_logf(const fmi2CallbackFunctions *host, fmi2String name, fmi2Status status, const char *format,
                      ...) {
    char message[2048];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    host_log(host, name, status, status >= fmi2Fatal ? "logStatusFatal" : "logStatusError", message);
}

/* --- the resource location ----------------------------------------------------------- */

static int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* The local path of a file URI (or of a plain path), percent escapes decoded; NULL if
   the location is not a local file. The caller frees it. */
static char *uri_to_path(const char *uri) {
    if (!uri) return NULL;
    const char *p = uri;
    if (strncmp(p, "file:", 5) == 0) {
        p += 5;
        if (strncmp(p, "//", 2) == 0) {
            p += 2;
            if (strncmp(p, "localhost/", 10) == 0) p += 9;
            else if (*p != '/') return NULL;     /* a remote host */
        }
    }
    char *path = malloc(strlen(p) + 1), *q = path;
    if (!path) return NULL;
    for (; *p; p++) {
        int high, low;
        if (*p == '%' && (high = hex_digit(p[1])) >= 0 && (low = hex_digit(p[2])) >= 0) {
            *q++ = (char)(high * 16 + low);
            p += 2;
        } else {
            *q++ = *p;
        }
    }
    *q = 0;
    size_t n = strlen(path);
    while (n > 1 && path[n - 1] == '/') path[--n] = 0;
    return path;
}

/* --- Python --------------------------------------------------------------------------- */

#define PYTHON_RECORD "rotorfmu_python.txt"

/* The value of "key=value" in the resources' record of the build's Python, or "". */
static void read_record(const char *resources, const char *key, char *value, size_t size) {
    value[0] = 0;
    if (!resources) return;
    char path[4096], line[4096];
    snprintf(path, sizeof path, "%s/%s", resources, PYTHON_RECORD);
    FILE *file = fopen(path, "r");
    if (!file) return;
    size_t k = strlen(key);
    while (fgets(line, sizeof line, file)) {
        if (strncmp(line, key, k) == 0 && line[k] == '=') {
            line[strcspn(line, "\r\n")] = 0;
            snprintf(value, size, "%s", line + k + 1);
            break;
        }
    }
    fclose(file);
}

static int is_file(const char *path) {
    struct stat info;
    return stat(path, &info) == 0 && S_ISREG(info.st_mode);
}

/* The prefix whose lib/pythonX.Y/os.py is the standard library of the library at
   `library`: its folder or one above it. */
static int home_of_library(const char *library, const char *version, char *home, size_t size) {
    char folder[4096], probe[4200];
    snprintf(folder, sizeof folder, "%s", library);
    for (int up = 0; up < 4; up++) {
        char *slash = strrchr(folder, '/');
        if (!slash) return 0;
        *slash = 0;
        snprintf(probe, sizeof probe, "%s/lib/python%s/os.py", folder[0] ? folder : "", version);
        if (is_file(probe)) {
            snprintf(home, size, "%s", folder[0] ? folder : "/");
            return 1;
        }
    }
    return 0;
}

static void *python_symbol(const char *name) { return dlsym(RTLD_DEFAULT, name); }

/* Make sure an interpreter runs, loading and starting the build's Python if the host
   has none. Returns 1 on success; logs why not and returns 0 otherwise. */
static int ensure_python(const fmi2CallbackFunctions *host, fmi2String name, const char *resources, int loggingOn) {
    static int started = 0;
    int (*is_initialized)(void) = (int (*)(void))python_symbol("Py_IsInitialized");
    if (is_initialized && is_initialized()) return 1;
    if (started) return 1;
    char library[4096], recorded_home[4096], version[32];
    const char *override = getenv("ROTORFMU_LIBPYTHON");
    read_record(resources, "library", library, sizeof library);
    read_record(resources, "home", recorded_home, sizeof recorded_home);
    if (!is_initialized) {
        const char *path = override && *override ? override : library;
        if (!*path) {
            host_logf(host, name, fmi2Error,
                      "status_gate: no libpython to load: %s/%s names none and ROTORFMU_LIBPYTHON is not set",
                      resources ? resources : "(no resources)", PYTHON_RECORD);
            return 0;
        }
        if (!dlopen(path, RTLD_NOW | RTLD_GLOBAL)) {
            host_logf(host, name, fmi2Error, "status_gate: cannot load the Python library %s (%s%s): %s", path,
                      override && *override ? "ROTORFMU_LIBPYTHON" : "recorded in resources/",
                      override && *override ? "" : PYTHON_RECORD, dlerror());
            return 0;
        }
        is_initialized = (int (*)(void))python_symbol("Py_IsInitialized");
        if (!is_initialized) {
            host_logf(host, name, fmi2Error, "status_gate: %s is not a Python library (no Py_IsInitialized)", path);
            return 0;
        }
        if (is_initialized()) return 1;
    }
    /* The library that holds Python now, wherever it came from (preloaded or ours). */
    Dl_info info;
    const char *loaded = dladdr((void *)is_initialized, &info) && info.dli_fname ? info.dli_fname : library;
    const char *(*get_version)(void) = (const char *(*)(void))python_symbol("Py_GetVersion");
    snprintf(version, sizeof version, "%s", get_version ? get_version() : "");
    char *dot = strchr(version, '.');
    if (dot) dot[1 + strspn(dot + 1, "0123456789")] = 0;
    char home[4096] = "";
    const char *forced = getenv("ROTORFMU_PYTHONHOME");
    if (forced && *forced) snprintf(home, sizeof home, "%s", forced);
    else if (getenv("PYTHONHOME") && *getenv("PYTHONHOME")) snprintf(home, sizeof home, "%s", getenv("PYTHONHOME"));
    else if (!home_of_library(loaded, version, home, sizeof home))
        snprintf(home, sizeof home, "%s", recorded_home);
    char probe[4200];
    snprintf(probe, sizeof probe, "%s/lib/python%s/os.py", home, version);
    if (!*home || !is_file(probe)) {
        host_logf(host, name, fmi2Error,
                  "status_gate: cannot find the standard library of Python %s (%s): no %s; set ROTORFMU_PYTHONHOME",
                  version, loaded, *home ? probe : "home");
        return 0;
    }
    wchar_t *(*decode)(const char *, size_t *) = (wchar_t *(*)(const char *, size_t *))python_symbol("Py_DecodeLocale");
    void (*set_home)(const wchar_t *) = (void (*)(const wchar_t *))python_symbol("Py_SetPythonHome");
    void (*set_program)(const wchar_t *) = (void (*)(const wchar_t *))python_symbol("Py_SetProgramName");
    void (*initialize)(int) = (void (*)(int))python_symbol("Py_InitializeEx");
    void *(*save_thread)(void) = (void *(*)(void))python_symbol("PyEval_SaveThread");
    if (!decode || !initialize || !save_thread) {
        host_logf(host, name, fmi2Error, "status_gate: %s lacks Py_DecodeLocale, Py_InitializeEx or PyEval_SaveThread",
                  loaded);
        return 0;
    }
    /* Python keeps these strings: they live as long as the process */
    static char program[4200];
    snprintf(program, sizeof program, "%s/bin/python%s", home, version);
    if (set_home) set_home(decode(home, NULL));
    else setenv("PYTHONHOME", home, 1);
    if (set_program && is_file(program)) set_program(decode(program, NULL));
    /* UTF-8 mode: paths are UTF-8 bytes whatever the host's locale (a C locale would
       make the file system encoding ASCII and "/home/josé" unreadable) */
    int *utf8_mode = (int *)python_symbol("Py_UTF8Mode");
    if (utf8_mode) *utf8_mode = 1;
    initialize(0);                       /* no signal handlers: the host owns them */
    save_thread();                       /* the wrapper takes the GIL per call */
    started = 1;                         /* it lives until the process exits */
    if (loggingOn && host && host->logger) {
        char message[8400];
        snprintf(message, sizeof message, "status_gate: started Python %s from %s with home %s", version, loaded, home);
        host_log(host, name, fmi2OK, "logAll", message);
    }
    return 1;
}

/* --- the wrapper -------------------------------------------------------------------- */

static int load_inner(const fmi2CallbackFunctions *host, fmi2String instanceName) {
    if (inner.handle) return 1;
    Dl_info info;
    if (!dladdr((void *)&load_inner, &info) || !info.dli_fname) {
        host_logf(host, instanceName, fmi2Error, "status_gate: cannot find its own path");
        return 0;
    }
    size_t length = strlen(info.dli_fname);
    char *path = malloc(length + sizeof(INNER_LIBRARY) + 1);
    if (!path) return 0;
    strcpy(path, info.dli_fname);
    char *slash = strrchr(path, '/');
    strcpy(slash ? slash + 1 : path, INNER_LIBRARY);
    void *handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        host_logf(host, instanceName, fmi2Error, "status_gate: cannot load pythonfmu's wrapper %s: %s", path,
                  dlerror());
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

static int debug_enabled(const Gate *gate, fmi2String category) {
    if (!gate->loggingOn) return 0;
    if (gate->nCategories == 0) return 1;
    for (size_t i = 0; i < gate->nCategories; i++)
        if (category && strcmp(category, gate->categories[i]) == 0) return 1;
    return 0;
}

static void gate_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                        fmi2String message, ...) {
    Gate *gate = (Gate *)env;
    (void)name;                          /* a reused wrapper instance knows its first name only */
    if (!gate) return;                   /* an idle slot */
    if (status > gate->worst && status <= fmi2Fatal) gate->worst = status;
    if (status == fmi2OK && !debug_enabled(gate, category)) return;
    host_log(&gate->host, gate->instanceName, status, category, message);
}

static fmi2Status gated(Gate *gate, fmi2Status status) {
    if (gate->worst > status) status = gate->worst;
    if (status == fmi2Fatal) gate->fatal = 1;
    return status;
}

static Gate *live_gate(fmi2Component c) {
    Gate *gate = (Gate *)c;
    return gate && gate->magic == GATE_MAGIC ? gate : NULL;
}

#define GATE(c) Gate *gate = live_gate(c); \
    if (!gate) return fmi2Error; \
    if (gate->fatal) return fmi2Fatal; \
    gate->worst = fmi2OK
#define FORWARD(call) return gated(gate, inner.call)

static void refuse(Gate *gate, const char *format, ...) {
    char message[1024];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    host_log(&gate->host, gate->instanceName, fmi2Error, "logStatusError", message);
}

static void free_categories(Gate *gate) {
    for (size_t i = 0; i < gate->nCategories; i++) free(gate->categories[i]);
    free(gate->categories);
    gate->categories = NULL;
    gate->nCategories = 0;
}

/* --- FMU states: handles the gate owns, so that a freed or foreign one is refused ---- */

static ptrdiff_t find_state(const Gate *gate, const void *state) {
    for (size_t i = 0; i < gate->nStates; i++)
        if ((const void *)gate->states[i] == state) return (ptrdiff_t)i;
    return -1;
}

static State *add_state(Gate *gate, void *inner_state) {
    if (gate->nStates == gate->capStates) {
        size_t cap = gate->capStates ? 2 * gate->capStates : 8;
        State **grown = realloc(gate->states, cap * sizeof *grown);
        if (!grown) return NULL;
        gate->states = grown;
        gate->capStates = cap;
    }
    State *state = malloc(sizeof *state);
    if (!state) return NULL;
    state->magic = STATE_MAGIC;
    state->inner = inner_state;
    gate->states[gate->nStates++] = state;
    return state;
}

static void drop_state(Gate *gate, size_t i) {
    State *state = gate->states[i];
    if (!gate->fatal && state->inner) inner.freeFMUstate(gate->component, &state->inner);
    state->magic = 0;
    free(state);
    gate->states[i] = gate->states[--gate->nStates];
}

static State *known_state(Gate *gate, fmi2FMUstate state, const char *call) {
    ptrdiff_t i = find_state(gate, state);
    if (i < 0) {
        refuse(gate, "%s: %p is not a live FMU state of this instance (freed already, or never returned by "
               "fmi2GetFMUstate or fmi2DeSerializeFMUstate)", call, state);
        return NULL;
    }
    return gate->states[i];
}

/* --- wrapper instances ---------------------------------------------------------------- */

static Slot *take_idle_slot(const char *location, int visible) {
    for (Slot **p = &idle_slots; *p; p = &(*p)->next) {
        Slot *slot = *p;
        if (slot->visible == visible && strcmp(slot->location, location) == 0) {
            *p = slot->next;
            slot->next = NULL;
            return slot;
        }
    }
    return NULL;
}

static void bind_slot(Slot *slot, Gate *gate) {
    if (gate) slot->callbacks = gate->host;
    slot->callbacks.logger = gate_logger;
    slot->callbacks.componentEnvironment = gate;
}

/* --- the FMI functions ---------------------------------------------------------------- */

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                     fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                     fmi2Boolean visible, fmi2Boolean loggingOn) {
    const char *name = instanceName ? instanceName : "";
    if (fmuType != fmi2CoSimulation) {
        host_logf(functions, name, fmi2Error, "status_gate: this FMU supports Co-Simulation only");
        return NULL;
    }
    char *resources = uri_to_path(fmuResourceLocation);
    if (!resources) {
        host_logf(functions, name, fmi2Error, "status_gate: the resource location %s is not a local file URI",
                  fmuResourceLocation ? fmuResourceLocation : "(null)");
        return NULL;
    }
    if (strstr(resources, "%20")) {
        /* pythonfmu would turn it into a space */
        host_logf(functions, name, fmi2Error, "status_gate: the resource path %s contains \"%%20\", which "
                  "pythonfmu 0.7.0 cannot take; move the FMU", resources);
        free(resources);
        return NULL;
    }
    if (!ensure_python(functions, name, resources, loggingOn) || !load_inner(functions, name)) {
        free(resources);
        return NULL;
    }
    Gate *gate = calloc(1, sizeof(Gate));
    char *location = malloc(strlen(resources) + 8);
    if (!gate || !location) {
        free(gate);
        free(location);
        free(resources);
        return NULL;
    }
    sprintf(location, "file://%s", resources);
    free(resources);
    gate->magic = GATE_MAGIC;
    if (functions) gate->host = *functions;
    gate->instanceName = strdup(name);
    gate->loggingOn = loggingOn;
    Slot *slot = take_idle_slot(location, visible);
    if (slot) {
        bind_slot(slot, gate);
        if (inner.reset(slot->component) > fmi2Warning || gate->worst > fmi2Warning) {
            /* cannot renew it: let it go (never call into it again) and start afresh */
            free(slot->location);
            free(slot);
            slot = NULL;
            gate->worst = fmi2OK;
        }
    }
    if (!slot && (slot = calloc(1, sizeof(Slot)))) {
        slot->location = location;
        location = NULL;
        slot->visible = visible;
        bind_slot(slot, gate);
        slot->component = inner.instantiate(name, fmuType, fmuGUID, slot->location, &slot->callbacks, visible, 1);
        if (!slot->component) {
            free(slot->location);
            free(slot);
            slot = NULL;
        }
    }
    free(location);
    if (!slot) {
        if (gate->worst < fmi2Error)
            host_logf(&gate->host, name, fmi2Error, "status_gate: pythonfmu's wrapper could not instantiate the FMU");
        gate->magic = 0;
        free(gate->instanceName);
        free(gate);
        return NULL;
    }
    gate->slot = slot;
    gate->component = slot->component;
    gate->worst = fmi2OK;
    /* The wrapper keeps its interpreter state in a global shared_ptr that is destroyed
       twice at process exit (its static destructor, then its fini function reading the
       freed block). Python was running before the wrapper saw it (the host's, or the one
       started above), so that state owns nothing: it is let go right away and both exit
       paths find it empty. */
    if (inner.releaseGlobalState) inner.releaseGlobalState();
    return gate;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    Gate *gate = live_gate(c);
    if (!gate) return;
    while (gate->nStates) drop_state(gate, gate->nStates - 1);
    free(gate->states);
    /* after fmi2Fatal the wrapper has already released its Python object: the slot is
       dropped; otherwise it waits for the next fmi2Instantiate */
    Slot *slot = gate->slot;
    if (gate->fatal) {
        free(slot->location);
        free(slot);
    } else {
        bind_slot(slot, NULL);
        slot->next = idle_slots;
        idle_slots = slot;
    }
    free_categories(gate);
    free(gate->instanceName);
    gate->magic = 0;
    free(gate);
}

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                                      const fmi2String categories[]) {
    Gate *gate = live_gate(c);
    if (!gate) return fmi2Error;
    gate->loggingOn = loggingOn;
    free_categories(gate);
    if (loggingOn && nCategories > 0 && categories) {
        gate->categories = calloc(nCategories, sizeof(char *));
        if (!gate->categories) return fmi2Error;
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

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    GATE(c);
    if (!state) { refuse(gate, "fmi2GetFMUstate: the state pointer is NULL"); return fmi2Error; }
    State *existing = NULL;
    if (*state) {
        /* FMI: update the state in place; the pointer stays */
        if (!(existing = known_state(gate, *state, "fmi2GetFMUstate"))) return fmi2Error;
    }
    void *taken = NULL;
    fmi2Status status = gated(gate, inner.getFMUstate(gate->component, &taken));
    if (status > fmi2Warning) return status;
    if (existing) {
        void *old = existing->inner;
        existing->inner = taken;
        if (old) inner.freeFMUstate(gate->component, &old);
        return status;
    }
    State *handle = add_state(gate, taken);
    if (!handle) { inner.freeFMUstate(gate->component, &taken); return fmi2Error; }
    *state = handle;
    return status;
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    GATE(c);
    State *handle = known_state(gate, state, "fmi2SetFMUstate");
    if (!handle) return fmi2Error;
    FORWARD(setFMUstate(gate->component, handle->inner));
}

EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    GATE(c);
    if (!state || !*state) return fmi2OK;  /* FMI: freeing NULL is ignored */
    ptrdiff_t i = find_state(gate, *state);
    if (i < 0) {
        known_state(gate, *state, "fmi2FreeFMUstate");
        return fmi2Error;
    }
    drop_state(gate, (size_t)i);
    *state = NULL;
    return gated(gate, fmi2OK);
}

EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    GATE(c);
    State *handle = known_state(gate, state, "fmi2SerializedFMUstateSize");
    if (!handle || !size) return fmi2Error;
    FORWARD(serializedFMUstateSize(gate->component, handle->inner, size));
}

EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    GATE(c);
    State *handle = known_state(gate, state, "fmi2SerializeFMUstate");
    if (!handle || !bytes) return fmi2Error;
    size_t needed = 0;
    fmi2Status status = gated(gate, inner.serializedFMUstateSize(gate->component, handle->inner, &needed));
    if (status > fmi2Warning) return status;
    if (size < needed) {
        refuse(gate, "fmi2SerializeFMUstate: %zu bytes given, the state needs %zu (fmi2SerializedFMUstateSize)",
               size, needed);
        return fmi2Error;
    }
    FORWARD(serializeFMUstate(gate->component, handle->inner, bytes, size));
}

EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    GATE(c);
    if (!state || (!bytes && size)) { refuse(gate, "fmi2DeSerializeFMUstate: NULL pointer"); return fmi2Error; }
    if (*state && !known_state(gate, *state, "fmi2DeSerializeFMUstate")) return fmi2Error;
    void *taken = NULL;
    fmi2Status status = gated(gate, inner.deSerializeFMUstate(gate->component, bytes, size, &taken));
    if (status > fmi2Warning) return status;
    /* the Python side answers None for bytes that are not one of its states */
    if (!taken || taken == python_symbol("_Py_NoneStruct")) {
        if (taken) inner.freeFMUstate(gate->component, &taken);
        refuse(gate, "fmi2DeSerializeFMUstate: the %zu bytes are not a serialised state of this FMU", size);
        return fmi2Error;
    }
    if (*state) {
        State *existing = gate->states[find_state(gate, *state)];
        void *old = existing->inner;
        existing->inner = taken;
        if (old) inner.freeFMUstate(gate->component, &old);
        return status;
    }
    State *handle = add_state(gate, taken);
    if (!handle) { inner.freeFMUstate(gate->component, &taken); return fmi2Error; }
    *state = handle;
    return status;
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
