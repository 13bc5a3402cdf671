/*
 * fmi3_glue.c - the FMI 3.0 co-simulation interface on the same model API as
 * fmi2_glue.c (see fmu.h): one model.c, built once against each layer, as the
 * Modelica Reference-FMUs do.
 *
 * model.c speaks the FMI 2 scalar types (fmi2Status, fmi2Real, ...), which
 * are plain C types; this file maps FMI 3 calls onto them.  Float64 is the
 * model's Real, Boolean its Boolean; every other type has no variable.  The
 * FMI 3 calling sequence for co-simulation without event mode is
 * Instantiated -> InitializationMode -> StepMode -> Terminated, with the
 * error state reached by a model error; each function checks it is called in
 * a state the standard allows (the masks below, FMI 3.0 section 4.2).
 * Memory comes from calloc/free (FMI 3 has no memory callbacks); the FMI 3
 * logger is kept in the instance's logger slot and cast back when called.
 *
 * No global mutable state: any number of instances may coexist.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmu.h"
#include "fmi3Functions.h"

/* --- where each function may be called ----------------------------------- */

#define ANY_INSTANTIATED (FmuInstantiated | FmuInitializationMode | FmuStepComplete \
                          | FmuTerminated | FmuError)
#define MASK_EnterInitializationMode FmuInstantiated
#define MASK_ExitInitializationMode  FmuInitializationMode
#define MASK_Terminate               FmuStepComplete
#define MASK_Get                     (FmuInitializationMode | FmuStepComplete | FmuTerminated \
                                      | FmuError)
#define MASK_Set                     (FmuInstantiated | FmuInitializationMode | FmuStepComplete)
#define MASK_DoStep                  FmuStepComplete

static const char *const LOG_CATEGORY_NAMES[] = {"logStatusError", "logStatusWarning",
                                                 "logCalls"};
#define N_LOG_CATEGORIES (sizeof LOG_CATEGORY_NAMES / sizeof LOG_CATEGORY_NAMES[0])

/* Relative tolerance on currentCommunicationPoint against the FMU time. */
#define TIME_TOLERANCE 1e-9

/* Byte image of an FMU state; a serialised state is exactly this struct. */
#define SNAPSHOT_MAGIC 0x56534633u /* "VSF3" */
typedef struct {
    unsigned magic;
    unsigned size;
    char identifier[32];
    char guid[48];
    FmuPhase phase;
    double start_time;
    double time;
    ModelData data;
} FmuSnapshot;

/* --- logging ------------------------------------------------------------- */

static const char *phase_name(FmuPhase phase) {
    switch (phase) {
        case FmuStartAndEnd: return "start/end";
        case FmuInstantiated: return "instantiated";
        case FmuInitializationMode: return "initialization mode";
        case FmuStepComplete: return "step mode";
        case FmuStepFailed: return "step failed";
        case FmuStepCanceled: return "step canceled";
        case FmuTerminated: return "terminated";
        case FmuError: return "error";
    }
    return "unknown";
}

static fmi3LogMessageCallback logger_of(const FmuInstance *inst) {
    return (fmi3LogMessageCallback)(void (*)(void))inst->logger;
}

static void vlog(const FmuInstance *inst, fmi2Status status, FmuLogCategory category,
                 const char *format, va_list args) {
    char message[1024];
    unsigned index = 0;
    if (!inst || !inst->logger) return;
    if (category != FmuLogStatusError && !(inst->log_categories & category)) return;
    while ((1u << index) != (unsigned)category && index + 1 < N_LOG_CATEGORIES) index++;
    vsnprintf(message, sizeof message, format, args);
    logger_of(inst)(inst->environment, (fmi3Status)status, LOG_CATEGORY_NAMES[index], message);
}

void fmu_log(const FmuInstance *inst, fmi2Status status, FmuLogCategory category,
             const char *format, ...) {
    va_list args;
    va_start(args, format);
    vlog(inst, status, category, format, args);
    va_end(args);
}

