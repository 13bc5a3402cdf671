/*
 * fmi2_glue.c - the FMI 2.0 co-simulation interface, written once for all
 * native vsa-embody FMUs (see fmu.h for the split between glue and model).
 *
 * Every function checks, in this order: the instance pointer, that it is
 * called in a state the FMI 2.0 standard allows (the masks below), and its
 * pointer/array arguments.  A refused call logs why through the master's
 * logger and returns fmi2Error without changing the instance; an invalid
 * value met by the model puts the instance into the error state.
 *
 * No global mutable state: any number of instances may coexist.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmu.h"

/* --- where each function may be called (FMI 2.0, section 4.2.4) ---------- */

#define ANY_INSTANTIATED (FmuInstantiated | FmuInitializationMode | FmuStepComplete \
                          | FmuStepFailed | FmuStepCanceled | FmuTerminated | FmuError)
#define MASK_SetDebugLogging         ANY_INSTANTIATED
#define MASK_FreeInstance            ANY_INSTANTIATED
#define MASK_Reset                   ANY_INSTANTIATED
#define MASK_SetupExperiment         FmuInstantiated
#define MASK_EnterInitializationMode FmuInstantiated
#define MASK_ExitInitializationMode  FmuInitializationMode
#define MASK_Terminate               (FmuStepComplete | FmuStepFailed)
#define MASK_Get                     (FmuInitializationMode | FmuStepComplete | FmuStepFailed \
                                      | FmuStepCanceled | FmuTerminated | FmuError)
#define MASK_Set                     (FmuInstantiated | FmuInitializationMode | FmuStepComplete)
#define MASK_FMUstate                ANY_INSTANTIATED
#define MASK_DoStep                  FmuStepComplete
#define MASK_Status                  (FmuStepComplete | FmuStepFailed | FmuStepCanceled \
                                      | FmuTerminated)

static const char *const LOG_CATEGORY_NAMES[] = {"logStatusError", "logStatusWarning",
                                                 "logCalls"};
#define N_LOG_CATEGORIES (sizeof LOG_CATEGORY_NAMES / sizeof LOG_CATEGORY_NAMES[0])

/* Relative tolerance when checking currentCommunicationPoint against the
 * time the FMU has reached (round-off of a master summing step sizes). */
#define TIME_TOLERANCE 1e-9

/* Byte image of an FMU state; a serialised state is exactly this struct. */
#define SNAPSHOT_MAGIC 0x56534146u /* "VSAF" */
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
        case FmuStepComplete: return "step complete";
        case FmuStepFailed: return "step failed";
        case FmuStepCanceled: return "step canceled";
        case FmuTerminated: return "terminated";
        case FmuError: return "error";
    }
    return "unknown";
}

static void vlog(const FmuInstance *inst, fmi2Status status, FmuLogCategory category,
                 const char *format, va_list args) {
    char message[1024];
    unsigned index = 0;
    if (!inst || !inst->logger || inst->quiet) return;
    if (category != FmuLogStatusError && !(inst->log_categories & category)) return;
    while ((1u << index) != (unsigned)category && index + 1 < N_LOG_CATEGORIES) index++;
    vsnprintf(message, sizeof message, format, args);
    /* The logger treats its message as a printf format: a '%' coming from an
     * interpolated string (e.g. a category name given by the master) must not
     * reach it, and the formats above never produce one themselves. */
    for (char *p = message; *p; p++) {
        if (*p == '%') *p = '?';
    }
    inst->logger(inst->environment, inst->instance_name, status, LOG_CATEGORY_NAMES[index],
                 message);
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
                           "before fmi2ExitInitializationMode)", name, phase_name(inst->phase));
}

fmi2Status fmu_check_finite(FmuInstance *inst, const char *name, double value) {
    if (isfinite(value)) return fmi2OK;
    return fmu_model_error(inst, "%s = %g at t = %.10g is not finite", name, value, inst->time);
}

/* The common entry check: a valid instance in an allowed state. */
static fmi2Status check_call(const FmuInstance *inst, unsigned mask, const char *function) {
    if (!inst) return fmi2Error; /* nothing to log through */
    if (!(inst->phase & mask)) {
        return fmu_usage_error(inst, "%s must not be called in state '%s'", function,
                               phase_name(inst->phase));
    }
    fmu_log(inst, fmi2OK, FmuLogCalls, "%s", function);
    return fmi2OK;
}

