/*
 * host.c - a minimal FMI 2.0 co-simulation master in plain C, with no Python
 * in the process: it loads the native binaries of extracted FMUs (dlopen, or
 * LoadLibrary on Windows) and runs the paper's closed loop.  It builds for
 * every platform of the native FMUs and loads the binary of the platform it
 * was compiled for (binaries/linux64, aarch64-linux, win64, darwin64, ...).
 *
 *   host ACTUATOR_DIR CONTROLLER_DIR [x3_0 [stop_time [step]]]
 *       Duffing closed loop (m = 1, phi = 3 + 2 x1 - x1^3, x1 = -2, x2 = 0,
 *       W = diag(1, 4)) from x3_0 (default -0.1167) with x4_0 on the manifold;
 *       zero-order hold of u over each step.  Prints J and the cost terms (and
 *       the plant's motor_work where it has one).  The actuator is any FMU with
 *       the states and rates of VsaActuator (VsaActuator, PhysicalActuator).
 *   host --alone FMU_DIR stop_time step NAME...
 *       One FMU from its start values, inputs held at their starts, stepped to
 *       stop_time; prints the Real variables NAME... at the end.
 *   host --bad-sequence ACTUATOR_DIR CONTROLLER_DIR
 *       Makes calls out of order and with invalid values; each must be
 *       refused with fmi2Error and a logged message (exit status 0 if so).
 *
 * GUIDs and value references are read from each modelDescription.xml (a
 * string search is enough for these well-formed files), so the host relies
 * on the variable names of fmu_src/INTERFACE.md only.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

#define HOST_NAME "host"
#include "host_common.h"

/* The FMI 2.0 binaries folder and library suffix of the platform compiled for. */
#if defined(_WIN32)
#define PLATFORM "win64"
#define SUFFIX ".dll"
#elif defined(__APPLE__) && defined(__aarch64__)
#define PLATFORM "aarch64-darwin"
#define SUFFIX ".dylib"
#elif defined(__APPLE__)
#define PLATFORM "darwin64"
#define SUFFIX ".dylib"
#elif defined(__aarch64__)
#define PLATFORM "aarch64-linux"
#define SUFFIX ".so"
#else
#define PLATFORM "linux64"
#define SUFFIX ".so"
#endif

/* --- the FMI functions of one loaded binary ------------------------------ */

typedef struct {
    void *library;
    char guid[128];
    char *model_description; /* text of modelDescription.xml */
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization_mode;
    fmi2ExitInitializationModeTYPE *exit_initialization_mode;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2DoStepTYPE *do_step;
    fmi2GetFMUstateTYPE *get_fmu_state;
    fmi2SetFMUstateTYPE *set_fmu_state;
    fmi2FreeFMUstateTYPE *free_fmu_state;
    fmi2DeSerializeFMUstateTYPE *deserialize_fmu_state;
} Fmu;

static int messages_logged = 0;

/* The logger: print the message, formatted, to stdout (stderr is kept for
 * the sanitizers so a test can tell their reports apart). */
static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list args;
    (void)env;
    messages_logged++;
    printf("  [%s] status %d %s: ", instance ? instance : "?", (int)status,
           category ? category : "?");
    va_start(args, message);
    vprintf(message, args);
    va_end(args);
    printf("\n");
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

/* Whether the model description has a variable called name (then *vr is its value
 * reference). */
static int find_variable(const Fmu *fmu, const char *name, fmi2ValueReference *vr) {
    char pattern[160];
    const char *p, *end;
    snprintf(pattern, sizeof pattern, "name=\"%s\"", name);
    p = strstr(fmu->model_description, pattern);
    end = p ? strstr(p, "</ScalarVariable>") : NULL;
    p = p ? strstr(p, "valueReference=\"") : NULL;
    if (!p || !end || p > end) return 0;
    *vr = (fmi2ValueReference)strtoul(p + strlen("valueReference=\""), NULL, 10);
    return 1;
}

/* Value reference of the variable called name, or exits. */
static fmi2ValueReference value_reference(const Fmu *fmu, const char *name) {
    fmi2ValueReference vr;
    if (!find_variable(fmu, name, &vr)) {
        fprintf(stderr, "host: no variable %s in modelDescription.xml\n", name);
        exit(2);
    }
    return vr;
}

