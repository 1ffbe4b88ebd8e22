/* rf_core.c: see rf_core.h. The bookkeeping of TableSlave (rotorfmu/fmu_runtime/slave.py). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rf_core.h"

#define RF_STATE_MAGIC 0x52464d55u /* "RFMU" */
#define RF_TIME_TOLERANCE 1e-9      /* relative, as fmu_runtime/slave.py's TIME_TOLERANCE */

const rf_model *const rf_M = &rf_the_model;

void rf_log(rf_instance *inst, int status, const char *format, ...) {
    static const char *categories[] = {"logAll", "logStatusWarning", "logStatusDiscard", "logStatusError",
                                       "logStatusFatal"};
    char message[1024];
    va_list args;
    if (inst->quiet || !rf_log_wanted(inst, status)) return;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    rf_log_send(inst, status, categories[status < 0 ? 0 : status > 4 ? 4 : status], message);
}

typedef struct {
    uint32_t magic;
    int32_t n_variables;
    uint64_t state_size;
    double time;
    int32_t initialized, failed;
} rf_state_header;

int rf_allocate(rf_instance *inst) {
    inst->model = rf_M;
    inst->v = calloc((size_t)rf_M->n_variables, sizeof(double));
    inst->state = calloc(1, rf_M->state_size ? rf_M->state_size : 1);
    inst->starts = malloc((size_t)rf_M->n_variables * sizeof(double) + 1);
    if (inst->starts) {
        int i;
        for (i = 0; i < rf_M->n_variables; i++) inst->starts[i] = rf_M->variables[i].start;
    }
    return inst->v != NULL && inst->state != NULL && inst->starts != NULL;
}

void rf_release(rf_instance *inst) {
    size_t i;
    for (i = 0; i < inst->n_live; i++) free(inst->live_states[i]);
    free(inst->live_states);
    free(inst->v);
    free(inst->state);
    free(inst->starts);
    inst->starts = NULL;
    inst->live_states = NULL;
    inst->n_live = inst->live_capacity = 0;
    inst->v = NULL;
    inst->state = NULL;
}

rf_instance *rf_new(const char *name, size_t env_size, int model_exchange) {
    rf_instance *inst = calloc(1, sizeof *inst);
    if (!inst) return NULL;
    inst->env = calloc(1, env_size ? env_size : 1);
    inst->name = malloc(strlen(name) + 1);
    if (!inst->env || !inst->name || !rf_allocate(inst)) {
        rf_delete(inst);
        return NULL;
    }
    strcpy(inst->name, name);
    inst->model_exchange = model_exchange;
    rf_reset(inst);
    return inst;
}

void rf_delete(rf_instance *inst) {
    if (!inst) return;
    rf_release(inst);
    free(inst->env);
    free(inst->name);
    free(inst);
}

void rf_reset(rf_instance *inst) {
    int i;
    for (i = 0; i < rf_M->n_variables; i++) inst->v[i] = inst->starts[i];
    memset(inst->state, 0, rf_M->state_size);
    inst->initialized = inst->failed = 0;
    inst->dirty = 1;
}

/* Initialization Mode (FMI 2.0 sec. 4.2.4, FMI 3.0 sec. 4.2.3): the outputs are computed from the parameters
   and inputs set so far when read, as at exitInitializationMode; parameters that fail the checks leave them at
   their start values, with nothing logged: exitInitializationMode reports them. Co-Simulation only (a Model
   Exchange host sets the continuous states itself). */
static void initial_outputs(rf_instance *inst) {
    int status;
    if (inst->model_exchange || inst->start_error[0]) return;
    inst->quiet = 1;
    status = rf_check_declared_bounds(inst);
    if (status < RF_ERROR && rf_M->check) status = rf_M->check(inst);
    inst->quiet = 0;
    if (status >= RF_ERROR) return;
    if (rf_M->start) rf_M->start(inst);
    if (rf_M->outputs) rf_M->outputs(inst);
}

