"""The merged sweep table (vsa_embody/app/sweep/store.py): a number a stored point lacks is
NaN in a one-joint table, and a list column of an n-joint table is null."""

from __future__ import annotations

import json
import math

from vsa_embody.app.sweep import SweepStore, spec_from_dict
from vsa_embody.app.sweep.store import FINAL


def test_an_infeasible_one_joint_point_reads_back_as_nan(tmp_path):
    """A stored row's NaN goes to JSON as null; the table gives NaN back, not null."""
    spec = spec_from_dict({"axes": {"gamma": [0.0, 3.0]}, "out": str(tmp_path / "out")})
    point = spec.points()[0]
    row = {"index": point.index, "key": point.key, **point.values, "status": "infeasible",
           "reason": "phi(x1_0) = 0", "x3_0": math.nan, "x4_0": math.nan, "J": math.nan}
    assert "infeasible" in FINAL
    stored = json.loads(json.dumps(row).replace("NaN", "null"))  # as the store reads it
    table = SweepStore(tmp_path / "out").table(spec, {point.key: stored}).to_pylist()
    assert [r["status"] for r in table] == ["infeasible", "pending"]
    for name in ("x3_0", "x4_0", "J"):
        assert math.isnan(table[0][name]), (name, table[0][name])
