/*
 * rf_fmi3.c: the FMI 3.0 interface (Co-Simulation and Model Exchange) of rotorfmu's
 * native FMUs, over the same core (rf_core.c) and model files as rf_fmi2.c. The
 * twin's Real, Integer and Boolean variables are Float64, Int32 and Boolean; the
 * value reference after the model's last variable is the independent variable time.
 * Types the FMUs do not have, clocks and dependencies are refused with fmi3Error.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "rf_core.h"
#include "rf_start.h"
#include "rf_values.h"

#define M rf_M
#define TIME_VR ((fmi3ValueReference)M->n_variables)

typedef struct {
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log;
    int logging_on;
} rf_env;

#define ENV(inst) ((rf_env *)(inst)->env)

int rf_log_wanted(const rf_instance *inst, int status) {
    const rf_env *env = ENV(inst);
    return env->log && (env->logging_on || status >= RF_ERROR);
}

void rf_log_send(rf_instance *inst, int status, const char *category, const char *message) {
    rf_env *env = ENV(inst);
    env->log(env->environment, (fmi3Status)status, category, message);
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    (void)nCategories;
    (void)categories;
    ENV((rf_instance *)instance)->logging_on = loggingOn;
    return fmi3OK;
}

static fmi3Instance instantiate(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean loggingOn,
                                fmi3InstanceEnvironment environment, fmi3LogMessageCallback log, int exchange) {
    rf_instance *inst;
    rf_env *env;
    char copy_token[RF_GUID_SIZE];
    if (!name) name = "?";
    if (exchange && M->n_states == 0) {
        if (log) log(environment, fmi3Error, "logStatusError", "instantiate: this FMU has no Model Exchange interface");
        return NULL;
    }
    inst = rf_new(name, sizeof *env, exchange);
    if (!inst) {
        if (log) log(environment, fmi3Fatal, "logStatusFatal", "out of memory");
        return NULL;
    }
    env = ENV(inst);
    env->environment = environment;
    env->log = log;
    env->logging_on = loggingOn;
    rf_read_start_values(inst, resources, 0, copy_token);
    /* a packed copy has a token of its own (rf_copy_guid) */
    if (token && *token && strcmp(token, M->guid) != 0 && strcmp(token, copy_token) != 0) {
        if (log)
            log(environment, fmi3Error, "logStatusError",
                copy_token[0] ? "instantiate: the instantiation token does not match, nor that of a packed copy "
                                "with this resources/" RF_START_VALUES_FILE " (edited after packing?)"
                              : "instantiate: the instantiation token does not match");
        rf_delete(inst);
        return NULL;
    }
    return inst;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)visible;
    return instantiate(instanceName, instantiationToken, resourcePath, loggingOn, instanceEnvironment, logMessage, 1);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)visible; (void)eventModeUsed; (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables; (void)nRequiredIntermediateVariables; (void)intermediateUpdate;
    return instantiate(instanceName, instantiationToken, resourcePath, loggingOn, instanceEnvironment, logMessage, 0);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError", "no Scheduled Execution interface");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) { rf_delete(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    ((rf_instance *)instance)->time = startTime;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    return (fmi3Status)rf_exit_initialization(instance);
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    (void)instance;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    (void)instance;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    rf_reset(instance);
    return fmi3OK;
}

/* --- values ---------------------------------------------------------------------- */

/* The element value references of vr[] (an array's value reference stands for its `length` elements, see
   rf_model.h), into buffer (capacity elements) or a fresh allocation; NULL after logging if a reference is
   not addressable or nValues is not the element count. *count: the elements; the caller frees a result
   other than buffer. */
static unsigned int *elements(rf_instance *inst, const fmi3ValueReference vr[], size_t nvr, size_t nValues,
                              unsigned int *buffer, size_t capacity, size_t *count) {
    size_t i, k, n = 0;
    unsigned int *out;
    for (i = 0; i < nvr; i++) {
        int length = vr[i] < (fmi3ValueReference)M->n_variables ? M->variables[vr[i]].length : 1;
        if (length == 0) {
            rf_log(inst, RF_ERROR, "value reference %u (%s) is an element of an array: address the array", vr[i],
                   M->variables[vr[i]].name);
            return NULL;
        }
        n += (size_t)length;
    }
    if (n != nValues) {
        rf_log(inst, RF_ERROR, "%zu values given for %zu value references of %zu elements", nValues, nvr, n);
        return NULL;
    }
    out = n <= capacity ? buffer : malloc(n * sizeof *out);
    if (!out) {
        rf_log(inst, RF_ERROR, "out of memory");
        return NULL;
    }
    for (i = 0, n = 0; i < nvr; i++) {
        int length = vr[i] < (fmi3ValueReference)M->n_variables ? M->variables[vr[i]].length : 1;
        for (k = 0; k < (size_t)length; k++) out[n++] = vr[i] + (unsigned int)k;
    }
    *count = n;
    return out;
}

#define RF_ELEMENTS 256