void rf_refresh(rf_instance *inst) {
    if (!inst->dirty || inst->failed) return;
    if (!inst->initialized) {
        inst->dirty = 0;
        initial_outputs(inst);
        return;
    }
    inst->dirty = 0;
    if (rf_M->outputs) rf_M->outputs(inst);
    if (rf_M->n_states && rf_M->derivatives) rf_M->derivatives(inst);
}

void rf_refresh_for(rf_instance *inst, const unsigned int vr[], size_t nvr) {
    size_t i;
    if (!inst->dirty) return;
    if (!inst->initialized) { /* any output may follow the values set in Initialization Mode */
        rf_refresh(inst);
        return;
    }
    for (i = 0; i < nvr; i++)
        if (vr[i] < (unsigned int)rf_M->n_variables && rf_M->variables[vr[i]].feedthrough) {
            rf_refresh(inst);
            return;
        }
}

int rf_exit_initialization(rf_instance *inst) {
    int status;
    if (inst->start_error[0]) { /* as the twin: a start-values file that cannot be applied fails here */
        rf_log(inst, RF_ERROR, "%s", inst->start_error);
        inst->failed = 1;
        return RF_ERROR;
    }
    status = rf_check_declared_bounds(inst);
    if (status < RF_ERROR && rf_M->check) status = rf_M->check(inst);
    if (status >= RF_ERROR) {
        inst->failed = 1;
        return status;
    }
    if (rf_M->start) rf_M->start(inst);
    inst->initialized = 1;
    inst->dirty = 1;
    return status;
}

int rf_do_step(rf_instance *inst, double t, double h) {
    int status;
    char a[64], b[64];
    if (!(h > 0.0) || isinf(h)) {
        rf_repr(h, RF_REAL, a, sizeof a);
        rf_log(inst, RF_ERROR, "doStep refused: step size %s is not a finite number > 0", a);
        return RF_ERROR;
    }
    if (!(fabs(t - inst->time) <= RF_TIME_TOLERANCE * fmax(1.0, fabs(inst->time)))) {
        rf_repr(t, RF_REAL, a, sizeof a);
        rf_repr(inst->time, RF_REAL, b, sizeof b);
        rf_log(inst, RF_ERROR, "doStep refused: communication point %s is not the FMU's time %s (steps must follow "
               "each other; restore an FMU state to go back)", a, b);
        return RF_ERROR;
    }
    if (!inst->initialized) {
        rf_log(inst, RF_ERROR, "doStep called before a successful exitInitializationMode");
        return RF_ERROR;
    }
    if (inst->failed) {
        rf_log(inst, RF_ERROR, "doStep called after an error");
        return RF_ERROR;
    }
    status = rf_M->step(inst, t, h);
    inst->dirty = 1;
    inst->time = t + h;
    if (status >= RF_ERROR) inst->failed = 1;
    return status;
}

int rf_bad_reference(rf_instance *inst, const unsigned int vr[], size_t nvr, char type, int set) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        const rf_variable *var = vr[i] < (unsigned int)rf_M->n_variables ? &rf_M->variables[vr[i]] : NULL;
        int ok = var && var->type == type;
        if (ok && set) ok = var->causality == RF_INPUT || (!inst->initialized && var->causality == RF_PARAMETER);
        if (!ok) {
            rf_log(inst, RF_ERROR, "cannot %s %s value reference %u (%s)%s", set ? "set" : "get",
                   type == RF_REAL ? "Real" : type == RF_INTEGER ? "Integer" : "Boolean", vr[i],
                   var ? var->name : "not in the table",
                   set && var && var->type == type && inst->initialized ? " after initialisation" : "");
            return 1;
        }
    }
    return 0;
}

size_t rf_state_bytes(void) {
    return sizeof(rf_state_header) + (size_t)rf_M->n_variables * sizeof(double) + rf_M->state_size;
}

