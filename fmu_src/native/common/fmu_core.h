/*
 * fmu_core.h - the FMI-version-independent part of the native FMUs' glue.
 *
 * One core, two thin glues: fmu_core.c holds everything that does not depend
 * on the FMI version (the instance lifecycle, the calling-sequence state
 * machine, logging, get/set by value reference, FMU states and their
 * serialisation, the communication step with its after-step checks), and
 * fmi2_glue.c / fmi3_glue.c only map their version's API onto it, the split
 * the Modelica Reference-FMUs make between cosimulation.c and
 * fmi2Functions.c / fmi3Functions.c.  A model (model.c) sees only fmu.h.
 *
 * Each glue defines the one FmuGlue object below, which tells the core the
 * few things that differ between the versions: how a message reaches the
 * master's logger, the names it logs, the phases of a live instance and the
 * tag of its FMU states.  The core's calls answer with an fmi2Status; the FMI 3
 * glue casts it (fmi3Status has the same values in the same order).
 */
#ifndef VSA_FMU_CORE_H
#define VSA_FMU_CORE_H

#include "fmu.h"

/* What one FMI version's glue tells the core (defined once, in the glue). */
typedef struct {
    /* Deliver a finished message to the master's logger of inst. */
    void (*emit)(const FmuInstance *inst, fmi2Status status, const char *category,
                 const char *message);
    const char *exit_initialization; /* name of the call ending initialisation */
    const char *step_phase_name;     /* how the version names FmuStepComplete */
    unsigned any_instantiated;       /* FmuPhase mask of a live instance */
    unsigned snapshot_magic;         /* tag of this version's FMU states */
    int arrays;                      /* 1: a value reference may name an array (FMI 3) */
} FmuGlue;

FMU_INTERNAL extern const FmuGlue fmu_glue;

/* Log categories in the order of every modelDescription.xml. */
FMU_INTERNAL extern const char *const FMU_LOG_CATEGORY_NAMES[3];

/* fmi2OK if inst is a live instance in one of the phases of mask (logging the
 * call under "logCalls"), else fmi2Error (logged when there is an instance). */
FMU_INTERNAL fmi2Status fmu_check_call(const FmuInstance *inst, unsigned mask,
                                       const char *function);

/* A new instance from the callbacks and logger in probe (its instance_name is
 * only used to log), or NULL after logging why: name must be non-empty,
 * refusal (a version-specific reason, or NULL) absent and token equal to the
 * model's GUID (token_name: how the version calls it). */
FMU_INTERNAL FmuInstance *fmu_instantiate(const FmuInstance *probe, const char *function,
                                          const char *name, const char *refusal,
                                          const char *token_name, const char *token,
                                          int logging_on);
FMU_INTERNAL void fmu_free_instance(FmuInstance *inst, const char *function);
FMU_INTERNAL void fmu_reset(FmuInstance *inst);
/* The Reset and Terminate calls (Terminate allowed in the phases of mask). */
FMU_INTERNAL fmi2Status fmu_reset_call(FmuInstance *inst, const char *function);
FMU_INTERNAL fmi2Status fmu_terminate(FmuInstance *inst, const char *function, unsigned mask);
FMU_INTERNAL fmi2Status fmu_set_debug_logging(FmuInstance *inst, const char *function,
                                              int logging_on, size_t n_categories,
                                              const char *const categories[]);
/* Record the experiment's start time (stop time checked, tolerance unused). */
FMU_INTERNAL fmi2Status fmu_set_start_time(FmuInstance *inst, const char *function,
                                           double start_time, int stop_time_defined,
                                           double stop_time);
FMU_INTERNAL fmi2Status fmu_exit_initialization(FmuInstance *inst);

/* Get or set one element values[i] of a typed array (a glue's per-type adapter). */
typedef fmi2Status (*FmuElement)(FmuInstance *inst, fmi2ValueReference vr, void *values,
                                 size_t i);
