"""The reference result packed in every native FMU (FMI-LS-REF) and the cross-check tree
(vsa_embody/fmubuild/reference.py).  Each native FMU replays the reference packed inside it,
with the packed inputs, in tests/test_golden.py."""

from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

from vsa_embody.contract import array_model_names, contract, model_names
from vsa_embody.fmubuild.golden import golden_dir, tolerance
from vsa_embody.fmubuild.me_reference import has_model_exchange, solver_tolerance
from vsa_embody.fmubuild.reference import (
    LS_FOLDER,
    MANIFEST,
    MAX_CSV_BYTES,
    MAX_REF_VARIABLES,
    parse_csv,
    read_packed,
    write_dist,
)

NATIVE = [("native", m) for m in model_names("native", fmi=2)] + \
    [("native3", m) for m in model_names("native", fmi=3)] + \
    [(kind, m) for m in array_model_names() for kind in ("native", "native3")]
NS = "{http://fmi-standard.org/fmi-ls-manifest}"


def _related(packed: dict[str, str]) -> dict[str, str]:
    root = ET.fromstring(packed[MANIFEST])
    assert root.tag == "fmiReferences"
    assert root.get(f"{NS}fmi-ls-name") == "org.fmi-standard.fmi-ls-ref"
    # the co-simulation files; the Model Exchange ones (<Model>_me_*.csv): test_me_reference
    return {r.get("role"): r.get("source") for r in root.findall("Related")
            if "_me_" not in r.get("source")}


@pytest.mark.parametrize(("kind", "model"), NATIVE)
def test_fmu_carries_its_reference_and_inputs(models: Path, kind: str, model: str) -> None:
    fmu = models / kind / f"{model}.fmu"
    packed = read_packed(fmu)
    related = _related(packed)
    assert related["result"] == f"{model}_ref.csv"
    assert packed[related["result"]] == (golden_dir() / f"{model}_ref.csv").read_text()
    c = contract(model)
    inputs = [v for v in c.variables if v.causality == "input"]
    assert ("testcase" in related) == (bool(inputs) and model != "EmbodimentController")
    if "testcase" in related:
        names, rows = parse_csv(packed[related["testcase"]])
        assert names == ["time", *(v.name for v in inputs)]
        assert rows[:, 0].tolist() == [c.start_time, c.stop_time]
        assert (rows[:, 1:] == [float(v.start) for v in inputs]).all()
    with zipfile.ZipFile(fmu) as zf:
        assert "documentation/fmi-ls-ref.txt" in zf.namelist()
        sources = [r.get("source") for r in ET.fromstring(packed[MANIFEST]).iter("Related")]
        assert all(f"{LS_FOLDER}/{s}" in zf.namelist() for s in sources)


def test_dist_tree_follows_the_cross_check_layout(models: Path, tmp_path: Path) -> None:
    folders = write_dist(models, tmp_path / "dist")
    expected = sum(len({n.split("/")[1] for n in zipfile.ZipFile(fmu).namelist()
                        if n.startswith("binaries/") and n.count("/") == 2})
                   * (1 + has_model_exchange(m))
                   for kind, m in NATIVE for fmu in [models / kind / f"{m}.fmu"])
    assert len(folders) == expected > 0
    for folder in folders:
        model = folder.name
        parts = folder.relative_to(tmp_path / "dist").parts
        assert parts[0] == "fmus" and parts[1] in ("2.0", "3.0") and parts[2] in ("cs", "me")
        assert parts[4:6] == ("vsa-embody", contract(model).version)
        c = contract(model)
        # every model has inputs; the controller's co-simulation reference leaves them unset
        has_inputs = model != "EmbodimentController" or parts[2] == "me"
        assert sorted(p.name for p in folder.iterdir()) == sorted(
            [f"{model}.fmu", f"{model}_ref.csv", f"{model}_ref.opt", "ReadMe.md"]
            + ([f"{model}_in.csv"] if has_inputs else []))
        ref = (folder / f"{model}_ref.csv").read_text()
        assert len(ref.encode()) < MAX_CSV_BYTES
        names, rows = parse_csv(ref)
        assert names[0] == "time" and 1 < len(names) <= MAX_REF_VARIABLES + 1
        assert set(names[1:]) <= set(c.names("output"))
        assert ("cost" in names) == ("cost" in c.names("output"))
        assert rows[0, 0] == c.start_time and rows[-1, 0] == pytest.approx(c.stop_time)
        opt = dict(line.split(", ") for line in
                   (folder / f"{model}_ref.opt").read_text().splitlines())
        if parts[2] == "cs":
            assert {k: float(v) for k, v in opt.items()} == {
                "StartTime": c.start_time, "StopTime": c.stop_time, "StepSize": c.step_size,
                "RelTol": tolerance(model)}
        else:  # a variable-step solver's tolerance, rows every 0.1 s
            assert {k: float(v) for k, v in opt.items()} == {
                "StartTime": c.start_time, "StopTime": c.stop_time, "StepSize": 0.0,
                "RelTol": solver_tolerance(model), "OutputIntervalLength": 0.1}
        readme = (folder / "ReadMe.md").read_text()
        assert parts[3] in readme
        assert ("Model Exchange, " in readme) == (parts[2] == "me")