void rf_save(const rf_instance *inst, unsigned char *blob) {
    rf_state_header header;
    memset(&header, 0, sizeof header);
    header.magic = RF_STATE_MAGIC;
    header.n_variables = rf_M->n_variables;
    header.state_size = rf_M->state_size;
    header.time = inst->time;
    header.initialized = inst->initialized;
    header.failed = inst->failed;
    memcpy(blob, &header, sizeof header);
    memcpy(blob + sizeof header, inst->v, (size_t)rf_M->n_variables * sizeof(double));
    memcpy(blob + sizeof header + (size_t)rf_M->n_variables * sizeof(double), inst->state, rf_M->state_size);
}

int rf_is_state(const unsigned char *bytes, size_t size) {
    rf_state_header header;
    if (!bytes || size != rf_state_bytes()) return 0;
    memcpy(&header, bytes, sizeof header);
    return header.magic == RF_STATE_MAGIC && header.n_variables == rf_M->n_variables &&
           header.state_size == rf_M->state_size && (header.initialized == 0 || header.initialized == 1) &&
           (header.failed == 0 || header.failed == 1);
}

void *rf_state_new(rf_instance *inst) {
    void *blob;
    if (inst->n_live == inst->live_capacity) {
        size_t capacity = inst->live_capacity ? 2 * inst->live_capacity : 4;
        void **grown = realloc(inst->live_states, capacity * sizeof *grown);
        if (!grown) goto nomemory;
        inst->live_states = grown;
        inst->live_capacity = capacity;
    }
    blob = malloc(rf_state_bytes());
    if (!blob) goto nomemory;
    inst->live_states[inst->n_live++] = blob;
    return blob;
nomemory:
    rf_log(inst, RF_ERROR, "out of memory for an FMU state");
    return NULL;
}

int rf_state_known(rf_instance *inst, const void *state, const char *call) {
    size_t i;
    for (i = 0; i < inst->n_live; i++)
        if (inst->live_states[i] == state) return 1;
    rf_log(inst, RF_ERROR, "%s: %p is not a live FMU state of this instance (freed already, or never returned by "
           "fmi2GetFMUstate or fmi2DeSerializeFMUstate)", call, state);
    return 0;
}

void rf_state_free(rf_instance *inst, void *state) {
    size_t i;
    for (i = 0; i < inst->n_live; i++)
        if (inst->live_states[i] == state) {
            free(state);
            inst->live_states[i] = inst->live_states[--inst->n_live];
            return;
        }
}

int rf_restore(rf_instance *inst, const unsigned char *blob, size_t size) {
    rf_state_header header;
    if (!rf_is_state(blob, size)) goto bad;
    memcpy(&header, blob, sizeof header);
    memcpy(inst->v, blob + sizeof header, (size_t)rf_M->n_variables * sizeof(double));
    memcpy(inst->state, blob + sizeof header + (size_t)rf_M->n_variables * sizeof(double), rf_M->state_size);
    inst->time = header.time;
    inst->initialized = header.initialized;
    inst->failed = header.failed;
    inst->dirty = 1;
    return RF_OK;
bad:
    rf_log(inst, RF_ERROR, "setFMUstate: not a state of this FMU (%s)", rf_M->identifier);
    return RF_ERROR;
}

int rf_event_indicators(rf_instance *inst, double z[], size_t n, const char *call) {
    if (n != (size_t)rf_M->n_event_indicators) {
        rf_log(inst, RF_ERROR, "%s: %zu event indicators asked for, the FMU has %d", call, n, rf_M->n_event_indicators);
        return RF_ERROR;
    }
    if (n == 0) return RF_OK;
    if (!inst->initialized || inst->failed) {
        rf_log(inst, RF_ERROR, "%s before a successful exitInitializationMode", call);
        return RF_ERROR;
    }
    rf_refresh(inst);
    rf_M->event_indicators(inst, z);
    return RF_OK;
}

int rf_update_discrete_states(rf_instance *inst, int *states_changed) {
    *states_changed = 0;
    if (!rf_M->event || !inst->initialized || inst->failed) return RF_OK;
    *states_changed = rf_M->event(inst);
    inst->dirty = 1;
    return RF_OK;
}

/* --- the FMU state calls ------------------------------------------------------------- */

