/*
 * rf_fmi2.c: the FMI 2.0 interface (Co-Simulation and Model Exchange) of rotorfmu's
 * native FMUs, shared by all of them. It keeps the bookkeeping of TableSlave
 * (rotorfmu/fmu_runtime/slave.py): values by value reference, parameters writable
 * until exitInitializationMode and inputs always, parameter checks at
 * exitInitializationMode (fmi2Error naming the culprit), feedthrough outputs
 * recomputed lazily when read after an input changed, and an FMU state that holds
 * the values and the model's hidden state (its noise generator included).
 * The equations are in the model file (<id>_model.c), see rf_model.h.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "rf_core.h"

typedef struct {
    char *name;
    fmi2CallbackFunctions callbacks;
    int logging_on;
    fmi2Type type;
    double start_time;
} rf_env;

#define M rf_M

#define ENV(inst) ((rf_env *)(inst)->env)

void rf_log(rf_instance *inst, int status, const char *format, ...) {
    static const char *categories[] = {"logAll", "logStatusWarning", "logStatusDiscard", "logStatusError",
                                       "logStatusFatal"};
    rf_env *env = ENV(inst);
    char message[1024], escaped[2048];
    size_t i, j;
    va_list args;
    if (!env->callbacks.logger || (!env->logging_on && status < RF_ERROR)) return;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    /* the message is the logger's format string (FMI 2.0, 2.1.5): a literal % is doubled */
    for (i = j = 0; message[i] && j + 2 < sizeof escaped; i++) {
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i];
    }
    escaped[j] = '\0';
    env->callbacks.logger(env->callbacks.componentEnvironment, env->name, (fmi2Status)status,
                          categories[status < 0 ? 0 : status > 4 ? 4 : status], escaped);
}

