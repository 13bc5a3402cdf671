"""n-joint scenario files on the CLI: optimize prints x3_0 and x4_0 as lists and J,
simulate writes per-joint columns, and bad input is a one-line error."""

from __future__ import annotations

import json

import pytest

from vsa_embody.app.cli import main

SCENARIO = """joints = 2
mass_matrix = [[1.2, 0.3], [0.3, 0.8]]
motion = "coupled-duffing"
alpha = [1.0, 0.8]
beta = [-2.0, -1.5]
gamma = [3.0, 2.0]
coupling = 0.5
x1_0 = [-2.0, -1.8]
x2_0 = [0.0, 0.0]
metric = [[1, 0.2, 0, 0], [0.2, 4, 0, 0], [0, 0, 1.5, 0], [0, 0, 0, 3]]
horizon = 1.0
cost = "reported"
grid_points = 3
"""


@pytest.mark.native
def test_optimize_and_simulate_take_an_n_joint_scenario(tmp_path, capsys, built_default):
    f = tmp_path / "two.toml"
    f.write_text(SCENARIO)
    assert main(["optimize", "--scenario", str(f), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["x3_0"]) == 2 and len(d["x4_0"]) == 2 and d["J"] > 0
    assert d["engine"] == "compiled"
    f.write_text(SCENARIO + f"x3_0 = {d['x3_0']}\n")
    csv = tmp_path / "run.csv"
    assert main(["simulate", "--scenario", str(f), "--csv", str(csv), "--n-out", "11"]) == 0
    header = csv.read_text().splitlines()[0].split(",")
    assert "stiffness_1" in header and len(csv.read_text().splitlines()) == 12
    assert f"J (reported) = {d['J']:.6g}"[:18] in capsys.readouterr().out


@pytest.mark.parametrize(("extra", "message"), [
    ("alpha = [1.0]\n", "alpha in scenario two.toml needs a list of 2 values"),
    ("beta = [-2.0, true]\n", "beta"),
    ("mass_matrix = [[1.0, 2.0], [2.0, 1.0]]\n", "mass_matrix must be positive definite"),
    ("motion = \"duffing\"\n", "not an n-joint motion"),
    ("wobble = 1\n", "unknown key 'wobble'"),
])
def test_bad_n_joint_scenarios_are_one_line_errors(tmp_path, capsys, extra, message):
    f = tmp_path / "two.toml"
    lines = [ln for ln in SCENARIO.splitlines() if ln.split(" =")[0] not in extra.split(" =")[0]]
    f.write_text("\n".join(lines) + "\n" + extra)
    assert main(["optimize", "--scenario", str(f)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err
