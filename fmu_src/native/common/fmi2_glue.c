/*
 * fmi2_glue.c - the FMI 2.0 interfaces of every native vsa-embody FMU:
 * co-simulation, and Model Exchange where the model has continuous states
 * (N_STATES > 0).  Each fmi2* function checks its place in the FMI 2.0 calling
 * sequence (the masks below; sections 3.2.3 and 4.2.4) and maps its arguments
 * onto the version-independent core (fmu_core.h), which does the work.
 */
#include <string.h>

#include "fmu_core.h"

/* --- where each function may be called (FMI 2.0, section 4.2.4) ---------- */

#define ANY_INSTANTIATED (FmuInstantiated | FmuInitializationMode | FmuStepComplete \
                          | FmuStepFailed | FmuStepCanceled | FmuTerminated | FmuError \
                          | FmuEventMode | FmuContinuousTimeMode)
#define MASK_SetupExperiment         FmuInstantiated
#define MASK_EnterInitializationMode FmuInstantiated
#define MASK_ExitInitializationMode  FmuInitializationMode
#define MASK_Terminate               (FmuStepComplete | FmuStepFailed | FmuEventMode \
                                      | FmuContinuousTimeMode)
#define MASK_Get                     (FmuInitializationMode | FmuStepComplete | FmuStepFailed \
                                      | FmuStepCanceled | FmuTerminated | FmuError \
                                      | FmuEventMode | FmuContinuousTimeMode)
#define MASK_Set                     (FmuInstantiated | FmuInitializationMode | FmuStepComplete \
                                      | FmuEventMode | FmuContinuousTimeMode)
/* Model Exchange (section 3.2.3) */
#define MASK_EnterEventMode          (FmuEventMode | FmuContinuousTimeMode)
#define MASK_NewDiscreteStates       FmuEventMode
#define MASK_EnterContinuousTimeMode FmuEventMode
#define MASK_CompletedIntegratorStep FmuContinuousTimeMode
#define MASK_SetTime                 (FmuEventMode | FmuContinuousTimeMode)
#define MASK_SetContinuousStates     FmuContinuousTimeMode
#define MASK_GetEventIndicators      (FmuInitializationMode | FmuEventMode \
                                      | FmuContinuousTimeMode | FmuTerminated | FmuError)
#define MASK_GetContinuousStates     MASK_GetEventIndicators
#define MASK_GetDerivatives          (FmuEventMode | FmuContinuousTimeMode | FmuTerminated \
                                      | FmuError)
#define MASK_GetNominals             (FmuInstantiated | FmuEventMode | FmuContinuousTimeMode \
                                      | FmuTerminated | FmuError)
#define MASK_DoStep                  FmuStepComplete
#define MASK_Status                  (FmuStepComplete | FmuStepFailed | FmuStepCanceled \
                                      | FmuTerminated)

/* The FMI 2.0 logger takes the instance name, and treats its message as a
 * printf format: a '%' coming from an interpolated string (e.g. a category
 * name given by the master) must not reach it. */
static void emit(const FmuInstance *inst, fmi2Status status, const char *category,
                 const char *message) {
    char text[1024];
    size_t i;
    for (i = 0; message[i] && i + 1 < sizeof text; i++)
        text[i] = message[i] == '%' ? '?' : message[i];
    text[i] = '\0';
    inst->logger(inst->environment, inst->instance_name, status, category, text);
}

const FmuGlue fmu_glue = {emit, "fmi2ExitInitializationMode", "step complete",
                          ANY_INSTANTIATED, 0x56534146u /* "VSAF" */, 0 /* scalars */};

#define BEGIN(function, mask)                                                   \
    FmuInstance *inst = (FmuInstance *)c;                                       \
    do {                                                                        \
        if (fmu_check_call(inst, (mask), (function)) != fmi2OK) return fmi2Error; \
    } while (0)

/* --- instance ------------------------------------------------------------ */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    FmuInstance probe, *inst;
    const char *name = instanceName ? instanceName : "(null)";
    const char *refusal = NULL;
    (void)fmuResourceLocation; /* the models need no resources */
    (void)visible;             /* and have no user interface */
    if (!functions || !functions->allocateMemory || !functions->freeMemory) {
        if (functions && functions->logger) {
            functions->logger(functions->componentEnvironment, name, fmi2Error,
                              FMU_LOG_CATEGORY_NAMES[0],
                              "fmi2Instantiate: allocateMemory and freeMemory are required");
        }
        return NULL;
    }
    memset(&probe, 0, sizeof probe);
    probe.instance_name = (char *)name;
    probe.environment = functions->componentEnvironment;
    probe.logger = functions->logger;
    probe.allocate_memory = functions->allocateMemory;
    probe.free_memory = functions->freeMemory;
    if (fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange)
        refusal = "fmuType must be fmi2ModelExchange or fmi2CoSimulation";
    else if (fmuType == fmi2ModelExchange && N_STATES == 0)
        refusal = "has no Model Exchange interface (co-simulation only)";
    inst = fmu_instantiate(&probe, "fmi2Instantiate", instanceName, refusal, "GUID", fmuGUID,
                           loggingOn);
    if (inst) inst->model_exchange = fmuType == fmi2ModelExchange;
    return inst;
}

