/*
 * fake_pythonfmu_export.c - a stand-in for pythonfmu's export library, for the tests of the
 * pythonfmu FMUs' forwarder (fmu_src/python/fmi2_forward.c) where no Python can run (under
 * wine).  It answers so that the caller can tell a forwarded call and its arguments:
 * fmi2Instantiate gives an instance for the name "fake" only; fmi2DoStep is fmi2OK for
 * (0.5, 0.25, fmi2True) only; fmi2Reset is fmi2Warning; fmi2GetReal gives 42.  It has
 * no other function, so the forwarder answers those with fmi2Error.
 */
#include <string.h>

#include "fmi2Functions.h"

static int instance;

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String resources, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean logging) {
    (void)type, (void)guid, (void)resources, (void)functions, (void)visible, (void)logging;
    return name && strcmp(name, "fake") == 0 ? &instance : NULL;
}

void fmi2FreeInstance(fmi2Component c) { (void)c; }

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean new_step) {
    return c == &instance && t == 0.5 && h == 0.25 && new_step == fmi2True ? fmi2OK : fmi2Error;
}

fmi2Status fmi2Reset(fmi2Component c) { return c == &instance ? fmi2Warning : fmi2Error; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    (void)vr;
    if (c != &instance || nvr != 1) return fmi2Error;
    value[0] = 42.0;
    return fmi2OK;
}