RF_VALUES(float64, fmi3Float64, RF_REAL, RF_AS_DOUBLE, RF_AS_DOUBLE)
#define RF_AS_INT32(x) ((fmi3Int32)(x))
RF_VALUES(int32, fmi3Int32, RF_INTEGER, RF_AS_INT32, RF_AS_DOUBLE)
#define RF_AS_BOOLEAN(x) ((fmi3Boolean)RF_AS_TRUTH(x))
RF_VALUES(boolean, fmi3Boolean, RF_BOOLEAN, RF_AS_BOOLEAN, RF_AS_ONE_OR_ZERO)

/* 1 (after logging) if vr[] names the independent variable time where it cannot be (it can be got as Float64) */
static int misuses_time(rf_instance *inst, const fmi3ValueReference vr[], size_t nvr, int gets_float64, int set) {
    size_t i;
    for (i = 0; i < nvr; i++)
        if (vr[i] == TIME_VR && !gets_float64) {
            rf_log(inst, RF_ERROR, "cannot %s the independent variable time", set ? "set" : "get");
            return 1;
        }
    return 0;
}

/* fmi3Get<T> and fmi3Set<T>: the arrays of vr[] expanded to their elements (elements()), then the bodies of
   rf_values.h; Float64 reads the independent variable time too */
#define RF_FMI3_VALUES(T, C, NAME, IS_FLOAT64)                                                                    \
    fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, C values[],          \
                          size_t nValues) {                                                                       \
        unsigned int buffer[RF_ELEMENTS], *e;                                                                     \
        size_t n, i;                                                                                              \
        int status = RF_OK;                                                                                       \
        if (misuses_time(instance, vr, nvr, IS_FLOAT64, 0)) return fmi3Error;                                    \
        e = elements(instance, vr, nvr, nValues, buffer, RF_ELEMENTS, &n);                                        \
        if (!e) return fmi3Error;                                                                                 \
        for (i = 0; i < n && status == RF_OK; i++) /* runs between time elements in one call each */            \
            if (e[i] == TIME_VR) {                                                                                \
                values[i] = (C)((rf_instance *)instance)->time;                                                  \
            } else {                                                                                              \
                size_t run = i;                                                                                   \
                while (run < n && e[run] != TIME_VR) run++;                                                       \
                status = rf_get_##NAME(instance, e + i, run - i, values + i);                                     \
                i = run - 1;                                                                                      \
            }                                                                                                     \
        if (e != buffer) free(e);                                                                                 \
        return (fmi3Status)status;                                                                                \
    }                                                                                                             \
    fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const C values[],    \
                          size_t nValues) {                                                                       \
        unsigned int buffer[RF_ELEMENTS], *e;                                                                     \
        size_t n;                                                                                                 \
        int status;                                                                                               \
        if (misuses_time(instance, vr, nvr, 0, 1)) return fmi3Error;                                             \
        e = elements(instance, vr, nvr, nValues, buffer, RF_ELEMENTS, &n);                                        \
        if (!e) return fmi3Error;                                                                                 \
        status = rf_set_##NAME(instance, e, n, values);                                                           \
        if (e != buffer) free(e);                                                                                 \
        return (fmi3Status)status;                                                                                \
    }

RF_FMI3_VALUES(Float64, fmi3Float64, float64, 1)
RF_FMI3_VALUES(Int32, fmi3Int32, int32, 0)
RF_FMI3_VALUES(Boolean, fmi3Boolean, boolean, 0)

static fmi3Status no_such_type(fmi3Instance instance, size_t nvr, const char *type) {
    if (nvr == 0) return fmi3OK;
    rf_log(instance, RF_ERROR, "this FMU has no %s variables", type);
    return fmi3Error;
}

