/*
 * fmi3_glue.c - the FMI 3.0 interfaces (co-simulation, and Model Exchange where
 * the model has continuous states, N_STATES > 0) on the same core and model API
 * as fmi2_glue.c (see fmu_core.h): one model.c, built once against each layer,
 * as the Modelica Reference-FMUs do.
 *
 * model.c speaks the FMI 2 scalar types (fmi2Status, fmi2Real, ...), which
 * are plain C types; this file maps FMI 3 calls onto the core.  Float64 is the
 * model's Real, Boolean its Boolean; every other type has no variable.  The
 * FMI 3 calling sequence for co-simulation without event mode is
 * Instantiated -> InitializationMode -> StepMode -> Terminated, and for Model
 * Exchange Instantiated -> InitializationMode -> EventMode <-> ContinuousTimeMode
 * -> Terminated, with the error state reached by a model error; each function
 * checks it is called in a state the standard allows (the masks below, FMI 3.0
 * sections 3.2 and 4.2).
 * Memory comes from calloc/free (FMI 3 has no memory callbacks); the FMI 3
 * logger is kept in the instance's logger slot and cast back when called.
 */
#include <stdlib.h>
#include <string.h>

#include "fmu_core.h"
#include "fmi3Functions.h"

/* --- where each function may be called ----------------------------------- */

#define ANY_INSTANTIATED (FmuInstantiated | FmuInitializationMode | FmuStepComplete \
                          | FmuTerminated | FmuError | FmuEventMode | FmuContinuousTimeMode \
                          | FmuConfigurationMode)
#define MASK_EnterInitializationMode FmuInstantiated
#define MASK_ExitInitializationMode  FmuInitializationMode
#define MASK_Terminate               (FmuStepComplete | FmuEventMode | FmuContinuousTimeMode)
#define MASK_Get                     (FmuInitializationMode | FmuStepComplete | FmuTerminated \
                                      | FmuError | FmuEventMode | FmuContinuousTimeMode)
#define MASK_Set                     (FmuInstantiated | FmuInitializationMode | FmuStepComplete \
                                      | FmuEventMode | FmuContinuousTimeMode)
#define MASK_DoStep                  FmuStepComplete
/* Model Exchange (section 3.2) */
#define MASK_EnterEventMode          FmuContinuousTimeMode
#define MASK_UpdateDiscreteStates    FmuEventMode
#define MASK_EnterContinuousTimeMode FmuEventMode
#define MASK_CompletedIntegratorStep FmuContinuousTimeMode
#define MASK_SetTime                 (FmuEventMode | FmuContinuousTimeMode)
#define MASK_SetContinuousStates     FmuContinuousTimeMode
#define MASK_Evaluate                (FmuInitializationMode | FmuEventMode \
                                      | FmuContinuousTimeMode | FmuTerminated | FmuError)

static void emit(const FmuInstance *inst, fmi2Status status, const char *category,
                 const char *message) {
    ((fmi3LogMessageCallback)(void (*)(void))inst->logger)(inst->environment,
                                                           (fmi3Status)status, category,
                                                           message);
}

const FmuGlue fmu_glue = {emit, "fmi3ExitInitializationMode", "step mode", ANY_INSTANTIATED,
                          0x56534633u /* "VSF3" */, 1 /* arrays */};

#define BEGIN(function, mask)                                                   \
    FmuInstance *inst = (FmuInstance *)instance;                                \
    do {                                                                        \
        if (fmu_check_call(inst, (mask), (function)) != fmi2OK) return fmi3Error; \
    } while (0)

/* --- instance ------------------------------------------------------------ */

