"""The binary of the pythonfmu FMUs (fmu_src/python/fmi2_forward.c, built by
vsa_embody.fmubuild.python_fmus.install_forwarder): every FMI 2.0 function exported, a NULL
component refused with fmi2Error instead of a crash, compiled through the compile cache.

The forwarding itself is what every other pythonfmu test runs through (fmpy, our master,
ecos in tests/test_ssp.py)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest

from vsa_embody.fmubuild.native import fmi_headers_dir, platform_folder
from vsa_embody.fmubuild.python_fmus import EXPORT_LIBRARY

HERE = Path(__file__).parent
FMI2_ERROR = 3

#: The child: load the FMU's binary, call every function of ``names`` that takes a component
#: with a NULL one, and fmi2DoStep / fmi2Reset with their exact signatures; then instantiate
#: a copy of the binary that has no export library next to it; print what came back.
CHILD = textwrap.dedent("""
    import ctypes, json, sys
    lib = ctypes.CDLL(sys.argv[1])
    exported = json.loads(sys.argv[2])
    takes_component = json.loads(sys.argv[3])
    out = {"missing": [n for n in exported if not hasattr(lib, n)], "status": {}}
    for name in takes_component:
        f = getattr(lib, name)
        f.argtypes = [ctypes.c_void_p]
        f.restype = None if name == "fmi2FreeInstance" else ctypes.c_int
        out["status"][name] = f(None)
    lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    out["fmi2DoStep"] = lib.fmi2DoStep(None, 0.0, 1e-3, 1)
    lib.fmi2Reset.argtypes = [ctypes.c_void_p]
    out["fmi2Reset"] = lib.fmi2Reset(None)
    alone = ctypes.CDLL(sys.argv[4])
    logger = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int,
                              ctypes.c_char_p, ctypes.c_char_p)
    log = []
    keep = logger(lambda _e, _n, status, _c, text: log.append([status, text.decode()]))
    callbacks = (ctypes.c_void_p * 5)(ctypes.cast(keep, ctypes.c_void_p))
    alone.fmi2Instantiate.restype = ctypes.c_void_p
    out["alone"] = alone.fmi2Instantiate(b"x", 1, b"", b"file:///nowhere", callbacks, 0, 1)
    out["log"] = log
    print(json.dumps(out))
""")


def fmi2_functions() -> tuple[list[str], list[str]]:
    """(every function fmi2Functions.h declares, those whose first parameter is the
    component), read from fmpy's FMI 2.0 headers."""
    folder = fmi_headers_dir()
    declared = re.findall(r"FMI2_Export\s+(fmi2\w+)TYPE\s+(fmi2\w+)\s*;",
                          (folder / "fmi2Functions.h").read_text())
    assert declared and all(t == n for t, n in declared)
    typedefs = (folder / "fmi2FunctionTypes.h").read_text()
    component = set(re.findall(r"typedef[^;]*?\b(fmi2\w+)TYPE\s*\(\s*fmi2Component\b",
                               typedefs))
    return [n for n, _ in declared], [n for n, _ in declared if n in component]


def test_the_headers_list_44_functions_41_with_a_component():
    exported, takes_component = fmi2_functions()
    assert len(exported) == 44 and len(takes_component) == 41
    assert set(exported) - set(takes_component) == {
        "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate"}


@pytest.mark.subprocess
def test_a_null_component_gives_fmi2error_not_a_signal(models, tmp_path):
    fmu = models / "python" / "VsaActuator.fmu"
    folder, suffix = platform_folder()
    with zipfile.ZipFile(fmu) as z:
        z.extractall(tmp_path, [f"binaries/{folder}/VsaActuator{suffix}",
                                f"binaries/{folder}/{EXPORT_LIBRARY}{suffix}"])
    exported, takes_component = fmi2_functions()
    binary = tmp_path / "binaries" / folder / f"VsaActuator{suffix}"
    alone = tmp_path / "alone" / binary.name
    alone.parent.mkdir()
    shutil.copyfile(binary, alone)
    child = subprocess.run([sys.executable, "-c", CHILD, str(binary), json.dumps(exported),
                            json.dumps(takes_component), str(alone)],
                           capture_output=True, text=True, timeout=60)
    assert child.returncode == 0, (child.returncode, child.stderr)
    assert child.stderr == ""  # no logger: nothing is written anywhere
    out = json.loads(child.stdout)
    assert out["missing"] == []
    assert out["fmi2DoStep"] == FMI2_ERROR and out["fmi2Reset"] == FMI2_ERROR
    statuses = {n: s for n, s in out["status"].items() if n != "fmi2FreeInstance"}
    assert len(statuses) == 40 and set(statuses.values()) == {FMI2_ERROR}, statuses
    # the export library is looked for next to the binary, and its absence is logged
    assert out["alone"] is None
    [[status, text]] = out["log"]
    assert status == FMI2_ERROR and "cannot load" in text, text
    assert str(alone.parent / f"{EXPORT_LIBRARY}{suffix}") in text, text


@pytest.mark.subprocess  # the cache's key preprocesses the source
def test_the_forwarder_is_taken_from_the_compile_cache(models, python_fmu_builder,
                                                       compiler_runs, tmp_path):
    """The session's build stored the forwarder; a pythonfmu build through that cache
    compiles nothing and ships the same binary next to pythonfmu's export library."""
    from vsa_embody.fmubuild.cache import models_cache
    folder, suffix = platform_folder()
    out = python_fmu_builder(HERE / "fmus" / "renamed_actuator.py",
                             tmp_path / "RenamedActuator.fmu", cache=models_cache(models))
    assert compiler_runs == []
    with zipfile.ZipFile(out) as z, zipfile.ZipFile(models / "python" / "VsaActuator.fmu") as ref:
        assert (z.read(f"binaries/{folder}/RenamedActuator{suffix}")
                == ref.read(f"binaries/{folder}/VsaActuator{suffix}"))
        assert (z.read(f"binaries/{folder}/{EXPORT_LIBRARY}{suffix}")
                == ref.read(f"binaries/{folder}/{EXPORT_LIBRARY}{suffix}"))
