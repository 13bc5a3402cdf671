/*
 * host_common.h - what the C test hosts host.c (FMI 2), host3.c (FMI 3) and
 * null_component_host.c share:
 * loading a shared library (dlopen, or LoadLibrary on Windows), reading a text
 * file, and finding an attribute in a modelDescription.xml by a string search
 * (enough for these well-formed files).  Every failure prints one line, prefixed
 * with HOST_NAME (which the including host defines), and exits with status 2.
 * Only static inline functions: a host that uses some of them warns about none.
 */
#ifndef HOST_COMMON_H
#define HOST_COMMON_H

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef HOST_NAME
#error "define HOST_NAME before including host_common.h"
#endif

#ifdef _WIN32
static inline void *open_library(const char *path) { return (void *)LoadLibraryA(path); }
static inline void *library_symbol(void *library, const char *name) {
    union { FARPROC f; void *p; } u; /* the same pun as the hosts' LOAD, the other way */
    u.f = GetProcAddress((HMODULE)library, name);
    return u.p;
}
static inline void close_library(void *library) { FreeLibrary((HMODULE)library); }
static inline const char *library_error(void) { return "LoadLibrary/GetProcAddress failed"; }
#else
static inline void *open_library(const char *path) {
    return dlopen(path, RTLD_NOW | RTLD_LOCAL);
}
static inline void *library_symbol(void *library, const char *name) {
    return dlsym(library, name);
}
static inline void close_library(void *library) { dlclose(library); }
static inline const char *library_error(void) { return dlerror(); }
#endif

/* The whole file at path, NUL-terminated (free it), or NULL. */
static inline char *read_text(const char *path) {
    FILE *f = fopen(path, "rb");
    char *text;
    long n;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    text = (char *)calloc((size_t)n + 1, 1);
    if (text && fread(text, 1, (size_t)n, f) != (size_t)n) {
        free(text);
        text = NULL;
    }
    fclose(f);
    return text;
}

/* The symbol name of library, or exits. */
static inline void *symbol(void *library, const char *name) {
    void *s = library_symbol(library, name);
    if (!s) {
        fprintf(stderr, HOST_NAME ": missing symbol %s: %s\n", name, library_error());
        exit(2);
    }
    return s;
}

/* The value of attribute "attribute" (the text after attribute=") of the model
 * description text, copied into out (size n), or exits. */
static inline void attribute(const char *text, const char *attribute, char *out, size_t n) {
    char pattern[64];
    const char *g;
    size_t len;
    snprintf(pattern, sizeof pattern, "%s=\"", attribute);
    g = strstr(text, pattern);
    if (!g) {
        fprintf(stderr, HOST_NAME ": no %s in modelDescription.xml\n", attribute);
        exit(2);
    }
    g += strlen(pattern);
    len = strcspn(g, "\"");
    if (len >= n) len = n - 1;
    memcpy(out, g, len);
    out[len] = '\0';
}

#endif
