#!/usr/bin/env python3
"""Benchmark: the Model Exchange references of the cross-check tree, replayed whole.

For every native FMU with Model Exchange, FMI 2 and FMI 3: the files of its ``me`` folder
(:func:`vsa_embody.fmubuild.reference.folder_files`), replayed by fmpy's
``simulate_fmu(fmi_type="ModelExchange", solver="CVode")`` at the ``_ref.opt`` RelTol over
the whole DefaultExperiment, the input file interpolated linearly whenever the solver sets
the time (fmpy itself applies it only at output points).  Prints the largest relative
difference |a - b| / (1 + |b|) against ``_ref.csv``, the variable and time where it is,
the agreement the ReadMe states, and the wall time; with ``--rtol`` other solver
tolerances too.

    python benchmarks/bench_me_references.py [--rtol 1e-6 1e-8 ...]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu
from fmpy.util import read_csv, read_ref_opt_file

from vsa_embody.contract import contract, model_names
from vsa_embody.fmubuild import build_fmus
from vsa_embody.fmubuild.me_reference import (
    agreement,
    has_model_exchange,
    interpolating_me_instance,
)
from vsa_embody.fmubuild.reference import folder_files


def replay(fmu: str, folder: Path, model: str, rtol: float | None = None):
    """(result, reference) of the me folder ``folder`` replayed through CVode."""
    opt = read_ref_opt_file(str(folder / f"{model}_ref.opt"))
    ref = read_csv(str(folder / f"{model}_ref.csv"))
    signals = read_csv(str(folder / f"{model}_in.csv"))
    instance = interpolating_me_instance(fmu, signals)
    res = simulate_fmu(fmu, fmi_type="ModelExchange", solver="CVode",
                       relative_tolerance=rtol or opt["RelTol"], start_time=opt["StartTime"],
                       stop_time=opt["StopTime"], output_interval=opt["OutputIntervalLength"],
                       input=signals, output=list(ref.dtype.names[1:]), fmu_instance=instance)
    instance.freeInstance()
    return res, ref


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rtol", type=float, nargs="*", default=[],
                        help="further solver tolerances to try besides each RelTol")
    args = parser.parse_args()
    root = build_fmus(kinds=("native",))["native"][0].parents[1]
    print(f"{'model':<22} {'FMI':>3} {'RelTol':>7} {'max rel diff':>12} {'where':<22} "
          f"{'ReadMe':>7} {'wall [s]':>8}")
    with tempfile.TemporaryDirectory() as tmp:
        for model in (m for m in model_names("native", fmi=2) if has_model_exchange(m)):
            folder = Path(tmp) / model
            folder.mkdir()
            for name, text in folder_files(contract(model), "me").items():
                (folder / name).write_text(text, encoding="utf-8")
            opt = read_ref_opt_file(str(folder / f"{model}_ref.opt"))
            for version, sub in ((2, "native"), (3, "native3")):
                for rtol in dict.fromkeys((opt["RelTol"], *args.rtol)):
                    t = time.perf_counter()
                    res, ref = replay(str(root / sub / f"{model}.fmu"), folder, model, rtol)
                    wall = time.perf_counter() - t
                    names = ref.dtype.names[1:]
                    err = np.array([np.abs(res[n] - ref[n]) / (1 + np.abs(ref[n]))
                                    for n in names])
                    k, i = np.unravel_index(err.argmax(), err.shape)
                    where = f"{names[k]} t={ref['time'][i]:g}"
                    print(f"{model:<22} {version:>3} {rtol:7.0e} {err.max():12.2e} "
                          f"{where:<22} {agreement(model):7.0e} {wall:8.2f}")


if __name__ == "__main__":
    main()
