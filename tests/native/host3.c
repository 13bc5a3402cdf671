/*
 * host3.c - a minimal FMI 3.0 co-simulation master in plain C, the FMI 3 twin
 * of host.c's closed loop and --alone runs: it loads the native binary of
 * extracted FMI 3 FMUs (dlopen, or LoadLibrary on Windows) for the platform it
 * was compiled for (binaries/x86_64-linux, aarch64-linux, x86_64-windows, ...)
 * through fmi3InstantiateCoSimulation, fmi3EnterInitializationMode,
 * fmi3ExitInitializationMode, fmi3DoStep and fmi3Get/SetFloat64.
 *
 *   host3 ACTUATOR_DIR CONTROLLER_DIR x3_0 stop_time step
 *       The closed loop of host.c (Duffing case, x4_0 on the manifold,
 *       zero-order hold of u); prints J and the cost terms.
 *   host3 --alone FMU_DIR stop_time step NAME...
 *       One FMU from its start values, stepped to stop_time; prints the
 *       Float64 variables NAME... at the end.
 *
 * The instantiation token and value references are read from each
 * modelDescription.xml by a string search, as host.c does.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#define HOST_NAME "host3"
#include "host_common.h"

/* The FMI 3.0 binaries folder and library suffix of the platform compiled for. */
#if defined(_WIN32)
#define PLATFORM "x86_64-windows"
#define SUFFIX ".dll"
#elif defined(__APPLE__) && defined(__aarch64__)
#define PLATFORM "aarch64-darwin"
#define SUFFIX ".dylib"
#elif defined(__APPLE__)
#define PLATFORM "x86_64-darwin"
#define SUFFIX ".dylib"
#elif defined(__aarch64__)
#define PLATFORM "aarch64-linux"
#define SUFFIX ".so"
#else
#define PLATFORM "x86_64-linux"
#define SUFFIX ".so"
#endif

typedef struct {
    void *library;
    char token[128];
    char *model_description;
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter_initialization_mode;
    fmi3ExitInitializationModeTYPE *exit_initialization_mode;
    fmi3TerminateTYPE *terminate;
    fmi3GetFloat64TYPE *get_float64;
    fmi3SetFloat64TYPE *set_float64;
    fmi3DoStepTYPE *do_step;
} Fmu;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message) {
    (void)env;
    printf("  [log] status %d %s: %s\n", (int)status, category ? category : "?",
           message ? message : "");
}

/* Value reference of the variable called name (in the same element), or exits. */
static fmi3ValueReference value_reference(const Fmu *fmu, const char *name) {
    char pattern[160];
    const char *p, *end;
    snprintf(pattern, sizeof pattern, " name=\"%s\"", name);
    p = strstr(fmu->model_description, pattern);
    end = p ? strchr(p, '>') : NULL;
    p = p ? strstr(p, "valueReference=\"") : NULL;
    if (!p || !end || p > end) {
        fprintf(stderr, "host3: no variable %s in modelDescription.xml\n", name);
        exit(2);
    }
    return (fmi3ValueReference)strtoul(p + strlen("valueReference=\""), NULL, 10);
}

static void load(Fmu *fmu, const char *dir) {
    char path[4096], identifier[128];
    memset(fmu, 0, sizeof *fmu);
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    fmu->model_description = read_text(path);
    if (!fmu->model_description) {
        fprintf(stderr, "host3: cannot read %s\n", path);
        exit(2);
    }
    attribute(fmu->model_description, "instantiationToken", fmu->token, sizeof fmu->token);
    attribute(fmu->model_description, "modelIdentifier", identifier, sizeof identifier);
    snprintf(path, sizeof path, "%s/binaries/" PLATFORM "/%s" SUFFIX, dir, identifier);
    fmu->library = open_library(path);
    if (!fmu->library) {
        fprintf(stderr, "host3: cannot load %s: %s\n", path, library_error());
        exit(2);
    }
#define LOAD(field, name)                                       \
    do {                                                        \
        union { void *p; __typeof__(fmu->field) f; } u;         \
        u.p = symbol(fmu->library, name);                       \
        fmu->field = u.f;                                       \
    } while (0)
    LOAD(instantiate, "fmi3InstantiateCoSimulation");
    LOAD(free_instance, "fmi3FreeInstance");
    LOAD(enter_initialization_mode, "fmi3EnterInitializationMode");
    LOAD(exit_initialization_mode, "fmi3ExitInitializationMode");
    LOAD(terminate, "fmi3Terminate");
    LOAD(get_float64, "fmi3GetFloat64");
    LOAD(set_float64, "fmi3SetFloat64");
    LOAD(do_step, "fmi3DoStep");
#undef LOAD
}

static void unload(Fmu *fmu) {
    close_library(fmu->library);
    free(fmu->model_description);
}

static fmi3Instance instantiate(const Fmu *fmu, const char *name) {
    fmi3Instance c = fmu->instantiate(name, fmu->token, NULL, fmi3False, fmi3False, fmi3False,
                                      fmi3False, NULL, 0, NULL, logger, NULL);
    if (!c) {
        fprintf(stderr, "host3: fmi3InstantiateCoSimulation(%s) failed\n", name);
        exit(2);
    }
    return c;
}

