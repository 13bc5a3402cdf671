#!/bin/sh
# System packages vsa-embody needs beyond Python: a C compiler and make (for the
# native FMUs and the C test host), libtbb12 (the ecos co-simulation engine of
# the test dependency ecospy), and the cross toolchains of the native FMUs' other
# platforms with what runs their binaries here: mingw-w64 (Windows x86_64) and
# wine64, gcc-aarch64-linux-gnu with its C library (Linux aarch64) and qemu-user.
# The macOS binaries are built by zig (the Python package ziglang).  Debian/Ubuntu;
# run as root.  Installs only what is missing, then prepares the wine prefix the
# tests use (the first start of wine in a fresh prefix takes ~5-20 s).
set -e
missing=""
need() {  # need COMMAND-OR-FILE PACKAGE
    if ! command -v "$1" >/dev/null 2>&1 && [ ! -e "$1" ]; then
        missing="$missing $2"
    fi
}
if ! command -v cc >/dev/null 2>&1 || ! command -v make >/dev/null 2>&1; then
    missing="build-essential"
fi
if ! ldconfig -p 2>/dev/null | grep -q 'libtbb\.so\.12'; then
    missing="$missing libtbb12"
fi
need x86_64-w64-mingw32-gcc gcc-mingw-w64-x86-64
need aarch64-linux-gnu-gcc gcc-aarch64-linux-gnu
need /usr/aarch64-linux-gnu/lib/libc.so.6 libc6-dev-arm64-cross
need qemu-aarch64 qemu-user
need /usr/lib/wine/wine64 wine64
if [ -n "$missing" ]; then
    apt-get update
    # shellcheck disable=SC2086  # the list is meant to split into package names
    apt-get install -y --no-install-recommends $missing
fi
echo "system dependencies present: $(cc --version | head -n 1), libtbb12," \
     "$(x86_64-w64-mingw32-gcc --version | head -n 1)," \
     "$(aarch64-linux-gnu-gcc --version | head -n 1), $(qemu-aarch64 --version | head -n 1)"
# The wine prefix of tests/native/test_cross_platforms.py ($VSA_EMBODY_WINEPREFIX or
# ~/.cache/vsa-embody/wine), initialised once so the tests do not pay for it.
prefix="${VSA_EMBODY_WINEPREFIX:-${HOME:-/root}/.cache/vsa-embody/wine}"
if [ ! -f "$prefix/system.reg" ]; then
    mkdir -p "$prefix"
    WINEPREFIX="$prefix" WINEDEBUG=-all /usr/lib/wine/wine64 wineboot -i >/dev/null 2>&1 || \
        echo "warning: could not initialise the wine prefix $prefix" >&2
    WINEPREFIX="$prefix" /usr/lib/wine/wineserver -w 2>/dev/null || true
    echo "wine prefix initialised: $prefix"
fi