/* --- inquiry, instantiation ------------------------------------------------------ */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n, const fmi2String categories[]) {
    (void)n;
    (void)categories;
    ENV((rf_instance *)c)->logging_on = loggingOn != 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *callbacks, fmi2Boolean visible, fmi2Boolean loggingOn) {
    rf_instance *inst;
    rf_env *env;
    (void)resources;
    (void)visible;
    if (!callbacks || !callbacks->logger) return NULL;
    if (!name) name = "?";
    if (guid && *guid && strcmp(guid, M->guid) != 0) { /* an importer that passes none is not checked */
        callbacks->logger(callbacks->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: the guid does not match this FMU's");
        return NULL;
    }
    if (type == fmi2ModelExchange && M->n_states == 0) {
        callbacks->logger(callbacks->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: this FMU has no Model Exchange interface");
        return NULL;
    }
    inst = calloc(1, sizeof *inst);
    env = calloc(1, sizeof *env);
    if (!inst || !env) goto nomemory;
    inst->env = env;
    env->name = malloc(strlen(name) + 1);
    if (!rf_allocate(inst) || !env->name) goto nomemory;
    strcpy(env->name, name);
    env->callbacks = *callbacks;
    env->logging_on = loggingOn != 0;
    env->type = type;
    inst->model_exchange = type == fmi2ModelExchange;
    rf_reset(inst);
    return inst;
nomemory:
    callbacks->logger(callbacks->componentEnvironment, name, fmi2Fatal, "logStatusFatal", "out of memory");
    if (inst) rf_release(inst);
    if (env) free(env->name);
    free(env);
    free(inst);
    return NULL;
}

void fmi2FreeInstance(fmi2Component c) {
    rf_instance *inst = c;
    if (!inst) return;
    free(ENV(inst)->name);
    free(inst->env);
    rf_release(inst);
    free(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    rf_instance *inst = c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    ENV(inst)->start_time = startTime;
    inst->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    (void)c;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    return (fmi2Status)rf_exit_initialization(c);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    (void)c;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    rf_instance *inst = c;
    rf_reset(inst);
    inst->time = ENV(inst)->start_time;
    return fmi2OK;
}

/* --- values ---------------------------------------------------------------------- */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    rf_instance *inst = c;
    size_t i;
    if (rf_bad_reference(inst, vr, nvr, RF_REAL, 0)) return fmi2Error;
    rf_refresh_for(inst, vr, nvr);
    for (i = 0; i < nvr; i++) value[i] = inst->v[vr[i]];
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    rf_instance *inst = c;
    size_t i;
    if (rf_bad_reference(inst, vr, nvr, RF_INTEGER, 0)) return fmi2Error;
    rf_refresh_for(inst, vr, nvr);
    for (i = 0; i < nvr; i++) value[i] = (fmi2Integer)inst->v[vr[i]];
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    rf_instance *inst = c;
    size_t i;
    if (rf_bad_reference(inst, vr, nvr, RF_BOOLEAN, 0)) return fmi2Error;
    rf_refresh_for(inst, vr, nvr);
    for (i = 0; i < nvr; i++) value[i] = inst->v[vr[i]] != 0.0;
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    (void)value;
    if (nvr == 0) return fmi2OK;
    rf_log(c, RF_ERROR, "cannot get String value reference %u: this FMU has no String variables", (unsigned)vr[0]);
    return fmi2Error;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    rf_instance *inst = c;
    size_t i;
    if (rf_bad_reference(inst, vr, nvr, RF_REAL, 1)) return fmi2Error;
    for (i = 0; i < nvr; i++) inst->v[vr[i]] = value[i];
    inst->dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    rf_instance *inst = c;
    size_t i;
    if (rf_bad_reference(inst, vr, nvr, RF_INTEGER, 1)) return fmi2Error;
    for (i = 0; i < nvr; i++) inst->v[vr[i]] = value[i];
    inst->dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    rf_instance *inst = c;
    size_t i;
    if (rf_bad_reference(inst, vr, nvr, RF_BOOLEAN, 1)) return fmi2Error;
    for (i = 0; i < nvr; i++) inst->v[vr[i]] = value[i] ? 1.0 : 0.0;
    inst->dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)value;
    if (nvr == 0) return fmi2OK;
    rf_log(c, RF_ERROR, "cannot set String value reference %u: this FMU has no String variables", (unsigned)vr[0]);
    return fmi2Error;
}

/* --- FMU state ------------------------------------------------------------------- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    rf_instance *inst = c;
    unsigned char *blob;
    if (!state) return fmi2Error;
    if (*state && !rf_state_known(inst, *state, "fmi2GetFMUstate")) return fmi2Error;
    blob = *state ? *state : rf_state_new(inst);
    if (!blob) return fmi2Error;
    rf_save(inst, blob);
    *state = blob;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    if (!rf_state_known(c, state, "fmi2SetFMUstate")) return fmi2Error;
    return (fmi2Status)rf_restore(c, state, rf_state_bytes());
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    if (!state || !*state) return fmi2OK; /* FMI: freeing NULL is ignored */
    if (!rf_state_known(c, *state, "fmi2FreeFMUstate")) return fmi2Error;
    rf_state_free(c, *state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    if (!rf_state_known(c, state, "fmi2SerializedFMUstateSize")) return fmi2Error;
    *size = rf_state_bytes();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    if (!rf_state_known(c, state, "fmi2SerializeFMUstate")) return fmi2Error;
    if (size < rf_state_bytes()) {
        rf_log(c, RF_ERROR, "fmi2SerializeFMUstate: %zu bytes given, %zu needed", size, rf_state_bytes());
        return fmi2Error;
    }
    memcpy(bytes, state, rf_state_bytes());
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    rf_instance *inst = c;
    unsigned char *blob;
    if (!state || (!bytes && size)) {
        rf_log(inst, RF_ERROR, "fmi2DeSerializeFMUstate: NULL pointer");
        return fmi2Error;
    }
    if (*state && !rf_state_known(inst, *state, "fmi2DeSerializeFMUstate")) return fmi2Error;
    if (!rf_is_state((const unsigned char *)bytes, size)) {
        rf_log(inst, RF_ERROR, "fmi2DeSerializeFMUstate: the %zu bytes are not a serialised state of this FMU", size);
        return fmi2Error;
    }
    blob = *state ? *state : rf_state_new(inst);
    if (!blob) return fmi2Error;
    memcpy(blob, bytes, size);
    *state = blob;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknown[], size_t nUnknown,
                                        const fmi2ValueReference known[], size_t nKnown, const fmi2Real dKnown[],
                                        fmi2Real dUnknown[]) {
    (void)unknown; (void)nUnknown; (void)known; (void)nKnown; (void)dKnown; (void)dUnknown;
    rf_log(c, RF_ERROR, "fmi2GetDirectionalDerivative is not provided (providesDirectionalDerivative=false)");
    return fmi2Error;
}

/* --- Co-Simulation ----------------------------------------------------------------- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    rf_log(c, RF_ERROR, "fmi2SetRealInputDerivatives: canInterpolateInputs is false");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    rf_log(c, RF_ERROR, "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    (void)noSetFMUStatePriorToCurrentPoint;
    return (fmi2Status)rf_do_step(c, t, h);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    rf_log(c, RF_ERROR, "fmi2CancelStep: doStep never returns fmi2Pending");
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    rf_log(c, RF_ERROR, "fmi2GetStatus: doStep never returns fmi2Pending");
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    rf_instance *inst = c;
    if (s == fmi2LastSuccessfulTime) {
        *value = inst->time;
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    rf_instance *inst = c;
    if (s == fmi2Terminated) {
        *value = inst->failed;
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}

/* --- Model Exchange ---------------------------------------------------------------- */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    (void)c;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    int changed;
    int status = rf_update_discrete_states(c, &changed);
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = changed ? fmi2True : fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return (fmi2Status)status;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    (void)c;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    (void)c;
    (void)noSetFMUStatePriorToCurrentPoint;
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    rf_instance *inst = c;
    inst->time = time;
    inst->dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    rf_instance *inst = c;
    size_t i;
    if (nx != (size_t)M->n_states) {
        rf_log(inst, RF_ERROR, "fmi2SetContinuousStates: %zu states given, the FMU has %d", nx, M->n_states);
        return fmi2Error;
    }
    for (i = 0; i < nx; i++) inst->v[M->state_vrs[i]] = x[i];
    inst->dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    rf_instance *inst = c;
    size_t i;
    if (nx != (size_t)M->n_states) {
        rf_log(inst, RF_ERROR, "fmi2GetContinuousStates: %zu states asked for, the FMU has %d", nx, M->n_states);
        return fmi2Error;
    }
    for (i = 0; i < nx; i++) x[i] = inst->v[M->state_vrs[i]];
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
    rf_instance *inst = c;
    size_t i;
    if (nx != (size_t)M->n_states) {
        rf_log(inst, RF_ERROR, "fmi2GetDerivatives: %zu derivatives asked for, the FMU has %d", nx, M->n_states);
        return fmi2Error;
    }
    if (!inst->initialized || inst->failed) {
        rf_log(inst, RF_ERROR, "fmi2GetDerivatives before a successful exitInitializationMode");
        return fmi2Error;
    }
    rf_refresh(inst);
    for (i = 0; i < nx; i++) dx[i] = inst->v[M->derivative_vrs[i]];
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real indicators[], size_t ni) {
    return (fmi2Status)rf_event_indicators(c, indicators, ni, "fmi2GetEventIndicators");
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real nominals[], size_t nx) {
    size_t i;
    (void)c;
    for (i = 0; i < nx; i++) nominals[i] = 1.0;
    return fmi2OK;
}
