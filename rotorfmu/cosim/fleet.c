/* A fleet's start and communication steps: the FMI calls of many copies of one system, each
 * stage for all of them in one foreign call (rotorfmu/cosim/fleet.py builds the arrays).
 * Host-side code, compiled together with sweep.c. */

#include <stddef.h>
#include <stdint.h>

#if defined _WIN32
#define RF_EXPORT __declspec(dllexport)
#else
#define RF_EXPORT __attribute__((visibility("default")))
#endif

int rf_sweep(const void *ops, size_t count, double t, size_t *failed);

typedef void *(*rf_instantiate)(const char *name, int type, const char *guid, const char *resources,
                                const void *callbacks, int visible, int logging_on);
typedef int (*rf_setup)(void *c, int tolerance_defined, double tolerance, double start, int stop_defined,
                        double stop);
typedef int (*rf_call)(void *c);
typedef void (*rf_free)(void *c);
typedef int (*rf_set)(void *c, const void *vr, size_t n, const void *values);

/* One component of the system: its FMU's functions and instantiation arguments. */
typedef struct {
    void *instantiate, *setup_experiment, *enter_initialization, *exit_initialization, *terminate, *free_instance;
    const char *name, *guid, *resources;
    int logging_on;
} rf_kind;

/* Parameter values set before a component's fmi2SetupExperiment (inputs = 0) or after its
 * fmi2EnterInitializationMode (inputs = 1); member i's values at values + i * stride. */
typedef struct {
    size_t component;
    int inputs;
    void *function; /* fmi2SetReal, fmi2SetInteger or fmi2SetBoolean */
    const void *vr;
    size_t n;
    const char *values;
    size_t stride;
} rf_values;

enum { RF_SET = 0, RF_SETUP = 1, RF_ENTER = 2, RF_START = 3, RF_EXIT = 4, RF_RESTART = 5 };

/* Instantiates component c of member i (i < n, c < m) into components[i * m + c] with the
 * callbacks at callbacks + (i * m + c) * size. Stops at the first that fails: returns its
 * slot + 1, else 0. */
RF_EXPORT size_t rf_fleet_instantiate(size_t n, size_t m, const rf_kind *kinds, const char *callbacks, size_t size,
                                      void **components) {
    for (size_t k = 0; k < n * m; k++) {
        const rf_kind *kind = &kinds[k % m];
        components[k] = ((rf_instantiate)kind->instantiate)(kind->name, 1, kind->guid, kind->resources,
                                                            callbacks + k * size, 0, kind->logging_on);
        if (!components[k]) return k + 1;
    }
    return 0;
}

/* Initialises members 0 .. n as the master does at t0: per component its parameters,
 * fmi2SetupExperiment and fmi2EnterInitializationMode, its inputs; member i's start
 * operations start[i] (count each), every fmi2ExitInitializationMode, the start operations
 * again. Stops at the first member that fails: returns it + 1 (its status, stage (RF_SET ..)
 * and where: the values' index, the component or the operation), else 0. */
RF_EXPORT size_t rf_fleet_initialize(size_t n, size_t m, const rf_kind *kinds, void *const *components,
                                     const rf_values *values, size_t count_values, const void *const *start,
                                     size_t count, double t0, int32_t *status, int32_t *stage, size_t *where) {
    for (size_t i = 0; i < n; i++) {
        void *const *own = components + i * m;
        int s = 0;
        for (size_t c = 0; c < m && !s; c++) {
            const rf_kind *kind = &kinds[c];
            for (int inputs = 0; inputs < 2 && !s; inputs++) {
                for (size_t k = 0; k < count_values && !s; k++) {
                    const rf_values *v = &values[k];
                    if (v->component != c || v->inputs != inputs) continue;
                    s = ((rf_set)v->function)(own[c], v->vr, v->n, v->values + i * v->stride);
                    if (s > 1) *stage = RF_SET, *where = k;
                    else s = 0;
                }
                if (inputs || s) continue;
                s = ((rf_setup)kind->setup_experiment)(own[c], 0, 0.0, t0, 0, 0.0);
                if (s > 1) {
                    *stage = RF_SETUP, *where = c;
                    break;
                }
                s = ((rf_call)kind->enter_initialization)(own[c]);
                if (s > 1) *stage = RF_ENTER, *where = c;
                else s = 0;
            }
        }
        if (!s && (s = rf_sweep(start[i], count, t0, where)) > 1) *stage = RF_START;
        for (size_t c = 0; c < m && !s; c++) {
            s = ((rf_call)kinds[c].exit_initialization)(own[c]);
            if (s > 1) *stage = RF_EXIT, *where = c;
            else s = 0;
        }
        if (!s && (s = rf_sweep(start[i], count, t0, where)) > 1) *stage = RF_RESTART;
        if (s > 1) {
            *status = s;
            return i + 1;
        }
    }
    return 0;
}

/* fmi2Terminate (where terminate[k]) and fmi2FreeInstance of every components[k] not NULL
 * (k < n * m, component k % m), then NULL. */
RF_EXPORT void rf_fleet_free(size_t n, size_t m, const rf_kind *kinds, void **components, const int8_t *terminate) {
    for (size_t k = 0; k < n * m; k++) {
        if (!components[k]) continue;
        if (terminate[k]) ((rf_call)kinds[k % m].terminate)(components[k]);
        ((rf_free)kinds[k % m].free_instance)(components[k]);
        components[k] = NULL;
    }
}

/* Runs the operations of systems active[0 .. n), active[i] at its communication point t[i]:
 * system s has count[s] operations at ops[s]. A system whose sweep fails stops there; the others go
 * on. status[i] is the result of active[i] (0, or its first status worse than fmi2Warning
 * with the index of the operation in failed[i]). Returns how many failed. */
RF_EXPORT size_t rf_fleet(const void *const *ops, const size_t *count, const int64_t *active, size_t n,
                          const double *t, int32_t *status, size_t *failed) {
    size_t failures = 0;
    for (size_t i = 0; i < n; i++) {
        int64_t s = active[i];
        status[i] = rf_sweep(ops[s], count[s], t[i], &failed[i]);
        if (status[i]) failures++;
    }
    return failures;
}
