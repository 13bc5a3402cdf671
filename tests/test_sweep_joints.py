"""Sweeps of an n-joint scenario: the spec's axes over the n-joint keys, each point's joint
optimum against each joint alone, and the tables with x3° and x4° as lists (a two-point
sweep, one point evaluated in this process and merged by the store beside the pending
one)."""

from __future__ import annotations

import csv
import json

import pyarrow.parquet as pq
import pytest

from vsa_embody.app.sweep import SweepStore, spec_from_dict
from vsa_embody.app.sweep.evaluate import evaluate_point
from vsa_embody.errors import ProblemError

#: A two-joint chain, short and coarse: each point is a 3 x 3 scan, Nelder-Mead and two
#: one-joint optima on the compiled engine.
BASE = {"joints": 2, "mass_matrix": [[1.2, 0.3], [0.3, 0.8]], "alpha": [1.0, 0.8],
        "beta": [-2.0, -1.5], "gamma": [3.0, 2.0], "x1_0": [-2.0, -1.8],
        "metric": [[1, 0.2, 0, 0], [0.2, 4, 0, 0], [0, 0, 1.5, 0], [0, 0, 0, 3]],
        "horizon": 1.0, "grid_points": 3, "xatol": 1e-4, "engine": "compiled"}


def test_a_two_joint_sweep_over_coupling_has_list_results(tmp_path, built_default):
    spec = spec_from_dict({"base": BASE, "axes": {"coupling": [0.0, 0.5],
                                                  "mass_matrix.0.1": [0.3]},
                           "out": str(tmp_path / "out")})
    points = spec.points()
    assert [p.settings["coupling"] for p in points] == [0.0, 0.5]
    assert points[0].settings["mass_matrix"] == [[1.2, 0.3], [0.3, 0.8]]
    p = points[1]  # one point computed, the other left pending
    row = evaluate_point({"index": p.index, "key": p.key, "values": p.values,
                          "settings": p.settings, "motor_work": False})
    assert row["status"] == "ok", row["reason"]
    assert len(row["x3_0"]) == len(row["x4_0"]) == 2 and min(row["x4_0"]) > 0
    assert row["J"] <= row["J_separate"] * (1 + 1e-9)  # the joint optimum is no worse
    assert row["saving_coordination"] == pytest.approx(1 - row["J"] / row["J_separate"])
    store = SweepStore(spec.out)
    store.save([row])
    parquet, table_csv, _ = store.write_tables(spec)
    table = pq.read_table(parquet).to_pylist()
    assert [t["status"] for t in table] == ["pending", "ok"]
    assert table[0]["x3_0"] is None and table[1]["x3_0"] == row["x3_0"]
    with open(table_csv, newline="") as f:
        text = list(csv.DictReader(f))
    assert json.loads(text[1]["x4_0"]) == row["x4_0"] and text[0]["x4_0"] == ""


@pytest.mark.parametrize(("axes", "message"), [
    ({"mass": [1.0]}, "unknown axis 'mass'"),
    ({"alpha.2": [1.0]}, "each index must be 0..1"),
    ({"metric.0.4": [0.1]}, "each index must be 0..3"),
    ({"mass_matrix.0.1": [2.0]}, "mass_matrix must be positive definite"),
])
def test_bad_n_joint_axes_are_one_line_errors(axes, message):
    with pytest.raises(ProblemError, match=message):
        spec_from_dict({"base": BASE, "axes": axes})