void fmi2FreeInstance(fmi2Component c) { fmu_free_instance((FmuInstance *)c, "fmi2FreeInstance"); }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    return fmu_set_debug_logging((FmuInstance *)c, "fmi2SetDebugLogging", loggingOn,
                                 nCategories, categories);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    BEGIN("fmi2SetupExperiment", MASK_SetupExperiment);
    (void)toleranceDefined; /* fixed-step models: no tolerance to honour */
    (void)tolerance;
    return fmu_set_start_time(inst, "fmi2SetupExperiment", startTime, stopTimeDefined,
                              stopTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    BEGIN("fmi2EnterInitializationMode", MASK_EnterInitializationMode);
    inst->phase = FmuInitializationMode;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    BEGIN("fmi2ExitInitializationMode", MASK_ExitInitializationMode);
    return fmu_exit_initialization(inst);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    return fmu_terminate((FmuInstance *)c, "fmi2Terminate", MASK_Terminate);
}

fmi2Status fmi2Reset(fmi2Component c) { return fmu_reset_call((FmuInstance *)c, "fmi2Reset"); }

/* --- get / set by value reference ---------------------------------------- */

static fmi2Status get_real(FmuInstance *inst, fmi2ValueReference vr, void *values, size_t i) {
    return fmu_get_real(inst, vr, (fmi2Real *)values + i);
}
static fmi2Status set_real(FmuInstance *inst, fmi2ValueReference vr, void *values, size_t i) {
    return model_set_real(inst, vr, ((const fmi2Real *)values)[i]);
}
static fmi2Status get_boolean(FmuInstance *inst, fmi2ValueReference vr, void *values,
                              size_t i) {
    return model_get_boolean(inst, vr, (fmi2Boolean *)values + i);
}
static fmi2Status set_boolean(FmuInstance *inst, fmi2ValueReference vr, void *values,
                              size_t i) {
    return model_set_boolean(inst, vr, ((const fmi2Boolean *)values)[i]);
}

/* One fmi2Get<Type>/fmi2Set<Type>: element NULL for a type without variables. */
#define ACCESS(function, ctype, mask, element)                                     \
    fmi2Status function(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, \
                        ctype value[]) {                                           \
        return fmu_variables((FmuInstance *)c, #function, (mask), vr, nvr,         \
                             (void *)value, nvr, (element));                       \
    }

ACCESS(fmi2GetReal, fmi2Real, MASK_Get, get_real)
ACCESS(fmi2GetInteger, fmi2Integer, MASK_Get, NULL)
ACCESS(fmi2GetBoolean, fmi2Boolean, MASK_Get, get_boolean)
ACCESS(fmi2GetString, fmi2String, MASK_Get, NULL)
ACCESS(fmi2SetReal, const fmi2Real, MASK_Set, set_real)
ACCESS(fmi2SetInteger, const fmi2Integer, MASK_Set, NULL)
ACCESS(fmi2SetBoolean, const fmi2Boolean, MASK_Set, set_boolean)
ACCESS(fmi2SetString, const fmi2String, MASK_Set, NULL)

/* --- FMU state ----------------------------------------------------------- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    return fmu_get_state((FmuInstance *)c, "fmi2GetFMUstate", FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    return fmu_set_state((FmuInstance *)c, "fmi2SetFMUstate", FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    return fmu_free_state((FmuInstance *)c, "fmi2FreeFMUstate", FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    return fmu_state_size((FmuInstance *)c, "fmi2SerializedFMUstateSize", FMUstate, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                 fmi2Byte serializedState[], size_t size) {
    return fmu_serialize_state((FmuInstance *)c, "fmi2SerializeFMUstate", FMUstate,
                               (unsigned char *)serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                   size_t size, fmi2FMUstate *FMUstate) {
    return fmu_deserialize_state((FmuInstance *)c, "fmi2DeSerializeFMUstate",
                                 (const unsigned char *)serializedState, size, FMUstate);
}

/* --- capabilities these FMUs do not have --------------------------------- */

#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif

#define REFUSE_IN(mask, function, why)                                          \
    do {                                                                        \
        BEGIN(function, (mask));                                                \
        return fmu_usage_error(inst, "%s: %s", function, why);                  \
    } while (0)
