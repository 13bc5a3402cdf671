#!/bin/sh
# System packages vsa-embody needs beyond Python: a C compiler and make (for the
# native FMUs and the C test host).  Debian/Ubuntu; run as root.
set -e
if command -v cc >/dev/null 2>&1 && command -v make >/dev/null 2>&1; then
    echo "system dependencies present: $(cc --version | head -n 1)"
    exit 0
fi
apt-get update
apt-get install -y --no-install-recommends build-essential
