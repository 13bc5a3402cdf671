"""Native C FMUs and pythonfmu FMUs agree (to 1e-9 at the same step).

The pythonfmu FMUs are built by ``vsa_embody.fmus.build_python_fmus(out_dir)``
(issue: pythonfmu FMUs).  Until that function exists in this branch the test
is skipped, saying so.
"""

from __future__ import annotations

import importlib
import importlib.util
import zipfile
from pathlib import Path

import pytest
from native_helpers import Slave, initialize_pair, run_pair


def python_fmus(out: Path) -> dict[str, Path]:
    """Build the pythonfmu FMUs, or skip if this branch cannot build them yet."""
    if importlib.util.find_spec("vsa_embody.fmus") is None:
        pytest.skip("pythonfmu FMUs not in this branch yet (no module vsa_embody.fmus)")
    build = getattr(importlib.import_module("vsa_embody.fmus"), "build_python_fmus", None)
    if build is None:
        pytest.skip("vsa_embody.fmus has no build_python_fmus(out_dir) yet")
    return {Path(p).stem: Path(p) for p in build(out)}


def test_native_and_python_fmus_agree(native_fmus: dict[str, Path],
                                      unzipped: dict[str, Path], tmp_path: Path) -> None:
    py = python_fmus(tmp_path / "python")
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
            results.append(run_pair(a, c, 0.0, 10000, 1e-3))  # 10 s
        for row_native, row_python in zip(*results, strict=True):
            assert row_python == pytest.approx(row_native, rel=1e-9, abs=1e-12)
    finally:
        for s in (*native, *python):
            s.free()
