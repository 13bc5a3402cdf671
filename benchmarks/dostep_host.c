/*
 * dostep_host.c - time the per-step hot path of one native FMU: n calls of
 * doStep (FMI 2.0 or 3.0) after initialisation with the start values, the
 * glue's checks and after-step finiteness probe included.  Prints the best
 * of `reps` runs in ns per doStep.  Used by benchmarks/bench_dostep.py.
 *
 *   dostep_host LIBRARY GUID VERSION(2|3) STEPS REPS
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "fmi2Functions.h"
#include "fmi3Functions.h"

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                 fmi2String category, fmi2String message, ...) {
    (void)env; (void)name; (void)status; (void)category;
    fprintf(stderr, "%s\n", message);
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                 fmi3String message) {
    (void)env; (void)status; (void)category;
    fprintf(stderr, "%s\n", message);
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void *symbol(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "missing %s\n", name);
        exit(1);
    }
    return f;
}

/* Seconds for n FMI 2 steps of h on a fresh instance. */
static double run2(void *lib, const char *guid, long n, double h) {
    fmi2CallbackFunctions cb = {logger2, calloc, free, NULL, NULL};
    fmi2Component c = ((fmi2InstantiateTYPE *)symbol(lib, "fmi2Instantiate"))(
        "bench", fmi2CoSimulation, guid, "", &cb, fmi2False, fmi2False);
    fmi2DoStepTYPE *step = (fmi2DoStepTYPE *)symbol(lib, "fmi2DoStep");
    double t = 0.0, t0;
    long i;
    ((fmi2SetupExperimentTYPE *)symbol(lib, "fmi2SetupExperiment"))(c, 0, 0.0, 0.0, 0, 0.0);
    ((fmi2EnterInitializationModeTYPE *)symbol(lib, "fmi2EnterInitializationMode"))(c);
    ((fmi2ExitInitializationModeTYPE *)symbol(lib, "fmi2ExitInitializationMode"))(c);
    t0 = now();
    for (i = 0; i < n; i++, t += h) {
        if (step(c, t, h, fmi2True) != fmi2OK) exit(1);
    }
    t0 = now() - t0;
    ((fmi2FreeInstanceTYPE *)symbol(lib, "fmi2FreeInstance"))(c);
    return t0;
}

/* Seconds for n FMI 3 steps of h on a fresh instance. */
static double run3(void *lib, const char *token, long n, double h) {
    fmi3Instance c = ((fmi3InstantiateCoSimulationTYPE *)symbol(
        lib, "fmi3InstantiateCoSimulation"))("bench", token, "", fmi3False, fmi3False,
                                              fmi3False, fmi3False, NULL, 0, NULL, logger3,
                                              NULL);
    fmi3DoStepTYPE *step = (fmi3DoStepTYPE *)symbol(lib, "fmi3DoStep");
    fmi3Boolean event, terminate, early;
    fmi3Float64 last;
    double t = 0.0, t0;
    long i;
    ((fmi3EnterInitializationModeTYPE *)symbol(lib, "fmi3EnterInitializationMode"))(
        c, fmi3False, 0.0, 0.0, fmi3False, 0.0);
    ((fmi3ExitInitializationModeTYPE *)symbol(lib, "fmi3ExitInitializationMode"))(c);
    t0 = now();
    for (i = 0; i < n; i++, t += h) {
        if (step(c, t, h, fmi3True, &event, &terminate, &early, &last) != fmi3OK) exit(1);
    }
    t0 = now() - t0;
    ((fmi3FreeInstanceTYPE *)symbol(lib, "fmi3FreeInstance"))(c);
    return t0;
}

int main(int argc, char **argv) {
    void *lib;
    long n, reps, r;
    double best = 1e300, s;
    if (argc != 6) {
        fprintf(stderr, "usage: %s LIBRARY GUID VERSION STEPS REPS\n", argv[0]);
        return 2;
    }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "%s\n", dlerror());
        return 1;
    }
    n = atol(argv[4]);
    reps = atol(argv[5]);
    for (r = 0; r < reps; r++) {
        s = argv[3][0] == '3' ? run3(lib, argv[2], n, 1e-3) : run2(lib, argv[2], n, 1e-3);
        if (s < best) best = s;
    }
    printf("%.1f\n", best / (double)n * 1e9);
    return 0;
}