static void check(fmi3Status status, const char *what) {
    if (status != fmi3OK) {
        fprintf(stderr, "host3: %s returned status %d\n", what, (int)status);
        exit(1);
    }
}

static void step(const Fmu *fmu, fmi3Instance c, double t, double h, const char *what) {
    fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
    fmi3Float64 last = 0.0;
    check(fmu->do_step(c, t, h, fmi3True, &event, &terminate, &early, &last), what);
    if (terminate || early) {
        fprintf(stderr, "host3: %s asked to terminate or returned early\n", what);
        exit(1);
    }
}

static int closed_loop(const Fmu *plant, const Fmu *ctrl, double x3_0, double stop_time,
                       double h) {
    const double x1_0 = -2.0;
    const double phi_x1_0 = 3.0 + 2.0 * x1_0 - x1_0 * x1_0 * x1_0;
    const double x4_0 = 1.0 * phi_x1_0 / (x3_0 - x1_0); /* m = 1 */
    const char *const states[4] = {"position", "velocity", "equilibrium", "stiffness"};
    fmi3ValueReference plant_out[4], ctrl_in[4], ctrl_u[2], plant_u[2], cost[4], start[2];
    double x[4], u[2], J[4], start_values[2] = {x3_0, x4_0};
    long k, n = lround(stop_time / h);
    fmi3Instance a, c;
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
    check(plant->enter_initialization_mode(a, fmi3False, 0.0, 0.0, fmi3True, stop_time),
          "enter init");
    check(ctrl->enter_initialization_mode(c, fmi3False, 0.0, 0.0, fmi3True, stop_time),
          "enter init");
    start[0] = value_reference(plant, "equilibrium_start");
    start[1] = value_reference(plant, "stiffness_start");
    check(plant->set_float64(a, start, 2, start_values, 2), "set plant start");
    start[0] = value_reference(ctrl, "equilibrium_start");
    start[1] = value_reference(ctrl, "stiffness_start");
    check(ctrl->set_float64(c, start, 2, start_values, 2), "set controller start");
    check(plant->get_float64(a, plant_out, 4, x, 4), "get plant state");
    check(ctrl->set_float64(c, ctrl_in, 4, x, 4), "set controller inputs");
    check(plant->exit_initialization_mode(a), "exit init");
    check(ctrl->exit_initialization_mode(c), "exit init");

    for (k = 0; k < n; k++) {
        double t = (double)k * h;
        check(plant->get_float64(a, plant_out, 4, x, 4), "get plant state");
        check(ctrl->set_float64(c, ctrl_in, 4, x, 4), "set controller inputs");
        check(ctrl->get_float64(c, ctrl_u, 2, u, 2), "get control");
        check(plant->set_float64(a, plant_u, 2, u, 2), "set plant inputs");
        step(plant, a, t, h, "plant step");
        step(ctrl, c, t, h, "controller step");
    }
    check(ctrl->get_float64(c, cost, 4, J, 4), "get cost");
    printf("steps = %ld\nstep = %.17g\n", n, h);
    printf("J = %.17g\nI_eq = %.17g\nI_k = %.17g\nI_u = %.17g\n", J[0], J[1], J[2], J[3]);
    check(plant->terminate(a), "terminate");
    check(ctrl->terminate(c), "terminate");
    plant->free_instance(a);
    ctrl->free_instance(c);
    return 0;
}

static int alone(const Fmu *fmu, double stop_time, double h, int n_names, char **names) {
    fmi3Instance c = instantiate(fmu, "alone");
    long k, n = lround(stop_time / h);
    int i;
    check(fmu->enter_initialization_mode(c, fmi3False, 0.0, 0.0, fmi3True, stop_time),
          "enter init");
    check(fmu->exit_initialization_mode(c), "exit init");
    for (k = 0; k < n; k++) step(fmu, c, (double)k * h, h, "step");
    printf("steps = %ld\n", n);
    for (i = 0; i < n_names; i++) {
        fmi3ValueReference vr = value_reference(fmu, names[i]);
        double value;
        check(fmu->get_float64(c, &vr, 1, &value, 1), "get");
        printf("%s = %.17g\n", names[i], value);
    }
    check(fmu->terminate(c), "terminate");
    fmu->free_instance(c);
    return 0;
}

int main(int argc, char **argv) {
    Fmu plant, ctrl;
    int status;
    if (argc >= 5 && strcmp(argv[1], "--alone") == 0) {
        load(&plant, argv[2]);
        status = alone(&plant, atof(argv[3]), atof(argv[4]), argc - 5, argv + 5);
        unload(&plant);
        return status;
    }
    if (argc != 6) {
        fprintf(stderr, "usage: %s ACTUATOR_DIR CONTROLLER_DIR x3_0 stop_time step\n"
                "       %s --alone FMU_DIR stop_time step NAME...\n", argv[0], argv[0]);
        return 2;
    }
    load(&plant, argv[1]);
    load(&ctrl, argv[2]);
    status = closed_loop(&plant, &ctrl, atof(argv[3]), atof(argv[4]), atof(argv[5]));
    unload(&plant);
    unload(&ctrl);
    return status;
}