static void *allocate(size_t n, size_t size) { return calloc(n, size); }

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
    FmuInstance probe;
    (void)resourcePath; (void)visible; (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables; (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    memset(&probe, 0, sizeof probe);
    probe.instance_name = (char *)(instanceName ? instanceName : "(null)");
    probe.environment = instanceEnvironment;
    probe.logger = (fmi2CallbackLogger)(void (*)(void))logMessage;
    probe.allocate_memory = allocate;
    probe.free_memory = free;
    return fmu_instantiate(&probe, "fmi3InstantiateCoSimulation", instanceName,
                           eventModeUsed ? "has no event mode (hasEventMode=false)" : NULL,
                           "instantiationToken", instantiationToken, loggingOn);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                          fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    FmuInstance probe, *inst;
    (void)resourcePath; (void)visible;
    memset(&probe, 0, sizeof probe);
    probe.instance_name = (char *)(instanceName ? instanceName : "(null)");
    probe.environment = instanceEnvironment;
    probe.logger = (fmi2CallbackLogger)(void (*)(void))logMessage;
    probe.allocate_memory = allocate;
    probe.free_memory = free;
    inst = fmu_instantiate(&probe, "fmi3InstantiateModelExchange", instanceName,
                           N_STATES == 0 ? "has no Model Exchange interface (co-simulation "
                                           "only)" : NULL,
                           "instantiationToken", instantiationToken, loggingOn);
    if (inst) inst->model_exchange = 1;
    return inst;
}

void fmi3FreeInstance(fmi3Instance instance) {
    fmu_free_instance((FmuInstance *)instance, "fmi3FreeInstance");
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    return (fmi3Status)fmu_set_debug_logging((FmuInstance *)instance, "fmi3SetDebugLogging",
                                             loggingOn, nCategories, categories);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    BEGIN("fmi3EnterInitializationMode", MASK_EnterInitializationMode);
    (void)toleranceDefined; (void)tolerance; /* fixed-step models */
    if (fmu_set_start_time(inst, "fmi3EnterInitializationMode", startTime, stopTimeDefined,
                           stopTime) != fmi2OK)
        return fmi3Error;
    inst->phase = FmuInitializationMode;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    BEGIN("fmi3ExitInitializationMode", MASK_ExitInitializationMode);
    /* co-simulation: step mode (no event mode); Model Exchange: event mode */
    return (fmi3Status)fmu_exit_initialization(inst);
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    return (fmi3Status)fmu_terminate((FmuInstance *)instance, "fmi3Terminate", MASK_Terminate);
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    return (fmi3Status)fmu_reset_call((FmuInstance *)instance, "fmi3Reset");
}

/* --- get / set ----------------------------------------------------------- */

static fmi2Status get_float64(FmuInstance *inst, fmi2ValueReference vr, void *values,
                              size_t i) {
    if (vr == N_VARIABLES) { /* the independent variable "time" */
        ((fmi3Float64 *)values)[i] = inst->time;
        return fmi2OK;
    }
    return fmu_get_real(inst, vr, (fmi3Float64 *)values + i);
}
static fmi2Status set_float64(FmuInstance *inst, fmi2ValueReference vr, void *values,
                              size_t i) {
    return model_set_real(inst, vr, ((const fmi3Float64 *)values)[i]);
}
static fmi2Status get_boolean(FmuInstance *inst, fmi2ValueReference vr, void *values,
                              size_t i) {
    fmi2Boolean b;
    if (model_get_boolean(inst, vr, &b) != fmi2OK) return fmi2Error;
    ((fmi3Boolean *)values)[i] = b ? fmi3True : fmi3False;
    return fmi2OK;
}
static fmi2Status set_boolean(FmuInstance *inst, fmi2ValueReference vr, void *values,
                              size_t i) {
    return model_set_boolean(inst, vr, ((const fmi3Boolean *)values)[i] ? fmi2True : fmi2False);
}

/* One fmi3Get<Type>/fmi3Set<Type>: element NULL for a type without variables. */
#define ACCESS(function, ctype, mask, element)                                     \
    fmi3Status function(fmi3Instance instance, const fmi3ValueReference valueReferences[], \
                        size_t nValueReferences, ctype values[], size_t nValues) { \
        return (fmi3Status)fmu_variables((FmuInstance *)instance, #function, (mask), \
                                         valueReferences, nValueReferences,       \
                                         (void *)values, nValues, (element));     \
    }

#ifdef MODEL_ARRAYS
/* --- array variables (a model with MODEL_ARRAYS, see fmu.h) ---------------
 * fmu_variables hands the model each element of an array (fmu_core.c).  Configuration Mode
 * (entered from Instantiated) is where the structural parameters are set; the model refuses
 * every other set there. */
#define MASK_GetArray (MASK_Get | FmuConfigurationMode)
#define MASK_SetArray (MASK_Set | FmuConfigurationMode)

static fmi2Status get_uint64(FmuInstance *inst, fmi2ValueReference vr, void *values,
                             size_t i) {
    uint64_t v;
    if (model_get_uint64(inst, vr, &v) != fmi2OK) return fmi2Error;
    ((fmi3UInt64 *)values)[i] = (fmi3UInt64)v;
    return fmi2OK;
}
static fmi2Status set_uint64(FmuInstance *inst, fmi2ValueReference vr, void *values,
                             size_t i) {
    return model_set_uint64(inst, vr, (uint64_t)((const fmi3UInt64 *)values)[i]);
}

ACCESS(fmi3GetFloat64, fmi3Float64, MASK_GetArray, get_float64)
ACCESS(fmi3SetFloat64, const fmi3Float64, MASK_SetArray, set_float64)
ACCESS(fmi3GetUInt64, fmi3UInt64, MASK_GetArray, get_uint64)
ACCESS(fmi3SetUInt64, const fmi3UInt64, MASK_SetArray, set_uint64)
#else
ACCESS(fmi3GetFloat64, fmi3Float64, MASK_Get, get_float64)
ACCESS(fmi3SetFloat64, const fmi3Float64, MASK_Set, set_float64)
ACCESS(fmi3GetUInt64, fmi3UInt64, MASK_Get, NULL)
ACCESS(fmi3SetUInt64, const fmi3UInt64, MASK_Set, NULL)
#endif
ACCESS(fmi3GetBoolean, fmi3Boolean, MASK_Get, get_boolean)
ACCESS(fmi3SetBoolean, const fmi3Boolean, MASK_Set, set_boolean)
ACCESS(fmi3GetFloat32, fmi3Float32, MASK_Get, NULL)
ACCESS(fmi3GetInt8, fmi3Int8, MASK_Get, NULL)
ACCESS(fmi3GetUInt8, fmi3UInt8, MASK_Get, NULL)
ACCESS(fmi3GetInt16, fmi3Int16, MASK_Get, NULL)
ACCESS(fmi3GetUInt16, fmi3UInt16, MASK_Get, NULL)
ACCESS(fmi3GetInt32, fmi3Int32, MASK_Get, NULL)
ACCESS(fmi3GetUInt32, fmi3UInt32, MASK_Get, NULL)
ACCESS(fmi3GetInt64, fmi3Int64, MASK_Get, NULL)
ACCESS(fmi3GetString, fmi3String, MASK_Get, NULL)
ACCESS(fmi3SetFloat32, const fmi3Float32, MASK_Set, NULL)
ACCESS(fmi3SetInt8, const fmi3Int8, MASK_Set, NULL)
ACCESS(fmi3SetUInt8, const fmi3UInt8, MASK_Set, NULL)
ACCESS(fmi3SetInt16, const fmi3Int16, MASK_Set, NULL)
ACCESS(fmi3SetUInt16, const fmi3UInt16, MASK_Set, NULL)
ACCESS(fmi3SetInt32, const fmi3Int32, MASK_Set, NULL)
ACCESS(fmi3SetUInt32, const fmi3UInt32, MASK_Set, NULL)
ACCESS(fmi3SetInt64, const fmi3Int64, MASK_Set, NULL)
ACCESS(fmi3SetString, const fmi3String, MASK_Set, NULL)

/* --- FMU state ----------------------------------------------------------- */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    return (fmi3Status)fmu_get_state((FmuInstance *)instance, "fmi3GetFMUState", FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    return (fmi3Status)fmu_set_state((FmuInstance *)instance, "fmi3SetFMUState", FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    return (fmi3Status)fmu_free_state((FmuInstance *)instance, "fmi3FreeFMUState", FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                      size_t *size) {
    return (fmi3Status)fmu_state_size((FmuInstance *)instance, "fmi3SerializedFMUStateSize",
                                      FMUState, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size) {
    return (fmi3Status)fmu_serialize_state((FmuInstance *)instance, "fmi3SerializeFMUState",
                                           FMUState, serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState) {
    return (fmi3Status)fmu_deserialize_state((FmuInstance *)instance,
                                             "fmi3DeserializeFMUState", serializedState,
                                             size, FMUState);
}

/* --- co-simulation step -------------------------------------------------- */

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    fmi2Status status;
    BEGIN("fmi3DoStep", MASK_DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!(eventHandlingNeeded && terminateSimulation && earlyReturn && lastSuccessfulTime))
        return (fmi3Status)fmu_usage_error(inst, "fmi3DoStep: output arguments must not be "
                                           "NULL");
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    status = fmu_do_step(inst, "fmi3DoStep", currentCommunicationPoint, communicationStepSize);
    /* after a discard: the step's start, and a request to end (see fmu_do_step) */
    *lastSuccessfulTime = inst->time;
    *terminateSimulation = inst->discarded ? fmi3True : fmi3False;
    return (fmi3Status)status;
}

/* --- what these FMUs do not provide --------------------------------------
 * Each of these refuses with a logged error; their arguments are unused. */
#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif

#define REFUSE(function, why)                                                   \
    do {                                                                        \
        BEGIN(function, ANY_INSTANTIATED);                                      \
        return (fmi3Status)fmu_usage_error(inst, "%s: %s", function, why);      \
    } while (0)

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption) {
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, FMU_LOG_CATEGORY_NAMES[0],
                               "fmi3InstantiateScheduledExecution: co-simulation only");
    return NULL;
}

#define NO_CLOCKS "the model has no clocks"

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues) {
    REFUSE("fmi3GetBinary", "the model has no Binary variable");
}
fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    REFUSE("fmi3SetBinary", "the model has no Binary variable");
}
fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[]) {
    REFUSE("fmi3GetClock", NO_CLOCKS);
}
fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[]) {
    REFUSE("fmi3SetClock", NO_CLOCKS);
}
fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    REFUSE("fmi3GetNumberOfVariableDependencies", "see the ModelStructure instead");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    REFUSE("fmi3GetVariableDependencies", "see the ModelStructure instead");
}
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance,
                                        const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns,
                                        const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity) {
    REFUSE("fmi3GetDirectionalDerivative", "not provided");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity) {
    REFUSE("fmi3GetAdjointDerivative", "not provided");
}
#ifdef MODEL_ARRAYS
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    BEGIN("fmi3EnterConfigurationMode", FmuInstantiated);
    inst->phase = FmuConfigurationMode;
    return fmi3OK;
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    BEGIN("fmi3ExitConfigurationMode", FmuConfigurationMode);
    inst->phase = FmuInstantiated;
    return fmi3OK;
}
#else
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    REFUSE("fmi3EnterConfigurationMode", "the model has no structural parameters");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    REFUSE("fmi3ExitConfigurationMode", "the model has no structural parameters");
}
#endif
fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance,
                                  const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    REFUSE("fmi3GetIntervalDecimal", NO_CLOCKS);
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]) {
    REFUSE("fmi3GetIntervalFraction", NO_CLOCKS);
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[]) {
    REFUSE("fmi3GetShiftDecimal", NO_CLOCKS);
}
fmi3Status fmi3GetShiftFraction(fmi3Instance instance,
                                const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[]) {
    REFUSE("fmi3GetShiftFraction", NO_CLOCKS);
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance,
                                  const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[]) {
    REFUSE("fmi3SetIntervalDecimal", NO_CLOCKS);
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    REFUSE("fmi3SetIntervalFraction", NO_CLOCKS);
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[]) {
    REFUSE("fmi3SetShiftDecimal", NO_CLOCKS);
}
fmi3Status fmi3SetShiftFraction(fmi3Instance instance,
                                const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[]) {
    REFUSE("fmi3SetShiftFraction", NO_CLOCKS);
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    REFUSE("fmi3EvaluateDiscreteStates", "the model has no discrete states");
}
fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    REFUSE("fmi3EnterStepMode", "no event mode: the FMU is in step mode after initialisation");
}
fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues) {
    REFUSE("fmi3GetOutputDerivatives", "not provided (maxOutputDerivativeOrder=0)");
}
fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    REFUSE("fmi3ActivateModelPartition", "no scheduled execution");
}

