"""The Windows binary of the pythonfmu FMUs (binaries/win64/<modelIdentifier>.dll): our
forwarder fmu_src/python/fmi2_forward.c cross-built with mingw-w64 next to pythonfmu's
export library, run under wine by a C host (null_component_host.c) with no Python anywhere.

In one wine process: every one of the 44 fmi2 functions is exported; the 41 that take a
component answer a NULL one with fmi2Error (fmi2FreeInstance returns), each called through
its exact type; pythonfmu's export library is still not loaded after them (it is opened on
the first fmi2Instantiate, so these answers need no Python: the wine prefix has none, and
pythonfmu's own DLL does not even load there); a copy of the binary with no export
library beside it logs why fmi2Instantiate cannot load it and returns NULL; and a copy next
to a stand-in export library (fake_pythonfmu_export.c) forwards an instance's calls with
their arguments, answers fmi2Error for a function that library lacks, and unloads it when
it is unloaded itself.

Skipped where mingw-w64 or wine is missing (build_scripts/install_system_deps.sh installs
both), or where the session's build kept pythonfmu's own win64 binary for want of mingw.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
import zipfile
from pathlib import Path

import pytest
from kept_cache import KEPT_CACHE
from test_cross_platforms import HOST_FLAGS, WINE_PREFIX, _wine

from vsa_embody.fmubuild.cache import CompileCache, compiler_identity, digest
from vsa_embody.fmubuild.native import FMI_HEADERS, fmi_headers_dir
from vsa_embody.fmubuild.python_fmus import EXPORT_LIBRARY

pytestmark = pytest.mark.subprocess

MINGW = "x86_64-w64-mingw32-gcc"
HOST_SOURCE = Path(__file__).with_name("null_component_host.c")
FAKE_SOURCE = Path(__file__).with_name("fake_pythonfmu_export.c")
FMI2_ERROR = 3
#: The fmi2 functions that take a component (of the 44 the host looks up; the count is
#: checked against the FMI headers in tests/test_python_fmu_forwarder.py).
TAKES_COMPONENT = 41


def _mingw(source: Path, out: Path, *flags: str) -> Path:
    """``source`` built by mingw-w64 into ``out`` through the cross builds' compile cache
    (keyed by the toolchain, the flags, the source, the headers beside it and the FMI
    headers it includes)."""
    headers = fmi_headers_dir()
    flags = (*HOST_FLAGS, *flags)
    key = digest("mingw test program", compiler_identity((MINGW,)), *flags,
                 source.read_bytes(), *(h.read_bytes() for h in sorted(source.parent.glob("*.h"))),
                 *((headers / h).read_bytes() for h in FMI_HEADERS))
    cache = CompileCache(KEPT_CACHE)
    if not cache.fetch(key, out):
        proc = subprocess.run([MINGW, *flags, f"-I{headers}", str(source), "-o", str(out)],
                              capture_output=True, text=True)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        cache.store(key, out)
    return out


def test_a_null_component_gives_fmi2error_under_wine(models: Path, tmp_path: Path) -> None:
    wine = _wine()
    if shutil.which(MINGW) is None or wine is None:
        pytest.skip("mingw-w64 or wine64 not installed (build_scripts/install_system_deps.sh)")
    fmu = models / "python" / "VsaActuator.fmu"
    binary = "binaries/win64/VsaActuator.dll"
    export = f"binaries/win64/{EXPORT_LIBRARY}.dll"
    with zipfile.ZipFile(fmu) as z:
        if export not in z.namelist():
            pytest.skip("the build kept pythonfmu's own win64 binary (no mingw-w64 then)")
        z.extractall(tmp_path, [binary, export])
    for copy in ("alone", "forwarding"):
        (tmp_path / copy).mkdir()
        shutil.copyfile(tmp_path / binary, tmp_path / copy / "VsaActuator.dll")
    _mingw(FAKE_SOURCE, tmp_path / "forwarding" / f"{EXPORT_LIBRARY}.dll", "-shared")
    exe = _mingw(HOST_SOURCE, tmp_path / "null_component_host.exe")
    env = dict(os.environ, WINEPREFIX=str(WINE_PREFIX), WINEDEBUG="-all")
    WINE_PREFIX.mkdir(parents=True, exist_ok=True)
    # output to files, not pipes: the wineserver inherits them and outlives the run
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        proc = subprocess.run([wine, str(exe), binary.replace("/", "\\"),
                               r"alone\VsaActuator.dll", r"forwarding\VsaActuator.dll"],
                              cwd=tmp_path, stdout=out, stderr=err, timeout=120, env=env)
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read(), err.read()
    assert proc.returncode == 0, (proc.returncode, stdout, stderr)
    lines = stdout.splitlines()
    assert [line for line in lines if line.startswith("missing")] == []
    statuses = dict(re.findall(r"^status (\w+) (-?\d+)$", stdout, re.MULTILINE))
    assert len(statuses) == TAKES_COMPONENT - 1 and "freed" in lines  # FreeInstance is void
    assert set(statuses.values()) == {str(FMI2_ERROR)}, statuses
    assert {"fmi2DoStep", "fmi2Reset"} <= statuses.keys()
    assert "export-loaded 0" in lines
    # the copy alone logs why, naming the library it looked for next to itself
    assert "alone 0" in lines
    [log] = [line for line in lines if line.startswith("log ")]
    assert log.startswith(f"log {FMI2_ERROR} fmi2Instantiate: cannot load "), log
    assert rf"\alone\{EXPORT_LIBRARY}.dll: " in log, log
    # with an export library beside it: an instance, its calls forwarded with their
    # arguments, fmi2Error for a function the library lacks, the library unloaded with it
    forwarded = dict(re.findall(r"^forwarded (\w+) (.+)$", stdout, re.MULTILINE))
    assert forwarded == {"fmi2Instantiate": "1", "fmi2DoStep": "0", "fmi2Reset": "1",
                         "fmi2GetDerivatives": str(FMI2_ERROR), "fmi2GetReal": "0 42"}
    assert "unloaded-export 0" in lines