#define BEGIN(function, mask)                                                   \
    FmuInstance *inst = (FmuInstance *)c;                                       \
    do {                                                                        \
        if (check_call(inst, (mask), (function)) != fmi2OK) return fmi2Error;   \
    } while (0)

#define REQUIRE(condition, function, what)                                      \
    do {                                                                        \
        if (!(condition)) return fmu_usage_error(inst, "%s: %s", (function), (what)); \
    } while (0)

/* --- instance ------------------------------------------------------------ */

static char *copy_string(const FmuInstance *inst, const char *text) {
    size_t n = strlen(text) + 1;
    char *copy = (char *)inst->allocate_memory(n, 1);
    if (copy) memcpy(copy, text, n);
    return copy;
}

static void reset_instance(FmuInstance *inst) {
    memset(&inst->data, 0, sizeof inst->data);
    model_set_start_values(&inst->data);
    inst->phase = FmuInstantiated;
    inst->start_time = 0.0;
    inst->time = 0.0;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    FmuInstance probe, *inst;
    const char *name = instanceName ? instanceName : "(null)";
    (void)fmuResourceLocation; /* the models need no resources */
    (void)visible;             /* and have no user interface */
    if (!functions || !functions->allocateMemory || !functions->freeMemory) {
        if (functions && functions->logger) {
            functions->logger(functions->componentEnvironment, name, fmi2Error,
                              "logStatusError",
                              "fmi2Instantiate: allocateMemory and freeMemory are required");
        }
        return NULL;
    }
    memset(&probe, 0, sizeof probe);
    probe.instance_name = (char *)name;
    probe.environment = functions->componentEnvironment;
    probe.logger = functions->logger;
    if (!instanceName || !*instanceName) {
        fmu_usage_error(&probe, "fmi2Instantiate: instanceName must be a non-empty string");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        fmu_usage_error(&probe, "fmi2Instantiate: %s supports co-simulation only",
                        MODEL_IDENTIFIER_STRING);
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        fmu_usage_error(&probe, "fmi2Instantiate: GUID %s does not match %s of %s",
                        fmuGUID ? fmuGUID : "(null)", MODEL_GUID, MODEL_IDENTIFIER_STRING);
        return NULL;
    }
    inst = (FmuInstance *)functions->allocateMemory(1, sizeof *inst);
    if (!inst) {
        fmu_usage_error(&probe, "fmi2Instantiate: out of memory");
        return NULL;
    }
    memset(inst, 0, sizeof *inst);
    inst->environment = functions->componentEnvironment;
    inst->logger = functions->logger;
    inst->allocate_memory = functions->allocateMemory;
    inst->free_memory = functions->freeMemory;
    inst->log_categories = loggingOn ? (FmuLogStatusError | FmuLogStatusWarning)
                                     : FmuLogStatusError;
    inst->instance_name = copy_string(inst, instanceName);
    if (!inst->instance_name) {
        fmu_usage_error(&probe, "fmi2Instantiate: out of memory");
        functions->freeMemory(inst);
        return NULL;
    }
    reset_instance(inst);
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    FmuInstance *inst = (FmuInstance *)c;
    if (!inst || check_call(inst, MASK_FreeInstance, "fmi2FreeInstance") != fmi2OK) return;
    inst->phase = FmuStartAndEnd; /* a dangling use would now fail the state check */
    inst->free_memory(inst->instance_name);
    inst->free_memory(inst);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    size_t i;
    unsigned j, selected = 0;
    BEGIN("fmi2SetDebugLogging", MASK_SetDebugLogging);
    if (nCategories == 0) {
        selected = FmuLogStatusError | FmuLogStatusWarning | FmuLogCalls;
    } else {
        REQUIRE(categories, "fmi2SetDebugLogging", "categories must not be NULL");
        for (i = 0; i < nCategories; i++) {
            for (j = 0; j < N_LOG_CATEGORIES; j++) {
                if (categories[i] && strcmp(categories[i], LOG_CATEGORY_NAMES[j]) == 0) break;
            }
            if (j == N_LOG_CATEGORIES) {
                return fmu_usage_error(inst, "fmi2SetDebugLogging: unknown log category %s",
                                       categories[i] ? categories[i] : "(null)");
            }
            selected |= 1u << j;
        }
    }
    if (loggingOn) inst->log_categories |= selected;
    else inst->log_categories &= ~selected;
    inst->log_categories |= FmuLogStatusError; /* errors are always reported */
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    BEGIN("fmi2SetupExperiment", MASK_SetupExperiment);
    (void)toleranceDefined; /* fixed-step models: no tolerance to honour */
    (void)tolerance;
    REQUIRE(isfinite(startTime), "fmi2SetupExperiment", "startTime must be finite");
    if (stopTimeDefined && !(stopTime >= startTime)) {
        return fmu_usage_error(inst, "fmi2SetupExperiment: stopTime %g < startTime %g",
                               stopTime, startTime);
    }
    inst->start_time = startTime;
    inst->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    BEGIN("fmi2EnterInitializationMode", MASK_EnterInitializationMode);
    inst->phase = FmuInitializationMode;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    fmi2Status status;
    BEGIN("fmi2ExitInitializationMode", MASK_ExitInitializationMode);
    status = model_exit_initialization_mode(inst);
    if (status == fmi2Error || status == fmi2Fatal) {
        inst->phase = FmuError;
        return status;
    }
    inst->phase = FmuStepComplete;
    return status;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    BEGIN("fmi2Terminate", MASK_Terminate);
    inst->phase = FmuTerminated;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    BEGIN("fmi2Reset", MASK_Reset);
    reset_instance(inst);
    return fmi2OK;
}

