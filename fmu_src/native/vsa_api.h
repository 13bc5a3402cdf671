/*
 * vsa_api.h - linkage of the equation functions (vsa_equations.c, vsa_physical.c).
 *
 * Hidden inside an FMU binary, so only the fmi2* functions are exported (see
 * common/fmu.h); the equation tests build an equations file alone with
 * -DVSA_API= to call it through ctypes.
 */
#ifndef VSA_API_H
#define VSA_API_H

#ifndef VSA_API
#if defined(__GNUC__) && !defined(_WIN32)
#define VSA_API __attribute__((visibility("hidden")))
#else
#define VSA_API
#endif
#endif

#endif /* VSA_API_H */
