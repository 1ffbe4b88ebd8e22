/* rf_core.c: see rf_core.h. The bookkeeping of TableSlave (rotorfmu/fmu_runtime/slave.py). */
#include <stdlib.h>
#include <string.h>

#include "rf_core.h"

#define RF_STATE_MAGIC 0x52464d55u /* "RFMU" */

const rf_model *const rf_M = &rf_the_model;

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
    return inst->v != NULL && inst->state != NULL;
}

void rf_release(rf_instance *inst) {
    free(inst->v);
    free(inst->state);
    inst->v = NULL;
    inst->state = NULL;
}

void rf_reset(rf_instance *inst) {
    int i;
    for (i = 0; i < rf_M->n_variables; i++) inst->v[i] = rf_M->variables[i].start;
    memset(inst->state, 0, rf_M->state_size);
    inst->initialized = inst->failed = 0;
    inst->dirty = 1;
}

void rf_refresh(rf_instance *inst) {
    if (!inst->dirty || !inst->initialized || inst->failed) return;
    inst->dirty = 0;
    if (rf_M->outputs) rf_M->outputs(inst);
    if (rf_M->n_states && rf_M->derivatives) rf_M->derivatives(inst);
}

void rf_refresh_for(rf_instance *inst, const unsigned int vr[], size_t nvr) {
    size_t i;
    if (!inst->dirty) return;
    for (i = 0; i < nvr; i++)
        if (vr[i] < (unsigned int)rf_M->n_variables && rf_M->variables[vr[i]].feedthrough) {
            rf_refresh(inst);
            return;
        }
}

int rf_exit_initialization(rf_instance *inst) {
    int status = rf_M->check ? rf_M->check(inst) : RF_OK;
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

int rf_restore(rf_instance *inst, const unsigned char *blob, size_t size) {
    rf_state_header header;
    if (!blob || size != rf_state_bytes()) goto bad;
    memcpy(&header, blob, sizeof header);
    if (header.magic != RF_STATE_MAGIC || header.n_variables != rf_M->n_variables ||
        header.state_size != rf_M->state_size)
        goto bad;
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
