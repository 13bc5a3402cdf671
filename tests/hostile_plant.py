"""Build the hostile plant FMUs of ``tests/fmus/hostile_plant.c``: our VsaActuator FMU with
its binary replaced by the shim, compiled with one behaviour flag, and the real library in
``resources/real.so``."""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

SOURCE = Path(__file__).parent / "fmus" / "hostile_plant.c"
#: The behaviours, by the name the tests use: the compile flag of each.
BEHAVIOURS = {"segv": "HOSTILE_SEGV", "exit": "HOSTILE_EXIT", "abort": "HOSTILE_ABORT",
              "hang": "HOSTILE_HANG", "fatal": "HOSTILE_FATAL", "chatty": "HOSTILE_CHATTY",
              "setreal": "HOSTILE_SETREAL", "flood": "HOSTILE_FLOOD"}
BINARY = "binaries/linux64/VsaActuator.so"


def build_hostile_plants(base_fmu: Path, out_dir: Path, cc: str,
                         behaviours: tuple[str, ...] | None = None) -> dict[str, Path]:
    """{behaviour: ``out_dir/hostile_<behaviour>.fmu``} for each of ``behaviours`` (default
    every one), from our VsaActuator FMU ``base_fmu``; the shims compile side by side."""
    out_dir.mkdir(parents=True, exist_ok=True)
    chosen = behaviours or tuple(BEHAVIOURS)
    shims = {b: out_dir / f"hostile_{b}.so" for b in chosen}
    compiles = {b: subprocess.Popen([cc, "-shared", "-fPIC", "-O0", f"-D{flag}", "-o",
                                     str(shims[b]), str(SOURCE), "-ldl"],
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
                for b, flag in BEHAVIOURS.items() if b in shims}
    for b, proc in compiles.items():
        out, _ = proc.communicate(timeout=120)
        assert proc.returncode == 0, (b, out)
    built = {}
    with zipfile.ZipFile(base_fmu) as src:
        entries = [(item, src.read(item)) for item in src.infolist()]
    for b, shim in shims.items():
        built[b] = out_dir / f"hostile_{b}.fmu"
        with zipfile.ZipFile(built[b], "w") as dst:
            for item, data in entries:
                if item.filename == BINARY:
                    dst.writestr("resources/real.so", data)
                    dst.writestr(BINARY, shim.read_bytes())
                else:
                    dst.writestr(item, data)
    return built
