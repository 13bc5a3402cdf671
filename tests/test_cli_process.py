"""The CLI as a process: SIGINT while it imports, what it imports before main(), and its
progress on long runs.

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


@pytest.mark.subprocess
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


#: Child prologue: SIGINT to ourselves when the CLI module itself starts to load.
_INTERRUPT_AT_CLI = _INTERRUPT_AT_NUMPY.replace('"numpy"', '"vsa_embody.app.cli"')


@pytest.mark.subprocess
@pytest.mark.parametrize("entry", _entry_points(),
                         ids=lambda e: "script" if "run_path" in e else "module")
def test_sigint_while_the_cli_module_imports_is_one_line_and_130(tmp_path, entry):
    """Before main() exists: the entry point imports the CLI inside its own handling."""
    argv = ["vsa-embody", "--version"]
    code = _INTERRUPT_AT_CLI + f"sys.argv = {argv!r}\n" + entry
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60, cwd=tmp_path)
    assert proc.returncode == 130, proc.stderr[-2000:]
    assert proc.stderr.strip() == "vsa-embody: interrupted", proc.stderr[-2000:]


@pytest.mark.subprocess
def test_the_cli_module_imports_without_numpy():
    """What runs before main() (and so outside its SIGINT handling) loads no numpy."""
    code = ("import sys, vsa_embody, vsa_embody.app.cli; "
            "print(sorted(m for m in ('numpy', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=True).stdout
    assert out.strip() == "[]"


def test_subpackages_are_modules_and_the_lazy_names_resolve():
    """``vsa_embody.simulate`` is the subpackage (its ``simulate`` the one-run function);
    every public name of the package resolves."""
    import types

    import vsa_embody
    import vsa_embody.simulate
    assert isinstance(vsa_embody.simulate, types.ModuleType)
    assert vsa_embody.simulate.simulate is sys.modules["vsa_embody.simulate.reference"].simulate
    assert vsa_embody.optimize is sys.modules["vsa_embody.search.methods"].optimize
    assert set(vsa_embody.__all__) <= set(dir(vsa_embody))
    for name in vsa_embody.__all__:
        assert getattr(vsa_embody, name) is not None


# -- progress of a long simulate ---------------------------------------------------------
def _progress_lines(err: str) -> list[str]:
    return [line for line in err.splitlines() if line.startswith("  simulate: t = ")]


@pytest.mark.parametrize("engine", ["reference", "fmu"])
def test_simulate_progress_is_a_few_increasing_lines(capsys, monkeypatch, tmp_path, models,
                                                     engine):
    from vsa_embody import defaults as D
    from vsa_embody.app.cli import main
    monkeypatch.setattr(D, "PROGRESS_SECONDS", 0.0)  # no throttle in time: one per tenth
    extra = ["--step", "1e-3", "--models-dir", str(models)] if engine == "fmu" else []
    rc = main(["simulate", "--engine", engine, "--horizon", "40", "--n-out", "5",
               "--csv", str(tmp_path / "run.csv"), "--progress", *extra])
    err = capsys.readouterr().err
    assert rc == 0, err
    lines = _progress_lines(err)
    assert 1 <= len(lines) <= 9, err
    times = [float(line.split("t = ")[1].split()[0]) for line in lines]
    assert times == sorted(times) and all(0.0 <= t <= 40.0 for t in times), lines
    assert all("caps " in line for line in lines)


def test_simulate_progress_is_off_when_not_a_terminal_or_quiet(capsys, tmp_path):
    from vsa_embody.app.cli import main
    base = ["simulate", "--engine", "reference", "--horizon", "5", "--n-out", "5",
            "--csv", str(tmp_path / "run.csv")]
    assert main(base) == 0
    assert not _progress_lines(capsys.readouterr().err)
    assert main([*base, "--progress", "--quiet"]) == 2
    assert "contradict" in capsys.readouterr().err


def test_a_stalled_run_still_reports(monkeypatch, capsys):
    """t standing still (a crawling integrator): a line every PROGRESS_STALL_SECONDS."""
    from vsa_embody import defaults as D
    from vsa_embody.app.progress import RunProgress as _RunProgress
    monkeypatch.setattr(D, "PROGRESS_STALL_SECONDS", 0.0)
    report = _RunProgress(100.0, "rhs evaluations", "max_rhs = 2e+07 evaluations")
    report(0.5, 256, 1.0)
    report(0.5, 512, 2.0)
    lines = _progress_lines(capsys.readouterr().err)
    assert lines and lines[-1].endswith("max_rhs = 2e+07 evaluations") and "stalled" in lines[-1]