/* One get/set call: the phase check (mask), the array checks (n_values must equal
 * nvr, or under a glue with arrays the sum of the variables' sizes, VARIABLE_FMI3_SIZE_INIT),
 * then element for every value reference in order (an array's elements are the scalars of
 * the following value references); element NULL means the model has no variable of this
 * type, so any non-empty call is a usage error. */
FMU_INTERNAL fmi2Status fmu_variables(FmuInstance *inst, const char *function, unsigned mask,
                                      const fmi2ValueReference vr[], size_t nvr, void *values,
                                      size_t n_values, FmuElement element);

/* FMU states (snapshots of the instance), checked on every use. */
FMU_INTERNAL fmi2Status fmu_get_state(FmuInstance *inst, const char *function, void **state);
FMU_INTERNAL fmi2Status fmu_set_state(FmuInstance *inst, const char *function,
                                      const void *state);
FMU_INTERNAL fmi2Status fmu_free_state(FmuInstance *inst, const char *function, void **state);
FMU_INTERNAL fmi2Status fmu_state_size(FmuInstance *inst, const char *function,
                                       const void *state, size_t *size);
FMU_INTERNAL fmi2Status fmu_serialize_state(FmuInstance *inst, const char *function,
                                            const void *state, unsigned char *bytes,
                                            size_t size);
FMU_INTERNAL fmi2Status fmu_deserialize_state(FmuInstance *inst, const char *function,
                                              const unsigned char *bytes, size_t size,
                                              void **state);

/* One communication step from t by h (phase already checked by the glue):
 * t must be the FMU time and h > 0; the model steps, and every Real that is
 * not an input must be finite after it, else the step is a model error.  A
 * step the model discards leaves the instance as it was at t (see fmu_core.c). */
FMU_INTERNAL fmi2Status fmu_do_step(FmuInstance *inst, const char *function, double t, double h);

/* --- Model Exchange ------------------------------------------------------
 * The calls of continuous-time mode, written once for both versions (the glue has checked
 * the phase).  Each refuses an instance instantiated for co-simulation and checks its
 * array arguments: the state arrays have N_STATES elements, the event indicators none. */

/* The time of the FMU: finite (messages and FMI 3's "time" variable; the models are
 * autonomous). */
FMU_INTERNAL fmi2Status fmu_set_time(FmuInstance *inst, const char *function, double time);
/* Set / get the continuous states (finite when set, else refused with nothing changed). */
FMU_INTERNAL fmi2Status fmu_set_continuous_states(FmuInstance *inst, const char *function,
                                                  const double x[], size_t nx);
FMU_INTERNAL fmi2Status fmu_get_continuous_states(FmuInstance *inst, const char *function,
                                                  double x[], size_t nx);
/* The states' derivatives (model_derivatives); non-finite ones are refused with
 * fmi2Discard, as a state outside the model's domain is. */
FMU_INTERNAL fmi2Status fmu_get_derivatives(FmuInstance *inst, const char *function,
                                            double dx[], size_t nx);
/* The states' nominal values: 1 each. */
FMU_INTERNAL fmi2Status fmu_get_nominals(FmuInstance *inst, const char *function, double x[],
                                         size_t nx);
/* The models have no event indicators: nz must be 0. */
FMU_INTERNAL fmi2Status fmu_get_event_indicators(FmuInstance *inst, const char *function,
                                                 size_t nz);
/* One Real by value reference for a get call: a derivative der(<state>) (value references
 * DERIVATIVE_VR0 ...) from model_derivatives, any other from model_get_real. */
FMU_INTERNAL fmi2Status fmu_get_real(FmuInstance *inst, fmi2ValueReference vr, double *value);

/* A usage error "function: what" (the REQUIRE of the glues). */
#define FMU_REQUIRE(inst, condition, function, what)                              \
    do {                                                                          \
        if (!(condition)) return fmu_usage_error((inst), "%s: %s", (function), (what)); \
    } while (0)

#endif /* VSA_FMU_CORE_H */
