"""The platforms a native FMU carries binaries for, and the toolchain that builds each.

Five platforms, each with its FMI 3.0 platform tuple and its FMI 2.0 binaries folder:

=================  ================  ===============  ================================
FMI 3.0 tuple      FMI 2.0 folder    library          compiler
=================  ================  ===============  ================================
x86_64-linux       linux64           ``.so``          ``cc`` (``$CC``) on x86_64 Linux,
                                                      else ``x86_64-linux-gnu-gcc``
aarch64-linux      aarch64-linux     ``.so``          ``cc`` on aarch64 Linux, else
                                                      ``aarch64-linux-gnu-gcc``
x86_64-windows     win64             ``.dll``         ``x86_64-w64-mingw32-gcc``
x86_64-darwin      darwin64          ``.dylib``       ``python -m ziglang cc -target
                                                      x86_64-macos``
aarch64-darwin     aarch64-darwin    ``.dylib``       ``python -m ziglang cc -target
                                                      aarch64-macos``
=================  ================  ===============  ================================

FMI 2.0.4 standardises ``win64``, ``linux64`` and ``darwin64`` for 64-bit x86 and says that
any other platform uses the FMI 3.0 platform tuple, hence ``aarch64-linux`` and
``aarch64-darwin`` in the FMI 2 FMUs too.  The cross compilers come from Debian
(``gcc-mingw-w64-x86-64``, ``gcc-aarch64-linux-gnu``: ``build_scripts/install_system_deps.sh``)
and the macOS one from PyPI (``ziglang``, a dependency of the package); the sources build
unchanged with the release flags on each.

:func:`resolve` turns requested platform names into :class:`Target` s (a platform with the
command of its compiler) and says, for each platform it leaves out, why.
"""

from __future__ import annotations

import importlib.util
import os
import shlex
import shutil
import struct
import sys
from dataclasses import dataclass

from ..errors import ProblemError


@dataclass(frozen=True)
class Platform:
    """One platform: FMI 3.0 tuple, FMI 2.0 binaries folder, shared library suffix."""

    name: str
    fmi2: str
    suffix: str

    @property
    def arch(self) -> str:
        return self.name.partition("-")[0]

    @property
    def system(self) -> str:
        return self.name.partition("-")[2]

    def folder(self, fmi: int) -> str:
        """The binaries folder of FMI version ``fmi`` (2 or 3)."""
        return self.fmi2 if fmi == 2 else self.name


#: Every platform a native FMU carries, in the order of the table above.
PLATFORMS: tuple[Platform, ...] = (
    Platform("x86_64-linux", "linux64", ".so"),
    Platform("aarch64-linux", "aarch64-linux", ".so"),
    Platform("x86_64-windows", "win64", ".dll"),
    Platform("x86_64-darwin", "darwin64", ".dylib"),
    Platform("aarch64-darwin", "aarch64-darwin", ".dylib"),
)
BY_NAME = {p.name: p for p in PLATFORMS}
#: What the project's tests do with each platform's binaries (tests/native/
#: test_cross_platforms.py; docs/native-fmus.md), for the ReadMe of the cross-check tree.
TESTED = {
    "x86_64-linux": "the whole test suite: every FMU against its reference result in fmpy, "
                    "the C host (tests/native/host.c), sanitizers, FMI 3 through fmpy.",
    "aarch64-linux": "the FMI 2 and FMI 3 binaries of every native FMU run by the C hosts "
                     "(tests/native/host.c, host3.c) built with aarch64-linux-gnu-gcc under "
                     "qemu-user; every number equals the x86_64 Linux one to 1e-12.",
    "x86_64-windows": "the FMI 2 and FMI 3 binaries of every native FMU run by the C hosts "
                      "(tests/native/host.c, host3.c) built with mingw-w64 under wine; every "
                      "number equals the x86_64 Linux one to 1e-12.",
    "x86_64-darwin": "not run (no macOS here); built by zig cc; the Mach-O header, the export "
                     "of every function the FMI standard requires and the link to libSystem "
                     "only are checked.",
    "aarch64-darwin": "not run (no macOS here); built by zig cc; the Mach-O header, the "
                      "export of every function the FMI standard requires and the link to "
                      "libSystem only are checked.",
}
#: What ``--platform`` accepts besides the tuples: every platform with a toolchain, the host.
ALL, HOST = "all", "host"


@dataclass(frozen=True)
class Target:
    """A platform with the compiler command that builds for it (a shell-split string)."""

    platform: Platform
    cc: str

    @property
    def name(self) -> str:
        return self.platform.name

    @property
    def compile_flags(self) -> tuple[str, ...]:
        """Flags this target adds to the release flags.  zig's clang (the macOS targets)
        reports ``-Wstrict-prototypes`` in the FMI 3.0 standard's own
        ``fmi3FunctionTypes.h`` (two callback types declared with ``()``), which the FMU
        ships unchanged, so that one warning is off there."""
        if self.platform.system == "darwin":
            return ("-Wno-strict-prototypes",)
        return ()

    def link_flags(self, library_name: str) -> tuple[str, ...]:
        """Linker flags of the shared library ``library_name`` on this platform: a macOS
        library names itself ``@rpath/<name>`` (not the path it was linked at)."""
        if self.platform.system == "darwin":
            return (f"-Wl,-install_name,@rpath/{library_name}",)
        return ()


