"""Benchmark: the per-step hot path of every native FMU, FMI 2.0 and FMI 3.0, in C.

Builds the native FMUs of this checkout into a temporary folder, compiles
``benchmarks/dostep_host.c`` and times ``doStep`` alone (1 ms steps from the start
values; the glue's checks and its after-step finiteness probe included, no Python in
the loop).  Prints the best of ``--reps`` runs in ns per step, per model and version.
No target is asserted; the machine is shared, so the load average is printed too.

    python benchmarks/bench_dostep.py [--steps N] [--reps R]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
import zipfile
from pathlib import Path

from fmpy import read_model_description

from vsa_embody.contract import model_names
from vsa_embody.fmubuild.native import build_native_fmu, compiler, fmi_headers_dir
from vsa_embody.fmubuild.native3 import build_native3_fmu

HOST = Path(__file__).with_name("dostep_host.c")


def _library(fmu: Path, dest: Path) -> tuple[Path, str]:
    """(shared library, GUID / instantiation token) of an unzipped FMU."""
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(dest)
    md = read_model_description(str(fmu))
    (lib,) = (dest / "binaries").glob(f"*/{md.coSimulation.modelIdentifier}.*")
    return lib, md.guid


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000, help="doStep calls per run")
    parser.add_argument("--reps", type=int, default=5, help="runs per FMU (the best is shown)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-dostep-") as tmp:
        root = Path(tmp)
        host = root / "dostep_host"
        subprocess.run([compiler(), "-std=c99", "-O2", "-D_POSIX_C_SOURCE=199309L",
                        f"-I{fmi_headers_dir()}", str(HOST), "-o", str(host), "-ldl"],
                       check=True)
        print(f"load average {os.getloadavg()[0]:.2f}; ns per doStep, best of {args.reps} "
              f"runs of {args.steps} steps")
        for model in model_names():
            row = []
            for version, build in ((2, build_native_fmu), (3, build_native3_fmu)):
                fmu = build(model, root / f"fmi{version}")
                lib, guid = _library(fmu, root / f"x{version}{model}")
                out = subprocess.run([str(host), str(lib), guid, str(version), str(args.steps),
                                      str(args.reps)], check=True, capture_output=True,
                                     text=True)
                row.append(f"FMI {version}: {float(out.stdout):8.1f}")
            print(f"{model:22s} " + "   ".join(row))


if __name__ == "__main__":
    main()
