/*
 * null_component_host.c - calls every FMI 2.0 function of one pythonfmu FMU
 * binary (fmu_src/python/fmi2_forward.c as the FMU ships it) with a NULL
 * component, each through its exact type of fmi2FunctionTypes.h, in plain C
 * with no Python in the process.  Built with mingw-w64 it runs the Windows
 * binary under wine; it builds for POSIX too (dlopen).
 *
 *   null_component_host BINARY ALONE_BINARY [FORWARDING_BINARY]
 *
 * BINARY is binaries/<platform>/<modelIdentifier><suffix> next to pythonfmu's
 * export library; ALONE_BINARY a copy of it in a folder without that library;
 * FORWARDING_BINARY a copy next to fake_pythonfmu_export.c's library under the
 * export library's name.
 * Prints one line per finding:
 *   missing NAME          BINARY does not export the function NAME
 *   status NAME S         NAME(NULL, ...) returned the fmi2Status S
 *   freed                 fmi2FreeInstance(NULL) returned
 *   export-loaded 0|1     whether the export library is in the process now
 *   alone 0|1             whether ALONE_BINARY's fmi2Instantiate gave an instance
 *   log S TEXT            a message ALONE_BINARY logged, with its status
 *   forwarded NAME S      what FORWARDING_BINARY's NAME answered for the instance of
 *                         "fake" (fmi2Instantiate: 1 if it gave one; fmi2GetReal: S
 *                         and the value)
 *   unloaded-export 0|1   whether the export library is still in the process after
 *                         FORWARDING_BINARY is unloaded (Windows only)
 */
#define _POSIX_C_SOURCE 200809L
#ifdef _WIN32
#define WIN32_LEAN_AND_MEAN
#endif
#include <stdarg.h>

#include "fmi2Functions.h"

#define HOST_NAME "null_component_host"
#include "host_common.h" /* open_library, close_library, library_symbol */

#define EXPORT_LIBRARY "libpythonfmu-export"
#ifdef _WIN32
#define SUFFIX ".dll"
static int export_loaded(const char *binary) {
    (void)binary;
    return GetModuleHandleA(EXPORT_LIBRARY SUFFIX) != NULL;
}
#else
#ifdef __APPLE__
#define SUFFIX ".dylib"
#else
#define SUFFIX ".so"
#endif
static int export_loaded(const char *binary) {
    char path[4096];
    const char *slash = strrchr(binary, '/');
    size_t folder = slash ? (size_t)(slash - binary) + 1 : 0;
    void *library;
    if (folder + sizeof EXPORT_LIBRARY SUFFIX > sizeof path) return -1;
    memcpy(path, binary, folder);
    memcpy(path + folder, EXPORT_LIBRARY SUFFIX, sizeof EXPORT_LIBRARY SUFFIX);
    library = dlopen(path, RTLD_NOW | RTLD_NOLOAD);
    if (library) dlclose(library);
    return library != NULL;
}
#endif

/* The function `name` of `library` into the function pointer at `slot` (1 if found). */
static int load(void *library, const char *name, void *slot, size_t size) {
    void *p = library_symbol(library, name);
    if (!p) {
        printf("missing %s\n", name);
        return 0;
    }
    memcpy(slot, &p, size);
    return 1;
}