fmi2Status fmu_usage_error(const FmuInstance *inst, const char *format, ...) {
    va_list args;
    va_start(args, format);
    vlog(inst, fmi2Error, FmuLogStatusError, format, args);
    va_end(args);
    return fmi2Error;
}

fmi2Status fmu_model_error(FmuInstance *inst, const char *format, ...) {
    va_list args;
    va_start(args, format);
    vlog(inst, fmi2Error, FmuLogStatusError, format, args);
    va_end(args);
    inst->phase = FmuError;
    return fmi2Error;
}

fmi2Status fmu_check_parameter_settable(const FmuInstance *inst, const char *name) {
    if (inst->phase & (FmuInstantiated | FmuInitializationMode)) return fmi2OK;
    return fmu_usage_error(inst, "fixed parameter %s cannot be set in state '%s' (only "
                           "before fmi3ExitInitializationMode)", name, phase_name(inst->phase));
}

fmi2Status fmu_check_finite(FmuInstance *inst, const char *name, double value) {
    if (isfinite(value)) return fmi2OK;
    return fmu_model_error(inst, "%s = %g at t = %.10g is not finite", name, value, inst->time);
}

static fmi3Status check_call(const FmuInstance *inst, unsigned mask, const char *function) {
    if (!inst) return fmi3Error;
    if (!(inst->phase & mask)) {
        return (fmi3Status)fmu_usage_error(inst, "%s must not be called in state '%s'",
                                           function, phase_name(inst->phase));
    }
    fmu_log(inst, fmi2OK, FmuLogCalls, "%s", function);
    return fmi3OK;
}

#define BEGIN(function, mask)                                                   \
    FmuInstance *inst = (FmuInstance *)instance;                                \
    do {                                                                        \
        if (check_call(inst, (mask), (function)) != fmi3OK) return fmi3Error;   \
    } while (0)

#define REQUIRE(condition, function, what)                                      \
    do {                                                                        \
        if (!(condition))                                                       \
            return (fmi3Status)fmu_usage_error(inst, "%s: %s", (function), (what)); \
    } while (0)

/* --- instance ------------------------------------------------------------ */

static void reset_instance(FmuInstance *inst) {
    memset(&inst->data, 0, sizeof inst->data);
    model_set_start_values(&inst->data);
    inst->phase = FmuInstantiated;
    inst->start_time = 0.0;
    inst->time = 0.0;
}

