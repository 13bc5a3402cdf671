"""The FMU contract (fmu_src/contract/*.toml) and everything generated from it.

Every built FMU of both kinds states exactly the contract's variables; the generated files in
the source tree are current; one edit of the contract reaches every XML, header, pythonfmu
declaration and doc table through the one build command.
"""

from __future__ import annotations

import json
import shutil
import zipfile
from dataclasses import replace
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from vsa_embody import defaults
from vsa_embody.contract import contract, fmu_starts, model_names, parse_contract
from vsa_embody.cosim import wiring
from vsa_embody.errors import ProblemError
from vsa_embody.fmubuild.generate import (
    REGENERATE,
    base_units,
    c_header,
    model_description,
    stale_files,
    write_generated,
)
from vsa_embody.model import equations as eq

ROOT = Path(__file__).resolve().parents[1]
KINDS = ("native", "python")
#: Every model, and those built as both kinds.
ALL_MODELS = model_names()
MODELS = model_names("python")


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("model", MODELS)
def test_built_fmus_state_the_contract(models, kind, model):
    path = models / kind / f"{model}.fmu"
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    c = contract(model)
    # the native FMU adds the Model Exchange derivatives der(<state>) after the contract's
    stated = c.variables + (c.derivatives() if kind == "native" else ())
    assert [v.name for v in md.modelVariables] == [v.name for v in stated]
    for v, spec in zip(md.modelVariables, stated, strict=True):
        assert (v.valueReference, v.causality, v.variability, v.type, v.unit, v.description) \
            == (spec.value_reference, spec.causality, spec.variability, spec.type, spec.unit,
                spec.description), spec.name
        if spec.start is None or spec.causality == "output":
            assert v.start is None, spec.name
        elif spec.type == "Boolean":
            assert v.start in (spec.start, str(spec.start).lower()), spec.name
        else:
            assert float(v.start) == spec.start, spec.name
    ex = md.defaultExperiment
    assert (float(ex.startTime), float(ex.stopTime), float(ex.stepSize)) == (
        c.start_time, c.stop_time, c.step_size)
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    deps = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.outputs}
    assert deps == {v.name: sorted(v.depends or ()) for v in c.variables
                    if v.causality == "output"}


@pytest.mark.parametrize("model", MODELS)
def test_both_kinds_have_one_model_description(models, model):
    """Apart from the generation tool, GUID, capabilities and the native Model Exchange
    derivatives the kinds are the same XML."""
    texts = {}
    for kind in KINDS:
        with zipfile.ZipFile(models / kind / f"{model}.fmu") as z:
            md = read_model_description(str(models / kind / f"{model}.fmu"))
            texts[kind] = [(v.name, v.valueReference, v.unit, v.start, v.description)
                           for v in md.modelVariables if v.derivative is None]
            assert md.guid == z.read("modelDescription.xml").decode().split('guid="')[1][:38]
    assert texts["native"] == texts["python"]


def test_python_fmus_pack_their_declarations(models):
    for model in MODELS:
        with zipfile.ZipFile(models / "python" / f"{model}.fmu") as z:
            packed = json.loads(z.read("resources/contract.json"))
        assert [v["name"] for v in packed["variables"]] == list(contract(model).names())


def test_start_values_come_from_the_defaults():
    """The stiffness start is the manifold stiffness of the default case, computed."""
    starts = fmu_starts()
    c = [starts[f"c{i}"] for i in range(defaults.N_COEFFICIENTS)]
    x4 = eq.manifold_stiffness(defaults.MASS, c, defaults.X1_0, defaults.X2_0,
                               defaults.FMU_EQUILIBRIUM_START)
    for model in MODELS:
        assert contract(model).variable("stiffness_start").start == x4
    assert contract("EmbodimentController").variable("stiffness").start == x4
    assert contract("PhysicalActuator").variable("bandwidth").start == defaults.SERVO_BANDWIDTH


def test_master_name_lists_are_the_contracts():
    plant = contract("VsaActuator")
    assert wiring.PLANT_INPUTS == plant.names("input")
    assert set(wiring.PLANT_OUTPUTS) | {"force"} == set(plant.names("output"))
    assert wiring.CONTROLLER_OUTPUTS == contract("EmbodimentController").names("output")
    assert wiring.N_COEFFICIENTS == defaults.N_COEFFICIENTS


def test_the_controllers_outputs_split_into_controls_and_reports_by_name():
    """The master reads the controls and the cost by name: every controller output is one
    or the other, the controls are the plant's inputs, and the columns keep both."""
    outputs = contract("EmbodimentController").names("output")
    assert wiring.CONTROLS == contract("VsaActuator").names("input")
    assert set(wiring.CONTROLS) | set(wiring.REPORTS) == set(outputs)
    assert not set(wiring.CONTROLS) & set(wiring.REPORTS)
    assert {wiring.COST, *wiring.COST_TERMS} <= set(wiring.REPORTS)
    assert set(outputs) <= set(wiring.COLUMNS)


