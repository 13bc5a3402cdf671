/*
 * fmu.h - the model API of the FMI layer shared by every native vsa-embody FMU
 * (co-simulation, and Model Exchange for the models whose contract has states).
 *
 * The FMI glue is written once: common/fmu_core.c owns the instance, the
 * calling-sequence state machine, argument checks, logging and FMU-state
 * handling, and fmi2_glue.c / fmi3_glue.c map the FMI 2.0 / 3.0 API onto it.
 * A model (the folder with config.h and model.c) only supplies the few model_*
 * functions declared at the end of this file: its start values,
 * the checks at the end of initialisation, one communication step,
 * get/set of its variables by value reference and, for Model Exchange, its
 * continuous states and their derivatives (the same equations the step
 * integrates).
 *
 * config.h of the model being compiled provides MODEL_IDENTIFIER_STRING,
 * MODEL_GUID and the ModelData struct (plain doubles and ints only, so that an
 * FMU state is a byte copy of it).
 */
#ifndef VSA_FMU_H
#define VSA_FMU_H

#include <stddef.h>

#include "fmi2Functions.h"
#include "config.h"

/* Number of continuous states of Model Exchange (contract.h defines it, with STATE_VR_INIT
 * and DERIVATIVE_VR0, for a contract with a [model_exchange] table): 0 = co-simulation only. */
#ifndef N_STATES
#define N_STATES 0
#endif

/* Internal helpers are hidden so that two FMUs loaded into one process never
 * resolve each other's symbols; only the fmi2* functions are exported. */
#if defined(__GNUC__) && !defined(_WIN32)
#define FMU_INTERNAL __attribute__((visibility("hidden")))
#else
#define FMU_INTERNAL
#endif

/* States of the FMI calling sequences (co-simulation: ... step complete ...; Model
 * Exchange: ... event mode, continuous-time mode ...), one bit each so that the set of
 * states in which a function may be called is a mask. */
typedef enum {
    FmuStartAndEnd        = 1 << 0,
    FmuInstantiated       = 1 << 1,
    FmuInitializationMode = 1 << 2,
    FmuStepComplete       = 1 << 3,
    FmuStepFailed         = 1 << 4,
    FmuStepCanceled       = 1 << 5,
    FmuTerminated         = 1 << 6,
    FmuError              = 1 << 7,
    FmuEventMode          = 1 << 8,
    FmuContinuousTimeMode = 1 << 9,
    FmuConfigurationMode  = 1 << 10  /* FMI 3: structural parameters settable */
} FmuPhase;

/* The phases a co-simulation instance never reaches, and those a Model Exchange one never
 * reaches. */
#define FMU_ME_PHASES (FmuEventMode | FmuContinuousTimeMode)
#define FMU_CS_PHASES (FmuStepComplete | FmuStepFailed | FmuStepCanceled)
/* The phases after initialisation in which the model's state is live. */
#define FMU_RUNNING (FmuStepComplete | FmuEventMode | FmuContinuousTimeMode)

/* Log categories declared in every modelDescription.xml (same order). */
typedef enum {
    FmuLogStatusError   = 1 << 0,  /* "logStatusError": errors, always on    */
    FmuLogStatusWarning = 1 << 1,  /* "logStatusWarning": warnings          */
    FmuLogCalls         = 1 << 2   /* "logCalls": every FMI call (debugging) */
} FmuLogCategory;

/* One FMU instance.  Everything an FMU state must restore is in the
 * (phase, start_time, time, data) part, see fmu_get_state in fmu_core.c.
 * discarded is 1 from a discarded step (fmi2Discard) until the next completed step,
 * restored state or reset: the FMU then asks to end the simulation (fmi2Terminated,
 * fmi3DoStep's terminateSimulation), see fmu_do_step. */
typedef struct {
    char *instance_name;
    fmi2ComponentEnvironment environment;
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocate_memory;
    fmi2CallbackFreeMemory free_memory;
    unsigned log_categories;   /* FmuLogCategory bits enabled by the master */
    int quiet;                 /* nonzero: the glue probes variables, log nothing */
    int model_exchange;        /* instantiated for Model Exchange (else co-simulation) */
    FmuPhase phase;
    double start_time;
    double time;
    ModelData data;
    int discarded;
} FmuInstance;

/* --- services of the glue for model.c ------------------------------------ */

/* Send a printf-formatted message through the master's logger.  Errors are
 * always sent; other categories only when enabled by the master (SetDebugLogging). */
