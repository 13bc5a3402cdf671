/* A hostile third-party plant FMU for the tests: our VsaActuator behind a forwarding shim
 * that misbehaves as one compile flag says.
 *
 * The shim is the FMU's binary; the real VsaActuator library is resources/real.so, opened
 * in fmi2Instantiate from the resource location.  Only the calls the master makes are
 * forwarded.  One flag per behaviour:
 *   -DHOSTILE_SEGV              a segfault in fmi2DoStep from t >= HOSTILE_AT
 *   -DHOSTILE_EXIT              exit(3) in fmi2DoStep from t >= HOSTILE_AT
 *   -DHOSTILE_ABORT             abort() in fmi2Instantiate
 *   -DHOSTILE_HANG              fmi2DoStep never returns from t >= HOSTILE_AT (SIGINT and
 *                               SIGTERM ignored); it writes the file "hanging" into its
 *                               resources folder first, so a test knows it is in the call
 *   -DHOSTILE_FATAL             fmi2DoStep returns fmi2Fatal from t >= HOSTILE_AT, no message
 *   -DHOSTILE_CHATTY            every call prints to stdout and stderr and logs 1 kB
 *   -DHOSTILE_SETREAL           fmi2SetReal returns fmi2Error, no message, once a step has
 *                               reached t >= HOSTILE_AT
 *   -DHOSTILE_FLOOD             every fmi2DoStep logs HOSTILE_FLOOD_MESSAGES messages of
 *                               HOSTILE_FLOOD_BYTES bytes (1 MB per step by default), the
 *                               k-th since instantiation starting "flood k "
 */
#include <dlfcn.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef HOSTILE_AT
#define HOSTILE_AT 0.005
#endif
#ifndef HOSTILE_FLOOD_MESSAGES
#define HOSTILE_FLOOD_MESSAGES 100
#endif
#ifndef HOSTILE_FLOOD_BYTES
#define HOSTILE_FLOOD_BYTES 10240
#endif

typedef void (*logger_t)(void *, const char *, int, const char *, const char *, ...);
typedef struct { logger_t logger; void *allocate, *release, *step_finished, *env; } callbacks_t;

static void *real;
static const callbacks_t *cbs;
static char resources_dir[4096];
static double now; /* the start of the last fmi2DoStep */

#define REAL(name, type) ((type)dlsym(real, #name))

static void chat(void *c, const char *call) {
#ifdef HOSTILE_CHATTY
    static char big[1024];
    memset(big, 'x', sizeof big - 1);
    printf("HOSTILE stdout from %s\n", call);
    fprintf(stderr, "HOSTILE stderr from %s\n", call);
    fflush(stdout);
    if (cbs && cbs->logger) cbs->logger(cbs->env, "hostile", 0, "chat", big);
#else
    (void)c; (void)call;
#endif
}

void *fmi2Instantiate(const char *name, int type, const char *guid, const char *resources,
                      const callbacks_t *callbacks, int visible, int logging) {
    char path[4096];
    const char *dir = strncmp(resources, "file://", 7) == 0 ? resources + 7 : resources;
#ifdef HOSTILE_ABORT
    abort();
#endif
    cbs = callbacks;
    snprintf(resources_dir, sizeof resources_dir, "%s", dir);
    snprintf(path, sizeof path, "%s/real.so", dir);
    real = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!real) return NULL;
    chat(NULL, "fmi2Instantiate");
    return REAL(fmi2Instantiate, void *(*)(const char *, int, const char *, const char *,
                                           const callbacks_t *, int, int))(
        name, type, guid, resources, callbacks, visible, logging);
}

