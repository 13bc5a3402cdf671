"""Shared fixtures: the FMUs are built once per test session into a temporary folder."""

from __future__ import annotations

from pathlib import Path

import pytest

from vsa_embody.fmus import build_python_fmu, build_python_fmus

HERE = Path(__file__).parent


@pytest.fixture(scope="session")
def models(tmp_path_factory) -> Path:
    """A models folder holding freshly built python/VsaActuator.fmu and
    python/EmbodimentController.fmu."""
    root = tmp_path_factory.mktemp("models")
    build_python_fmus(root)
    return root


@pytest.fixture(scope="session")
def plant_fmu(models) -> Path:
    """The freshly built VsaActuator FMU."""
    return models / "python" / "VsaActuator.fmu"


@pytest.fixture(scope="session")
def controller_fmu(models) -> Path:
    """The freshly built EmbodimentController FMU."""
    return models / "python" / "EmbodimentController.fmu"


@pytest.fixture(scope="session")
def renamed_plant_fmu(tmp_path_factory) -> Path:
    """A third-party-style plant FMU with other variable names (tests/fmus/)."""
    out = tmp_path_factory.mktemp("renamed") / "RenamedActuator.fmu"
    return build_python_fmu(HERE / "fmus" / "renamed_actuator.py", out)