#define CALL(name, args)                                                        \
    do {                                                                        \
        name##TYPE *f;                                                          \
        if (load(library, #name, &f, sizeof f)) printf("status %s %d\n", #name, (int)f args); \
    } while (0)
#define CALL2(name, args)                                                       \
    do {                                                                        \
        name##TYPE *f;                                                          \
        if (load(library, #name, &f, sizeof f))                                 \
            printf("forwarded %s %d\n", #name, (int)f args);                    \
    } while (0)
#define FIND(name)                                                              \
    do {                                                                        \
        name##TYPE *f;                                                          \
        load(library, #name, &f, sizeof f);                                     \
    } while (0)

static void logger(fmi2ComponentEnvironment environment, fmi2String instance,
                   fmi2Status status, fmi2String category, fmi2String message, ...) {
    (void)environment, (void)instance, (void)category;
    printf("log %d %s\n", (int)status, message);
}

/* The calls of FORWARDING_BINARY with the instance of the fake export library. */
static void forwarding(const char *path, const fmi2CallbackFunctions *callbacks) {
    void *library = open_library(path);
    fmi2Component c;
    fmi2ValueReference vr[1] = {0};
    fmi2Real value[1] = {0}, derivatives[1] = {0};
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    if (!library) {
        fprintf(stderr, "cannot load %s\n", path);
        return;
    }
    if (!load(library, "fmi2Instantiate", &instantiate, sizeof instantiate)) return;
    c = instantiate("fake", fmi2CoSimulation, "", "file:///nowhere", callbacks, fmi2False,
                    fmi2True);
    printf("forwarded fmi2Instantiate %d\n", c != NULL);
    if (!c) return;
    CALL2(fmi2DoStep, (c, 0.5, 0.25, fmi2True));
    CALL2(fmi2Reset, (c));
    CALL2(fmi2GetDerivatives, (c, derivatives, 1));
    {
        fmi2GetRealTYPE *get;
        if (load(library, "fmi2GetReal", &get, sizeof get)) {
            int status = (int)get(c, vr, 1, value);
            printf("forwarded fmi2GetReal %d %g\n", status, value[0]);
        }
    }
    if (load(library, "fmi2FreeInstance", &free_instance, sizeof free_instance))
        free_instance(c);
    close_library(library);
#ifdef _WIN32
    printf("unloaded-export %d\n", export_loaded(path));
#endif
}

int main(int argc, char **argv) {
    void *library;
    fmi2ValueReference vr[1] = {0};
    fmi2Real reals[1] = {0}, direction[1] = {1};
    fmi2Integer integers[1] = {0}, orders[1] = {1};
    fmi2Boolean booleans[1] = {0}, flag = 0, flag2 = 0;
    fmi2String strings[1] = {""};
    fmi2FMUstate state = NULL;
    fmi2Byte bytes[8] = {0};
    size_t size = 0;
    fmi2EventInfo event;
    fmi2Status status_value;
    fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};
    fmi2FreeInstanceTYPE *free_instance;
    fmi2InstantiateTYPE *instantiate;
    if (argc != 3 && argc != 4) {
        fprintf(stderr, "usage: %s BINARY ALONE_BINARY [FORWARDING_BINARY]\n", argv[0]);
        return 2;
    }
    library = open_library(argv[1]);
    if (!library) {
        fprintf(stderr, "cannot load %s\n", argv[1]);
        return 1;
    }
    FIND(fmi2GetTypesPlatform);
    FIND(fmi2GetVersion);
    FIND(fmi2Instantiate);
    CALL(fmi2SetDebugLogging, (NULL, fmi2True, 0, NULL));
    if (load(library, "fmi2FreeInstance", &free_instance, sizeof free_instance)) {
        free_instance(NULL);
        printf("freed\n");
    }
    CALL(fmi2SetupExperiment, (NULL, fmi2False, 0.0, 0.0, fmi2False, 1.0));
    CALL(fmi2EnterInitializationMode, (NULL));
    CALL(fmi2ExitInitializationMode, (NULL));
    CALL(fmi2Terminate, (NULL));
    CALL(fmi2Reset, (NULL));
    CALL(fmi2GetReal, (NULL, vr, 1, reals));
    CALL(fmi2GetInteger, (NULL, vr, 1, integers));
    CALL(fmi2GetBoolean, (NULL, vr, 1, booleans));
    CALL(fmi2GetString, (NULL, vr, 1, strings));
    CALL(fmi2SetReal, (NULL, vr, 1, reals));
    CALL(fmi2SetInteger, (NULL, vr, 1, integers));
    CALL(fmi2SetBoolean, (NULL, vr, 1, booleans));
    CALL(fmi2SetString, (NULL, vr, 1, strings));
    CALL(fmi2GetFMUstate, (NULL, &state));
    CALL(fmi2SetFMUstate, (NULL, state));
    CALL(fmi2FreeFMUstate, (NULL, &state));
    CALL(fmi2SerializedFMUstateSize, (NULL, state, &size));
    CALL(fmi2SerializeFMUstate, (NULL, state, bytes, sizeof bytes));
    CALL(fmi2DeSerializeFMUstate, (NULL, bytes, sizeof bytes, &state));
    CALL(fmi2GetDirectionalDerivative, (NULL, vr, 1, vr, 1, direction, reals));
    CALL(fmi2EnterEventMode, (NULL));
    CALL(fmi2NewDiscreteStates, (NULL, &event));
    CALL(fmi2EnterContinuousTimeMode, (NULL));
    CALL(fmi2CompletedIntegratorStep, (NULL, fmi2True, &flag, &flag2));
    CALL(fmi2SetTime, (NULL, 0.0));
    CALL(fmi2SetContinuousStates, (NULL, reals, 1));
    CALL(fmi2GetDerivatives, (NULL, reals, 1));
    CALL(fmi2GetEventIndicators, (NULL, reals, 1));
    CALL(fmi2GetContinuousStates, (NULL, reals, 1));
    CALL(fmi2GetNominalsOfContinuousStates, (NULL, reals, 1));
    CALL(fmi2SetRealInputDerivatives, (NULL, vr, 1, orders, reals));
    CALL(fmi2GetRealOutputDerivatives, (NULL, vr, 1, orders, reals));
    CALL(fmi2DoStep, (NULL, 0.0, 1e-3, fmi2True));
    CALL(fmi2CancelStep, (NULL));
    CALL(fmi2GetStatus, (NULL, fmi2DoStepStatus, &status_value));
    CALL(fmi2GetRealStatus, (NULL, fmi2LastSuccessfulTime, reals));
    CALL(fmi2GetIntegerStatus, (NULL, fmi2DoStepStatus, integers));
    CALL(fmi2GetBooleanStatus, (NULL, fmi2Terminated, booleans));
    CALL(fmi2GetStringStatus, (NULL, fmi2PendingStatus, strings));
    printf("export-loaded %d\n", export_loaded(argv[1]));
    library = open_library(argv[2]);
    if (!library) {
        fprintf(stderr, "cannot load %s\n", argv[2]);
        return 1;
    }
    if (load(library, "fmi2Instantiate", &instantiate, sizeof instantiate))
        printf("alone %d\n", instantiate("x", fmi2CoSimulation, "", "file:///nowhere",
                                         &callbacks, fmi2False, fmi2True) != NULL);
    if (argc == 4) forwarding(argv[3], &callbacks);
    fflush(stdout);
    return 0;
}
