"""Which toolchain builds the forwarder of each binary a pythonfmu FMU carries
(vsa_embody.fmubuild.python_fmus.install_forwarder), checked with every compiler replaced
by a stub: the platform is read from each binary's header (pythonfmu names its folders
linux64, win64, darwin64 whatever the machine), and a binary whose platform has no
toolchain, or is none of ours, stays pythonfmu's own and is reported."""

from __future__ import annotations

import struct
import zipfile
from pathlib import Path

from vsa_embody.fmubuild import native, python_fmus
from vsa_embody.fmubuild.platforms import binary_platform
from vsa_embody.fmubuild.python_fmus import EXPORT_LIBRARY, install_forwarder

DESCRIPTION = b"""<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{x}">
  <CoSimulation modelIdentifier="M"/>
</fmiModelDescription>"""


def elf(machine: int) -> bytes:
    return b"\x7fELF" + bytes(14) + struct.pack("<H", machine) + bytes(40)


def pe(machine: int) -> bytes:
    return b"MZ" + bytes(0x3A) + struct.pack("<I", 0x40) + b"PE\0\0" + struct.pack("<H", machine)


def macho(cpu: int) -> bytes:
    return struct.pack("<Ii", 0xFEEDFACF, cpu) + bytes(24)


#: pythonfmu's binaries in the FMU: Linux and Windows x86_64 as its PyPI package ships them,
#: an arm64 library in darwin64 as a pythonfmu built on an Apple silicon Mac names it, and
#: a universal (fat) macOS library, which is none of our platforms.
SHIPPED = {"binaries/linux64/M.so": elf(62), "binaries/win64/M.dll": pe(0x8664),
           "binaries/darwin64/M.dylib": macho(0x0100000C),
           "binaries/darwin-fat/M.dylib": struct.pack(">I", 0xCAFEBABE) + bytes(28)}


def test_each_binary_gets_the_forwarder_of_its_own_platform(tmp_path: Path,
                                                             monkeypatch) -> None:
    assert [getattr(binary_platform(d), "name", None) for d in SHIPPED.values()] == [
        "x86_64-linux", "x86_64-windows", "aarch64-darwin", None]
    fmu = tmp_path / "M.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", DESCRIPTION)
        for name, data in SHIPPED.items():
            z.writestr(name, data)
        z.writestr("resources/slavemodule.txt", "m")
    runs: list[list[str]] = []

    def stub(cmd, what):
        runs.append(list(cmd))
        out = Path(cmd[cmd.index("-o") + 1])
        out.write_bytes(f"forwarder by {cmd[0]}".encode())

    def toolchain(platform, host_cc=None):
        if platform.system == "windows":
            return None, "x86_64-w64-mingw32-gcc not found"
        return f"cc-for-{platform.name}", ""

    monkeypatch.setattr(native, "run_compiler", stub)
    monkeypatch.setattr(python_fmus, "toolchain", toolchain)
    gaps = install_forwarder(fmu)
    assert gaps == {"win64": "x86_64-w64-mingw32-gcc not found",
                    "darwin-fat": "its format or architecture is none of x86_64-linux, "
                                  "aarch64-linux, x86_64-windows, x86_64-darwin, "
                                  "aarch64-darwin"}
    with zipfile.ZipFile(fmu) as z:
        files = {n: z.read(n) for n in z.namelist()}
    assert files["binaries/linux64/M.so"] == b"forwarder by cc-for-x86_64-linux"
    assert files[f"binaries/linux64/{EXPORT_LIBRARY}.so"] == SHIPPED["binaries/linux64/M.so"]
    assert files["binaries/darwin64/M.dylib"] == b"forwarder by cc-for-aarch64-darwin"
    assert (files[f"binaries/darwin64/{EXPORT_LIBRARY}.dylib"]
            == SHIPPED["binaries/darwin64/M.dylib"])
    # the two without a forwarder are left exactly as pythonfmu shipped them
    for name in ("binaries/win64/M.dll", "binaries/darwin-fat/M.dylib"):
        assert files[name] == SHIPPED[name]
    assert not any(n.startswith(("binaries/win64/", "binaries/darwin-fat/")) and
                   EXPORT_LIBRARY in n for n in files)
    assert files["resources/slavemodule.txt"] == b"m"
    [linux, darwin] = runs
    assert '-DFORWARD_LIBRARY="libpythonfmu-export.so"' in linux and "-ldl" in linux
    assert '-DFORWARD_LIBRARY="libpythonfmu-export.dylib"' in darwin
    assert "-Wl,-install_name,@rpath/M.dylib" in darwin and "-Wno-strict-prototypes" in darwin


def test_windows_links_no_posix_library(tmp_path: Path, monkeypatch) -> None:
    fmu = tmp_path / "M.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", DESCRIPTION)
        z.writestr("binaries/win64/M.dll", SHIPPED["binaries/win64/M.dll"])
    runs: list[list[str]] = []

    def stub(cmd, what):
        runs.append(list(cmd))
        Path(cmd[cmd.index("-o") + 1]).write_bytes(b"dll")

    monkeypatch.setattr(native, "run_compiler", stub)
    monkeypatch.setattr(python_fmus, "toolchain", lambda p, host_cc=None: ("mingw", ""))
    assert install_forwarder(fmu) == {}
    [cmd] = runs
    assert cmd[0] == "mingw" and '-DFORWARD_LIBRARY="libpythonfmu-export.dll"' in cmd
    assert not {"-ldl", "-lpthread"} & set(cmd)
    with zipfile.ZipFile(fmu) as z:
        assert z.read("binaries/win64/M.dll") == b"dll"
        assert z.read(f"binaries/win64/{EXPORT_LIBRARY}.dll") == SHIPPED["binaries/win64/M.dll"]


def test_build_fmus_reports_a_pythonfmu_binary_left_as_pythonfmu_built_it(monkeypatch):
    """What pythonfmu's installed package ships (linux64, win64) without mingw-w64: the win64
    library is the one gap, and that is what ``build-fmus`` lists."""
    def toolchain(platform, host_cc=None):
        if platform.system == "windows":
            return None, "x86_64-w64-mingw32-gcc not found"
        return "cc", ""

    monkeypatch.setattr(python_fmus, "toolchain", toolchain)
    assert python_fmus.forwarder_gaps() == {"win64": "x86_64-w64-mingw32-gcc not found"}
