"""Building a pythonfmu FMU in a process that already runs one (vsa_embody.fmubuild.python_fmus).

A running pythonfmu FMU imports pythonfmu from its own ``resources/`` folder, a copy without
the builder's binaries; a build after it must still take the installed package's builder and
our scripts, not that FMU's copies, or the new FMU has no ``binaries/``.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest

HERE = Path(__file__).parent

CHILD = textwrap.dedent("""
    import shutil, sys
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    fmu, script, out = sys.argv[1:4]
    md = read_model_description(fmu)
    folder = extract(fmu)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=folder,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="first")
    slave.instantiate()          # imports pythonfmu from the FMU's resources
    assert "pythonfmu" in sys.modules and str(folder) in sys.modules["pythonfmu"].__file__
    slave.freeInstance()
    shutil.rmtree(folder, ignore_errors=True)
    from vsa_embody.fmubuild.python_fmus import build_python_fmu
    build_python_fmu(script, out)
""")


@pytest.mark.subprocess
def test_a_build_after_a_running_pythonfmu_fmu_packs_its_binaries(plant_fmu, tmp_path):
    out = tmp_path / "RenamedActuator.fmu"
    child = subprocess.run([sys.executable, "-c", CHILD, str(plant_fmu),
                            str(HERE / "fmus" / "renamed_actuator.py"), str(out)],
                           capture_output=True, text=True, timeout=120)
    assert child.returncode == 0, child.stderr
    with zipfile.ZipFile(out) as z:
        names = z.namelist()
    assert any(n.startswith("binaries/") and n.endswith(".so") for n in names), names
    from fmpy import read_model_description
    names = {v.name for v in read_model_description(str(out)).modelVariables}
    assert {"q", "m", "rbar_dot"} <= names, names