static void load(Fmu *fmu, const char *dir) {
    char path[4096], identifier[128];
    memset(fmu, 0, sizeof *fmu);
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    fmu->model_description = read_text(path);
    if (!fmu->model_description) {
        fprintf(stderr, "host: cannot read %s\n", path);
        exit(2);
    }
    attribute(fmu->model_description, "guid", fmu->guid, sizeof fmu->guid);
    attribute(fmu->model_description, "modelIdentifier", identifier, sizeof identifier);
    snprintf(path, sizeof path, "%s/binaries/" PLATFORM "/%s" SUFFIX, dir, identifier);
    fmu->library = open_library(path);
    if (!fmu->library) {
        fprintf(stderr, "host: cannot load %s: %s\n", path, library_error());
        exit(2);
    }
    /* POSIX dlsym returns data pointers; the cast through a union is the
     * portable way to obtain function pointers from it. */
#define LOAD(field, name)                                       \
    do {                                                        \
        union { void *p; __typeof__(fmu->field) f; } u;         \
        u.p = symbol(fmu->library, name);                       \
        fmu->field = u.f;                                       \
    } while (0)
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(free_instance, "fmi2FreeInstance");
    LOAD(setup_experiment, "fmi2SetupExperiment");
    LOAD(enter_initialization_mode, "fmi2EnterInitializationMode");
    LOAD(exit_initialization_mode, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(reset, "fmi2Reset");
    LOAD(get_real, "fmi2GetReal");
    LOAD(set_real, "fmi2SetReal");
    LOAD(do_step, "fmi2DoStep");
    LOAD(get_fmu_state, "fmi2GetFMUstate");
    LOAD(set_fmu_state, "fmi2SetFMUstate");
    LOAD(free_fmu_state, "fmi2FreeFMUstate");
    LOAD(deserialize_fmu_state, "fmi2DeSerializeFMUstate");
#undef LOAD
}

static void unload(Fmu *fmu) {
    close_library(fmu->library);
    free(fmu->model_description);
}

static fmi2Component instantiate(const Fmu *fmu, const char *name) {
    fmi2Component c = fmu->instantiate(name, fmi2CoSimulation, fmu->guid, "", &CALLBACKS,
                                       fmi2False, fmi2False);
    if (!c) {
        fprintf(stderr, "host: fmi2Instantiate(%s) failed\n", name);
        exit(2);
    }
    return c;
}

static void check(fmi2Status status, const char *what) {
    if (status != fmi2OK) {
        fprintf(stderr, "host: %s returned status %d\n", what, (int)status);
        exit(1);
    }
}

static double now(void) {
#ifdef _WIN32
    return 1e-3 * (double)GetTickCount64();
#else
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
#endif
}

/* --- the closed loop ----------------------------------------------------- */

static int closed_loop(const Fmu *plant, const Fmu *ctrl, double x3_0, double stop_time,
                       double step) {
    const double x1_0 = -2.0;
    const double phi_x1_0 = 3.0 + 2.0 * x1_0 - x1_0 * x1_0 * x1_0; /* phi(x1 at t0) */
    const double x4_0 = 1.0 * phi_x1_0 / (x3_0 - x1_0);           /* m = 1 */
    fmi2ValueReference plant_out[4], ctrl_in[4], ctrl_u[2], plant_u[2], cost[4], start[2];
    const char *const states[4] = {"position", "velocity", "equilibrium", "stiffness"};
    fmi2Component a, c;
    double x[4], u[2], J[4], start_values[2] = {x3_0, x4_0}, t0;
    long k, n = lround(stop_time / step);
    int i;

    for (i = 0; i < 4; i++) {
        plant_out[i] = value_reference(plant, states[i]);
        ctrl_in[i] = value_reference(ctrl, states[i]);
    }
    ctrl_u[0] = value_reference(ctrl, "equilibrium_rate");
    ctrl_u[1] = value_reference(ctrl, "stiffness_rate");
    plant_u[0] = value_reference(plant, "equilibrium_rate");
    plant_u[1] = value_reference(plant, "stiffness_rate");
    cost[0] = value_reference(ctrl, "cost");
    cost[1] = value_reference(ctrl, "cost_equilibrium");
    cost[2] = value_reference(ctrl, "cost_stiffness");
    cost[3] = value_reference(ctrl, "cost_control");

    a = instantiate(plant, "actuator");
    c = instantiate(ctrl, "controller");
    check(plant->setup_experiment(a, fmi2False, 0.0, 0.0, fmi2True, stop_time), "setup");
    check(ctrl->setup_experiment(c, fmi2False, 0.0, 0.0, fmi2True, stop_time), "setup");
    check(plant->enter_initialization_mode(a), "enter init");
    check(ctrl->enter_initialization_mode(c), "enter init");
    start[0] = value_reference(plant, "equilibrium_start");
    start[1] = value_reference(plant, "stiffness_start");
    check(plant->set_real(a, start, 2, start_values), "set plant start");
    start[0] = value_reference(ctrl, "equilibrium_start");
    start[1] = value_reference(ctrl, "stiffness_start");
    check(ctrl->set_real(c, start, 2, start_values), "set controller start");
    check(plant->get_real(a, plant_out, 4, x), "get plant state");
    check(ctrl->set_real(c, ctrl_in, 4, x), "set controller inputs");
    check(plant->exit_initialization_mode(a), "exit init");
    check(ctrl->exit_initialization_mode(c), "exit init");

    t0 = now();
    for (k = 0; k < n; k++) {
        double t = (double)k * step;
        check(plant->get_real(a, plant_out, 4, x), "get plant state");
        check(ctrl->set_real(c, ctrl_in, 4, x), "set controller inputs");
        check(ctrl->get_real(c, ctrl_u, 2, u), "get control");
        check(plant->set_real(a, plant_u, 2, u), "set plant inputs");
        check(plant->do_step(a, t, step, fmi2True), "plant step");
        check(ctrl->do_step(c, t, step, fmi2True), "controller step");
    }
    check(ctrl->get_real(c, cost, 4, J), "get cost");
    printf("x3_0 = %.17g\nx4_0 = %.17g\nsteps = %ld\nstep = %.17g\n", x3_0, x4_0, n, step);
    printf("J = %.17g\nI_eq = %.17g\nI_k = %.17g\nI_u = %.17g\n", J[0], J[1], J[2], J[3]);
    printf("wall_time = %.6f\n", now() - t0);
    if (find_variable(plant, "motor_work", &start[0])) {
        check(plant->get_real(a, start, 1, J), "get motor_work");
        printf("motor_work = %.17g\n", J[0]);
    }
    check(plant->terminate(a), "terminate");
    check(ctrl->terminate(c), "terminate");
    plant->free_instance(a);
    ctrl->free_instance(c);
    return 0;
}

/* --- one FMU alone -------------------------------------------------------- */

static int alone(const Fmu *fmu, double stop_time, double step, int n_names,
                 char **names) {
    fmi2Component c = instantiate(fmu, "alone");
    long k, n = lround(stop_time / step);
    int i;
    check(fmu->setup_experiment(c, fmi2False, 0.0, 0.0, fmi2True, stop_time), "setup");
    check(fmu->enter_initialization_mode(c), "enter init");
    check(fmu->exit_initialization_mode(c), "exit init");
    for (k = 0; k < n; k++) check(fmu->do_step(c, (double)k * step, step, fmi2True), "step");
    printf("steps = %ld\n", n);
    for (i = 0; i < n_names; i++) {
        fmi2ValueReference vr = value_reference(fmu, names[i]);
        double value;
        check(fmu->get_real(c, &vr, 1, &value), "get");
        printf("%s = %.17g\n", names[i], value);
    }
    check(fmu->terminate(c), "terminate");
    fmu->free_instance(c);
    return 0;
}

/* --- calls that must be refused ------------------------------------------ */

static int refused = 0, attempted = 0;

/* One call that must return fmi2Error and log at least one message. */
static void expect_error(fmi2Status status, const char *what) {
    static int logged_before = 0;
    int logged = messages_logged - logged_before;
    attempted++;
    if (status == fmi2Error && logged > 0) {
        refused++;
        printf("refused as expected: %s\n", what);
    } else {
        printf("NOT REFUSED: %s (status %d, %d messages)\n", what, (int)status, logged);
    }
    logged_before = messages_logged;
}

static int bad_sequence(const Fmu *plant, const Fmu *ctrl) {
    fmi2ValueReference vr_rate = value_reference(plant, "stiffness_rate");
    fmi2ValueReference vr_mass = value_reference(plant, "mass");
    fmi2ValueReference vr_pos = value_reference(ctrl, "position");
    fmi2ValueReference vr_eq_start = value_reference(ctrl, "equilibrium_start");
    fmi2ValueReference vr_w12 = value_reference(ctrl, "W12");
    fmi2ValueReference vr_unknown = 9999;
    fmi2Component a = instantiate(plant, "bad-actuator");
    fmi2Component c = instantiate(ctrl, "bad-controller");
    fmi2FMUstate ctrl_state = NULL;
    fmi2Byte garbage[16] = {0};
    double value = NAN, out;
    fmi2Component wrong;

    wrong = plant->instantiate("wrong-guid", fmi2CoSimulation, "{not-the-guid}", "", &CALLBACKS,
                               fmi2False, fmi2False);
    expect_error(wrong ? fmi2OK : fmi2Error, "fmi2Instantiate with a wrong GUID");
    expect_error(plant->do_step(a, 0.0, 1e-3, fmi2True), "fmi2DoStep before initialisation");
    expect_error(plant->exit_initialization_mode(a),
                 "fmi2ExitInitializationMode before fmi2EnterInitializationMode");
    expect_error(plant->get_real(a, &vr_mass, 1, &out), "fmi2GetReal in instantiated state");
    check(plant->enter_initialization_mode(a), "enter init");
    expect_error(plant->setup_experiment(a, fmi2False, 0.0, 0.0, fmi2False, 0.0),
                 "fmi2SetupExperiment in initialization mode");
    expect_error(plant->get_real(a, &vr_unknown, 1, &out), "fmi2GetReal of an unknown vr");
    expect_error(plant->get_real(a, &vr_mass, 1, NULL), "fmi2GetReal with value = NULL");
    check(plant->exit_initialization_mode(a), "exit init");
    value = 2.0;
    expect_error(plant->set_real(a, &vr_mass, 1, &value), "fmi2SetReal of mass after init");
    expect_error(plant->do_step(a, 5.0, 1e-3, fmi2True), "fmi2DoStep at the wrong time");
    expect_error(plant->do_step(a, 0.0, -1e-3, fmi2True), "fmi2DoStep with a negative step");
    value = -1000.0; /* drives the stiffness through zero within the step */
    check(plant->set_real(a, &vr_rate, 1, &value), "set stiffness_rate");
    expect_error(plant->do_step(a, 0.0, 0.01, fmi2True), "stiffness reaching zero");
    expect_error(plant->do_step(a, 0.0, 1e-3, fmi2True), "fmi2DoStep in the error state");
    check(plant->reset(a), "reset after error");
    check(plant->enter_initialization_mode(a), "enter init after reset");
    value = NAN;
    expect_error(plant->set_real(a, &vr_rate, 1, &value), "fmi2SetReal of a NaN input");
    check(plant->reset(a), "reset after error");
    expect_error(plant->deserialize_fmu_state(a, garbage, sizeof garbage, &ctrl_state),
                 "fmi2DeSerializeFMUstate of garbage");
    check(ctrl->get_fmu_state(c, &ctrl_state), "get controller state");
    expect_error(plant->set_fmu_state(a, ctrl_state), "fmi2SetFMUstate of a controller state");
    check(ctrl->free_fmu_state(c, &ctrl_state), "free controller state");

    check(ctrl->enter_initialization_mode(c), "enter init");
    value = -2.0; /* x3 at t0 = x1 at t0: manifold stiffness undefined */
    check(ctrl->set_real(c, &vr_eq_start, 1, &value), "set equilibrium_start");
    check(ctrl->set_real(c, &vr_pos, 1, &value), "set position");
    expect_error(ctrl->exit_initialization_mode(c), "controller with x3_0 = x1_0");
    check(ctrl->reset(c), "reset");
    check(ctrl->enter_initialization_mode(c), "enter init");
    value = 3.0; /* W = [[1, 3], [3, 4]] is indefinite */
    check(ctrl->set_real(c, &vr_w12, 1, &value), "set W12");
    expect_error(ctrl->exit_initialization_mode(c), "controller with W not SPD");
    check(ctrl->reset(c), "reset");
    expect_error(ctrl->terminate(c), "fmi2Terminate in instantiated state");

    plant->free_instance(a);
    ctrl->free_instance(c);
    printf("bad-sequence: %d of %d calls refused with fmi2Error and a logged message\n",
           refused, attempted);
    return refused == attempted ? 0 : 1;
}

int main(int argc, char **argv) {
    Fmu plant, ctrl;
    int bad = argc > 1 && strcmp(argv[1], "--bad-sequence") == 0;
    int first = bad ? 2 : 1, status;
    if (argc > 1 && strcmp(argv[1], "--alone") == 0) {
        if (argc < 5) {
            fprintf(stderr, "usage: %s --alone FMU_DIR stop_time step NAME...\n", argv[0]);
            return 2;
        }
        load(&plant, argv[2]);
        status = alone(&plant, atof(argv[3]), atof(argv[4]), argc - 5, argv + 5);
        unload(&plant);
        return status;
    }
    if (argc < first + 2) {
        fprintf(stderr, "usage: %s [--bad-sequence] ACTUATOR_DIR CONTROLLER_DIR "
                "[x3_0 [stop_time [step]]]\n", argv[0]);
        return 2;
    }
    load(&plant, argv[first]);
    load(&ctrl, argv[first + 1]);
    if (bad) {
        status = bad_sequence(&plant, &ctrl);
    } else {
        double x3_0 = argc > first + 2 ? atof(argv[first + 2]) : -0.1167;
        double stop_time = argc > first + 3 ? atof(argv[first + 3]) : 100.0;
        double step = argc > first + 4 ? atof(argv[first + 4]) : 1e-3;
        status = closed_loop(&plant, &ctrl, x3_0, stop_time, step);
    }
    unload(&plant);
    unload(&ctrl);
    return status;
}