int rf_get_fmu_state(rf_instance *inst, void **state, const char *call) {
    unsigned char *blob;
    if (!state) return RF_ERROR;
    if (*state && !rf_state_known(inst, *state, call)) return RF_ERROR;
    blob = *state ? *state : rf_state_new(inst);
    if (!blob) return RF_ERROR;
    rf_save(inst, blob);
    *state = blob;
    return RF_OK;
}

int rf_set_fmu_state(rf_instance *inst, void *state, const char *call) {
    if (!rf_state_known(inst, state, call)) return RF_ERROR;
    return rf_restore(inst, state, rf_state_bytes());
}

int rf_free_fmu_state(rf_instance *inst, void **state, const char *call) {
    if (!state || !*state) return RF_OK; /* FMI: freeing NULL is ignored */
    if (!rf_state_known(inst, *state, call)) return RF_ERROR;
    rf_state_free(inst, *state);
    *state = NULL;
    return RF_OK;
}

int rf_serialized_size(rf_instance *inst, void *state, size_t *size, const char *call) {
    if (!rf_state_known(inst, state, call)) return RF_ERROR;
    *size = rf_state_bytes();
    return RF_OK;
}

int rf_serialize(rf_instance *inst, void *state, unsigned char bytes[], size_t size, const char *call) {
    if (!rf_state_known(inst, state, call)) return RF_ERROR;
    if (size < rf_state_bytes()) {
        rf_log(inst, RF_ERROR, "%s: %zu bytes given, %zu needed", call, size, rf_state_bytes());
        return RF_ERROR;
    }
    memcpy(bytes, state, rf_state_bytes());
    return RF_OK;
}

int rf_deserialize(rf_instance *inst, const unsigned char bytes[], size_t size, void **state, const char *call) {
    unsigned char *blob;
    if (!state || (!bytes && size)) {
        rf_log(inst, RF_ERROR, "%s: NULL pointer", call);
        return RF_ERROR;
    }
    if (*state && !rf_state_known(inst, *state, call)) return RF_ERROR;
    if (!rf_is_state(bytes, size)) {
        rf_log(inst, RF_ERROR, "%s: the %zu bytes are not a serialised state of this FMU", call, size);
        return RF_ERROR;
    }
    blob = *state ? *state : rf_state_new(inst);
    if (!blob) return RF_ERROR;
    memcpy(blob, bytes, size);
    *state = blob;
    return RF_OK;
}

/* --- Model Exchange ------------------------------------------------------------------ */

static int rf_check_count(rf_instance *inst, size_t n, const char *call, const char *what) {
    if (n == (size_t)rf_M->n_states) return 1;
    rf_log(inst, RF_ERROR, "%s: %zu %s, the FMU has %d", call, n, what, rf_M->n_states);
    return 0;
}

int rf_set_continuous_states(rf_instance *inst, const double x[], size_t n, const char *call) {
    size_t i;
    if (!rf_check_count(inst, n, call, "states given")) return RF_ERROR;
    for (i = 0; i < n; i++) inst->v[rf_M->state_vrs[i]] = x[i];
    inst->dirty = 1;
    return RF_OK;
}

int rf_get_continuous_states(rf_instance *inst, double x[], size_t n, const char *call) {
    size_t i;
    if (!rf_check_count(inst, n, call, "states asked for")) return RF_ERROR;
    for (i = 0; i < n; i++) x[i] = inst->v[rf_M->state_vrs[i]];
    return RF_OK;
}

int rf_get_derivatives(rf_instance *inst, double dx[], size_t n, const char *call) {
    size_t i;
    if (!rf_check_count(inst, n, call, "derivatives asked for")) return RF_ERROR;
    if (!inst->initialized || inst->failed) {
        rf_log(inst, RF_ERROR, "%s before a successful exitInitializationMode", call);
        return RF_ERROR;
    }
    rf_refresh(inst);
    for (i = 0; i < n; i++) dx[i] = inst->v[rf_M->derivative_vrs[i]];
    return RF_OK;
}
