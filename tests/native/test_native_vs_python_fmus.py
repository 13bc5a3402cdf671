"""Native C FMUs and pythonfmu FMUs agree (to 1e-9 at the same step).

Both kinds are built from their sources for the test and co-simulated with the
same fixed-step loop (native_helpers.run_pair).
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest
from native_helpers import Slave, initialize_pair, run_pair


def test_native_and_python_fmus_agree(models: Path, native_fmus: dict[str, Path],
                                      unzipped: dict[str, Path], tmp_path: Path) -> None:
    py = {p.stem: p for p in (models / "python").glob("*.fmu")}
    assert set(py) >= {"VsaActuator", "EmbodimentController"}
    dirs = {}
    for model, fmu in py.items():
        dirs[model] = tmp_path / "unzipped" / model
        with zipfile.ZipFile(fmu) as zf:
            zf.extractall(dirs[model])
    native = (Slave(native_fmus["VsaActuator"], unzipped["VsaActuator"], "na"),
              Slave(native_fmus["EmbodimentController"], unzipped["EmbodimentController"], "nc"))
    python = (Slave(py["VsaActuator"], dirs["VsaActuator"], "pa"),
              Slave(py["EmbodimentController"], dirs["EmbodimentController"], "pc"))
    try:
        results = []
        for a, c in (native, python):
            initialize_pair(a, c)
            # 2 s: the whole 100 s loop agrees to 1e-10 in J and the final state
            # (tests/test_cosim.py::test_python_fmus_compute_the_native_100_s_loop); here
            # every row of the trajectory, at 1e-3 s
            results.append(run_pair(a, c, 0.0, 2000, 1e-3))
        for row_native, row_python in zip(*results, strict=True):
            assert row_python == pytest.approx(row_native, rel=1e-9, abs=1e-12)
    finally:
        for s in (*native, *python):
            s.free()
