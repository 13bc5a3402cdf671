"""A sweep's points on the fastest engine against the reference (scipy) engine: the same
optimum, fixed-stiffness optimum and motor work; and the fastest built is the default."""

from __future__ import annotations

import pytest

from vsa_embody.app.sweep import spec_from_dict
from vsa_embody.app.sweep.evaluate import evaluate_chunk, physical_engine

#: A tiny study with motor work: one point, 0.5 s horizon, tight tolerances.
BASE = {"horizon": 0.5, "rtol": 1e-8, "atol": 1e-10, "grid_points": 5, "xatol": 1e-4,
        "design": "antagonistic-quadratic", "bandwidth": 100.0}
COMPARED = ("x3_0", "J", "J_fixed", "E_abs_optimal", "E_abs_fixed", "E_abs_first_guess",
            "J_first_guess")


def _rows(engine: str | None) -> list[dict]:
    base = BASE if engine is None else {**BASE, "engine": engine}
    spec = spec_from_dict({"base": base, "axes": {"spring_constant": [0.2]},
                           "motor_work": True})
    return evaluate_chunk([{"index": p.index, "key": p.key, "values": p.values,
                            "settings": p.settings, "motor_work": True}
                           for p in spec.points()])


def test_fast_and_reference_engines_agree_on_a_tiny_sweep(built_default):
    fast, reference = _rows(None), _rows("reference")
    for f, r in zip(fast, reference, strict=True):
        assert f["status"] == r["status"] == "ok", (f["reason"], r["reason"])
        for column in COMPARED:
            assert f[column] == pytest.approx(r[column], rel=1e-6), column


def test_the_physical_plant_follows_the_points_engine():
    assert physical_engine(None) is None  # the fastest built
    assert physical_engine("compiled") == "compiled"
    assert physical_engine("reference") == physical_engine("batch") == "reference"
