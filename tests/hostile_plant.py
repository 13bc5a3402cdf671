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
              "hang": "HOSTILE_HANG", "fatal": "HOSTILE_FATAL", "chatty": "HOSTILE_CHATTY"}
BINARY = "binaries/linux64/VsaActuator.so"


def build_hostile_plant(behaviour: str, base_fmu: Path, out_dir: Path, cc: str) -> Path:
    """``out_dir/hostile_<behaviour>.fmu`` from our VsaActuator FMU ``base_fmu``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    shim = out_dir / f"hostile_{behaviour}.so"
    subprocess.run([cc, "-shared", "-fPIC", "-O1", f"-D{BEHAVIOURS[behaviour]}", "-o",
                    str(shim), str(SOURCE), "-ldl"], check=True, capture_output=True,
                   timeout=120)
    target = out_dir / f"hostile_{behaviour}.fmu"
    with zipfile.ZipFile(base_fmu) as src, zipfile.ZipFile(target, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == BINARY:
                dst.writestr("resources/real.so", data)
                dst.writestr(BINARY, shim.read_bytes())
            else:
                dst.writestr(item, data)
    return target
