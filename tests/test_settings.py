"""The settings registry: one place of every default, and what is generated from it."""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

import pytest

from vsa_embody import settings as S
from vsa_embody.errors import ProblemError

ROOT = Path(__file__).resolve().parents[1]


def test_docs_options_md_is_generated_from_the_registry():
    """docs/options.md is up to date (regenerate: python -m vsa_embody.settings FILE)."""
    text = (ROOT / "docs" / "options.md").read_text(encoding="utf-8")
    assert text == S.options_markdown(), "run `python -m vsa_embody.settings docs/options.md`"
    for s in S.REGISTRY.values():
        assert f"| `{s.name}` |" in text


@pytest.mark.subprocess
def test_the_registry_imports_no_other_module_of_the_package():
    """Every layer may read the registry: it imports vsa_embody.errors only (the package
    root itself loads its lazy-name helper, vsa_embody._lazy, and the errors)."""
    code = ("import sys, vsa_embody.settings; "
            "print(sorted(m for m in sys.modules if m.startswith('vsa_embody')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=60).stdout
    assert eval(out) == ["vsa_embody", "vsa_embody._lazy", "vsa_embody.errors",
                         "vsa_embody.settings"]


def test_every_setting_is_described():
    for s in S.REGISTRY.values():
        assert s.kind in S.KINDS and s.help and s.group in S.GROUPS, s.name
        if s.kind == "int" and s.scenario:
            assert s.low is not None and s.high is not None, s.name
        if s.default is not None and s.kind in ("float", "int"):
            assert isinstance(s.default, (int, float)), s.name
            assert s.low is None or s.default >= s.low, s.name
            assert s.high is None or s.default <= s.high, s.name
        if s.choices and s.default is not None:
            assert s.default in s.choices, s.name


def test_get_takes_none_for_the_default():
    assert S.get("n_out") == S.default("n_out") == 2001
    assert S.get("n_out", 5) == 5
    assert S.get("step") == 1e-3
    metric = S.default("metric")
    metric.append(9.0)  # a copy: the registry cannot be changed through it
    assert S.default("metric") == [1.0, 0.0, 4.0]
    with pytest.raises(ProblemError, match="unknown setting 'bogus'"):
        S.get("bogus")


def test_check_value_names_the_key_and_the_value():
    assert S.check_value("mass", 2) == 2.0 and isinstance(S.check_value("mass", 2), float)
    for name, value, text in (("mass", "x", "mass in here must be a number, got 'x'"),
                              ("n_out", 1, r"n_out in here must be in \[2, 10000000\], got 1"),
                              ("weights", [1, 2], "weights in here needs 3 numbers, got 2"),
                              ("fixed_stiffness", 1, "must be true or false"),
                              ("map", {"q": 1}, "must be a table of names")):
        with pytest.raises(ProblemError, match=text):
            S.check_value(name, value, "here")


def test_scenario_defaults_and_sweep_axes_come_from_the_registry():
    from vsa_embody.app.scenario import DEFAULTS
    from vsa_embody.app.sweep.spec import LIST_AXES, PLANT_AXES, PROBLEM_AXES
    assert set(DEFAULTS) == {s.name for s in S.scenario_settings()}
    for name, value in DEFAULTS.items():
        s = S.setting(name)
        assert value == (s.default if s.layered else None), name
    assert set(PROBLEM_AXES) >= {"mass", "horizon", "stabilisation"}
    assert PLANT_AXES == ("bandwidth", "damping") and LIST_AXES == ("coefficients", "metric")


def test_the_cli_options_are_generated_with_their_defaults():
    """Each flag of a setting shows the registry's default and unit in its help."""
    from vsa_embody.app.cli import build_parser
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    checked = 0
    for command in sub.choices.values():
        for action in command._actions:
            if action.dest not in S.REGISTRY or not action.option_strings:
                continue
            s = S.setting(action.dest)
            if s.kind == "bool":  # a switch: its default is off
                continue
            assert s.default_label() in action.help or s.default is None, action.dest
            if s.unit and s.kind != "bool":
                assert f"[{s.unit}]" in action.help, action.dest
            checked += 1
    assert checked >= 100  # the problem and engine flags of five commands, and more
    verify = sub.choices["verify"].parse_args([])
    assert verify.steps == S.default("verify.steps")
    assert verify.tolerance == S.default("verify.tolerance")
    assert sub.choices["design"].parse_args(["x"]).step == S.default("step")


def test_library_defaults_resolve_to_the_registry():
    """A None default runs as the registry's value: the same numbers as passing it."""
    from vsa_embody.model.problem import Motion, Problem
    from vsa_embody.search.methods import linesearch
    from vsa_embody.simulate.reference import simulate
    p = Problem(Motion.duffing(), horizon=2.0)
    run = simulate(p, -0.1)
    assert run.t.size == S.default("n_out")
    explicit = simulate(p, -0.1, rtol=S.default("reference.rtol"),
                        atol=S.default("reference.atol"), n_out=S.default("n_out"))
    assert run.J == explicit.J
    a = linesearch(p, engine="reference", max_iter=2)
    b = linesearch(p, engine="reference", max_iter=2, eps1=S.default("eps1"),
                   delta=S.default("delta"))
    assert a.J == b.J and a.extra["travel_bound"] == 2 * S.default("eps1")


def test_native_is_a_deprecated_engine_name():
    from vsa_embody.search.engines import resolve_engine
    with pytest.warns(S.DeprecatedNameWarning, match="engine 'native' is deprecated"):
        assert resolve_engine("native", "reference", {}) == "compiled"
    from vsa_embody.app.scenario import check_settings
    with pytest.warns(S.DeprecatedNameWarning):
        assert check_settings({"engine": "native"})["engine"] == "compiled"


def test_the_sub_step_limit_is_the_registry_s_in_every_copy():
    """The limit exists once in the registry; the equations shipped inside the FMUs
    (Python ``model/equations.py``, which the pythonfmu FMUs pack and run without the
    registry, and C) carry copies that must agree."""
    from vsa_embody.model import equations as eq
    limit = S.default("limits.max_substeps")
    assert eq.MAX_SUBSTEPS == limit
    header = (ROOT / "fmu_src" / "native" / "vsa_equations.h").read_text(encoding="utf-8")
    m = re.search(r"#define VSA_MAX_SUBSTEPS ([0-9.eE+]+)", header)
    assert m and float(m.group(1)) == limit


def test_a_sweep_spec_may_name_the_deprecated_engine():
    from vsa_embody.app.sweep.spec import spec_from_dict
    with pytest.warns(S.DeprecatedNameWarning, match="engine 'native'"):
        spec = spec_from_dict({"base": {"engine": "native", "horizon": 2.0},
                               "axes": {"mass": [1.0, 2.0]}})
    assert spec.base["engine"] == "compiled"
    assert all(p.settings["engine"] == "compiled" for p in spec.points())