def test_generated_files_are_current():
    stale = stale_files()
    assert not stale, (f"generated files are stale: {', '.join(map(str, stale))}; "
                       f"run `{REGENERATE}`")


def test_variable_tables_live_in_one_document():
    """The generated tables are in fmu_src/INTERFACE.md, every model's once, and no other
    document carries a copy that could go stale beside it."""
    interface = (ROOT / "fmu_src" / "INTERFACE.md").read_text(encoding="utf-8")
    for model in ALL_MODELS:
        assert interface.count(f"<!-- BEGIN generated: {model} -->") == 1, model
    others = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").rglob("*.md"))]
    holders = [p.relative_to(ROOT) for p in others
               if p.is_file() and "<!-- BEGIN generated:" in p.read_text(encoding="utf-8")]
    assert holders == []


@pytest.mark.subprocess
def test_one_edit_reaches_every_generated_file(tmp_path, monkeypatch, models, compiler_runs):
    """Edit one description in a copy of the source tree and run the one build command,
    into a copy of the session's build (with its compile cache), as a user who has built once.

    A description is a C comment in ``contract.h``, but it is also part of the contract's
    GUID (:func:`vsa_embody.fmubuild.generate.guid`), which ``fmu_core.c`` compiles in: the
    rebuild compiles that one file per model whose contract changed (all four: the others'
    ``mass`` is ``like = "VsaActuator.mass"``), once for both FMI versions, links the eight
    FMU binaries and takes everything else, the engine included, from the cache."""
    from vsa_embody.app.cli import main

    out = tmp_path / "models"
    shutil.copytree(models, out)
    src = tmp_path / "src"
    shutil.copytree(ROOT / "fmu_src", src / "fmu_src")
    toml = src / "fmu_src" / "contract" / "VsaActuator.toml"
    old = 'description = "output inertia m"'
    new = 'description = "moving mass m of the load"'
    text = toml.read_text(encoding="utf-8")
    assert text.count(old) == 1
    toml.write_text(text.replace(old, new), encoding="utf-8")
    monkeypatch.setenv("VSA_EMBODY_SOURCE", str(src))
    assert main(["build-fmus", "--out", str(out)]) == 0
    assert compiler_runs.compiled() == ["fmu_core.c"] * len(ALL_MODELS)
    assert len(compiler_runs.links()) == 2 * len(ALL_MODELS)  # FMI 2 and 3; not the engine
    assert "moving mass m of the load" in (src / "fmu_src" / "native" / "VsaActuator"
                                           / "contract.h").read_text()
    assert "moving mass m of the load" in (src / "fmu_src" / "native" / "EmbodiedActuator"
                                           / "contract.h").read_text()  # like VsaActuator.mass
    assert "| moving mass m of the load |" in (src / "fmu_src" / "INTERFACE.md").read_text()
    for kind in KINDS:
        md = read_model_description(str(out / kind / "VsaActuator.fmu"))
        assert md.modelVariables[0].description == "moving mass m of the load", kind
    with zipfile.ZipFile(out / "python" / "VsaActuator.fmu") as z:
        packed = json.loads(z.read("resources/contract.json"))
    assert packed["variables"][0]["description"] == "moving mass m of the load"
    with zipfile.ZipFile(out / "native" / "VsaActuator.fmu") as z:
        assert "moving mass m of the load" in z.read("sources/contract.h").decode()
    assert stale_files(src) == [] and write_generated(src) == []


def test_contract_errors_name_the_fault(tmp_path):
    path = tmp_path / "Bad.toml"
    good = (ROOT / "fmu_src" / "contract" / "VsaActuator.toml").read_text(encoding="utf-8")
    path.write_text(good.replace("value_reference = 1\n", "value_reference = 7\n", 1))
    with pytest.raises(ProblemError, match="value_reference 7 must be 1"):
        parse_contract(path)
    path.write_text(good.replace('start = "=mass"', 'start = "=no_such_default"'))
    with pytest.raises(ProblemError, match="no_such_default"):
        parse_contract(path)
    path.write_text(good + '\n[[variable]]\nname = "x"\n')
    with pytest.raises(ProblemError, match="variable 13"):
        parse_contract(path)


def _like_copy(tmp_path, **edits: tuple[str, str]) -> Path:
    """A copy of the contract folder with ``{model: (old, new)}`` replaced once each."""
    folder = tmp_path / "contract"
    shutil.copytree(ROOT / "fmu_src" / "contract", folder)
    for model, (old, new) in edits.items():
        path = folder / f"{model}.toml"
        text = path.read_text(encoding="utf-8")
        assert text.count(old) == 1, (model, old)
        path.write_text(text.replace(old, new), encoding="utf-8")
    return folder


