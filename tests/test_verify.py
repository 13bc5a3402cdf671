"""``vsa-embody verify``: passes on our FMUs, fails on a deliberately broken plant FMU."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from vsa_embody.app.cli import main

HERE = Path(__file__).parent
MAP = ["m=mass", "q0=position_start", "dq0=velocity_start", "rbar0=equilibrium_start",
       "k0=stiffness_start", "rbar_dot=equilibrium_rate", "k_dot=stiffness_rate",
       "q=position", "dq=velocity", "rbar=equilibrium", "k=stiffness"]
SHORT = ["--horizon", "10", "--x3-0", "-0.1411", "--steps", "1e-3", "1e-2",
         "--trajectory-tolerance", "0.02"]


@pytest.fixture(scope="module")
def broken_plant(tmp_path_factory, python_fmu_builder) -> Path:
    """The renamed third-party plant with a 5 % gain error on the equilibrium rate."""
    source = (HERE / "fmus" / "renamed_actuator.py").read_text()
    good = "self.rbar_dot, self.k_dot"
    assert good in source
    folder = tmp_path_factory.mktemp("broken")
    # its own module and class name: pythonfmu imports the script by name into this
    # process, so a second "renamed_actuator" would shadow (or be shadowed by) the good one
    script = folder / "broken_actuator.py"
    script.write_text(source.replace(good, "1.05 * self.rbar_dot, self.k_dot")
                      .replace("class RenamedActuator(", "class BrokenActuator("))
    return python_fmu_builder(script, folder / "BrokenActuator.fmu")


def _junit(path: Path) -> ET.Element:
    suite = ET.parse(path).getroot()
    assert suite.tag == "testsuite"
    return suite


def test_verify_passes_on_our_fmus(models, tmp_path, capsys):
    junit = tmp_path / "verify.xml"
    code = main(["verify", *SHORT, "--models-dir", str(models), "--junit", str(junit)])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "| jacobi | 0.01 |" in out and "4 of 4 cases" in out
    suite = _junit(junit)
    assert suite.get("tests") == "4" and suite.get("failures") == "0"


@pytest.mark.subprocess  # a third-party plant runs in a child process
def test_verify_fails_on_a_broken_plant(models, broken_plant, tmp_path, capsys):
    junit = tmp_path / "verify.xml"
    code = main(["verify", *SHORT, "--models-dir", str(models), "--plant", str(broken_plant),
                 "--map", *MAP, "--junit", str(junit)])
    out = capsys.readouterr().out
    assert code == 1, out
    assert "FAIL" in out
    suite = _junit(junit)
    assert int(suite.get("failures")) == 4
    assert all(tc.find("failure") is not None for tc in suite.iter("testcase"))


def test_verify_with_the_renamed_good_plant_passes(models, tmp_path, capsys,
                                                   renamed_plant_fmu):
    code = main(["verify", *SHORT[:4], "--steps", "1e-3", "--models-dir", str(models),
                 "--plant", str(renamed_plant_fmu), "--map", *MAP])
    assert code == 0, capsys.readouterr().out


def test_verify_bad_flags_are_usage_errors(models, capsys):
    assert main(["verify", "--step", "1e-3", "--models-dir", str(models)]) == 2
    assert "--steps" in capsys.readouterr().err
    assert main(["verify", "--steps", "0", "--models-dir", str(models)]) == 2
