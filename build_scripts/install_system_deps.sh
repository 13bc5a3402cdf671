#!/bin/sh
# System packages vsa-embody needs beyond Python: a C compiler and make (for the
# native FMUs and the C test host), and libtbb12 (the ecos co-simulation engine of
# the test dependency ecospy).  Debian/Ubuntu; run as root.
set -e
missing=""
if ! command -v cc >/dev/null 2>&1 || ! command -v make >/dev/null 2>&1; then
    missing="build-essential"
fi
if ! ldconfig -p 2>/dev/null | grep -q 'libtbb\.so\.12'; then
    missing="$missing libtbb12"
fi
if [ -z "$missing" ]; then
    echo "system dependencies present: $(cc --version | head -n 1), libtbb12"
    exit 0
fi
apt-get update
# shellcheck disable=SC2086  # the list is meant to split into package names
apt-get install -y --no-install-recommends $missing
