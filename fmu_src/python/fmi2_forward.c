/*
 * fmi2_forward.c - the binary of every vsa-embody pythonfmu FMU, on every
 * platform pythonfmu ships a library for (Linux, Windows, macOS).
 *
 * pythonfmu's export library dereferences the component of every fmi2* call
 * before anything checks it, so a NULL component crashes the host.  This
 * library is the FMU's binaries/<platform>/<modelIdentifier>.<so|dll|dylib>
 * instead: it exports every function of fmi2Functions.h, answers a NULL
 * component with fmi2Error (nothing is logged then: there is no instance, so
 * no logger) and forwards every other call to pythonfmu's export library,
 * which the FMU ships next to it as FORWARD_LIBRARY (a compile-time
 * definition).
 *
 * That library is opened on the first fmi2Instantiate (once per process, also
 * when several threads instantiate at the same time), from this library's own
 * folder (dladdr; GetModuleHandleEx on Windows), with RTLD_LOCAL on POSIX, so
 * two FMUs in one process keep their own copies.  Opening it lazily keeps
 * Python out of every call that does not need it: a NULL component is refused
 * even where the export library cannot load (no matching Python), and the
 * library is not opened from DllMain, where Windows forbids loading others.
 * It is closed when this one is unloaded.  Why it could not be opened is
 * logged by fmi2Instantiate, which then returns NULL.  A function the export
 * library does not provide (pythonfmu FMUs are co-simulation only) answers
 * fmi2Error.
 */
#ifdef _WIN32
/* The few kernel32 functions, types and constants used here, declared as the Windows SDK
 * declares them (the same ABI): <windows.h> costs mingw-w64 about a second of CPU to
 * parse, twenty times the rest of this file, and every pythonfmu FMU build compiles it. */
#include <stdarg.h>
#include <wchar.h>
#define WINAPI __stdcall
#define CALLBACK __stdcall
#define WINBASEAPI __declspec(dllimport)
typedef int BOOL;
typedef unsigned long DWORD;
typedef void *HMODULE, *HINSTANCE, *PVOID, *LPVOID;
typedef const wchar_t *LPCWSTR;
typedef long long(WINAPI *FARPROC)(void);
typedef union { PVOID Ptr; } INIT_ONCE, *PINIT_ONCE;
typedef BOOL(CALLBACK *PINIT_ONCE_FN)(PINIT_ONCE, PVOID, PVOID *);
#define INIT_ONCE_STATIC_INIT {0}
#define GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT 0x2
#define GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS 0x4
#define LOAD_WITH_ALTERED_SEARCH_PATH 0x8
#define FORMAT_MESSAGE_IGNORE_INSERTS 0x200
#define FORMAT_MESSAGE_FROM_SYSTEM 0x1000
#define CP_UTF8 65001
#define DLL_PROCESS_DETACH 0
#define TRUE 1
WINBASEAPI BOOL WINAPI GetModuleHandleExW(DWORD flags, LPCWSTR name, HMODULE *module);
WINBASEAPI DWORD WINAPI GetModuleFileNameW(HMODULE module, wchar_t *name, DWORD size);
WINBASEAPI HMODULE WINAPI LoadLibraryExW(LPCWSTR name, void *file, DWORD flags);
WINBASEAPI FARPROC WINAPI GetProcAddress(HMODULE module, const char *name);
WINBASEAPI BOOL WINAPI FreeLibrary(HMODULE module);
WINBASEAPI DWORD WINAPI GetLastError(void);
WINBASEAPI DWORD WINAPI FormatMessageA(DWORD flags, const void *source, DWORD message,
                                       DWORD language, char *buffer, DWORD size,
                                       va_list *arguments);
WINBASEAPI int WINAPI WideCharToMultiByte(unsigned code_page, DWORD flags, const wchar_t *wide,
                                          int wide_length, char *out, int size,
                                          const char *default_char, BOOL *used_default);
WINBASEAPI BOOL WINAPI InitOnceExecuteOnce(PINIT_ONCE once, PINIT_ONCE_FN function,
                                           PVOID parameter, LPVOID *context);
#else
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#endif
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"

#ifndef FORWARD_LIBRARY
#error "FORWARD_LIBRARY must name the export library shipped next to this one"
#endif

