"""Fixtures of the native FMU tests: the FMUs are built once per session."""

from __future__ import annotations

import shutil
import zipfile
from pathlib import Path

import pytest

from vsa_embody.contract import model_names
from vsa_embody.fmubuild.native import fmi_headers_dir

#: The co-simulation blocks (the models built as both kinds).
MODELS = model_names("python")

HOST_SOURCE = Path(__file__).with_name("host.c")

if shutil.which("cc") is None:  # pragma: no cover - depends on the machine
    pytest.skip("no C compiler (cc) on PATH: the native FMUs, the C twins and the C host "
                "cannot be built", allow_module_level=True)


@pytest.fixture(scope="session")
def native_fmus(models: Path) -> dict[str, Path]:
    """{model identifier: path of the built .fmu} (the session's build, tests/conftest.py)."""
    return {model: models / "native" / f"{model}.fmu" for model in MODELS}


@pytest.fixture(scope="session")
def unzipped(native_fmus: dict[str, Path],
             tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """{model identifier: folder with the extracted FMU} (shared, do not modify)."""
    root = tmp_path_factory.mktemp("native_unzipped")
    dirs = {}
    for model in MODELS:
        dirs[model] = root / model
        with zipfile.ZipFile(native_fmus[model]) as zf:
            zf.extractall(dirs[model])
    return dirs


@pytest.fixture(scope="session")
def host(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The C host program (release build), see host.c."""
    from native_helpers import cc

    exe = tmp_path_factory.mktemp("host") / "host"
    cc(["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-Wpedantic",
        f"-I{fmi_headers_dir()}", str(HOST_SOURCE), "-o", str(exe), "-ldl", "-lm"])
    return exe