/* --- get / set by value reference ---------------------------------------- */

#define CHECK_ARRAYS(function)                                                   \
    do {                                                                         \
        if (nvr == 0) return fmi2OK;                                             \
        REQUIRE(vr, function, "vr must not be NULL");                            \
        REQUIRE(value, function, "value must not be NULL");                      \
    } while (0)

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    size_t i;
    BEGIN("fmi2GetReal", MASK_Get);
    CHECK_ARRAYS("fmi2GetReal");
    for (i = 0; i < nvr; i++) {
        if (model_get_real(inst, vr[i], &value[i]) != fmi2OK) return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
    BEGIN("fmi2GetInteger", MASK_Get);
    CHECK_ARRAYS("fmi2GetInteger");
    return fmu_usage_error(inst, "fmi2GetInteger: %s has no Integer variable (value "
                           "reference %u)", MODEL_IDENTIFIER_STRING, vr[0]);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
    size_t i;
    BEGIN("fmi2GetBoolean", MASK_Get);
    CHECK_ARRAYS("fmi2GetBoolean");
    for (i = 0; i < nvr; i++) {
        if (model_get_boolean(inst, vr[i], &value[i]) != fmi2OK) return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    BEGIN("fmi2GetString", MASK_Get);
    CHECK_ARRAYS("fmi2GetString");
    return fmu_usage_error(inst, "fmi2GetString: %s has no String variable (value "
                           "reference %u)", MODEL_IDENTIFIER_STRING, vr[0]);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    size_t i;
    BEGIN("fmi2SetReal", MASK_Set);
    CHECK_ARRAYS("fmi2SetReal");
    for (i = 0; i < nvr; i++) {
        if (model_set_real(inst, vr[i], value[i]) != fmi2OK) return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    BEGIN("fmi2SetInteger", MASK_Set);
    CHECK_ARRAYS("fmi2SetInteger");
    return fmu_usage_error(inst, "fmi2SetInteger: %s has no Integer variable (value "
                           "reference %u)", MODEL_IDENTIFIER_STRING, vr[0]);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    size_t i;
    BEGIN("fmi2SetBoolean", MASK_Set);
    CHECK_ARRAYS("fmi2SetBoolean");
    for (i = 0; i < nvr; i++) {
        if (model_set_boolean(inst, vr[i], value[i]) != fmi2OK) return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    BEGIN("fmi2SetString", MASK_Set);
    CHECK_ARRAYS("fmi2SetString");
    return fmu_usage_error(inst, "fmi2SetString: %s has no String variable (value "
                           "reference %u)", MODEL_IDENTIFIER_STRING, vr[0]);
}

static const int GLUE_IS_INPUT[N_VARIABLES] = VARIABLE_IS_INPUT_INIT;

/* 1 if some Real variable other than an input (an input holds what the master set; the
 * model refuses a step on a bad one itself) is not finite, with its value reference and
 * value in *bad_vr, *bad_value: every value reference is probed quietly (one that is not
 * a Real is no error here). */
static int non_finite_real(FmuInstance *inst, fmi2ValueReference *bad_vr, double *bad_value) {
    const FmuPhase phase = inst->phase;
    fmi2ValueReference vr;
    double value;
    int found = 0;
    inst->quiet = 1;
    for (vr = 0; vr < (fmi2ValueReference)N_VARIABLES && !found; vr++) {
        if (GLUE_IS_INPUT[vr]) continue;
        if (model_get_real(inst, vr, &value) == fmi2OK && !isfinite(value)) {
            *bad_vr = vr;
            *bad_value = value;
            found = 1;
        }
    }
    inst->quiet = 0;
    inst->phase = phase;
    return found;
}

static const char *const GLUE_VARIABLE_NAMES[N_VARIABLES] = VARIABLE_NAMES_INIT;

/* --- FMU state ----------------------------------------------------------- */

static void take_snapshot(const FmuInstance *inst, FmuSnapshot *snap) {
    memset(snap, 0, sizeof *snap); /* no stray padding bytes in a serialised state */
    snap->magic = SNAPSHOT_MAGIC;
    snap->size = (unsigned)sizeof *snap;
    strncpy(snap->identifier, MODEL_IDENTIFIER_STRING, sizeof snap->identifier - 1);
    strncpy(snap->guid, MODEL_GUID, sizeof snap->guid - 1);
    snap->phase = inst->phase;
    snap->start_time = inst->start_time;
    snap->time = inst->time;
    snap->data = inst->data;
}

/* fmi2OK if snap is a state of this model (checked on every restore, since
 * a master may hand over a pointer or bytes from another FMU). */
static fmi2Status check_snapshot(const FmuInstance *inst, const FmuSnapshot *snap,
                                 const char *function) {
    if (snap->magic != SNAPSHOT_MAGIC || snap->size != sizeof *snap
        || strncmp(snap->identifier, MODEL_IDENTIFIER_STRING, sizeof snap->identifier) != 0
        || strncmp(snap->guid, MODEL_GUID, sizeof snap->guid) != 0) {
        return fmu_usage_error(inst, "%s: not a state of this %s FMU", function,
                               MODEL_IDENTIFIER_STRING);
    }
    /* exactly one phase bit, and one of an instantiated FMU */
    if (!(snap->phase & ANY_INSTANTIATED) || (snap->phase & (snap->phase - 1)) != 0
        || !isfinite(snap->time) || !isfinite(snap->start_time)
        || snap->time < snap->start_time) {
        return fmu_usage_error(inst, "%s: corrupt state (phase %d)", function, (int)snap->phase);
    }
    return fmi2OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    FmuSnapshot *snap;
    BEGIN("fmi2GetFMUstate", MASK_FMUstate);
    REQUIRE(FMUstate, "fmi2GetFMUstate", "FMUstate must not be NULL");
    snap = (FmuSnapshot *)*FMUstate;
    if (snap) { /* the master asks us to overwrite a state it got before */
        if (check_snapshot(inst, snap, "fmi2GetFMUstate") != fmi2OK) return fmi2Error;
    } else {
        snap = (FmuSnapshot *)inst->allocate_memory(1, sizeof *snap);
        REQUIRE(snap, "fmi2GetFMUstate", "out of memory");
    }
    take_snapshot(inst, snap);
    *FMUstate = snap;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    const FmuSnapshot *snap = (const FmuSnapshot *)FMUstate;
    BEGIN("fmi2SetFMUstate", MASK_FMUstate);
    REQUIRE(snap, "fmi2SetFMUstate", "FMUstate must not be NULL");
    FmuPhase old_phase;
    double old_start, old_time;
    ModelData old_data;
    fmi2ValueReference bad_vr;
    double bad_value;
    if (check_snapshot(inst, snap, "fmi2SetFMUstate") != fmi2OK) return fmi2Error;
    old_phase = inst->phase;
    old_start = inst->start_time;
    old_time = inst->time;
    old_data = inst->data;
    inst->phase = snap->phase;
    inst->start_time = snap->start_time;
    inst->time = snap->time;
    inst->data = snap->data;
    /* a stepping state must have every Real finite (e.g. max_step, the state): a
     * corrupt one is refused and the instance keeps its own state */
    if (inst->phase == FmuStepComplete && non_finite_real(inst, &bad_vr, &bad_value)) {
        inst->phase = old_phase;
        inst->start_time = old_start;
        inst->time = old_time;
        inst->data = old_data;
        return fmu_usage_error(inst, "fmi2SetFMUstate: corrupt state (%s = %g)",
                               GLUE_VARIABLE_NAMES[bad_vr], bad_value);
    }
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN("fmi2FreeFMUstate", MASK_FMUstate);
    REQUIRE(FMUstate, "fmi2FreeFMUstate", "FMUstate must not be NULL");
    if (*FMUstate) {
        if (check_snapshot(inst, (const FmuSnapshot *)*FMUstate, "fmi2FreeFMUstate") != fmi2OK)
            return fmi2Error;
        inst->free_memory(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    BEGIN("fmi2SerializedFMUstateSize", MASK_FMUstate);
    REQUIRE(FMUstate, "fmi2SerializedFMUstateSize", "FMUstate must not be NULL");
    REQUIRE(size, "fmi2SerializedFMUstateSize", "size must not be NULL");
    if (check_snapshot(inst, (const FmuSnapshot *)FMUstate, "fmi2SerializedFMUstateSize")
        != fmi2OK)
        return fmi2Error;
    *size = sizeof(FmuSnapshot);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                 fmi2Byte serializedState[], size_t size) {
    BEGIN("fmi2SerializeFMUstate", MASK_FMUstate);
    REQUIRE(FMUstate, "fmi2SerializeFMUstate", "FMUstate must not be NULL");
    REQUIRE(serializedState, "fmi2SerializeFMUstate", "serializedState must not be NULL");
    if (check_snapshot(inst, (const FmuSnapshot *)FMUstate, "fmi2SerializeFMUstate") != fmi2OK)
        return fmi2Error;
    if (size < sizeof(FmuSnapshot)) {
        return fmu_usage_error(inst, "fmi2SerializeFMUstate: buffer of %lu bytes, need %lu",
                               (unsigned long)size, (unsigned long)sizeof(FmuSnapshot));
    }
    memcpy(serializedState, FMUstate, sizeof(FmuSnapshot));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                   size_t size, fmi2FMUstate *FMUstate) {
    FmuSnapshot copy, *snap;
    BEGIN("fmi2DeSerializeFMUstate", MASK_FMUstate);
    REQUIRE(serializedState, "fmi2DeSerializeFMUstate", "serializedState must not be NULL");
    REQUIRE(FMUstate, "fmi2DeSerializeFMUstate", "FMUstate must not be NULL");
    if (size != sizeof(FmuSnapshot)) {
        return fmu_usage_error(inst, "fmi2DeSerializeFMUstate: %lu bytes given, a %s state "
                               "has %lu", (unsigned long)size, MODEL_IDENTIFIER_STRING,
                               (unsigned long)sizeof(FmuSnapshot));
    }
    memcpy(&copy, serializedState, sizeof copy); /* the bytes may be unaligned */
    if (check_snapshot(inst, &copy, "fmi2DeSerializeFMUstate") != fmi2OK) return fmi2Error;
    snap = (FmuSnapshot *)*FMUstate;
    if (snap) {
        if (check_snapshot(inst, snap, "fmi2DeSerializeFMUstate") != fmi2OK) return fmi2Error;
    } else {
        snap = (FmuSnapshot *)inst->allocate_memory(1, sizeof *snap);
        REQUIRE(snap, "fmi2DeSerializeFMUstate", "out of memory");
    }
    *snap = copy;
    *FMUstate = snap;
    return fmi2OK;
}

/* --- capabilities these FMUs do not have --------------------------------- */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    BEGIN("fmi2GetDirectionalDerivative", ANY_INSTANTIATED);
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown;
    (void)dvKnown; (void)dvUnknown;
    return fmu_usage_error(inst, "fmi2GetDirectionalDerivative: not provided "
                           "(providesDirectionalDerivative=false)");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[]) {
    BEGIN("fmi2SetRealInputDerivatives", ANY_INSTANTIATED);
    (void)vr; (void)nvr; (void)order; (void)value;
    return fmu_usage_error(inst, "fmi2SetRealInputDerivatives: inputs are held constant over "
                           "a step (canInterpolateInputs=false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[],
                                        fmi2Real value[]) {
    BEGIN("fmi2GetRealOutputDerivatives", ANY_INSTANTIATED);
    (void)vr; (void)nvr; (void)order; (void)value;
    return fmu_usage_error(inst, "fmi2GetRealOutputDerivatives: not provided "
                           "(maxOutputDerivativeOrder=0)");
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    BEGIN("fmi2CancelStep", ANY_INSTANTIATED);
    return fmu_usage_error(inst, "fmi2CancelStep: fmi2DoStep always completes synchronously");
}

/* --- co-simulation step -------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    double t = currentCommunicationPoint, h = communicationStepSize;
    double scale;
    fmi2Status status;
    BEGIN("fmi2DoStep", MASK_DoStep);
    (void)noSetFMUStatePriorToCurrentPoint; /* states are cheap copies: nothing to free */
    if (!isfinite(t) || !isfinite(h) || !(h > 0.0)) {
        return fmu_usage_error(inst, "fmi2DoStep: need a finite time and a step size > 0, got "
                               "t = %g, h = %g", t, h);
    }
    scale = fabs(t) > 1.0 ? fabs(t) : 1.0;
    if (fabs(t - inst->time) > TIME_TOLERANCE * scale) {
        return fmu_usage_error(inst, "fmi2DoStep: currentCommunicationPoint %.17g differs from "
                               "the FMU time %.17g", t, inst->time);
    }
    status = model_do_step(inst, inst->time, h);
    if (status == fmi2Error || status == fmi2Fatal) {
        inst->phase = FmuError;
        return status;
    }
    {   /* every quantity that comes out after fmi2OK is finite, or the step is an error */
        fmi2ValueReference bad_vr;
        double bad_value;
        if (non_finite_real(inst, &bad_vr, &bad_value)) {
            return fmu_model_error(inst, "fmi2DoStep: %s = %g is not finite after the step "
                                   "from t = %.10g by h = %g (inputs or parameters too "
                                   "extreme)", GLUE_VARIABLE_NAMES[bad_vr], bad_value, t, h);
        }
    }
    inst->time = t + h;
    return status;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    BEGIN("fmi2GetStatus", MASK_Status);
    (void)s; (void)value;
    return fmu_usage_error(inst, "fmi2GetStatus: no asynchronous step is ever pending");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    BEGIN("fmi2GetRealStatus", MASK_Status);
    REQUIRE(value, "fmi2GetRealStatus", "value must not be NULL");
    if (s != fmi2LastSuccessfulTime) {
        return fmu_usage_error(inst, "fmi2GetRealStatus: only fmi2LastSuccessfulTime is "
                               "available");
    }
    *value = inst->time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    BEGIN("fmi2GetIntegerStatus", MASK_Status);
    (void)s; (void)value;
    return fmu_usage_error(inst, "fmi2GetIntegerStatus: no integer status is available");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    BEGIN("fmi2GetBooleanStatus", MASK_Status);
    REQUIRE(value, "fmi2GetBooleanStatus", "value must not be NULL");
    if (s != fmi2Terminated) {
        return fmu_usage_error(inst, "fmi2GetBooleanStatus: only fmi2Terminated is available");
    }
    *value = fmi2False; /* the models never ask to end the simulation */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    BEGIN("fmi2GetStringStatus", MASK_Status);
    (void)s; (void)value;
    return fmu_usage_error(inst, "fmi2GetStringStatus: no string status is available");
}