#define REFUSE(function, why) REFUSE_IN(ANY_INSTANTIATED, function, why)

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    REFUSE("fmi2GetDirectionalDerivative", "not provided (providesDirectionalDerivative=false)");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[]) {
    REFUSE("fmi2SetRealInputDerivatives", "inputs are held constant over a step "
           "(canInterpolateInputs=false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[],
                                        fmi2Real value[]) {
    REFUSE("fmi2GetRealOutputDerivatives", "not provided (maxOutputDerivativeOrder=0)");
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    REFUSE("fmi2CancelStep", "fmi2DoStep always completes synchronously");
}

/* --- co-simulation step -------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    BEGIN("fmi2DoStep", MASK_DoStep);
    (void)noSetFMUStatePriorToCurrentPoint; /* states are cheap copies: nothing to free */
    return fmu_do_step(inst, "fmi2DoStep", currentCommunicationPoint, communicationStepSize);
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    REFUSE_IN(MASK_Status, "fmi2GetStatus", "no asynchronous step is ever pending");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    BEGIN("fmi2GetRealStatus", MASK_Status);
    FMU_REQUIRE(inst, value, "fmi2GetRealStatus", "value must not be NULL");
    if (s != fmi2LastSuccessfulTime) {
        return fmu_usage_error(inst, "fmi2GetRealStatus: only fmi2LastSuccessfulTime is "
                               "available");
    }
    *value = inst->time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    REFUSE_IN(MASK_Status, "fmi2GetIntegerStatus", "no integer status is available");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    BEGIN("fmi2GetBooleanStatus", MASK_Status);
    FMU_REQUIRE(inst, value, "fmi2GetBooleanStatus", "value must not be NULL");
    if (s != fmi2Terminated) {
        return fmu_usage_error(inst, "fmi2GetBooleanStatus: only fmi2Terminated is available");
    }
    /* true after a discarded step: a retry with the same inputs is discarded again */
    *value = inst->discarded ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    REFUSE_IN(MASK_Status, "fmi2GetStringStatus", "no string status is available");
}

/* --- Model Exchange ------------------------------------------------------
 * The models have no events: event mode only passes through, fmi2NewDiscreteStates
 * reports nothing to update and fmi2CompletedIntegratorStep asks for no event. */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    BEGIN("fmi2EnterEventMode", MASK_EnterEventMode);
    inst->phase = FmuEventMode;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo) {
    BEGIN("fmi2NewDiscreteStates", MASK_NewDiscreteStates);
    FMU_REQUIRE(inst, eventInfo, "fmi2NewDiscreteStates", "fmi2EventInfo must not be NULL");
    eventInfo->newDiscreteStatesNeeded = fmi2False;
    eventInfo->terminateSimulation = fmi2False;
    eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
    eventInfo->valuesOfContinuousStatesChanged = fmi2False;
    eventInfo->nextEventTimeDefined = fmi2False;
    eventInfo->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    BEGIN("fmi2EnterContinuousTimeMode", MASK_EnterContinuousTimeMode);
    inst->phase = FmuContinuousTimeMode;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c,
                                       fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode,
                                       fmi2Boolean *terminateSimulation) {
    BEGIN("fmi2CompletedIntegratorStep", MASK_CompletedIntegratorStep);
    (void)noSetFMUStatePriorToCurrentPoint; /* states are cheap copies: nothing to free */
    FMU_REQUIRE(inst, enterEventMode && terminateSimulation, "fmi2CompletedIntegratorStep",
                "output arguments must not be NULL");
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    BEGIN("fmi2SetTime", MASK_SetTime);
    return fmu_set_time(inst, "fmi2SetTime", time);
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    BEGIN("fmi2SetContinuousStates", MASK_SetContinuousStates);
    return fmu_set_continuous_states(inst, "fmi2SetContinuousStates", x, nx);
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    BEGIN("fmi2GetDerivatives", MASK_GetDerivatives);
    return fmu_get_derivatives(inst, "fmi2GetDerivatives", derivatives, nx);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    BEGIN("fmi2GetEventIndicators", MASK_GetEventIndicators);
    (void)eventIndicators;
    return fmu_get_event_indicators(inst, "fmi2GetEventIndicators", ni);
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    BEGIN("fmi2GetContinuousStates", MASK_GetContinuousStates);
    return fmu_get_continuous_states(inst, "fmi2GetContinuousStates", x, nx);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    BEGIN("fmi2GetNominalsOfContinuousStates", MASK_GetNominals);
    return fmu_get_nominals(inst, "fmi2GetNominalsOfContinuousStates", x_nominal, nx);
}