FMU_INTERNAL void fmu_log(const FmuInstance *inst, fmi2Status status, FmuLogCategory category,
                          const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* A call that was refused and had no effect (wrong value reference, a fixed
 * parameter set too late, ...): logs and returns fmi2Error, state unchanged. */
FMU_INTERNAL fmi2Status fmu_usage_error(const FmuInstance *inst, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* The model met an invalid value (non-finite input, stiffness <= 0, ...):
 * logs, puts the instance into the error state (only get, reset, free and
 * FMU-state calls remain allowed) and returns fmi2Error. */
FMU_INTERNAL fmi2Status fmu_model_error(FmuInstance *inst, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* fmi2OK if a fixed parameter may still be set (before the end of
 * initialisation), else a logged usage error naming the variable. */
FMU_INTERNAL fmi2Status fmu_check_parameter_settable(const FmuInstance *inst, const char *name);

/* fmi2OK if value is finite, else a model error naming it with value and time. */
FMU_INTERNAL fmi2Status fmu_check_finite(FmuInstance *inst, const char *name, double value);

/* Store value in *slot if it is finite and >= 0 (a gain or a cost weight), else a
 * logged usage error naming the variable and the value, *slot unchanged. */
FMU_INTERNAL fmi2Status fmu_set_nonnegative(const FmuInstance *inst, const char *name,
                                            double *slot, double value);

/* The model error of a step h at t that would need more than limit RK4 sub-steps of
 * max_step (or whose max_step is not a number > 0), with its numbers. */
FMU_INTERNAL fmi2Status fmu_substep_refusal(FmuInstance *inst, double t, double h,
                                            double max_step, double limit);

/* Set the fixed Real parameter name in *slot: only before the end of initialisation
 * (fmu_check_parameter_settable); finite (fmu_check_finite), and with nonnegative (a
 * gain or a cost weight) also >= 0, the old value kept when refused (fmu_set_nonnegative). */
FMU_INTERNAL fmi2Status fmu_set_parameter(FmuInstance *inst, const char *name, double *slot,
                                          double value, int nonnegative);

/* A Boolean fixed parameter of a model: value reference, name, and the offset of its
 * int slot in ModelData (offsetof). */
typedef struct {
    fmi2ValueReference vr;
    const char *name;
    size_t offset;
} FmuBoolean;

/* Get/set the Boolean with value reference vr among a model's n Booleans (booleans may
 * be NULL when n = 0); any other vr is a usage error, and so is a set after
 * initialisation. */
FMU_INTERNAL fmi2Status fmu_get_boolean(FmuInstance *inst, const FmuBoolean *booleans, size_t n,
                                        fmi2ValueReference vr, fmi2Boolean *value);
FMU_INTERNAL fmi2Status fmu_set_boolean(FmuInstance *inst, const FmuBoolean *booleans, size_t n,
                                        fmi2ValueReference vr, fmi2Boolean value);

/* --- what every model.c implements --------------------------------------- */

/* Fill the model data with the start values of modelDescription.xml. */
FMU_INTERNAL void model_set_start_values(ModelData *data);

/* Check the parameters and set up the initial state (fmi2ExitInitializationMode). */
FMU_INTERNAL fmi2Status model_exit_initialization_mode(FmuInstance *inst);

/* Advance the model from time t by h > 0 with the inputs held.  fmi2Discard refuses
 * the step (logged, the instance stays usable): the core puts the data back as they
 * were before the call, so a model may discard at any point of its step. */
FMU_INTERNAL fmi2Status model_do_step(FmuInstance *inst, double t, double h);

/* Get/set one variable by value reference.  Unknown references, variables
 * of another type and non-settable variables are usage errors. */
FMU_INTERNAL fmi2Status model_get_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real *value);
FMU_INTERNAL fmi2Status model_set_real(FmuInstance *inst, fmi2ValueReference vr, fmi2Real value);
FMU_INTERNAL fmi2Status model_get_boolean(FmuInstance *inst, fmi2ValueReference vr,
                                          fmi2Boolean *value);
FMU_INTERNAL fmi2Status model_set_boolean(FmuInstance *inst, fmi2ValueReference vr,
                                          fmi2Boolean value);

/* --- what a model.c with Model Exchange (N_STATES > 0) implements --------- */

#if N_STATES > 0
/* The slot in data of continuous state k, 0 <= k < N_STATES, in the order of STATE_VR_INIT
 * (contract.h): the same double the model's step integrates and model_get_real reads. */
FMU_INTERNAL double *model_state(ModelData *data, int k);

/* The time derivatives dx of the N_STATES states at the current data (states, inputs and
 * parameters), from the same right-hand side the step integrates.  fmi2Discard (logged,
 * the instance stays usable) where the state is outside the model's domain (e.g. a
 * stiffness <= 0): the integrator should retry with a smaller step. */
FMU_INTERNAL fmi2Status model_derivatives(FmuInstance *inst, double dx[N_STATES]);
#endif

/* --- what a model.c with FMI 3 array variables implements ------------------
 * Its config.h defines MODEL_ARRAYS.  The FMI 3 glue then hands each element of an array
 * to model_get_real / model_set_real: element k (row-major) of the array with value
 * reference vr as vr + k * FMU_ELEMENT_STRIDE (k = 0 is vr itself).  The FMI 2 build of
 * such a model names its scalars by these same references
 * (vsa_embody.fmubuild.generate.ELEMENT_STRIDE), so one model.c serves both. */
#ifdef MODEL_ARRAYS
#include <stdint.h>

#define FMU_ELEMENT_STRIDE 65536u

/* Number of values of the variable vr at the current structural parameters: 1 for a
 * scalar and for an unknown reference (whose get or set then reports it). */
FMU_INTERNAL size_t model_elements(const FmuInstance *inst, fmi2ValueReference vr);
/* Get/set a UInt64 (the structural parameters); set only in Instantiated or Configuration
 * Mode. */
FMU_INTERNAL fmi2Status model_get_uint64(FmuInstance *inst, fmi2ValueReference vr,
                                         uint64_t *value);
FMU_INTERNAL fmi2Status model_set_uint64(FmuInstance *inst, fmi2ValueReference vr,
                                         uint64_t value);
#endif

#endif /* VSA_FMU_H */
