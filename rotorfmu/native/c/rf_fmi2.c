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
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "rf_core.h"
#include "rf_start.h"
#include "rf_values.h"

typedef struct {
    fmi2CallbackFunctions callbacks;
    int logging_on;
    fmi2Type type;
    double start_time;
} rf_env;

#define M rf_M

#define ENV(inst) ((rf_env *)(inst)->env)

int rf_log_wanted(const rf_instance *inst, int status) {
    const rf_env *env = ENV(inst);
    return env->callbacks.logger && (env->logging_on || status >= RF_ERROR);
}

void rf_log_send(rf_instance *inst, int status, const char *category, const char *message) {
    rf_env *env = ENV(inst);
    char escaped[2048];
    size_t i, j;
    /* the message is the logger's format string (FMI 2.0, 2.1.5): a literal % is doubled */
    for (i = j = 0; message[i] && j + 2 < sizeof escaped; i++) {
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i];
    }
    escaped[j] = '\0';
    env->callbacks.logger(env->callbacks.componentEnvironment, inst->name, (fmi2Status)status, category, escaped);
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
    char copy_guid[RF_GUID_SIZE];
    (void)visible;
    if (!callbacks || !callbacks->logger) return NULL;
    if (!name) name = "?";
    if (type == fmi2ModelExchange && M->n_states == 0) {
        callbacks->logger(callbacks->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: this FMU has no Model Exchange interface");
        return NULL;
    }
    inst = rf_new(name, sizeof *env, type == fmi2ModelExchange);
    if (!inst) {
        callbacks->logger(callbacks->componentEnvironment, name, fmi2Fatal, "logStatusFatal", "out of memory");
        return NULL;
    }
    env = ENV(inst);
    env->callbacks = *callbacks;
    env->logging_on = loggingOn != 0;
    env->type = type;
    rf_read_start_values(inst, resources, 1, copy_guid);
    /* an importer that passes no guid is not checked; a packed copy has a guid of its own (rf_copy_guid) */
    if (guid && *guid && strcmp(guid, M->guid) != 0 && strcmp(guid, copy_guid) != 0) {
        callbacks->logger(callbacks->componentEnvironment, name, fmi2Error, "logStatusError",
                          copy_guid[0] ? "fmi2Instantiate: the guid does not match this FMU's nor that of a packed "
                                         "copy with this resources/" RF_START_VALUES_FILE " (edited after packing?)"
                                       : "fmi2Instantiate: the guid does not match this FMU's");
        rf_delete(inst);
        return NULL;
    }
    return inst;
}

void fmi2FreeInstance(fmi2Component c) { rf_delete(c); }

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

RF_VALUES(real, fmi2Real, RF_REAL, RF_AS_DOUBLE, RF_AS_DOUBLE)
#define RF_AS_INTEGER(x) ((fmi2Integer)(x))
RF_VALUES(integer, fmi2Integer, RF_INTEGER, RF_AS_INTEGER, RF_AS_DOUBLE)
#define RF_AS_BOOLEAN(x) ((fmi2Boolean)RF_AS_TRUTH(x))
RF_VALUES(boolean, fmi2Boolean, RF_BOOLEAN, RF_AS_BOOLEAN, RF_AS_ONE_OR_ZERO)

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    return (fmi2Status)rf_get_real(c, vr, nvr, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    return (fmi2Status)rf_get_integer(c, vr, nvr, value);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    return (fmi2Status)rf_get_boolean(c, vr, nvr, value);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    (void)value;
    if (nvr == 0) return fmi2OK;
    rf_log(c, RF_ERROR, "cannot get String value reference %u: this FMU has no String variables", (unsigned)vr[0]);
    return fmi2Error;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    return (fmi2Status)rf_set_real(c, vr, nvr, value);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    return (fmi2Status)rf_set_integer(c, vr, nvr, value);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    return (fmi2Status)rf_set_boolean(c, vr, nvr, value);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)value;
    if (nvr == 0) return fmi2OK;
    rf_log(c, RF_ERROR, "cannot set String value reference %u: this FMU has no String variables", (unsigned)vr[0]);
    return fmi2Error;
}

/* --- FMU state ------------------------------------------------------------------- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    return (fmi2Status)rf_get_fmu_state(c, state, "fmi2GetFMUstate");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    return (fmi2Status)rf_set_fmu_state(c, state, "fmi2SetFMUstate");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    return (fmi2Status)rf_free_fmu_state(c, state, "fmi2FreeFMUstate");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    return (fmi2Status)rf_serialized_size(c, state, size, "fmi2SerializedFMUstateSize");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    return (fmi2Status)rf_serialize(c, state, (unsigned char *)bytes, size, "fmi2SerializeFMUstate");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    return (fmi2Status)rf_deserialize(c, (const unsigned char *)bytes, size, state, "fmi2DeSerializeFMUstate");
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
    return (fmi2Status)rf_set_continuous_states(c, x, nx, "fmi2SetContinuousStates");
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    return (fmi2Status)rf_get_continuous_states(c, x, nx, "fmi2GetContinuousStates");
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
    return (fmi2Status)rf_get_derivatives(c, dx, nx, "fmi2GetDerivatives");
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
