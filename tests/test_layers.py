"""The package's import contracts ([tool.importlinter] in pyproject.toml) hold.

The layers contract puts the adapters (app, fmubuild, cosim) above the core (problem1 ...
model), and the acyclic-siblings contract keeps every package's parts a DAG.  Both count
function-level imports; a wrong-way lazy import in a copy of the package breaks them.  The
core reaches the adapters' cost engines through the root's table, never by an import.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")


def _lint_imports(root: Path) -> subprocess.CompletedProcess:
    """``lint-imports`` on the package under ``root`` with ``root``'s pyproject.toml."""
    if not LINT_IMPORTS.is_file():
        pytest.skip(f"{LINT_IMPORTS} is not installed (pip install -e '.[test]')")
    env = {**os.environ, "PYTHONPATH": str(root)}
    return subprocess.run([str(LINT_IMPORTS), "--no-cache", "--no-logo"], cwd=root, env=env,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.subprocess
def test_the_import_contracts_are_kept():
    proc = _lint_imports(ROOT)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "0 broken" in proc.stdout and " KEPT" in proc.stdout


def _package_copy(tmp_path: Path) -> Path:
    shutil.copytree(ROOT / "vsa_embody", tmp_path / "vsa_embody",
                    ignore=shutil.ignore_patterns("__pycache__", "*.json"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path)
    return tmp_path


@pytest.mark.subprocess
@pytest.mark.parametrize("module, statement, broken", [
    ("model/equations.py", "from ..cosim import master",
     "vsa_embody.model is not allowed to import vsa_embody.cosim"),
    ("search/methods.py", "from ..app.io import write_text",
     "vsa_embody.search is not allowed to import vsa_embody.app"),
    ("app/io.py", "from . import cli", "No cycles are allowed in vsa_embody.app"),
])
def test_a_lazy_import_the_wrong_way_breaks_a_contract(tmp_path, module, statement, broken):
    """An import inside a function body counts as much as one at the top of the module (the
    message names the edited copy's import: the real package keeps the contracts)."""
    root = _package_copy(tmp_path)
    path = root / "vsa_embody" / module
    path.write_text(path.read_text(encoding="utf-8")
                    + f"\n\ndef _lazy():\n    {statement}  # noqa: F401\n", encoding="utf-8")
    proc = _lint_imports(root)
    assert proc.returncode != 0
    assert broken in proc.stdout, proc.stdout


@pytest.mark.subprocess
def test_the_search_finds_the_fmu_engine_without_importing_the_cosimulation():
    """``engine="fmu"`` resolves through vsa_embody.ENGINE_PLUGINS on first use."""
    code = """if True:
        import sys
        from vsa_embody.search import engines, minimize
        assert "fmu" in engines.ENGINES, engines.ENGINES
        assert not [m for m in sys.modules if m.startswith("vsa_embody.cosim")]
        factory = engines.plugin_factory("fmu")
        from vsa_embody.cosim import CosimRunner
        assert factory is CosimRunner
        print("ok")
    """
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stdout + proc.stderr


def test_an_unknown_engine_names_the_known_ones():
    from vsa_embody.errors import ProblemError
    from vsa_embody.model.problem import Motion, Problem
    from vsa_embody.search.engines import CostEvaluator

    with pytest.raises(ProblemError, match=r"unknown engine 'fmi'; choose one of reference, "
                                           r"batch, compiled, fmu$"):
        CostEvaluator(Problem(Motion.harmonic()), "fmi")