/* --- Model Exchange ------------------------------------------------------
 * The models have no events: event mode only passes through,
 * fmi3UpdateDiscreteStates reports nothing to update and fmi3CompletedIntegratorStep
 * asks for no event. */

#define BEGIN_ME(function, mask)                                                \
    BEGIN(function, (mask));                                                    \
    do {                                                                        \
        if (!inst->model_exchange)                                              \
            return (fmi3Status)fmu_usage_error(inst, "%s: the instance is for " \
                                               "co-simulation, not Model Exchange", \
                                               function);                       \
    } while (0)

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    BEGIN_ME("fmi3EnterEventMode", MASK_EnterEventMode);
    inst->phase = FmuEventMode;
    return fmi3OK;
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    BEGIN_ME("fmi3UpdateDiscreteStates", MASK_UpdateDiscreteStates);
    if (!(discreteStatesNeedUpdate && terminateSimulation && nominalsOfContinuousStatesChanged
          && valuesOfContinuousStatesChanged && nextEventTimeDefined && nextEventTime))
        return (fmi3Status)fmu_usage_error(inst, "fmi3UpdateDiscreteStates: output arguments "
                                           "must not be NULL");
    *discreteStatesNeedUpdate = fmi3False;
    *terminateSimulation = fmi3False;
    *nominalsOfContinuousStatesChanged = fmi3False;
    *valuesOfContinuousStatesChanged = fmi3False;
    *nextEventTimeDefined = fmi3False;
    *nextEventTime = 0.0;
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    BEGIN_ME("fmi3EnterContinuousTimeMode", MASK_EnterContinuousTimeMode);
    inst->phase = FmuContinuousTimeMode;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation) {
    BEGIN_ME("fmi3CompletedIntegratorStep", MASK_CompletedIntegratorStep);
    (void)noSetFMUStatePriorToCurrentPoint; /* states are cheap copies: nothing to free */
    if (!(enterEventMode && terminateSimulation))
        return (fmi3Status)fmu_usage_error(inst, "fmi3CompletedIntegratorStep: output "
                                           "arguments must not be NULL");
    *enterEventMode = fmi3False;
    *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    BEGIN("fmi3SetTime", MASK_SetTime);
    return (fmi3Status)fmu_set_time(inst, "fmi3SetTime", time);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    BEGIN("fmi3SetContinuousStates", MASK_SetContinuousStates);
    return (fmi3Status)fmu_set_continuous_states(inst, "fmi3SetContinuousStates",
                                                 continuousStates, nContinuousStates);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    BEGIN("fmi3GetContinuousStateDerivatives", MASK_Evaluate);
    return (fmi3Status)fmu_get_derivatives(inst, "fmi3GetContinuousStateDerivatives",
                                           derivatives, nContinuousStates);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators) {
    BEGIN("fmi3GetEventIndicators", MASK_Evaluate);
    (void)eventIndicators;
    return (fmi3Status)fmu_get_event_indicators(inst, "fmi3GetEventIndicators",
                                                nEventIndicators);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    BEGIN("fmi3GetContinuousStates", MASK_Evaluate);
    return (fmi3Status)fmu_get_continuous_states(inst, "fmi3GetContinuousStates",
                                                 continuousStates, nContinuousStates);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates) {
    BEGIN("fmi3GetNominalsOfContinuousStates", MASK_Evaluate);
    return (fmi3Status)fmu_get_nominals(inst, "fmi3GetNominalsOfContinuousStates", nominals,
                                        nContinuousStates);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    BEGIN_ME("fmi3GetNumberOfEventIndicators", ANY_INSTANTIATED);
    if (!nEventIndicators)
        return (fmi3Status)fmu_usage_error(inst, "fmi3GetNumberOfEventIndicators: "
                                           "nEventIndicators must not be NULL");
    *nEventIndicators = 0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    BEGIN_ME("fmi3GetNumberOfContinuousStates", ANY_INSTANTIATED);
    if (!nContinuousStates)
        return (fmi3Status)fmu_usage_error(inst, "fmi3GetNumberOfContinuousStates: "
                                           "nContinuousStates must not be NULL");
    *nContinuousStates = N_STATES;
    return fmi3OK;
}
