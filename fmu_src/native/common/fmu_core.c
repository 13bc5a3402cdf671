/*
 * fmu_core.c - the FMI-version-independent glue of the native FMUs (see
 * fmu_core.h): written once, mapped onto FMI 2.0 by fmi2_glue.c and onto
 * FMI 3.0 by fmi3_glue.c.
 *
 * Every call is checked, in this order: the instance pointer, that it is called
 * in a state the standard allows (the glue's masks), and its pointer/array
 * arguments.  Most entries check the first two themselves (fmu_check_call); for
 * fmu_set_start_time, fmu_exit_initialization and fmu_do_step the glue's BEGIN
 * does.  A refused call logs why through the master's logger and returns
 * fmi2Error without changing the instance; an invalid value met by the model
 * puts the instance into the error state.
 *
 * No global mutable state: any number of instances may coexist.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmu_core.h"

const char *const FMU_LOG_CATEGORY_NAMES[3] = {"logStatusError", "logStatusWarning",
                                               "logCalls"};
#define N_LOG_CATEGORIES (sizeof FMU_LOG_CATEGORY_NAMES / sizeof FMU_LOG_CATEGORY_NAMES[0])

/* Relative tolerance when checking the communication point against the time
 * the FMU has reached (round-off of a master summing step sizes). */
#define TIME_TOLERANCE 1e-9

/* Byte image of an FMU state; a serialised state is exactly this struct. */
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

static const int IS_INPUT[N_VARIABLES] = VARIABLE_IS_INPUT_INIT;
static const int IS_PARAMETER[N_VARIABLES] = VARIABLE_IS_PARAMETER_INIT;
/* A model's config.h may name Real outputs the probe after each step skips: finite by
 * construction, or checked by the model's own model_do_step (see non_finite_real); the
 * default skips none. */
#ifndef PROBE_SKIP_INIT
#define PROBE_SKIP_INIT {0}
#endif
static const char PROBE_SKIP[N_VARIABLES] = PROBE_SKIP_INIT;

/* Which Reals the finiteness probe reads: the parameters, the other non-inputs, or both. */
enum { PROBE_PARAMETERS = 1, PROBE_OTHERS = 2, PROBE_ALL = 3 };
static int non_finite_real(FmuInstance *inst, int which, fmi2ValueReference *bad_vr,
                           double *bad_value);
static const char *const VARIABLE_NAMES[N_VARIABLES] = VARIABLE_NAMES_INIT;
#ifndef MODEL_ARRAYS
/* FMI 3: values per value reference (1 scalar, n an array, 0 an array's further element);
 * a model with FMI 3 arrays says it itself (model_elements). */
static const unsigned short FMI3_SIZE[N_VARIABLES] = VARIABLE_FMI3_SIZE_INIT;
#endif

/* --- logging ------------------------------------------------------------- */