/* Every fmi2* function that takes a component, in the order of fmi2Functions.h. */
#define COMPONENT_FUNCTIONS(X)                                                  \
    X(fmi2SetDebugLogging) X(fmi2FreeInstance) X(fmi2SetupExperiment)           \
    X(fmi2EnterInitializationMode) X(fmi2ExitInitializationMode)                \
    X(fmi2Terminate) X(fmi2Reset) X(fmi2GetReal) X(fmi2GetInteger)              \
    X(fmi2GetBoolean) X(fmi2GetString) X(fmi2SetReal) X(fmi2SetInteger)        \
    X(fmi2SetBoolean) X(fmi2SetString) X(fmi2GetFMUstate) X(fmi2SetFMUstate)    \
    X(fmi2FreeFMUstate) X(fmi2SerializedFMUstateSize) X(fmi2SerializeFMUstate)  \
    X(fmi2DeSerializeFMUstate) X(fmi2GetDirectionalDerivative)                  \
    X(fmi2EnterEventMode) X(fmi2NewDiscreteStates)                              \
    X(fmi2EnterContinuousTimeMode) X(fmi2CompletedIntegratorStep)               \
    X(fmi2SetTime) X(fmi2SetContinuousStates) X(fmi2GetDerivatives)             \
    X(fmi2GetEventIndicators) X(fmi2GetContinuousStates)                        \
    X(fmi2GetNominalsOfContinuousStates) X(fmi2SetRealInputDerivatives)         \
    X(fmi2GetRealOutputDerivatives) X(fmi2DoStep) X(fmi2CancelStep)             \
    X(fmi2GetStatus) X(fmi2GetRealStatus) X(fmi2GetIntegerStatus)               \
    X(fmi2GetBooleanStatus) X(fmi2GetStringStatus)

#define FIELD(name) name##TYPE *name;
static struct {
    void *library;
    fmi2InstantiateTYPE *fmi2Instantiate;
    COMPONENT_FUNCTIONS(FIELD)
} target;
#undef FIELD

/* Longest path of the export library (characters). */
#define PATH_SIZE 4096
/* Why FORWARD_LIBRARY could not be opened (empty once it is). */
static char load_error[3 * PATH_SIZE + 256];
/* An object of this library, whose address maps to the library's path. */
static const char anchor = 0;

#ifdef _WIN32
#define WIDEN_(text) L##text
#define WIDEN(text) WIDEN_(text)

/* The symbol `name` of the export library into the function pointer at `slot`. */
static void resolve(void *slot, size_t size, const char *name) {
    FARPROC symbol = GetProcAddress((HMODULE)target.library, name);
    memcpy(slot, &symbol, size);
}

/* The path `wide` in UTF-8 into `out` (of `size` bytes). */
static void utf8(const wchar_t *wide, char *out, int size) {
    if (WideCharToMultiByte(CP_UTF8, 0, wide, -1, out, size, NULL, NULL) == 0)
        snprintf(out, (size_t)size, "(a path not convertible to UTF-8)");
}

/* Open FORWARD_LIBRARY from this library's folder into target.library, or say why not. */
static int open_library(void) {
    wchar_t path[PATH_SIZE];
    const wchar_t name[] = WIDEN(FORWARD_LIBRARY);
    char shown[3 * PATH_SIZE], reason[256];
    HMODULE self;
    DWORD length, error;
    size_t folder;
    if (!GetModuleHandleExW(GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS |
                                GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
                            (LPCWSTR)(const void *)&anchor, &self) ||
        (length = GetModuleFileNameW(self, path, PATH_SIZE)) == 0 || length >= PATH_SIZE) {
        snprintf(load_error, sizeof load_error, "cannot find the folder of the FMU's binary");
        return 0;
    }
    for (folder = length; folder > 0 && path[folder - 1] != L'\\' && path[folder - 1] != L'/';)
        folder--;
    if (folder + sizeof name / sizeof name[0] > PATH_SIZE) {
        snprintf(load_error, sizeof load_error, "the FMU's folder path is too long");
        return 0;
    }
    memcpy(path + folder, name, sizeof name);
    /* its dependencies (python3.dll) are searched from its own folder first */
    target.library = (void *)LoadLibraryExW(path, NULL, LOAD_WITH_ALTERED_SEARCH_PATH);
    if (target.library) return 1;
    error = GetLastError();
    if (!FormatMessageA(FORMAT_MESSAGE_FROM_SYSTEM | FORMAT_MESSAGE_IGNORE_INSERTS, NULL, error,
                        0, reason, sizeof reason, NULL))
        reason[0] = 0;
    for (length = (DWORD)strlen(reason); length > 0 && (unsigned char)reason[length - 1] <= ' ';)
        reason[--length] = 0;
    utf8(path, shown, sizeof shown);
    snprintf(load_error, sizeof load_error, "cannot load %s: %s (Windows error %lu)", shown,
             reason, (unsigned long)error);
    return 0;
}