#define RF_UNUSED_TYPE(T, C)                                                                                       \
    fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, C values[],           \
                          size_t nValues) {                                                                        \
        (void)vr; (void)values; (void)nValues;                                                                     \
        return no_such_type(instance, nvr, #T);                                                                    \
    }                                                                                                              \
    fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const C values[],     \
                          size_t nValues) {                                                                        \
        (void)vr; (void)values; (void)nValues;                                                                     \
        return no_such_type(instance, nvr, #T);                                                                    \
    }

RF_UNUSED_TYPE(Float32, fmi3Float32)
RF_UNUSED_TYPE(Int8, fmi3Int8)
RF_UNUSED_TYPE(UInt8, fmi3UInt8)
RF_UNUSED_TYPE(Int16, fmi3Int16)
RF_UNUSED_TYPE(UInt16, fmi3UInt16)
RF_UNUSED_TYPE(UInt32, fmi3UInt32)
RF_UNUSED_TYPE(Int64, fmi3Int64)
RF_UNUSED_TYPE(UInt64, fmi3UInt64)
RF_UNUSED_TYPE(String, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues) {
    (void)vr; (void)valueSizes; (void)values; (void)nValues;
    return no_such_type(instance, nvr, "Binary");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    (void)vr; (void)valueSizes; (void)values; (void)nValues;
    return no_such_type(instance, nvr, "Binary");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[]) {
    (void)vr; (void)values;
    return no_such_type(instance, nvr, "Clock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[]) {
    (void)vr; (void)values;
    return no_such_type(instance, nvr, "Clock");
}

static fmi3Status refused(fmi3Instance instance, const char *what) {
    rf_log(instance, RF_ERROR, "%s is not provided by this FMU", what);
    return fmi3Error;
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference; (void)nDependencies;
    return refused(instance, "fmi3GetNumberOfVariableDependencies (see the model description)");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent; (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents;
    (void)dependencyKinds; (void)nDependencies;
    return refused(instance, "fmi3GetVariableDependencies (see the model description)");
}

/* --- FMU state ------------------------------------------------------------------- */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *state) {
    return (fmi3Status)rf_get_fmu_state(instance, state, "fmi3GetFMUState");
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState state) {
    return (fmi3Status)rf_set_fmu_state(instance, state, "fmi3SetFMUState");
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *state) {
    return (fmi3Status)rf_free_fmu_state(instance, state, "fmi3FreeFMUState");
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState state, size_t *size) {
    return (fmi3Status)rf_serialized_size(instance, state, size, "fmi3SerializedFMUStateSize");
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState state, fmi3Byte serializedState[],
                                 size_t size) {
    return (fmi3Status)rf_serialize(instance, state, serializedState, size, "fmi3SerializeFMUState");
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *state) {
    return (fmi3Status)rf_deserialize(instance, serializedState, size, state, "fmi3DeserializeFMUState");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    return refused(instance, "fmi3GetDirectionalDerivative");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    return refused(instance, "fmi3GetAdjointDerivative");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) { return refused(instance, "configuration mode"); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) { return refused(instance, "configuration mode"); }

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    (void)vr; (void)intervals; (void)qualifiers;
    return no_such_type(instance, nvr, "Clock");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    (void)vr; (void)counters; (void)resolutions; (void)qualifiers;
    return no_such_type(instance, nvr, "Clock");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               fmi3Float64 shifts[]) {
    (void)vr; (void)shifts;
    return no_such_type(instance, nvr, "Clock");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    (void)vr; (void)counters; (void)resolutions;
    return no_such_type(instance, nvr, "Clock");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[]) {
    (void)vr; (void)intervals;
    return no_such_type(instance, nvr, "Clock");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr; (void)counters; (void)resolutions;
    return no_such_type(instance, nvr, "Clock");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Float64 shifts[]) {
    (void)vr; (void)shifts;
    return no_such_type(instance, nvr, "Clock");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr; (void)counters; (void)resolutions;
    return no_such_type(instance, nvr, "Clock");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    (void)instance;
    return fmi3OK;
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    int changed;
    int status = rf_update_discrete_states(instance, &changed);
    if (discreteStatesNeedUpdate) *discreteStatesNeedUpdate = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (nominalsOfContinuousStatesChanged) *nominalsOfContinuousStatesChanged = fmi3False;
    if (valuesOfContinuousStatesChanged) *valuesOfContinuousStatesChanged = changed ? fmi3True : fmi3False;
    if (nextEventTimeDefined) *nextEventTimeDefined = fmi3False;
    if (nextEventTime) *nextEventTime = 0.0;
    return (fmi3Status)status;
}

/* --- Model Exchange ---------------------------------------------------------------- */

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    (void)instance;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    (void)instance;
    (void)noSetFMUStatePriorToCurrentPoint;
    *enterEventMode = fmi3False;
    *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    rf_instance *inst = instance;
    inst->time = time;
    inst->dirty = 1;
    return fmi3OK;
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 states[], size_t n) {
    return (fmi3Status)rf_set_continuous_states(instance, states, n, "fmi3SetContinuousStates");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[], size_t n) {
    return (fmi3Status)rf_get_derivatives(instance, derivatives, n, "fmi3GetContinuousStateDerivatives");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t n) {
    return (fmi3Status)rf_event_indicators(instance, eventIndicators, n, "fmi3GetEventIndicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 states[], size_t n) {
    return (fmi3Status)rf_get_continuous_states(instance, states, n, "fmi3GetContinuousStates");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t n) {
    size_t i;
    (void)instance;
    for (i = 0; i < n; i++) nominals[i] = 1.0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *n) {
    (void)instance;
    *n = (size_t)M->n_event_indicators;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *n) {
    (void)instance;
    *n = (size_t)M->n_states;
    return fmi3OK;
}

/* --- Co-Simulation ----------------------------------------------------------------- */

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    (void)instance;
    return fmi3OK;
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues) {
    (void)vr; (void)nvr; (void)orders; (void)values; (void)nValues;
    return refused(instance, "fmi3GetOutputDerivatives (maxOutputDerivativeOrder is 0)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    rf_instance *inst = instance;
    int status;
    (void)noSetFMUStatePriorToCurrentPoint;
    status = rf_do_step(inst, currentCommunicationPoint, communicationStepSize);
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = status >= RF_ERROR ? currentCommunicationPoint : inst->time;
    return (fmi3Status)status;
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference;
    (void)activationTime;
    return refused(instance, "Scheduled Execution");
}
