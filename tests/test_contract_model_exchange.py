"""The contract's [model_exchange] table: the derivative variables it generates, their units
and dependencies, and one-line errors for a table that does not fit the contract."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from vsa_embody.contract import contract, derivative_unit, parse_contract
from vsa_embody.errors import ProblemError
from vsa_embody.fmubuild.generate import c_header

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("unit, want", [
    ("m", "m/s"), ("m/s", "m/s2"), ("N/m", "N/(m.s)"), ("N/(m.s)", "N/(m.s2)"),
    ("m2.s", "m2"), ("N2.s/m2", "N2/m2"), ("J.s", "J"), ("1", "1/s"), ("kg", "kg/s")])
def test_a_derivative_has_its_states_unit_over_seconds(unit, want):
    assert derivative_unit(unit) == want


def test_the_derivatives_follow_the_contract_and_time():
    c = contract("VsaActuator")
    ders = c.derivatives()
    assert [d.name for d in ders] == [f"der({s})" for s in c.model_exchange.states]
    assert [d.value_reference for d in ders] == list(range(len(c.variables) + 1,
                                                           len(c.variables) + 5))
    velocity = ders[1]
    assert velocity.depends == ("position", "equilibrium", "stiffness")
    # the states' own initial dependencies stand in for the states
    assert velocity.initial_depends == ("mass", "position_start", "equilibrium_start",
                                        "stiffness_start")
    header = c_header(c)
    assert "#define N_STATES 4" in header
    assert f"#define DERIVATIVE_VR0 {ders[0].value_reference}" in header


def _copy_with(tmp_path, text_from, text_to) -> Path:
    folder = tmp_path / "contract"
    shutil.copytree(ROOT / "fmu_src" / "contract", folder)
    path = folder / "VsaActuator.toml"
    text = path.read_text(encoding="utf-8")
    assert text_from in text
    path.write_text(text.replace(text_from, text_to), encoding="utf-8")
    return path


@pytest.mark.parametrize("edit, message", [
    (('states = ["position",', 'states = ["mass",'), "state 'mass' must be a continuous Real"),
    (('depends.stiffness = ["stiffness_rate"]\n', ''), "depends must have one entry per state"),
    (('depends.position = ["velocity"]', 'depends.position = ["speed"]'),
     "der(position) depends on 'speed'"),
])
def test_a_table_that_does_not_fit_is_a_one_line_error(tmp_path, edit, message):
    path = _copy_with(tmp_path, *edit)
    with pytest.raises(ProblemError, match=re.escape(message)) as exc:
        parse_contract(path)
    assert "\n" not in str(exc.value) and str(path) in str(exc.value)
