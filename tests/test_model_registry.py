"""The model registry: the models are the files of ``fmu_src/contract/``, and each one's
``[build]`` table says how it is built, so a new model is one TOML file and one folder."""

from __future__ import annotations

import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from vsa_embody.contract import contract, model_names, parse_contract
from vsa_embody.errors import ProblemError
from vsa_embody.fmubuild import build_models
from vsa_embody.fmubuild.generate import guid, write_generated
from vsa_embody.fmubuild.golden import golden_result
from vsa_embody.fmubuild.native import NativeBuildError, build_native_fmu
from vsa_embody.fmubuild.python_fmus import python_script
from vsa_embody.fmus import fmu_path

ROOT = Path(__file__).resolve().parents[1]
#: The new model: VsaActuator's equations and C code under another name, native only.
NEW = "TwinActuator"
#: VsaActuator's [build] facts that a native-only model without an SSP does not state.
PYTHON_ONLY = ('kinds = ["native", "python"]\n', 'python = "vsa_actuator.py"\n',
               'ssp = "VsaClosedLoop.ssp"\n')


def _new_model_toml(**replace: str) -> str:
    """VsaActuator's contract renamed to :data:`NEW`, native only, with ``{old: new}``
    replacements of its text."""
    text = (ROOT / "fmu_src" / "contract" / "VsaActuator.toml").read_text(encoding="utf-8")
    text = text.replace('name = "VsaActuator"', f'name = "{NEW}"', 1)
    for line in PYTHON_ONLY:
        assert text.count(line) == 1, line
        text = text.replace(line, 'kinds = ["native"]\n' if line.startswith("kinds") else "")
    for old, new in replace.items():
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    return text


def _tree_with_new_model(tmp_path: Path, monkeypatch, **replace: str) -> Path:
    """A copy of the source tree plus :data:`NEW`: its TOML file and its folder (VsaActuator's
    ``config.h`` and ``model.c``), the builders pointed at it by ``$VSA_EMBODY_SOURCE``."""
    src = tmp_path / "src"
    for folder in ("fmu_src", "docs"):
        shutil.copytree(ROOT / folder, src / folder)
    shutil.copy2(ROOT / "README.md", src / "README.md")
    (src / "fmu_src" / "contract" / f"{NEW}.toml").write_text(_new_model_toml(**replace),
                                                              encoding="utf-8")
    folder = src / "fmu_src" / "native" / NEW
    folder.mkdir()
    for name in ("config.h", "model.c"):
        shutil.copy2(ROOT / "fmu_src" / "native" / "VsaActuator" / name, folder / name)
    monkeypatch.setenv("VSA_EMBODY_SOURCE", str(src))
    return src


def test_the_models_are_the_contract_files(tmp_path, monkeypatch):
    """Sorted stems of fmu_src/contract/*.toml; a tree without the folder lists the packaged
    contracts (an installed wheel), which are the same models."""
    stems = tuple(sorted(p.stem for p in (ROOT / "fmu_src" / "contract").glob("*.toml")))
    assert model_names() == stems and len(stems) >= 4
    assert model_names("python") == tuple(m for m in stems if m != "EmbodiedActuator")
    assert model_names("native", fmi=3) == stems
    monkeypatch.setenv("VSA_EMBODY_SOURCE", str(tmp_path))
    assert model_names() == stems


@pytest.mark.subprocess
def test_adding_a_model_is_one_toml_and_one_folder(tmp_path, monkeypatch, models,
                                                   compiler_runs):
    """With the new TOML file and folder, and nothing else edited, the registry lists the
    model, the one build command generates its header and builds its FMUs of both FMI
    versions (the others' come from the cache), its golden scheme runs, and the FMU
    computes what VsaActuator does."""
    src = _tree_with_new_model(tmp_path, monkeypatch)
    assert NEW in model_names() and NEW in model_names("native", fmi=3)
    assert NEW not in model_names("python")
    assert write_generated(src) == [src / "fmu_src" / "native" / NEW / "contract.h"]

    out = tmp_path / "models"
    shutil.copytree(models, out)
    built = build_models(out, kinds=("native",))
    assert out / "native" / f"{NEW}.fmu" in built["native"]
    assert out / "native3" / f"{NEW}.fmu" in built["native3"]
    assert len(compiler_runs.links()) == 2   # the new model's FMI 2 and 3 binaries only
    fmu = fmu_path(NEW, "native", out)
    md = read_model_description(str(fmu))
    assert (md.modelName, md.guid) == (NEW, guid(contract(NEW), "native"))
    with zipfile.ZipFile(fmu) as z:
        assert md.guid in z.read("sources/contract.h").decode()
    with pytest.raises(ProblemError, match=f"{NEW} is built natively only"):
        fmu_path(NEW, "python", out)

    twin = simulate_fmu(str(fmu), stop_time=1.0)
    plant = simulate_fmu(str(out / "native" / "VsaActuator.fmu"), stop_time=1.0)
    for name in contract(NEW).names("output"):
        np.testing.assert_array_equal(twin[name], plant[name], err_msg=name)
    names, rows = golden_result(NEW, until=1.0)
    plant_names, plant_rows = golden_result("VsaActuator", until=1.0)
    assert names == plant_names and len(rows) == 11
    np.testing.assert_array_equal(rows, plant_rows)


