"""Shared fixtures: the paper's problems; the FMUs, built once per test session."""

from __future__ import annotations

import fcntl
import os
import shutil
import signal
from pathlib import Path

import pytest

from vsa_embody.fmubuild import build_models
from vsa_embody.fmubuild.native import NativeBuildError, compiler
from vsa_embody.fmubuild.python_fmus import build_python_fmu
from vsa_embody.model.problem import Motion, Problem

HERE = Path(__file__).parent

# A launcher without job control (``cmd &`` in a script, nohup) starts pytest with SIGINT
# ignored, and every child process inherits that: the tests that interrupt a child CLI run
# would then see it finish with 0.  A Python-level handler is reset to the default at exec,
# so installing the normal one here gives the children the SIGINT a terminal gives them.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


def _no_compiler() -> str | None:
    """Why native FMUs cannot be built here (None: they can), as the builder itself says."""
    try:
        compiler()
    except NativeBuildError as exc:
        return f"native FMUs cannot be built: {exc}"
    return None


#: Why native FMUs cannot be built here (None: they can).
NO_COMPILER = _no_compiler()


def _shared_models(tmp_path_factory, worker: str | None) -> Path:
    """This session's models folder, built once even when pytest-xdist runs several workers:
    every FMU of both kinds (native also as FMI 3) and the engine, by ``build_models`` as
    `vsa-embody build-fmus` builds them, its compile cache starting empty.

    Without xdist the build goes into the session's own temporary folder.  With xdist, every
    worker's temporary folder has the same parent: the first worker to take the lock there
    builds into a folder named by xdist's id of this run (so a build left by an earlier run,
    as under a fixed ``--basetemp``, is never reused), the others wait and reuse it.  A marker
    file says the build finished, so a failed build is never mistaken for a finished one."""
    if worker is None:
        root = tmp_path_factory.mktemp("models")
        build_models(root)
        return root
    shared = tmp_path_factory.getbasetemp().parent
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID", "run")
    root, done = shared / f"models-{run}", shared / f"models-{run}.done"
    with open(shared / "models.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            shutil.rmtree(root, ignore_errors=True)
            root.mkdir()
            build_models(root)
            done.touch()
    return root


@pytest.fixture(scope="session", autouse=True)
def session_models_folder(tmp_path_factory):
    """Point ``$VSA_EMBODY_MODELS`` at the session's build (where a compiler exists), so the
    optimisers default to the compiled engine as they do after ``vsa-embody build-fmus``, in
    this process and in the CLI subprocesses.  The engine's agreement with the scipy
    reference is tests/test_compiled_engine.py; tests of the reference engine name it."""
    if NO_COMPILER:
        yield None
        return
    root = _shared_models(tmp_path_factory, os.environ.get("PYTEST_XDIST_WORKER"))
    saved = os.environ.get("VSA_EMBODY_MODELS")
    os.environ["VSA_EMBODY_MODELS"] = str(root)
    yield root
    if saved is None:
        os.environ.pop("VSA_EMBODY_MODELS", None)
    else:
        os.environ["VSA_EMBODY_MODELS"] = saved


@pytest.fixture(scope="session")
def models(session_models_folder) -> Path:
    """A models folder holding freshly built FMUs of both kinds (VsaActuator,
    EmbodimentController and PhysicalActuator in python/ and in native/, every native model
    also in native/ and as FMI 3 in native3/) and the compiled engine, built once per test
    session; every test that needs an FMU takes it from here."""
    if NO_COMPILER:
        pytest.skip(NO_COMPILER)
    return session_models_folder


@pytest.fixture(scope="session")
def plant_fmu(models) -> Path:
    """The freshly built VsaActuator FMU."""
    return models / "python" / "VsaActuator.fmu"


@pytest.fixture(scope="session")
def controller_fmu(models) -> Path:
    """The freshly built EmbodimentController FMU."""
    return models / "python" / "EmbodimentController.fmu"


@pytest.fixture(scope="session")
def physical_fmu(models) -> Path:
    """The freshly built pythonfmu PhysicalActuator FMU."""
    return models / "python" / "PhysicalActuator.fmu"


@pytest.fixture(scope="session")
def renamed_plant_fmu(tmp_path_factory) -> Path:
    """A third-party-style plant FMU with other variable names (tests/fmus/)."""
    out = tmp_path_factory.mktemp("renamed") / "RenamedActuator.fmu"
    return build_python_fmu(HERE / "fmus" / "renamed_actuator.py", out)


class CompilerRuns(list):
    """The compiler commands the native builders ran (compiles and links; the compile
    cache's preprocessor runs are not compiler runs)."""

    def compiled(self) -> list[str]:
        """Names of the C files compiled, sorted (a one-shot ``-shared`` build of C files
        counts each of them)."""
        return sorted(Path(arg).name for cmd in self for arg in cmd
                      if arg.endswith(".c") and ("-c" in cmd or "-shared" in cmd))

    def links(self) -> list[list[str]]:
        """The link steps (``-shared`` commands)."""
        return [cmd for cmd in self if "-shared" in cmd]


@pytest.fixture
def compiler_runs(monkeypatch) -> CompilerRuns:
    """Every compiler command the native builders run from now on, recorded as they run."""
    from vsa_embody.fmubuild import native

    runs = CompilerRuns()
    real = native.run_compiler

    def recording(cmd, what):
        runs.append(list(cmd))
        real(cmd, what)

    monkeypatch.setattr(native, "run_compiler", recording)
    return runs


@pytest.fixture
def duffing() -> Problem:
    """The paper's Duffing case (Table 1), reported cost."""
    return Problem(Motion.duffing(1.0, -2.0, 3.0), mass=1.0, x1_0=-2.0, x2_0=0.0,
                   metric=(1.0, 0.0, 4.0), horizon=100.0, cost="reported")