static void close_library(void) { FreeLibrary((HMODULE)target.library); }
#else
/* The symbol `name` of the export library into the function pointer at `slot`
 * (ISO C has no cast from void * to a function pointer: the bytes are copied). */
static void resolve(void *slot, size_t size, const char *name) {
    void *symbol = dlsym(target.library, name);
    memcpy(slot, &symbol, size);
}

/* Open FORWARD_LIBRARY from this library's folder into target.library, or say why not. */
static int open_library(void) {
    Dl_info info;
    char path[PATH_SIZE];
    const char *slash;
    size_t folder;
    if (!dladdr(&anchor, &info) || !info.dli_fname) {
        snprintf(load_error, sizeof load_error, "cannot find the folder of the FMU's binary");
        return 0;
    }
    slash = strrchr(info.dli_fname, '/');
    folder = slash ? (size_t)(slash - info.dli_fname) + 1 : 0;
    if (folder + sizeof FORWARD_LIBRARY > sizeof path) {
        snprintf(load_error, sizeof load_error, "the FMU's folder path is too long");
        return 0;
    }
    memcpy(path, info.dli_fname, folder);
    memcpy(path + folder, FORWARD_LIBRARY, sizeof FORWARD_LIBRARY);
    target.library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (target.library) return 1;
    snprintf(load_error, sizeof load_error, "cannot load %s", dlerror());
    return 0;
}

static void close_library(void) { dlclose(target.library); }
#endif

/* Open the export library and resolve its functions (run once per process). */
static void open_target(void) {
    if (!open_library()) return;
    resolve(&target.fmi2Instantiate, sizeof target.fmi2Instantiate, "fmi2Instantiate");
#define RESOLVE(name) resolve(&target.name, sizeof target.name, #name);
    COMPONENT_FUNCTIONS(RESOLVE)
#undef RESOLVE
    if (!target.fmi2Instantiate)
        snprintf(load_error, sizeof load_error, "%s has no fmi2Instantiate", FORWARD_LIBRARY);
}

static void close_target(void) {
    if (target.library) close_library();
    memset(&target, 0, sizeof target);
}

#ifdef _WIN32
static INIT_ONCE opened = INIT_ONCE_STATIC_INIT;

static BOOL CALLBACK open_once(PINIT_ONCE once, PVOID parameter, PVOID *context) {
    (void)once, (void)parameter, (void)context;
    open_target();
    return TRUE;
}

static void open_target_once(void) { InitOnceExecuteOnce(&opened, open_once, NULL, NULL); }

BOOL WINAPI DllMain(HINSTANCE instance, DWORD reason, LPVOID reserved);

/* An unload by FreeLibrary (reserved NULL) closes the export library; at process exit
 * (reserved not NULL) it is left to the system, as Windows asks. */
BOOL WINAPI DllMain(HINSTANCE instance, DWORD reason, LPVOID reserved) {
    (void)instance;
    if (reason == DLL_PROCESS_DETACH && reserved == NULL) close_target();
    return TRUE;
}
#else
static pthread_once_t opened = PTHREAD_ONCE_INIT;

static void open_target_once(void) { pthread_once(&opened, open_target); }

__attribute__((destructor)) static void close_at_unload(void) { close_target(); }
#endif

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    open_target_once();
    if (target.fmi2Instantiate && !load_error[0])
        return target.fmi2Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation,
                                      functions, visible, loggingOn);
    if (functions && functions->logger) {
        /* the FMI 2.0 logger reads its message as a printf format */
        char text[sizeof load_error + 32];
        size_t i;
        snprintf(text, sizeof text, "fmi2Instantiate: %s", load_error);
        for (i = 0; text[i]; i++)
            if (text[i] == '%') text[i] = '?';
        functions->logger(functions->componentEnvironment,
                          instanceName ? instanceName : "(null)", fmi2Error, "logStatusError",
                          text);
    }
    return NULL;
}

void fmi2FreeInstance(fmi2Component c) {
    if (c && target.fmi2FreeInstance) target.fmi2FreeInstance(c);
}

/* One forwarding function: `params` its parameter list (the component named c),
 * `args` the call's arguments. */
#define FORWARD(name, params, args)                                            \
    fmi2Status name params {                                                   \
        if (!c || !target.name) return fmi2Error;                              \
        return target.name args;                                               \
    }