def test_like_takes_the_target_fields_and_states_the_rest():
    """A ``like`` variable is its target's, except what it states; outputs take no start."""
    embodied, controller = contract("EmbodiedActuator"), contract("EmbodimentController")
    plant = contract("VsaActuator")
    assert embodied.variable("W11") == replace(controller.variable("W11"), value_reference=9)
    assert embodied.variable("mass") == plant.variable("mass")
    rate = controller.variable("equilibrium_rate")  # like the plant's input, as an output
    assert (rate.causality, rate.start, rate.unit) == ("output", None,
                                                       plant.variable("equilibrium_rate").unit)
    assert controller.variable("position").start == defaults.X1_0


def test_like_follows_an_edit_of_the_target(tmp_path):
    folder = _like_copy(tmp_path, EmbodimentController=(
        '"control metric W, entry (1,2) = (2,1)"', '"W12, edited once"'))
    assert parse_contract(folder / "EmbodiedActuator.toml").variable("W12").description \
        == "W12, edited once"


@pytest.mark.parametrize(("edits", "message"), [
    ({"EmbodiedActuator": ('like = "EmbodimentController.W11"', 'like = "Nowhere.W11"')},
     r"EmbodiedActuator.toml, variable 9 \(Nowhere.W11\): like 'Nowhere.W11' names no "
     "contract"),
    ({"EmbodiedActuator": ('like = "EmbodimentController.W11"',
                           'like = "EmbodimentController.W99"')},
     r"variable 9 .*: like 'EmbodimentController.W99': .*EmbodimentController.toml has no "
     "variable 'W99'"),
    ({"EmbodiedActuator": ('like = "EmbodimentController.W11"', 'like = "W11"')},
     "must be"),
    ({"EmbodiedActuator": ('like = "EmbodimentController.W11"\n',
                           'like = "EmbodimentController.W11"\nunit = "m"\n')},
     r"variable 9 \(EmbodimentController.W11\): unit 'm' conflicts with 'kg'"),
    ({"EmbodiedActuator": ('like = "EmbodimentController.W11"\n',
                           'like = "EmbodimentController.W11"\ntype = "Integer"\n')},
     "type 'Integer' conflicts with 'Real'"),
    ({"EmbodiedActuator": ('like = "VsaActuator.mass"', 'like = "EmbodiedActuator.mass"')},
     "like cycle EmbodiedActuator.mass -> EmbodiedActuator.mass"),
    ({"EmbodimentController": ('like = "VsaActuator.mass"', 'like = "PhysicalActuator.mass"'),
      "PhysicalActuator": ('like = "VsaActuator.mass"', 'like = "EmbodimentController.mass"')},
     "like cycle EmbodimentController.mass -> PhysicalActuator.mass -> "
     "EmbodimentController.mass"),
])
def test_like_errors_name_the_file_and_variable(tmp_path, edits, message):
    folder = _like_copy(tmp_path, **edits)
    model = next(iter(edits))
    with pytest.raises(ProblemError, match=message) as info:
        parse_contract(folder / f"{model}.toml")
    assert "\n" not in str(info.value) and "contract " in str(info.value)


def test_packaged_contracts_are_the_toml_files():
    """The copy an installed wheel reads (no fmu_src/ there) states what the TOML files do."""
    from vsa_embody._paths import PACKAGED_CONTRACTS
    from vsa_embody.contract import _packaged

    packaged = _packaged(str(PACKAGED_CONTRACTS))
    assert sorted(packaged) == sorted(ALL_MODELS)
    for model in ALL_MODELS:
        assert replace(packaged[model], source=None) == replace(contract(model), source=None)


def test_a_checkout_without_fmu_src_reads_the_packaged_contracts(tmp_path, monkeypatch):
    from vsa_embody import contract as module

    monkeypatch.setenv("VSA_EMBODY_SOURCE", str(tmp_path))
    c = module.contract("EmbodiedActuator")
    assert c.source == module.PACKAGED_CONTRACTS and c.variable("W11").unit == "kg"
    monkeypatch.setattr(module, "PACKAGED_CONTRACTS", tmp_path / "none.json")
    with pytest.raises(ProblemError, match="no contract for 'EmbodiedActuator' at"):
        module.contract("EmbodiedActuator")


def test_units_are_parsed_to_base_units():
    assert base_units("N/(m.s)") == {"kg": 1, "s": -3}
    assert base_units("1/(m3.s2)") == {"m": -3, "s": -2}
    assert base_units("N2.s/m2") == {"kg": 2, "s": -3}
    assert base_units("1") == {}
    with pytest.raises(ProblemError, match="furlong"):
        base_units("furlong/s")


def test_generated_xml_and_header_agree():
    for model in MODELS:
        c = contract(model)
        header = c_header(c)
        for v in c.variables:
            assert f"vr_{v.name} = {v.value_reference}" in header
        assert model_description(c, "native").count("<ScalarVariable") == (
            len(c.variables) + len(c.derivatives()))