static void *allocate(size_t n, size_t size) { return calloc(n, size); }

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
    FmuInstance probe, *inst;
    size_t n;
    (void)resourcePath; (void)visible; (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables; (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    memset(&probe, 0, sizeof probe);
    probe.instance_name = (char *)(instanceName ? instanceName : "(null)");
    probe.environment = instanceEnvironment;
    probe.logger = (fmi2CallbackLogger)(void (*)(void))logMessage;
    if (!instanceName || !*instanceName) {
        fmu_usage_error(&probe, "fmi3InstantiateCoSimulation: instanceName must be a "
                        "non-empty string");
        return NULL;
    }
    if (eventModeUsed) {
        fmu_usage_error(&probe, "fmi3InstantiateCoSimulation: %s has no event mode "
                        "(hasEventMode=false)", MODEL_IDENTIFIER_STRING);
        return NULL;
    }
    if (!instantiationToken || strcmp(instantiationToken, MODEL_GUID) != 0) {
        fmu_usage_error(&probe, "fmi3InstantiateCoSimulation: instantiationToken %s does not "
                        "match %s of %s", instantiationToken ? instantiationToken : "(null)",
                        MODEL_GUID, MODEL_IDENTIFIER_STRING);
        return NULL;
    }
    inst = (FmuInstance *)calloc(1, sizeof *inst);
    n = strlen(instanceName) + 1;
    if (!inst || !(inst->instance_name = (char *)malloc(n))) {
        free(inst);
        fmu_usage_error(&probe, "fmi3InstantiateCoSimulation: out of memory");
        return NULL;
    }
    memcpy(inst->instance_name, instanceName, n);
    inst->environment = instanceEnvironment;
    inst->logger = (fmi2CallbackLogger)(void (*)(void))logMessage;
    inst->allocate_memory = allocate;
    inst->free_memory = free;
    inst->log_categories = loggingOn ? (FmuLogStatusError | FmuLogStatusWarning)
                                     : FmuLogStatusError;
    reset_instance(inst);
    return inst;
}

void fmi3FreeInstance(fmi3Instance instance) {
    FmuInstance *inst = (FmuInstance *)instance;
    if (!inst || check_call(inst, ANY_INSTANTIATED, "fmi3FreeInstance") != fmi3OK) return;
    inst->phase = FmuStartAndEnd;
    free(inst->instance_name);
    free(inst);
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    size_t i;
    unsigned j, selected = 0;
    BEGIN("fmi3SetDebugLogging", ANY_INSTANTIATED);
    if (nCategories == 0) {
        selected = FmuLogStatusError | FmuLogStatusWarning | FmuLogCalls;
    } else {
        REQUIRE(categories, "fmi3SetDebugLogging", "categories must not be NULL");
        for (i = 0; i < nCategories; i++) {
            for (j = 0; j < N_LOG_CATEGORIES; j++) {
                if (categories[i] && strcmp(categories[i], LOG_CATEGORY_NAMES[j]) == 0) break;
            }
            if (j == N_LOG_CATEGORIES) {
                return (fmi3Status)fmu_usage_error(inst, "fmi3SetDebugLogging: unknown log "
                                                   "category %s",
                                                   categories[i] ? categories[i] : "(null)");
            }
            selected |= 1u << j;
        }
    }
    if (loggingOn) inst->log_categories |= selected;
    else inst->log_categories &= ~selected;
    inst->log_categories |= FmuLogStatusError;
    return fmi3OK;
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    BEGIN("fmi3EnterInitializationMode", MASK_EnterInitializationMode);
    (void)toleranceDefined; (void)tolerance; /* fixed-step models */
    REQUIRE(isfinite(startTime), "fmi3EnterInitializationMode", "startTime must be finite");
    if (stopTimeDefined && !(stopTime >= startTime)) {
        return (fmi3Status)fmu_usage_error(inst, "fmi3EnterInitializationMode: stopTime %g < "
                                           "startTime %g", stopTime, startTime);
    }
    inst->start_time = startTime;
    inst->time = startTime;
    inst->phase = FmuInitializationMode;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    fmi2Status status;
    BEGIN("fmi3ExitInitializationMode", MASK_ExitInitializationMode);
    status = model_exit_initialization_mode(inst);
    if (status == fmi2Error || status == fmi2Fatal) {
        inst->phase = FmuError;
        return (fmi3Status)status;
    }
    inst->phase = FmuStepComplete; /* step mode: no event mode */
    return (fmi3Status)status;
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    BEGIN("fmi3Terminate", MASK_Terminate);
    inst->phase = FmuTerminated;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    BEGIN("fmi3Reset", ANY_INSTANTIATED);
    reset_instance(inst);
    return fmi3OK;
}

/* --- get / set ----------------------------------------------------------- */

#define CHECK_ARRAYS(function)                                                   \
    do {                                                                         \
        if (nValueReferences == 0) return fmi3OK;                                \
        REQUIRE(valueReferences, function, "valueReferences must not be NULL");  \
        REQUIRE(values, function, "values must not be NULL");                    \
        if (nValues != nValueReferences)                                         \
            return (fmi3Status)fmu_usage_error(inst, "%s: nValues = %lu, expected %lu " \
                                               "(scalar variables only)", function, \
                                               (unsigned long)nValues,           \
                                               (unsigned long)nValueReferences); \
    } while (0)

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues) {
    size_t i;
    BEGIN("fmi3GetFloat64", MASK_Get);
    CHECK_ARRAYS("fmi3GetFloat64");
    for (i = 0; i < nValueReferences; i++) {
        if (valueReferences[i] == N_VARIABLES) { /* the independent variable "time" */
            values[i] = inst->time;
            continue;
        }
        if (model_get_real(inst, valueReferences[i], &values[i]) != fmi2OK) return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues) {
    size_t i;
    BEGIN("fmi3SetFloat64", MASK_Set);
    CHECK_ARRAYS("fmi3SetFloat64");
    for (i = 0; i < nValueReferences; i++) {
        if (model_set_real(inst, valueReferences[i], values[i]) != fmi2OK) return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Boolean values[], size_t nValues) {
    size_t i;
    fmi2Boolean b;
    BEGIN("fmi3GetBoolean", MASK_Get);
    CHECK_ARRAYS("fmi3GetBoolean");
    for (i = 0; i < nValueReferences; i++) {
        if (model_get_boolean(inst, valueReferences[i], &b) != fmi2OK) return fmi3Error;
        values[i] = b ? fmi3True : fmi3False;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Boolean values[], size_t nValues) {
    size_t i;
    BEGIN("fmi3SetBoolean", MASK_Set);
    CHECK_ARRAYS("fmi3SetBoolean");
    for (i = 0; i < nValueReferences; i++) {
        if (model_set_boolean(inst, valueReferences[i], values[i] ? fmi2True : fmi2False)
            != fmi2OK)
            return fmi3Error;
    }
    return fmi3OK;
}

/* The types without variables: every non-empty call is a usage error. */
#define NO_VARIABLES(function, ctype, mask)                                        \
    fmi3Status function(fmi3Instance instance, const fmi3ValueReference valueReferences[], \
                        size_t nValueReferences, ctype values[], size_t nValues) { \
        BEGIN(#function, mask);                                                    \
        CHECK_ARRAYS(#function);                                                   \
        return (fmi3Status)fmu_usage_error(inst, "%s: %s has no such variable (value " \
                                           "reference %u)", #function,             \
                                           MODEL_IDENTIFIER_STRING, valueReferences[0]); \
    }

NO_VARIABLES(fmi3GetFloat32, fmi3Float32, MASK_Get)
NO_VARIABLES(fmi3GetInt8, fmi3Int8, MASK_Get)
NO_VARIABLES(fmi3GetUInt8, fmi3UInt8, MASK_Get)
NO_VARIABLES(fmi3GetInt16, fmi3Int16, MASK_Get)
NO_VARIABLES(fmi3GetUInt16, fmi3UInt16, MASK_Get)
NO_VARIABLES(fmi3GetInt32, fmi3Int32, MASK_Get)
NO_VARIABLES(fmi3GetUInt32, fmi3UInt32, MASK_Get)
NO_VARIABLES(fmi3GetInt64, fmi3Int64, MASK_Get)
NO_VARIABLES(fmi3GetUInt64, fmi3UInt64, MASK_Get)
NO_VARIABLES(fmi3GetString, fmi3String, MASK_Get)
NO_VARIABLES(fmi3SetFloat32, const fmi3Float32, MASK_Set)
NO_VARIABLES(fmi3SetInt8, const fmi3Int8, MASK_Set)
NO_VARIABLES(fmi3SetUInt8, const fmi3UInt8, MASK_Set)
NO_VARIABLES(fmi3SetInt16, const fmi3Int16, MASK_Set)
NO_VARIABLES(fmi3SetUInt16, const fmi3UInt16, MASK_Set)
NO_VARIABLES(fmi3SetInt32, const fmi3Int32, MASK_Set)
NO_VARIABLES(fmi3SetUInt32, const fmi3UInt32, MASK_Set)
NO_VARIABLES(fmi3SetInt64, const fmi3Int64, MASK_Set)
NO_VARIABLES(fmi3SetUInt64, const fmi3UInt64, MASK_Set)
NO_VARIABLES(fmi3SetString, const fmi3String, MASK_Set)

/* --- FMU state ----------------------------------------------------------- */

static void take_snapshot(const FmuInstance *inst, FmuSnapshot *snap) {
    memset(snap, 0, sizeof *snap);
    snap->magic = SNAPSHOT_MAGIC;
    snap->size = (unsigned)sizeof *snap;
    strncpy(snap->identifier, MODEL_IDENTIFIER_STRING, sizeof snap->identifier - 1);
    strncpy(snap->guid, MODEL_GUID, sizeof snap->guid - 1);
    snap->phase = inst->phase;
    snap->start_time = inst->start_time;
    snap->time = inst->time;
    snap->data = inst->data;
}

static fmi3Status check_snapshot(const FmuInstance *inst, const FmuSnapshot *snap,
                                 const char *function) {
    if (snap->magic != SNAPSHOT_MAGIC || snap->size != sizeof *snap
        || strncmp(snap->identifier, MODEL_IDENTIFIER_STRING, sizeof snap->identifier) != 0
        || strncmp(snap->guid, MODEL_GUID, sizeof snap->guid) != 0
        || !(snap->phase & ANY_INSTANTIATED)) {
        return (fmi3Status)fmu_usage_error(inst, "%s: not a state of this %s FMU", function,
                                           MODEL_IDENTIFIER_STRING);
    }
    return fmi3OK;
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    FmuSnapshot *snap;
    BEGIN("fmi3GetFMUState", ANY_INSTANTIATED);
    REQUIRE(FMUState, "fmi3GetFMUState", "FMUState must not be NULL");
    snap = (FmuSnapshot *)*FMUState;
    if (snap) {
        if (check_snapshot(inst, snap, "fmi3GetFMUState") != fmi3OK) return fmi3Error;
    } else {
        snap = (FmuSnapshot *)calloc(1, sizeof *snap);
        REQUIRE(snap, "fmi3GetFMUState", "out of memory");
    }
    take_snapshot(inst, snap);
    *FMUState = snap;
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    const FmuSnapshot *snap = (const FmuSnapshot *)FMUState;
    BEGIN("fmi3SetFMUState", ANY_INSTANTIATED);
    REQUIRE(snap, "fmi3SetFMUState", "FMUState must not be NULL");
    if (check_snapshot(inst, snap, "fmi3SetFMUState") != fmi3OK) return fmi3Error;
    inst->phase = snap->phase;
    inst->start_time = snap->start_time;
    inst->time = snap->time;
    inst->data = snap->data;
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    BEGIN("fmi3FreeFMUState", ANY_INSTANTIATED);
    REQUIRE(FMUState, "fmi3FreeFMUState", "FMUState must not be NULL");
    if (*FMUState) {
        if (check_snapshot(inst, (const FmuSnapshot *)*FMUState, "fmi3FreeFMUState") != fmi3OK)
            return fmi3Error;
        free(*FMUState);
        *FMUState = NULL;
    }
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                      size_t *size) {
    BEGIN("fmi3SerializedFMUStateSize", ANY_INSTANTIATED);
    REQUIRE(FMUState && size, "fmi3SerializedFMUStateSize", "arguments must not be NULL");
    if (check_snapshot(inst, (const FmuSnapshot *)FMUState, "fmi3SerializedFMUStateSize")
        != fmi3OK)
        return fmi3Error;
    *size = sizeof(FmuSnapshot);
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size) {
    BEGIN("fmi3SerializeFMUState", ANY_INSTANTIATED);
    REQUIRE(FMUState && serializedState, "fmi3SerializeFMUState", "arguments must not be NULL");
    if (check_snapshot(inst, (const FmuSnapshot *)FMUState, "fmi3SerializeFMUState") != fmi3OK)
        return fmi3Error;
    REQUIRE(size >= sizeof(FmuSnapshot), "fmi3SerializeFMUState", "buffer too small");
    memcpy(serializedState, FMUState, sizeof(FmuSnapshot));
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState) {
    FmuSnapshot copy, *snap;
    BEGIN("fmi3DeserializeFMUState", ANY_INSTANTIATED);
    REQUIRE(serializedState && FMUState, "fmi3DeserializeFMUState",
            "arguments must not be NULL");
    REQUIRE(size == sizeof(FmuSnapshot), "fmi3DeserializeFMUState", "wrong state size");
    memcpy(&copy, serializedState, sizeof copy);
    if (check_snapshot(inst, &copy, "fmi3DeserializeFMUState") != fmi3OK) return fmi3Error;
    snap = (FmuSnapshot *)*FMUState;
    if (snap) {
        if (check_snapshot(inst, snap, "fmi3DeserializeFMUState") != fmi3OK) return fmi3Error;
    } else {
        snap = (FmuSnapshot *)calloc(1, sizeof *snap);
        REQUIRE(snap, "fmi3DeserializeFMUState", "out of memory");
    }
    *snap = copy;
    *FMUState = snap;
    return fmi3OK;
}

/* --- co-simulation step -------------------------------------------------- */

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    double t = currentCommunicationPoint, h = communicationStepSize, scale;
    fmi2Status status;
    BEGIN("fmi3DoStep", MASK_DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    REQUIRE(eventHandlingNeeded && terminateSimulation && earlyReturn && lastSuccessfulTime,
            "fmi3DoStep", "output arguments must not be NULL");
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = inst->time;
    if (!isfinite(t) || !isfinite(h) || !(h > 0.0)) {
        return (fmi3Status)fmu_usage_error(inst, "fmi3DoStep: need a finite time and a step "
                                           "size > 0, got t = %g, h = %g", t, h);
    }
    scale = fabs(t) > 1.0 ? fabs(t) : 1.0;
    if (fabs(t - inst->time) > TIME_TOLERANCE * scale) {
        return (fmi3Status)fmu_usage_error(inst, "fmi3DoStep: currentCommunicationPoint %.17g "
                                           "differs from the FMU time %.17g", t, inst->time);
    }
    status = model_do_step(inst, inst->time, h);
    if (status == fmi2Error || status == fmi2Fatal) {
        inst->phase = FmuError;
        return (fmi3Status)status;
    }
    inst->time = t + h;
    *lastSuccessfulTime = inst->time;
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

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                          fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                               "fmi3InstantiateModelExchange: co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption) {
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                               "fmi3InstantiateScheduledExecution: co-simulation only");
    return NULL;
}

#define COSIM_ONLY "co-simulation only"
#define NO_CLOCKS "the model has no clocks"

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    REFUSE("fmi3EnterEventMode", "no event mode (hasEventMode=false)");
}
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
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    REFUSE("fmi3EnterConfigurationMode", "the model has no structural parameters");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    REFUSE("fmi3ExitConfigurationMode", "the model has no structural parameters");
}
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
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    REFUSE("fmi3UpdateDiscreteStates", "no event mode (hasEventMode=false)");
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    REFUSE("fmi3EnterContinuousTimeMode", COSIM_ONLY);
}
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation) {
    REFUSE("fmi3CompletedIntegratorStep", COSIM_ONLY);
}
fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    REFUSE("fmi3SetTime", COSIM_ONLY);
}
fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    REFUSE("fmi3SetContinuousStates", COSIM_ONLY);
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    REFUSE("fmi3GetContinuousStateDerivatives", COSIM_ONLY);
}
fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators) {
    REFUSE("fmi3GetEventIndicators", COSIM_ONLY);
}
fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    REFUSE("fmi3GetContinuousStates", COSIM_ONLY);
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates) {
    REFUSE("fmi3GetNominalsOfContinuousStates", COSIM_ONLY);
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    REFUSE("fmi3GetNumberOfEventIndicators", COSIM_ONLY);
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    REFUSE("fmi3GetNumberOfContinuousStates", COSIM_ONLY);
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
    REFUSE("fmi3ActivateModelPartition", COSIM_ONLY);
}