FORWARD(fmi2SetDebugLogging,
        (fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
         const fmi2String categories[]),
        (c, loggingOn, nCategories, categories))
FORWARD(fmi2SetupExperiment,
        (fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
         fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime),
        (c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime))
FORWARD(fmi2EnterInitializationMode, (fmi2Component c), (c))
FORWARD(fmi2ExitInitializationMode, (fmi2Component c), (c))
FORWARD(fmi2Terminate, (fmi2Component c), (c))
FORWARD(fmi2Reset, (fmi2Component c), (c))

#define ACCESS(name, value_type)                                               \
    FORWARD(name,                                                              \
            (fmi2Component c, const fmi2ValueReference vr[], size_t nvr,       \
             value_type value[]),                                              \
            (c, vr, nvr, value))
ACCESS(fmi2GetReal, fmi2Real)
ACCESS(fmi2GetInteger, fmi2Integer)
ACCESS(fmi2GetBoolean, fmi2Boolean)
ACCESS(fmi2GetString, fmi2String)
ACCESS(fmi2SetReal, const fmi2Real)
ACCESS(fmi2SetInteger, const fmi2Integer)
ACCESS(fmi2SetBoolean, const fmi2Boolean)
ACCESS(fmi2SetString, const fmi2String)
#undef ACCESS

FORWARD(fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *FMUstate), (c, FMUstate))
FORWARD(fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate FMUstate), (c, FMUstate))
FORWARD(fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *FMUstate), (c, FMUstate))
FORWARD(fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate FMUstate, size_t *size),
        (c, FMUstate, size))
FORWARD(fmi2SerializeFMUstate,
        (fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size),
        (c, FMUstate, serializedState, size))
FORWARD(fmi2DeSerializeFMUstate,
        (fmi2Component c, const fmi2Byte serializedState[], size_t size,
         fmi2FMUstate *FMUstate),
        (c, serializedState, size, FMUstate))
FORWARD(fmi2GetDirectionalDerivative,
        (fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
         const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[],
         fmi2Real dvUnknown[]),
        (c, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown))

FORWARD(fmi2EnterEventMode, (fmi2Component c), (c))
FORWARD(fmi2NewDiscreteStates, (fmi2Component c, fmi2EventInfo *eventInfo), (c, eventInfo))
FORWARD(fmi2EnterContinuousTimeMode, (fmi2Component c), (c))
FORWARD(fmi2CompletedIntegratorStep,
        (fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
         fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation),
        (c, noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation))
FORWARD(fmi2SetTime, (fmi2Component c, fmi2Real time), (c, time))
FORWARD(fmi2SetContinuousStates, (fmi2Component c, const fmi2Real x[], size_t nx), (c, x, nx))
FORWARD(fmi2GetDerivatives, (fmi2Component c, fmi2Real derivatives[], size_t nx),
        (c, derivatives, nx))
FORWARD(fmi2GetEventIndicators, (fmi2Component c, fmi2Real eventIndicators[], size_t ni),
        (c, eventIndicators, ni))
FORWARD(fmi2GetContinuousStates, (fmi2Component c, fmi2Real x[], size_t nx), (c, x, nx))
FORWARD(fmi2GetNominalsOfContinuousStates, (fmi2Component c, fmi2Real x_nominal[], size_t nx),
        (c, x_nominal, nx))

FORWARD(fmi2SetRealInputDerivatives,
        (fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
         const fmi2Integer order[], const fmi2Real value[]),
        (c, vr, nvr, order, value))
FORWARD(fmi2GetRealOutputDerivatives,
        (fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
         const fmi2Integer order[], fmi2Real value[]),
        (c, vr, nvr, order, value))
FORWARD(fmi2DoStep,
        (fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
         fmi2Boolean noSetFMUStatePriorToCurrentPoint),
        (c, currentCommunicationPoint, communicationStepSize,
         noSetFMUStatePriorToCurrentPoint))
FORWARD(fmi2CancelStep, (fmi2Component c), (c))

#define STATUS(name, value_type)                                               \
    FORWARD(name, (fmi2Component c, const fmi2StatusKind s, value_type *value), (c, s, value))
STATUS(fmi2GetStatus, fmi2Status)
STATUS(fmi2GetRealStatus, fmi2Real)
STATUS(fmi2GetIntegerStatus, fmi2Integer)
STATUS(fmi2GetBooleanStatus, fmi2Boolean)
STATUS(fmi2GetStringStatus, fmi2String)
#undef STATUS