#define FORWARD0(name) \
    int name(void *c) { chat(c, #name); return REAL(name, int (*)(void *))(c); }
FORWARD0(fmi2EnterInitializationMode)
FORWARD0(fmi2ExitInitializationMode)
FORWARD0(fmi2Terminate)
FORWARD0(fmi2Reset)

#define FORWARD_VALUES(name, type) \
    int name(void *c, const unsigned *vr, size_t n, type *v) { \
        chat(c, #name); return REAL(name, int (*)(void *, const unsigned *, size_t, type *))(c, vr, n, v); }
FORWARD_VALUES(fmi2GetReal, double)
#ifdef HOSTILE_SETREAL
int fmi2SetReal(void *c, const unsigned *vr, size_t n, const double *v) {
    if (now >= HOSTILE_AT) return 3;
    return REAL(fmi2SetReal, int (*)(void *, const unsigned *, size_t, const double *))(
        c, vr, n, v);
}
#else
FORWARD_VALUES(fmi2SetReal, double)
#endif
FORWARD_VALUES(fmi2SetInteger, int)
FORWARD_VALUES(fmi2SetBoolean, int)

int fmi2SetupExperiment(void *c, int tol_defined, double tol, double start, int stop_defined,
                        double stop) {
    chat(c, "fmi2SetupExperiment");
    return REAL(fmi2SetupExperiment, int (*)(void *, int, double, double, int, double))(
        c, tol_defined, tol, start, stop_defined, stop);
}

static void flood(void) {
#ifdef HOSTILE_FLOOD
    static char text[HOSTILE_FLOOD_BYTES + 1];
    static unsigned long k;
    int i, n;
    for (i = 0; i < HOSTILE_FLOOD_MESSAGES; i++) {
        n = snprintf(text, sizeof text, "flood %lu ", k++);
        if (n < HOSTILE_FLOOD_BYTES) memset(text + n, 'x', HOSTILE_FLOOD_BYTES - n);
        text[HOSTILE_FLOOD_BYTES] = 0;
        if (cbs && cbs->logger) cbs->logger(cbs->env, "hostile", 0, "flood", text);
    }
#endif
}

int fmi2DoStep(void *c, double t, double h, int new_step) {
    chat(c, "fmi2DoStep");
    flood();
    now = t;
    if (t >= HOSTILE_AT) {
#ifdef HOSTILE_SEGV
        *(volatile int *)0 = 1;
#endif
#ifdef HOSTILE_EXIT
        exit(3);
#endif
#ifdef HOSTILE_HANG
        char marker[4200];
        FILE *f;
        signal(SIGINT, SIG_IGN);
        signal(SIGTERM, SIG_IGN);
        snprintf(marker, sizeof marker, "%s/hanging", resources_dir);
        if ((f = fopen(marker, "w")) != NULL) fclose(f);
        for (;;) pause();
#endif
#ifdef HOSTILE_FATAL
        return 4;
#endif
    }
    return REAL(fmi2DoStep, int (*)(void *, double, double, int))(c, t, h, new_step);
}

void fmi2FreeInstance(void *c) {
    chat(c, "fmi2FreeInstance");
    REAL(fmi2FreeInstance, void (*)(void *))(c);
}

/* The rest of the FMI 2.0 co-simulation API, which the master never calls, refuses
 * (fmi2Error), so that fmpy, which binds every function, loads the plant in process. */
const char *fmi2GetTypesPlatform(void) { return "default"; }
const char *fmi2GetVersion(void) { return "2.0"; }
#define REFUSED(name) int name(void *c) { (void)c; return 3; }
REFUSED(fmi2SetDebugLogging)
REFUSED(fmi2GetInteger)
REFUSED(fmi2GetBoolean)
REFUSED(fmi2GetString)
REFUSED(fmi2SetString)
REFUSED(fmi2GetFMUstate)
REFUSED(fmi2SetFMUstate)
REFUSED(fmi2FreeFMUstate)
REFUSED(fmi2SerializedFMUstateSize)
REFUSED(fmi2SerializeFMUstate)
REFUSED(fmi2DeSerializeFMUstate)
REFUSED(fmi2GetDirectionalDerivative)
REFUSED(fmi2SetRealInputDerivatives)
REFUSED(fmi2GetRealOutputDerivatives)
REFUSED(fmi2CancelStep)
REFUSED(fmi2GetStatus)
REFUSED(fmi2GetRealStatus)
REFUSED(fmi2GetIntegerStatus)
REFUSED(fmi2GetBooleanStatus)
REFUSED(fmi2GetStringStatus)