@pytest.mark.parametrize(("old", "new", "message"), [
    ("[build]\n", "[builds]\n", r"missing table \[build\]"),
    ('kinds = ["native", "python"]', 'kinds = ["native", "java"]',
     r"\[build\]: kinds \['native', 'java'\] must be some of native, python"),
    ('kinds = ["native", "python"]', "kinds = []", "kinds .* must be some of"),
    ("fmi = [2, 3]", "fmi = [3]", r"\[build\]: fmi \[3\] must be a list of FMI versions"),
    ("fmi = [2, 3]", "fmi = [2, 4]", r"fmi \[2, 4\] must be"),
    ("fmi = [2, 3]", "fmi = [[2], 3]", r"fmi \[\[2\], 3\] must be"),
    ("fmi = [2, 3]", "fmi = [2, 2]", r"fmi \[2, 2\] must be"),
    ('python = "vsa_actuator.py"\n', "", r"\[build\]: missing key 'python'"),
    ('kinds = ["native", "python"]', 'kinds = ["python"]',
     r"\[build\]: fmi 3 is built natively only"),
    ('golden = "actuator"\n', "", r"\[build\]: missing key 'golden'"),
    ('golden = "actuator"', "golden = 7", "golden 7 must be a non-empty string"),
    ('golden_sources = ["model/equations.py"]', "golden_sources = []",
     "golden_sources must name"),
    ('ssp = "VsaClosedLoop.ssp"', 'ssp = "loop.zip"', "must be a file name ending in .ssp"),
    ("fmi = [2, 3]\n", "fmi = [2, 3]\ncolour = \"red\"\n", r"\[build\]: unknown keys colour"),
])
def test_build_facts_errors_name_the_file_and_key(tmp_path, old, new, message):
    text = (ROOT / "fmu_src" / "contract" / "VsaActuator.toml").read_text(encoding="utf-8")
    assert text.count(old) == 1, old
    path = tmp_path / "VsaActuator.toml"
    path.write_text(text.replace(old, new), encoding="utf-8")
    with pytest.raises(ProblemError, match=message) as info:
        parse_contract(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_a_contract_is_named_as_its_file(tmp_path):
    path = tmp_path / "Other.toml"
    shutil.copy2(ROOT / "fmu_src" / "contract" / "VsaActuator.toml", path)
    with pytest.raises(ProblemError, match="name 'VsaActuator' must be the file's stem 'Other'"):
        parse_contract(path)


def test_builders_name_the_contract_key_of_a_missing_file(tmp_path, monkeypatch):
    """A fact naming no file or scheme fails the builder that needs it with one line naming
    the contract file and the key."""
    toml = rf"{NEW}.toml, \[build\]"
    _tree_with_new_model(tmp_path, monkeypatch, **{
        'equations = "vsa_equations"': 'equations = "no_such_equations"',
        'golden = "actuator"': 'golden = "no_such_scheme"'})
    with pytest.raises(NativeBuildError, match=rf"{toml} equations: 'no_such_equations' "
                                               "names no file .*no_such_equations.c"):
        build_native_fmu(NEW, tmp_path / "out")
    with pytest.raises(ProblemError, match=rf"{toml} golden: 'no_such_scheme' is none of "
                                           "actuator, controller, physical, embodied"):
        golden_result(NEW, until=0.1)
    with pytest.raises(ProblemError, match=f"{NEW} has no pythonfmu build"):
        python_script(NEW)
    monkeypatch.setenv("VSA_EMBODY_SOURCE", str(tmp_path / "src2"))
    shutil.copytree(ROOT / "fmu_src", tmp_path / "src2" / "fmu_src")
    (tmp_path / "src2" / "fmu_src" / "python" / "vsa_actuator.py").unlink()
    with pytest.raises(ProblemError, match=r"VsaActuator.toml, \[build\] python: .* does not "
                                           "exist"):
        python_script("VsaActuator")