def host_platform() -> Platform:
    """The platform of this machine (fmpy's platform tuple); ProblemError if it is none
    of :data:`PLATFORMS`."""
    import fmpy

    found = BY_NAME.get(fmpy.platform_tuple)
    if found is None:
        raise ProblemError(f"this machine's platform {fmpy.platform_tuple} is none of "
                           f"{', '.join(BY_NAME)}")
    return found


#: ELF e_machine, PE Machine and Mach-O cputype of each architecture (the Mach-O one also
#: read by the tests' load-command reader, tests/native/binary_formats.py).
_ELF_MACHINES = {62: "x86_64", 183: "aarch64"}
_PE_MACHINES = {0x8664: "x86_64", 0xAA64: "aarch64"}
MACHO_CPUS = {0x01000007: "x86_64", 0x0100000C: "aarch64"}


def binary_platform(data: bytes) -> Platform | None:
    """The platform of :data:`PLATFORMS` the shared library ``data`` (its bytes, or at
    least its headers) is built for, read from its ELF, PE or 64-bit Mach-O header; None
    for anything else (a 32-bit or universal library, another architecture).

    A binaries folder does not say it: pythonfmu names its folder ``linux64``,
    ``win64`` or ``darwin64`` whatever the machine it was built on."""
    try:
        if data[:4] == b"\x7fELF":
            system, arch = "linux", _ELF_MACHINES.get(struct.unpack_from("<H", data, 18)[0])
        elif data[:2] == b"MZ":
            (pe,) = struct.unpack_from("<I", data, 0x3C)
            if data[pe:pe + 4] != b"PE\0\0":
                return None
            system = "windows"
            arch = _PE_MACHINES.get(struct.unpack_from("<H", data, pe + 4)[0])
        elif data[:4] == b"\xcf\xfa\xed\xfe":  # MH_MAGIC_64, little-endian
            system, arch = "darwin", MACHO_CPUS.get(struct.unpack_from("<i", data, 4)[0])
        else:
            return None
    except struct.error:  # cut short
        return None
    return BY_NAME.get(f"{arch}-{system}")


def _zig(target: str) -> tuple[str | None, str]:
    if importlib.util.find_spec("ziglang") is None:
        return None, "ziglang is not installed (pip install ziglang)"
    return f"{shlex.quote(sys.executable)} -m ziglang cc -target {target}", ""


def _gcc(command: str, package: str) -> tuple[str | None, str]:
    if shutil.which(command) is None:
        return None, (f"{command} not found (apt-get install {package}, or "
                      "build_scripts/install_system_deps.sh)")
    return command, ""


def toolchain(platform: Platform, host_cc: str | None = None) -> tuple[str | None, str]:
    """(compiler command, "") for ``platform``, or (None, why there is none).

    The host's compiler is ``host_cc`` or ``$CC`` or ``cc``.
    """
    if platform == host_platform():
        cc = host_cc or os.environ.get("CC", "cc")
        if shutil.which(shlex.split(cc)[0]) is None:
            return None, f"C compiler {cc!r} not found (install one or set CC)"
        return cc, ""
    if platform.system == "linux":
        return _gcc(f"{platform.arch}-linux-gnu-gcc", f"gcc-{platform.arch}-linux-gnu"
                    .replace("_", "-"))
    if platform.system == "windows":
        return _gcc("x86_64-w64-mingw32-gcc", "gcc-mingw-w64-x86-64")
    return _zig(f"{platform.arch}-macos")


def parse_platforms(names: list[str] | tuple[str, ...] | None) -> tuple[list[Platform], bool]:
    """(platforms, explicit) of the requested ``names``: ``all`` (or None) is every
    platform, only those with a toolchain (explicit False); ``host`` this machine's; a
    tuple names itself.  ProblemError names an unknown one."""
    if not names or list(names) == [ALL]:
        return list(PLATFORMS), False
    chosen: list[Platform] = []
    for name in names:
        if name == HOST:
            p = host_platform()
        elif name in BY_NAME:
            p = BY_NAME[name]
        else:
            raise ProblemError(f"unknown platform {name!r}; choose {ALL}, {HOST} or one of "
                               f"{', '.join(BY_NAME)}")
        if p not in chosen:
            chosen.append(p)
    return chosen, True


def resolve(names: list[str] | tuple[str, ...] | None = None, host_cc: str | None = None
            ) -> tuple[list[Target], dict[str, str]]:
    """(targets to build, {skipped platform: why}) of the requested platform ``names``
    (:func:`parse_platforms`).  With ``all`` a platform without a toolchain is skipped
    and reported; a platform named explicitly without one is a ProblemError, as is a
    request that leaves no platform at all."""
    platforms, explicit = parse_platforms(names)
    targets: list[Target] = []
    skipped: dict[str, str] = {}
    for p in platforms:
        cc, why = toolchain(p, host_cc)
        if cc is None:
            if explicit:
                raise ProblemError(f"cannot build for platform {p.name}: {why}")
            skipped[p.name] = why
        else:
            targets.append(Target(p, cc))
    if not targets:
        raise ProblemError("no platform has a toolchain: "
                           + "; ".join(f"{k}: {v}" for k, v in skipped.items()))
    return targets, skipped
