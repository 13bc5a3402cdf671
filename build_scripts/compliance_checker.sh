#!/usr/bin/env bash
# Build the FMU Compliance Checker (modelica-tools/FMUComplianceChecker) from local source
# folders and run it on FMI 2 FMUs with each FMU's own DefaultExperiment.
#
# Optional tool: never called by the tests, `make` or CI. It needs cmake, a C/C++ compiler and
# two source checkouts: the checker and the FMI Library (modelon-community/fmi-library) at the
# tag the checker pins (2.0.3). The checker's CMake clones FMIL from GitHub; here it is pointed at
# the local FMIL folder instead, so nothing is downloaded.
#
# usage: build_scripts/compliance_checker.sh CHECKER_SRC FMIL_SRC BUILD_DIR [FMU ...]
#   CHECKER_SRC  checkout of FMUComplianceChecker
#   FMIL_SRC     git checkout of fmi-library (must contain tag 2.0.3)
#   BUILD_DIR    scratch folder outside the repository (build tree, binary, logs)
#   FMU ...      FMI 2 FMUs to check; default models/native/*.fmu models/python/*.fmu
# An FMU with both interfaces is checked once per interface: co-simulation (-k cs) with the
# communication step of its DefaultExperiment, Model Exchange (-k me) with the checker's own
# explicit Euler at the step $ME_STEP (default 0.001 s).  Euler is first order and unstabilised:
# over EmbodiedActuator's 100 s horizon at 0.01 s it drifts off the manifold until the stiffness
# reaches 0 (t = 24.76 s), where the FMU answers fmi2Discard as it should; 0.001 s stays inside.
# A pythonfmu FMU's binary does not link libpython (it expects a Python host process), so for an
# FMU with resources/slavemodule.txt (pythonfmu) the checker runs with LD_PRELOAD set to the libpython of
# $PYTHON (default python3); without it the FMU fails to load (undefined symbol _Py_NoneStruct).
# Exit status: 0 when every FMU's check ends without error, 1 otherwise, 2 on bad usage.
set -euo pipefail

if [ $# -lt 3 ]; then
    awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" >&2
    exit 2
fi
checker_src=$(realpath "$1"); fmil_src=$(realpath "$2"); build=$(realpath -m "$3"); shift 3
for d in "$checker_src/CMakeLists.txt" "$fmil_src/.git"; do
    [ -e "$d" ] || { echo "error: not found: $d" >&2; exit 2; }
done
if [ $# -eq 0 ]; then set -- models/native/*.fmu models/python/*.fmu; fi

bin="$build/install/fmuCheck.linux64"
if [ ! -x "$bin" ]; then
    mkdir -p "$build"
    rm -rf "$build/src"
    cp -r "$checker_src" "$build/src"
    # Point the ExternalProject at the local FMIL checkout instead of GitHub.
    sed -i "s|GIT_REPOSITORY \"https://github.com/modelon-community/fmi-library.git\"|GIT_REPOSITORY \"$fmil_src\"|" \
        "$build/src/CMakeLists.txt"
    grep -q "GIT_REPOSITORY \"$fmil_src\"" "$build/src/CMakeLists.txt" \
        || { echo "error: could not redirect the FMIL download in the checker's CMakeLists.txt" >&2; exit 1; }
    mkdir -p "$build/build"
    (cd "$build/build" \
        && cmake -DFMUCHK_INSTALL_PREFIX="$build/install" -DCMAKE_BUILD_TYPE=Release \
                 -DCMAKE_C_FLAGS="-fcommon -Wno-implicit-function-declaration" ../src \
        && make -j2 install) > "$build/build.log" 2>&1 \
        || { echo "error: checker build failed, see $build/build.log" >&2; tail -20 "$build/build.log" >&2; exit 1; }
fi

# DefaultExperiment of an FMU: "start stop step" (empty fields when absent).
default_experiment() {
    unzip -p "$1" modelDescription.xml | python3 -c '
import sys, xml.etree.ElementTree as ET
d = ET.fromstring(sys.stdin.buffer.read()).find("DefaultExperiment")
a = {} if d is None else d.attrib
print(a.get("startTime", "0"), a.get("stopTime", ""), a.get("stepSize", ""))'
}

# run_check FMU KIND NAME INTERFACE STEP: one checker run (-k INTERFACE) and its summary line.
run_check() {
    local fmu=$1 kind=$2 name=$3 interface=$4 step=$5 tag="$2-$3-$4" preload="" rc
    local args=(-k "$interface" -l 3 -o "$build/runs/$tag.csv")
    [ -n "$stop" ] && args+=(-s "$stop")
    [ -n "$step" ] && args+=(-h "$step")
    local log="$build/runs/$tag.log"
    if unzip -l "$fmu" | grep 'resources/slavemodule.txt' > /dev/null; then
        preload=$("${PYTHON:-python3}" -c 'import sysconfig as s, os
print(os.path.join(s.get_config_var("LIBDIR"), s.get_config_var("LDLIBRARY")))')
    fi
    set +e
    if [ -n "$preload" ]; then
        LD_PRELOAD="$preload" "$bin" "${args[@]}" -e "$log" "$fmu"
    else
        "$bin" "${args[@]}" -e "$log" "$fmu"
    fi
    rc=$?
    set -e
    local errors warnings rows
    errors=$(grep -c "\[ERROR\]\|\[FATAL\]" "$log" || true)
    warnings=$(grep -c "\[WARNING\]" "$log" || true)
    rows=$(($(wc -l < "$build/runs/$tag.csv" 2>/dev/null || echo 1) - 1))
    printf '%-8s %-22s %-2s rc=%d errors=%d warnings=%d rows=%d (stop=%s step=%s)\n' \
        "$kind" "$name" "$interface" "$rc" "$errors" "$warnings" "$rows" "${stop:-?}" "${step:-?}"
    [ "$rc" -eq 0 ] && [ "$errors" -eq 0 ] || status=1
}

status=0
mkdir -p "$build/runs"
for fmu in "$@"; do
    [ -f "$fmu" ] || { echo "error: FMU not found: $fmu" >&2; status=1; continue; }
    name=$(basename "$fmu" .fmu); kind=$(basename "$(dirname "$fmu")")
    read -r start stop step <<< "$(default_experiment "$fmu")"
    run_check "$fmu" "$kind" "$name" cs "$step"
    if unzip -p "$fmu" modelDescription.xml | grep -q '<ModelExchange'; then
        run_check "$fmu" "$kind" "$name" me "${ME_STEP:-0.001}"
    fi
done
exit $status
