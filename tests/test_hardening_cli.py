"""The CLI under SIGINT while it imports numpy, and its progress on long runs (issue 11).

The SIGINT is deterministic: a child process installs an import hook that sends SIGINT to
itself when numpy is first imported, then runs the real entry point (the installed
``vsa-embody`` script, and ``python -m vsa_embody``).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

#: Child prologue: SIGINT to ourselves at the first ``import numpy``, from anywhere.
_INTERRUPT_AT_NUMPY = """
import os, signal, sys
class _Interrupt:
    def find_spec(self, name, path=None, target=None):
        if name == "numpy":
            sys.meta_path.remove(self)
            os.kill(os.getpid(), signal.SIGINT)
        return None
sys.meta_path.insert(0, _Interrupt())
"""

SCRIPT = Path(sys.executable).with_name("vsa-embody")


def _entry_points() -> list[str]:
    runs = ["import runpy; runpy.run_module('vsa_embody', run_name='__main__')"]
    if SCRIPT.is_file():
        runs.append(f"import runpy; runpy.run_path({str(SCRIPT)!r}, run_name='__main__')")
    return runs


@pytest.mark.parametrize("entry", _entry_points(),
                         ids=lambda e: "script" if "run_path" in e else "module")
def test_sigint_while_numpy_imports_is_one_line_and_130(tmp_path, entry):
    csv = tmp_path / "run.csv"
    argv = ["vsa-embody", "simulate", "--engine", "reference", "--horizon", "1",
            "--n-out", "3", "--csv", str(csv)]
    code = _INTERRUPT_AT_NUMPY + f"sys.argv = {argv!r}\n" + entry
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60, cwd=tmp_path)
    assert proc.returncode == 130, proc.stderr[-2000:]
    assert proc.stderr.strip() == "vsa-embody: interrupted", proc.stderr[-2000:]
    assert not csv.exists()


def test_the_cli_module_imports_without_numpy():
    """What runs before main() (and so outside its SIGINT handling) loads no numpy."""
    code = ("import sys, vsa_embody, vsa_embody.app.cli; "
            "print(sorted(m for m in ('numpy', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=True).stdout
    assert out.strip() == "[]"


def test_lazy_package_names_are_the_functions():
    """``vsa_embody.simulate`` stays the function even after its subpackage is imported."""
    import vsa_embody
    import vsa_embody.optimize.search
    import vsa_embody.simulate.reference
    assert vsa_embody.simulate is sys.modules["vsa_embody.simulate.reference"].simulate
    assert vsa_embody.optimize is sys.modules["vsa_embody.optimize.search"].optimize
    assert set(vsa_embody.__all__) <= set(dir(vsa_embody))
