"""A sweep that names no engine says so when its local workers will run on scipy."""

from __future__ import annotations

from vsa_embody.app.sweep import spec_from_dict
from vsa_embody.app.sweep.execute import _say_engine

FAST = {"horizon": 2.0}


def test_an_unbuilt_engine_is_announced(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("VSA_EMBODY_MODELS", str(tmp_path / "nothing-built"))
    lines: list[str] = []
    spec = spec_from_dict({"base": FAST, "axes": {"gamma": [2.0, 3.0]},
                           "out": str(tmp_path / "out")})
    _say_engine(spec, lines.append)
    assert len(lines) == 1 and "compiled engine not built" in lines[0]
    assert "reference engine (scipy)" in lines[0] and "build-fmus" in lines[0]
    named = spec_from_dict({"base": {**FAST, "engine": "reference"},
                            "axes": {"gamma": [2.0, 3.0]}, "out": str(tmp_path / "out")})
    lines.clear()
    _say_engine(named, lines.append)
    assert lines == []                                  # the user chose it
