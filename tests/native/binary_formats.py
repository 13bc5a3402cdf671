"""Read what the tests check of a shared library built for another platform, in plain Python.

The platform a binary is built for is :func:`vsa_embody.fmubuild.platforms.binary_platform`'s.

- :func:`macho_dylib`: a 64-bit Mach-O library's file type, the libraries it links
  (``LC_LOAD_DYLIB`` and its weak, re-export, lazy and upward kinds) and the symbols it
  exports (external, defined in a section, not private: what ``dlsym`` finds);
- :func:`required_functions`: the functions the FMI standard requires of a binary, read
  from the standard's headers.

Only the fields these checks need are read (the layouts of ``<mach-o/loader.h>`` and
``<mach-o/nlist.h>``).
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass
from pathlib import Path

from vsa_embody.fmubuild.platforms import MACHO_CPUS

MH_MAGIC_64 = 0xFEEDFACF
MH_DYLIB = 6
LC_SYMTAB = 0x2
#: LC_LOAD_DYLIB, LC_LOAD_WEAK_DYLIB, LC_REEXPORT_DYLIB, LC_LAZY_LOAD_DYLIB,
#: LC_LOAD_UPWARD_DYLIB: every way a library links another.
LINKING_COMMANDS = {0xC, 0x80000018, 0x8000001F, 0x20, 0x80000023}
N_STAB, N_PEXT, N_TYPE, N_EXT, N_SECT = 0xE0, 0x10, 0x0E, 0x01, 0x0E


@dataclass(frozen=True)
class MachODylib:
    cpu: str
    filetype: int
    linked: tuple[str, ...]
    exported: frozenset[str]


def macho_dylib(path: Path) -> MachODylib:
    """The header, linked libraries and exported symbols (without the leading ``_``) of
    the 64-bit little-endian Mach-O file ``path``."""
    data = path.read_bytes()
    magic, cpu, _sub, filetype, ncmds, _size, _flags, _res = struct.unpack_from("<IiiIIIII",
                                                                               data, 0)
    assert magic == MH_MAGIC_64, f"{path}: magic {magic:#x} is not MH_MAGIC_64"
    linked: list[str] = []
    exported: set[str] = set()
    offset = 32
    for _ in range(ncmds):
        cmd, cmdsize = struct.unpack_from("<II", data, offset)
        if cmd in LINKING_COMMANDS:
            (name_offset,) = struct.unpack_from("<I", data, offset + 8)
            raw = data[offset + name_offset:offset + cmdsize]
            linked.append(raw.split(b"\0", 1)[0].decode())
        elif cmd == LC_SYMTAB:
            symoff, nsyms, stroff, _strsize = struct.unpack_from("<IIII", data, offset + 8)
            for i in range(nsyms):
                strx, n_type, _sect, _desc, _value = struct.unpack_from("<IBBHQ", data,
                                                                        symoff + 16 * i)
                if (n_type & N_STAB or n_type & N_PEXT or not n_type & N_EXT
                        or n_type & N_TYPE != N_SECT):
                    continue
                name = data[stroff + strx:data.index(b"\0", stroff + strx)].decode()
                exported.add(name[1:] if name.startswith("_") else name)
        offset += cmdsize
    return MachODylib(MACHO_CPUS.get(cpu, f"unknown {cpu:#x}"), filetype, tuple(linked),
                      frozenset(exported))


def _defined(text: str, prefix: str) -> list[str]:
    return re.findall(rf"#define\s+({prefix}\w+)\s+{prefix}FullName\(", text)


def required_functions(headers: Path, fmi: int, interfaces: set[str]) -> set[str]:
    """The functions a binary of FMI version ``fmi`` must export.

    FMI 2.0: the common functions and those of each interface type the model description
    declares (``interfaces`` holds "ModelExchange" and/or "CoSimulation"), the sections of
    ``fmi2Functions.h``.  FMI 3.0: every function ``fmi3Functions.h`` declares (the
    standard requires all of them to be present whatever the interface types).
    """
    if fmi == 3:
        return set(_defined((headers / "fmi3Functions.h").read_text(), "fmi3"))
    text = (headers / "fmi2Functions.h").read_text()
    common, _, rest = text.partition("Functions for FMI2 for Model Exchange")
    me, _, cs = rest.partition("Functions for FMI2 for Co-Simulation")
    required = set(_defined(common, "fmi2"))
    if "ModelExchange" in interfaces:
        required |= set(_defined(me, "fmi2"))
    if "CoSimulation" in interfaces:
        required |= set(_defined(cs, "fmi2"))
    return required
