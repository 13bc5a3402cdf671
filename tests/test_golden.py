"""Golden results: every built FMU reproduces its ``<Model>_ref.csv``, and the files are current."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from vsa_embody.contract import contract, model_names
from vsa_embody.fmubuild.golden import (
    golden_digest,
    golden_result,
    read_golden,
    stale_golden,
)

#: Relative agreement (|a - b| / (1 + |b|)) of an FMU with its golden file: the sampled
#: models repeat the scheme of the golden run; EmbodiedActuator is checked against scipy.
TOLERANCE = {"EmbodiedActuator": 1e-8}
SAMPLED_TOLERANCE = 1e-9
#: How much of the DefaultExperiment each kind replays (seconds; keeps the tests fast).
REPLAY = {"native": 10.0, "native3": 10.0, "python": 2.0}


def test_golden_files_are_current():
    assert stale_golden() == [], "golden files are stale: run `vsa-embody build-fmus`"


def test_golden_digest_follows_the_contract(monkeypatch):
    before = golden_digest("VsaActuator")
    import vsa_embody.fmubuild.golden as golden
    monkeypatch.setattr(golden, "GENERATOR_VERSION", golden.GENERATOR_VERSION + 1)
    assert golden_digest("VsaActuator") != before


def test_golden_digest_follows_numbers_not_words(tmp_path, monkeypatch):
    """A description edit leaves the golden file current (no number changes); a changed
    start makes it stale.  Each edit in its own copy (contracts are cached by path)."""
    from vsa_embody._paths import source_root
    before = golden_digest("VsaActuator")
    edits = {"words": ('description = "output inertia m"',
                       'description = "moving mass m of the load"'),
             "numbers": ("start_time = 0.0", "start_time = 1.0")}
    digest = {}
    for name, (old, new) in edits.items():
        root = tmp_path / name
        shutil.copytree(source_root() / "fmu_src" / "contract", root / "fmu_src" / "contract")
        toml = root / "fmu_src" / "contract" / "VsaActuator.toml"
        text = toml.read_text(encoding="utf-8")
        assert text.count(old) == 1
        toml.write_text(text.replace(old, new), encoding="utf-8")
        monkeypatch.setenv("VSA_EMBODY_SOURCE", str(root))
        digest[name] = golden_digest("VsaActuator")
    assert digest["words"] == before
    assert digest["numbers"] != before


@pytest.mark.parametrize("model", model_names())
def test_generator_reproduces_the_stored_rows(model):
    names, stored = read_golden(model)
    fresh_names, fresh = golden_result(model, until=1.0)
    assert names == fresh_names == ["time", *contract(model).names("output")]
    ex = contract(model)
    assert stored[-1, 0] == pytest.approx(ex.stop_time)
    np.testing.assert_allclose(fresh, stored[:len(fresh)], rtol=1e-9, atol=1e-12)


def _replay(path, names, seconds):
    md = read_model_description(str(path))
    step = float(md.defaultExperiment.stepSize)
    res = simulate_fmu(str(path), stop_time=seconds, output_interval=step, output=names[1:])
    every = int(round(0.1 / step))
    return np.array([list(r) for r in res[::every]])


@pytest.mark.parametrize("kind", ["native", "native3", "python"])
@pytest.mark.parametrize("model", model_names())
def test_fmu_matches_its_golden_file(models, kind, model):
    """Every FMU of the session's build (conftest: FMI 3 ones in native3/ too; skipped with
    its reason where no compiler builds them)."""
    if kind == "python" and model not in model_names("python"):
        pytest.skip(f"{model} is built natively only")
    names, golden = read_golden(model)
    got = _replay(models / kind / f"{model}.fmu", names, REPLAY[kind])
    want = golden[:len(got)]
    assert got.shape == want.shape and got.shape[0] > 10
    np.testing.assert_array_equal(got[:, 0].round(9), want[:, 0].round(9))
    err = np.abs(got - want) / (1 + np.abs(want))
    assert err.max() <= TOLERANCE.get(model, SAMPLED_TOLERANCE), names[int(err.max(0).argmax())]


@pytest.mark.parametrize("model", model_names())
def test_every_real_has_a_unit(model):
    # but the null-space input's coefficients: v is in sqrt(J) (u^T W u = u0^T W u0 + v^2),
    # which no FMI unit (integer exponents of the base units) states
    missing = [v.name for v in contract(model).variables
               if v.type == "Real" and not v.unit and v.array != "v_coefficients"]
    assert missing == []