static const char *phase_name(FmuPhase phase) {
    switch (phase) {
        case FmuStartAndEnd: return "start/end";
        case FmuInstantiated: return "instantiated";
        case FmuInitializationMode: return "initialization mode";
        case FmuStepComplete: return fmu_glue.step_phase_name;
        case FmuStepFailed: return "step failed";
        case FmuStepCanceled: return "step canceled";
        case FmuTerminated: return "terminated";
        case FmuError: return "error";
        case FmuEventMode: return "event mode";
        case FmuContinuousTimeMode: return "continuous-time mode";
        case FmuConfigurationMode: return "configuration mode";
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
    fmu_glue.emit(inst, status, FMU_LOG_CATEGORY_NAMES[index], message);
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

/* --- checks offered to the models ---------------------------------------- */

fmi2Status fmu_check_parameter_settable(const FmuInstance *inst, const char *name) {
    if (inst->phase & (FmuInstantiated | FmuInitializationMode)) return fmi2OK;
    return fmu_usage_error(inst, "fixed parameter %s cannot be set in state '%s' (only "
                           "before %s)", name, phase_name(inst->phase),
                           fmu_glue.exit_initialization);
}

fmi2Status fmu_check_finite(FmuInstance *inst, const char *name, double value) {
    if (isfinite(value)) return fmi2OK;
    return fmu_model_error(inst, "%s = %g at t = %.10g is not finite", name, value, inst->time);
}

fmi2Status fmu_set_nonnegative(const FmuInstance *inst, const char *name, double *slot,
                              double value) {
    if (!(isfinite(value) && value >= 0.0)) {
        return fmu_usage_error(inst, "%s = %g must be finite and >= 0 (not set, it stays %g)",
                               name, value, *slot);
    }
    *slot = value;
    return fmi2OK;
}

fmi2Status fmu_substep_refusal(FmuInstance *inst, double t, double h, double max_step,
                               double limit) {
    return fmu_model_error(inst, "step h = %g at t = %.10g needs %g RK4 sub-steps of "
                           "max_step = %g: too many (max_step must be > 0, at most %g "
                           "sub-steps)", h, t, ceil(h / max_step), max_step, limit);
}

fmi2Status fmu_set_parameter(FmuInstance *inst, const char *name, double *slot, double value,
                             int nonnegative) {
    if (fmu_check_parameter_settable(inst, name) != fmi2OK) return fmi2Error;
    if (nonnegative) return fmu_set_nonnegative(inst, name, slot, value);
    if (fmu_check_finite(inst, name, value) != fmi2OK) return fmi2Error;
    *slot = value;
    return fmi2OK;
}

static const FmuBoolean *find_boolean(const FmuBoolean *booleans, size_t n,
                                      fmi2ValueReference vr) {
    size_t i;
    for (i = 0; i < n; i++) {
        if (booleans[i].vr == vr) return &booleans[i];
    }
    return NULL;
}

fmi2Status fmu_get_boolean(FmuInstance *inst, const FmuBoolean *booleans, size_t n,
                           fmi2ValueReference vr, fmi2Boolean *value) {
    const FmuBoolean *b = find_boolean(booleans, n, vr);
    if (!b) {
        return fmu_usage_error(inst, "fmi2GetBoolean: no Boolean variable with value "
                               "reference %u", vr);
    }
    *value = *(const int *)((const char *)&inst->data + b->offset) ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmu_set_boolean(FmuInstance *inst, const FmuBoolean *booleans, size_t n,
                           fmi2ValueReference vr, fmi2Boolean value) {
    const FmuBoolean *b = find_boolean(booleans, n, vr);
    if (!b) {
        return fmu_usage_error(inst, "fmi2SetBoolean: no Boolean variable with value "
                               "reference %u", vr);
    }
    if (fmu_check_parameter_settable(inst, b->name) != fmi2OK) return fmi2Error;
    *(int *)((char *)&inst->data + b->offset) = value ? 1 : 0;
    return fmi2OK;
}

/* --- calling sequence and instance --------------------------------------- */

fmi2Status fmu_check_call(const FmuInstance *inst, unsigned mask, const char *function) {
    if (!inst) return fmi2Error; /* nothing to log through */
    if (!(inst->phase & mask)) {
        return fmu_usage_error(inst, "%s must not be called in state '%s'", function,
                               phase_name(inst->phase));
    }
    fmu_log(inst, fmi2OK, FmuLogCalls, "%s", function);
    return fmi2OK;
}

void fmu_reset(FmuInstance *inst) {
    memset(&inst->data, 0, sizeof inst->data);
    model_set_start_values(&inst->data);
    inst->phase = FmuInstantiated;
    inst->start_time = 0.0;
    inst->time = 0.0;
    inst->discarded = 0;
}

fmi2Status fmu_reset_call(FmuInstance *inst, const char *function) {
    if (fmu_check_call(inst, fmu_glue.any_instantiated, function) != fmi2OK) return fmi2Error;
    fmu_reset(inst);
    return fmi2OK;
}

fmi2Status fmu_terminate(FmuInstance *inst, const char *function, unsigned mask) {
    if (fmu_check_call(inst, mask, function) != fmi2OK) return fmi2Error;
    inst->phase = FmuTerminated;
    return fmi2OK;
}

FmuInstance *fmu_instantiate(const FmuInstance *probe, const char *function, const char *name,
                             const char *refusal, const char *token_name, const char *token,
                             int logging_on) {
    FmuInstance *inst;
    size_t n;
    if (!name || !*name) {
        fmu_usage_error(probe, "%s: instanceName must be a non-empty string", function);
        return NULL;
    }
    if (refusal) {
        fmu_usage_error(probe, "%s: %s %s", function, MODEL_IDENTIFIER_STRING, refusal);
        return NULL;
    }
    if (!token || strcmp(token, MODEL_GUID) != 0) {
        fmu_usage_error(probe, "%s: %s %s does not match %s of %s", function, token_name,
                        token ? token : "(null)", MODEL_GUID, MODEL_IDENTIFIER_STRING);
        return NULL;
    }
    inst = (FmuInstance *)probe->allocate_memory(1, sizeof *inst);
    if (!inst) {
        fmu_usage_error(probe, "%s: out of memory", function);
        return NULL;
    }
    memset(inst, 0, sizeof *inst);
    inst->environment = probe->environment;
    inst->logger = probe->logger;
    inst->allocate_memory = probe->allocate_memory;
    inst->free_memory = probe->free_memory;
    inst->log_categories = logging_on ? (FmuLogStatusError | FmuLogStatusWarning)
                                      : FmuLogStatusError;
    n = strlen(name) + 1;
    inst->instance_name = (char *)inst->allocate_memory(n, 1);
    if (!inst->instance_name) {
        fmu_usage_error(probe, "%s: out of memory", function);
        probe->free_memory(inst);
        return NULL;
    }
    memcpy(inst->instance_name, name, n);
    fmu_reset(inst);
    return inst;
}

void fmu_free_instance(FmuInstance *inst, const char *function) {
    if (!inst || fmu_check_call(inst, fmu_glue.any_instantiated, function) != fmi2OK) return;
    inst->phase = FmuStartAndEnd; /* a dangling use would now fail the state check */
    inst->free_memory(inst->instance_name);
    inst->free_memory(inst);
}

fmi2Status fmu_set_debug_logging(FmuInstance *inst, const char *function, int logging_on,
                                 size_t n_categories, const char *const categories[]) {
    size_t i;
    unsigned j, selected = 0;
    if (fmu_check_call(inst, fmu_glue.any_instantiated, function) != fmi2OK) return fmi2Error;
    if (n_categories == 0) {
        selected = FmuLogStatusError | FmuLogStatusWarning | FmuLogCalls;
    } else {
        FMU_REQUIRE(inst, categories, function, "categories must not be NULL");
        for (i = 0; i < n_categories; i++) {
            for (j = 0; j < N_LOG_CATEGORIES; j++) {
                if (categories[i] && strcmp(categories[i], FMU_LOG_CATEGORY_NAMES[j]) == 0)
                    break;
            }
            if (j == N_LOG_CATEGORIES) {
                return fmu_usage_error(inst, "%s: unknown log category %s", function,
                                       categories[i] ? categories[i] : "(null)");
            }
            selected |= 1u << j;
        }
    }
    if (logging_on) inst->log_categories |= selected;
    else inst->log_categories &= ~selected;
    inst->log_categories |= FmuLogStatusError; /* errors are always reported */
    return fmi2OK;
}

fmi2Status fmu_set_start_time(FmuInstance *inst, const char *function, double start_time,
                              int stop_time_defined, double stop_time) {
    FMU_REQUIRE(inst, isfinite(start_time), function, "startTime must be finite");
    if (stop_time_defined && !(stop_time >= start_time)) {
        return fmu_usage_error(inst, "%s: stopTime %g < startTime %g", function, stop_time,
                               start_time);
    }
    inst->start_time = start_time;
    inst->time = start_time;
    return fmi2OK;
}

fmi2Status fmu_exit_initialization(FmuInstance *inst) {
    fmi2ValueReference bad_vr;
    double bad_value;
    fmi2Status status = model_exit_initialization_mode(inst);
    if (status == fmi2Error || status == fmi2Fatal) {
        inst->phase = FmuError;
        return status;
    }
    /* a parameter can only be non-finite here from a corrupt restored state */
    if (non_finite_real(inst, PROBE_PARAMETERS, &bad_vr, &bad_value)) {
        return fmu_model_error(inst, "%s: parameter %s = %g is not finite",
                               fmu_glue.exit_initialization, VARIABLE_NAMES[bad_vr], bad_value);
    }
    inst->phase = inst->model_exchange ? FmuEventMode : FmuStepComplete;
    return status;
}

/* --- get / set by value reference ---------------------------------------- */

/* fmu_variables under FMI 3: a value reference names the values of its variable, each
 * handed to the model as a scalar of its own value reference.  A model with FMI 3 arrays
 * (MODEL_ARRAYS, fmu.h) says how many at its structural parameters (model_elements), and
 * element k of vr is vr + k * FMU_ELEMENT_STRIDE; for the others an array's elements are
 * the scalars of the value references after it (FMI3_SIZE), and one outside the model
 * (the glue's "time") names one value. */
#ifdef MODEL_ARRAYS
#define VALUES_OF(inst, v) model_elements((inst), (v))
#define ELEMENT_OF(v, j) ((v) + (fmi2ValueReference)(j) * FMU_ELEMENT_STRIDE)
#else
#define VALUES_OF(inst, v) ((v) < (fmi2ValueReference)N_VARIABLES ? FMI3_SIZE[(v)] : 1)
#define ELEMENT_OF(v, j) ((v) + (fmi2ValueReference)(j))
#endif
static fmi2Status array_variables(FmuInstance *inst, const char *function,
                                  const fmi2ValueReference vr[], size_t nvr, void *values,
                                  size_t n_values, FmuElement element) {
    size_t i, j, need = 0, at = 0;
    for (i = 0; i < nvr; i++) {
        size_t size = VALUES_OF(inst, vr[i]);
        if (size == 0) {
            return fmu_usage_error(inst, "%s: value reference %u (%s) is an element of an "
                                   "array, not a variable of FMI 3; use the array's value "
                                   "reference", function, vr[i], VARIABLE_NAMES[vr[i]]);
        }
        need += size;
    }
    if (n_values != need) {
        return fmu_usage_error(inst, "%s: nValues = %lu, the %lu value references hold %lu "
                               "values", function, (unsigned long)n_values,
                               (unsigned long)nvr, (unsigned long)need);
    }
    if (!element) {
        return fmu_usage_error(inst, "%s: %s has no variable of this type (value reference "
                               "%u)", function, MODEL_IDENTIFIER_STRING, vr[0]);
    }
    /* all or nothing, as the scalar path below: a refused value restores the instance */
    {
        const ModelData before = inst->data;
        for (i = 0; i < nvr; i++) {
            size_t size = VALUES_OF(inst, vr[i]);
            for (j = 0; j < size; j++) {
                if (element(inst, ELEMENT_OF(vr[i], j), values, at++) != fmi2OK) {
                    inst->data = before;
                    return fmi2Error;
                }
            }
        }
    }
    return fmi2OK;
}

fmi2Status fmu_variables(FmuInstance *inst, const char *function, unsigned mask,
                         const fmi2ValueReference vr[], size_t nvr, void *values,
                         size_t n_values, FmuElement element) {
    size_t i;
    if (fmu_check_call(inst, mask, function) != fmi2OK) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    FMU_REQUIRE(inst, vr, function, "value references must not be NULL");
    FMU_REQUIRE(inst, values, function, "values must not be NULL");
    if (fmu_glue.arrays) return array_variables(inst, function, vr, nvr, values, n_values,
                                                element);
    if (n_values != nvr) {
        return fmu_usage_error(inst, "%s: nValues = %lu, expected %lu (scalar variables only)",
                               function, (unsigned long)n_values, (unsigned long)nvr);
    }
    if (!element) {
        return fmu_usage_error(inst, "%s: %s has no variable of this type (value reference "
                               "%u)", function, MODEL_IDENTIFIER_STRING, vr[0]);
    }
    /* All or nothing: a set with one refused value leaves the instance as it was
     * (ModelData is plain values, so a copy restores it); a get changes nothing.
     * A derivative at a state outside the model's domain is discarded, not an error. */
    {
        const ModelData before = inst->data;
        for (i = 0; i < nvr; i++) {
            fmi2Status status = element(inst, vr[i], values, i);
            if (status != fmi2OK) {
                inst->data = before;
                return status == fmi2Discard ? fmi2Discard : fmi2Error;
            }
        }
    }
    return fmi2OK;
}

/* 1 if some Real variable of the kinds in which (PROBE_*) is not finite, with its value
 * reference and value in *bad_vr, *bad_value.  Inputs are never probed (an input holds
 * what the master set; the model refuses a step on a bad one itself), nor, after a step
 * (PROBE_OTHERS alone), the outputs a model names in PROBE_SKIP_INIT: finite by
 * construction, or checked by its model_do_step, which refuses the step otherwise.  A
 * restored state (PROBE_ALL) is probed for them too, since its bytes may be any.
 * Every other value reference is read quietly (one that is not a Real is no error here).
 *
 * The parameters are finite whenever the FMU steps: a set checks them, the start values
 * are finite, and a state restored in step mode (PROBE_ALL) or in initialisation (checked
 * at its end, fmu_exit_initialization) is probed; a step never writes them.  So the probe
 * after each step reads only the others, with the same verdict as reading them all. */
static int non_finite_real(FmuInstance *inst, int which, fmi2ValueReference *bad_vr,
                           double *bad_value) {
    const FmuPhase phase = inst->phase;
    fmi2ValueReference vr;
    double value;
    int found = 0;
    inst->quiet = 1;
    for (vr = 0; vr < (fmi2ValueReference)N_VARIABLES && !found; vr++) {
        if (IS_INPUT[vr] || (which == PROBE_OTHERS && PROBE_SKIP[vr])) continue;
        if (!(which & (IS_PARAMETER[vr] ? PROBE_PARAMETERS : PROBE_OTHERS))) continue;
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

/* --- FMU state ----------------------------------------------------------- */

static void take_snapshot(const FmuInstance *inst, FmuSnapshot *snap) {
    memset(snap, 0, sizeof *snap); /* no stray padding bytes in a serialised state */
    snap->magic = fmu_glue.snapshot_magic;
    snap->size = (unsigned)sizeof *snap;
    strncpy(snap->identifier, MODEL_IDENTIFIER_STRING, sizeof snap->identifier - 1);
    strncpy(snap->guid, MODEL_GUID, sizeof snap->guid - 1);
    snap->phase = inst->phase;
    snap->start_time = inst->start_time;
    snap->time = inst->time;
    snap->data = inst->data;
}

/* fmi2OK if snap is a state of this model (checked on every use, since a
 * master may hand over a pointer or bytes from another FMU). */
static fmi2Status check_snapshot(const FmuInstance *inst, const FmuSnapshot *snap,
                                 const char *function) {
    if (snap->magic != fmu_glue.snapshot_magic || snap->size != sizeof *snap
        || strncmp(snap->identifier, MODEL_IDENTIFIER_STRING, sizeof snap->identifier) != 0
        || strncmp(snap->guid, MODEL_GUID, sizeof snap->guid) != 0) {
        return fmu_usage_error(inst, "%s: not a state of this %s FMU", function,
                               MODEL_IDENTIFIER_STRING);
    }
    /* exactly one phase bit, and one of an instantiated FMU */
    if (!(snap->phase & fmu_glue.any_instantiated) || (snap->phase & (snap->phase - 1)) != 0
        || !isfinite(snap->time) || !isfinite(snap->start_time)
        || snap->time < snap->start_time) {
        return fmu_usage_error(inst, "%s: corrupt state (phase %d)", function, (int)snap->phase);
    }
    return fmi2OK;
}

/* The state in *state after checking it, or a fresh one when *state is NULL. */
static FmuSnapshot *reuse_or_allocate(FmuInstance *inst, void **state, const char *function) {
    FmuSnapshot *snap = (FmuSnapshot *)*state;
    if (snap) return check_snapshot(inst, snap, function) == fmi2OK ? snap : NULL;
    snap = (FmuSnapshot *)inst->allocate_memory(1, sizeof *snap);
    if (!snap) fmu_usage_error(inst, "%s: out of memory", function);
    return snap;
}

fmi2Status fmu_get_state(FmuInstance *inst, const char *function, void **state) {
    FmuSnapshot *snap;
    if (fmu_check_call(inst, fmu_glue.any_instantiated, function) != fmi2OK) return fmi2Error;
    FMU_REQUIRE(inst, state, function, "FMUstate must not be NULL");
    snap = reuse_or_allocate(inst, state, function);
    if (!snap) return fmi2Error;
    take_snapshot(inst, snap);
    *state = snap;
    return fmi2OK;
}

fmi2Status fmu_set_state(FmuInstance *inst, const char *function, const void *state) {
    const FmuSnapshot *snap = (const FmuSnapshot *)state;
    FmuPhase old_phase;
    double old_start, old_time;
    ModelData old_data;
    fmi2ValueReference bad_vr;
    double bad_value;
    if (fmu_check_call(inst, fmu_glue.any_instantiated, function) != fmi2OK) return fmi2Error;
    FMU_REQUIRE(inst, snap, function, "FMUstate must not be NULL");
    if (check_snapshot(inst, snap, function) != fmi2OK) return fmi2Error;
    if (snap->phase & (inst->model_exchange ? FMU_CS_PHASES : FMU_ME_PHASES)) {
        return fmu_usage_error(inst, "%s: a state in phase '%s' belongs to a %s instance, "
                               "this one is for %s", function, phase_name(snap->phase),
                               inst->model_exchange ? "co-simulation" : "Model Exchange",
                               inst->model_exchange ? "Model Exchange" : "co-simulation");
    }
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
    if ((inst->phase & FMU_RUNNING)
        && non_finite_real(inst, PROBE_ALL, &bad_vr, &bad_value)) {
        inst->phase = old_phase;
        inst->start_time = old_start;
        inst->time = old_time;
        inst->data = old_data;
        return fmu_usage_error(inst, "%s: corrupt state (%s = %g)", function,
                               VARIABLE_NAMES[bad_vr], bad_value);
    }
    /* the probe reads outputs through the model's getters, which may mark data (the
     * controller's once-only start-time warning): the state restored is the snapshot's */
    inst->data = snap->data;
    inst->discarded = 0;
    return fmi2OK;
}

fmi2Status fmu_free_state(FmuInstance *inst, const char *function, void **state) {
    if (fmu_check_call(inst, fmu_glue.any_instantiated, function) != fmi2OK) return fmi2Error;
    FMU_REQUIRE(inst, state, function, "FMUstate must not be NULL");
    if (*state) {
        if (check_snapshot(inst, (const FmuSnapshot *)*state, function) != fmi2OK)
            return fmi2Error;
        inst->free_memory(*state);
        *state = NULL;
    }
    return fmi2OK;
}

fmi2Status fmu_state_size(FmuInstance *inst, const char *function, const void *state,
                          size_t *size) {
    if (fmu_check_call(inst, fmu_glue.any_instantiated, function) != fmi2OK) return fmi2Error;
    FMU_REQUIRE(inst, state, function, "FMUstate must not be NULL");
    FMU_REQUIRE(inst, size, function, "size must not be NULL");
    if (check_snapshot(inst, (const FmuSnapshot *)state, function) != fmi2OK) return fmi2Error;
    *size = sizeof(FmuSnapshot);
    return fmi2OK;
}

fmi2Status fmu_serialize_state(FmuInstance *inst, const char *function, const void *state,
                               unsigned char *bytes, size_t size) {
    if (fmu_check_call(inst, fmu_glue.any_instantiated, function) != fmi2OK) return fmi2Error;
    FMU_REQUIRE(inst, state, function, "FMUstate must not be NULL");
    FMU_REQUIRE(inst, bytes, function, "serializedState must not be NULL");
    if (check_snapshot(inst, (const FmuSnapshot *)state, function) != fmi2OK) return fmi2Error;
    if (size < sizeof(FmuSnapshot)) {
        return fmu_usage_error(inst, "%s: buffer of %lu bytes, need %lu", function,
                               (unsigned long)size, (unsigned long)sizeof(FmuSnapshot));
    }
    memcpy(bytes, state, sizeof(FmuSnapshot));
    return fmi2OK;
}

fmi2Status fmu_deserialize_state(FmuInstance *inst, const char *function,
                                 const unsigned char *bytes, size_t size, void **state) {
    FmuSnapshot copy, *snap;
    if (fmu_check_call(inst, fmu_glue.any_instantiated, function) != fmi2OK) return fmi2Error;
    FMU_REQUIRE(inst, bytes, function, "serializedState must not be NULL");
    FMU_REQUIRE(inst, state, function, "FMUstate must not be NULL");
    if (size != sizeof(FmuSnapshot)) {
        return fmu_usage_error(inst, "%s: %lu bytes given, a %s state has %lu", function,
                               (unsigned long)size, MODEL_IDENTIFIER_STRING,
                               (unsigned long)sizeof(FmuSnapshot));
    }
    memcpy(&copy, bytes, sizeof copy); /* the bytes may be unaligned */
    if (check_snapshot(inst, &copy, function) != fmi2OK) return fmi2Error;
    snap = reuse_or_allocate(inst, state, function);
    if (!snap) return fmi2Error;
    *snap = copy;
    *state = snap;
    return fmi2OK;
}

/* --- co-simulation step -------------------------------------------------- */

/* A discarded step (fmi2Discard from model_do_step: the controller's degenerate state)
 * leaves the instance exactly as it was before the call: the time stays t, so the last
 * successful time (fmi2GetRealStatus, fmi3DoStep's lastSuccessfulTime) is the step's
 * start, and the data are put back from a copy taken before the step, whatever the
 * model wrote.  The phase stays step mode: a master may set inputs and step again from
 * t with no state restore, and that step is bit-identical to one taken there in the
 * first place (tests/test_fmi_discard.py); restoring a state taken at t gives the same
 * instance.  The controller's refusal depends on the state at t, not on h, so a retry
 * with the same inputs is discarded again: the FMU asks to end the simulation
 * (discarded, answered as fmi2Terminated and terminateSimulation) until a step
 * completes, a state is restored or the instance is reset. */
fmi2Status fmu_do_step(FmuInstance *inst, const char *function, double t, double h) {
    double scale;
    fmi2Status status;
    fmi2ValueReference bad_vr;
    double bad_value;
    ModelData before;
    if (!isfinite(t) || !isfinite(h) || !(h > 0.0)) {
        return fmu_usage_error(inst, "%s: need a finite time and a step size > 0, got "
                               "t = %g, h = %g", function, t, h);
    }
    scale = fabs(t) > 1.0 ? fabs(t) : 1.0;
    if (fabs(t - inst->time) > TIME_TOLERANCE * scale) {
        return fmu_usage_error(inst, "%s: currentCommunicationPoint %.17g differs from "
                               "the FMU time %.17g", function, t, inst->time);
    }
    before = inst->data;
    status = model_do_step(inst, inst->time, h);
    if (status == fmi2Error || status == fmi2Fatal) {
        inst->phase = FmuError;
        return status;
    }
    if (status == fmi2Discard) {
        inst->data = before;
        inst->discarded = 1;
        return status;
    }
    /* every quantity that comes out after fmi2OK is finite, or the step is an error */
    if (non_finite_real(inst, PROBE_OTHERS, &bad_vr, &bad_value)) {
        return fmu_model_error(inst, "%s: %s = %g is not finite after the step from "
                               "t = %.10g by h = %g (inputs or parameters too extreme)",
                               function, VARIABLE_NAMES[bad_vr], bad_value, t, h);
    }
    inst->time = t + h;
    inst->discarded = 0;
    return status;
}

/* --- Model Exchange ------------------------------------------------------ */

#if N_STATES > 0
static const fmi2ValueReference STATE_VR[N_STATES] = STATE_VR_INIT;
#define N_SLOTS N_STATES
#else /* co-simulation only: no Model Exchange instance exists, so none of these is reached */
#define N_SLOTS 1
static const fmi2ValueReference STATE_VR[1] = {0};
static double *model_state(ModelData *data, int k) {
    (void)k;
    return (double *)(void *)data;
}
static fmi2Status model_derivatives(FmuInstance *inst, double dx[1]) {
    (void)inst;
    dx[0] = 0.0;
    return fmi2OK;
}
#endif

/* fmi2OK if inst is a Model Exchange instance and n (the caller's array length) is
 * expected (with its array non-NULL when n > 0), else a usage error. */
static fmi2Status me_arguments(const FmuInstance *inst, const char *function, const void *array,
                               size_t n, size_t expected) {
    if (!inst->model_exchange) {
        return fmu_usage_error(inst, "%s: the instance is for co-simulation, not Model "
                               "Exchange", function);
    }
    if (n != expected) {
        return fmu_usage_error(inst, "%s: %lu elements given, %s has %lu", function,
                               (unsigned long)n, MODEL_IDENTIFIER_STRING,
                               (unsigned long)expected);
    }
    FMU_REQUIRE(inst, array || n == 0, function, "the array must not be NULL");
    return fmi2OK;
}

fmi2Status fmu_set_time(FmuInstance *inst, const char *function, double time) {
    if (me_arguments(inst, function, &time, 0, 0) != fmi2OK) return fmi2Error;
    if (!isfinite(time)) return fmu_usage_error(inst, "%s: time %g is not finite", function, time);
    inst->time = time;
    return fmi2OK;
}

fmi2Status fmu_set_continuous_states(FmuInstance *inst, const char *function, const double x[],
                                     size_t nx) {
    size_t k;
    if (me_arguments(inst, function, x, nx, N_STATES) != fmi2OK) return fmi2Error;
    for (k = 0; k < nx; k++) {
        if (!isfinite(x[k])) {
            return fmu_usage_error(inst, "%s: state %lu (%s) = %g at t = %.10g is not finite "
                                   "(nothing set)", function, (unsigned long)k,
                                   VARIABLE_NAMES[STATE_VR[k]], x[k], inst->time);
        }
    }
    for (k = 0; k < nx; k++) *model_state(&inst->data, (int)k) = x[k];
    return fmi2OK;
}

fmi2Status fmu_get_continuous_states(FmuInstance *inst, const char *function, double x[],
                                     size_t nx) {
    size_t k;
    if (me_arguments(inst, function, x, nx, N_STATES) != fmi2OK) return fmi2Error;
    for (k = 0; k < nx; k++) x[k] = *model_state(&inst->data, (int)k);
    return fmi2OK;
}

fmi2Status fmu_get_derivatives(FmuInstance *inst, const char *function, double dx[],
                               size_t nx) {
    double d[N_SLOTS];
    size_t k;
    fmi2Status status;
    if (me_arguments(inst, function, dx, nx, N_STATES) != fmi2OK) return fmi2Error;
    if (nx == 0) return fmi2OK;
    status = model_derivatives(inst, d);
    if (status != fmi2OK) return status;
    for (k = 0; k < nx; k++) {
        if (!isfinite(d[k])) {
            fmu_log(inst, fmi2Discard, FmuLogStatusWarning, "%s: der(%s) = %g at t = %.10g is "
                    "not finite (the state is too extreme)", function,
                    VARIABLE_NAMES[STATE_VR[k]], d[k], inst->time);
            return fmi2Discard;
        }
    }
    for (k = 0; k < nx; k++) dx[k] = d[k];
    return fmi2OK;
}

fmi2Status fmu_get_nominals(FmuInstance *inst, const char *function, double x[], size_t nx) {
    size_t k;
    if (me_arguments(inst, function, x, nx, N_STATES) != fmi2OK) return fmi2Error;
    for (k = 0; k < nx; k++) x[k] = 1.0;
    return fmi2OK;
}

fmi2Status fmu_get_event_indicators(FmuInstance *inst, const char *function, size_t nz) {
    return me_arguments(inst, function, NULL, nz, 0);
}

fmi2Status fmu_get_real(FmuInstance *inst, fmi2ValueReference vr, double *value) {
#if N_STATES > 0
    double d[N_STATES];
    fmi2Status status;
    if (vr >= DERIVATIVE_VR0 && vr < DERIVATIVE_VR0 + N_STATES) {
        status = model_derivatives(inst, d);
        if (status != fmi2OK) return status;
        *value = d[vr - DERIVATIVE_VR0];
        return fmi2OK;
    }
#endif
    return model_get_real(inst, vr, value);
}
