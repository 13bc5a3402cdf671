"""The FMUs and SSPs start from the paper's line-search optimum (vsa_embody/fmubuild/optimum.py),
so an unconfigured run shows the README's case."""

from __future__ import annotations

import json

import pytest

from vsa_embody import defaults as D
from vsa_embody.contract import contract, fmu_starts, model_names
from vsa_embody.fmubuild import optimum
from vsa_embody.fmubuild.golden import read_golden
from vsa_embody.fmubuild.ssp import PAPER_X3_0, paper_problem, parameter_values, ssd_xml
from vsa_embody.search.methods import linesearch


def test_stored_optimum_is_current() -> None:
    assert not optimum.stale(), "run vsa-embody build-fmus (it computes the optimum again)"


def test_a_changed_input_makes_it_stale(monkeypatch) -> None:
    real = optimum.optimum_inputs()
    monkeypatch.setattr(optimum, "optimum_inputs",
                        lambda: {**real, "settings": {**real["settings"], "delta": 0.001}})
    assert optimum.stale()


def test_stored_optimum_is_what_the_line_search_gives(engine_models, monkeypatch) -> None:
    """The line search again (compiled engine, which agrees with the reference to 1e-12):
    the same x3° (a point of the search's grid) and J."""
    monkeypatch.setenv("VSA_EMBODY_MODELS", str(engine_models))
    stored = json.loads(optimum.optimum_path().read_text(encoding="utf-8"))
    again = linesearch(paper_problem(), engine="compiled")
    assert again.success
    assert again.x3_0 == pytest.approx(stored["x3_0"], rel=1e-12)
    assert again.J == pytest.approx(stored["J"], rel=1e-9)
    assert stored["x4_0"] == pytest.approx(paper_problem().stiffness_on_manifold(
        stored["x3_0"]), rel=1e-15)


def test_every_fmu_and_ssp_starts_at_the_optimum() -> None:
    x3 = D.fmu_equilibrium_start()
    assert fmu_starts()["x3_0"] == x3 == PAPER_X3_0 == D.FMU_EQUILIBRIUM_START
    for model in model_names():
        starts = {v.name: v.start for v in contract(model).variables}
        for name in ("equilibrium_start", "equilibrium"):
            if name in starts and starts[name] is not None:
                assert starts[name] == x3, (model, name)
        assert contract(model).stop_time == paper_problem().horizon
    values = parameter_values(paper_problem(), PAPER_X3_0)
    assert values["plant.equilibrium_start"] == x3
    assert b"parameter_set='paper'" in ssd_xml("VsaActuator", 100.0, values)


def test_an_unconfigured_run_shows_the_readme_case() -> None:
    """EmbodiedActuator's DefaultExperiment (its golden file, which the FMUs reproduce:
    tests/test_golden.py) ends at the optimum's J."""
    names, rows = read_golden("EmbodiedActuator")
    stored = json.loads(optimum.optimum_path().read_text(encoding="utf-8"))
    assert rows[-1, names.index("cost")] == pytest.approx(stored["J"], rel=1e-8)


def test_an_ssp_written_after_the_optimum_moved_starts_at_the_new_one(tmp_path, monkeypatch,
                                                                      plant_fmu,
                                                                      controller_fmu) -> None:
    """build-fmus computes the optimum, then writes the SSPs in the same process: their
    parameter set takes the stored value as it is then, as the FMUs' start values do."""
    import zipfile

    from vsa_embody.fmubuild.ssp import PARAMETER_SET, write_ssp
    moved = tmp_path / "optimum.json"
    stored = json.loads(D.OPTIMUM_FILE.read_text(encoding="utf-8"))
    moved.write_text(json.dumps({**stored, "x3_0": stored["x3_0"] + 0.01}), encoding="utf-8")
    monkeypatch.setattr(D, "OPTIMUM_FILE", moved)
    ssp = write_ssp(tmp_path / "moved.ssp", plant_fmu, controller_fmu, "VsaActuator")
    with zipfile.ZipFile(ssp) as z:
        ssv = z.read(PARAMETER_SET).decode()
    assert repr(stored["x3_0"] + 0.01) in ssv and repr(stored["x3_0"]) not in ssv
