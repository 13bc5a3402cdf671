"""Shared fixtures: the paper's problems; the FMUs and the compiled engine, built once per
test session for the tests that ask for them.

Nothing is built unless a test asks: ``models`` (every FMU of both kinds and the engine),
``engine_models`` (the same build, for a test that needs only the engine), the FMU
fixtures below, ``renamed_plant_fmu`` and ``python_fmu_builder`` (pythonfmu builds),
``c_compiler`` and ``compiler_runs``.  Every other test sees the library as a checkout
without a build sees it: ``$VSA_EMBODY_MODELS`` names an empty folder, so the optimisers'
default engine is the pure-Python one whatever the checkout's ``models/`` holds.  A test
of the default engine after ``vsa-embody build-fmus`` asks for ``built_default``.

Markers (declared in pyproject.toml, ``--strict-markers``): the fixtures a test asks for
give it ``fmu`` and ``native`` (see :data:`FIXTURE_MARKERS`), and every test under
tests/native/ is ``native``; ``subprocess`` is enforced at run time: a test whose body
starts a child process without it fails, saying so; ``slow`` is given by hand.  ``make
test-fast`` runs ``-m "not fmu and not native and not slow"``.
"""

from __future__ import annotations

import _posixsubprocess
import fcntl
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

# The session caches the bytecode of the package and of the test modules (``__pycache__``,
# ignored by git) even where $PYTHONDONTWRITEBYTECODE is set: otherwise each of the two
# workers compiles every test module and the package from source at collection (8 s of CPU
# each, 2.5 s with the cache, measured) and so does every child process the tests start
# (a CLI run, a Dask worker, an example script) for the package.
sys.dont_write_bytecode = False
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)

import fmpy  # noqa: E402, F401  (see below)
import pytest  # noqa: E402
from kept_cache import build_models_seeded  # noqa: E402

from vsa_embody.fmus import MODELS_ENV  # noqa: E402
from vsa_embody.model.problem import Motion, Problem  # noqa: E402

HERE = Path(__file__).parent

# A launcher without job control (``cmd &`` in a script, nohup) starts pytest with SIGINT
# ignored, and every child process inherits that: the tests that interrupt a child CLI run
# would then see it finish with 0.  A Python-level handler is reset to the default at exec,
# so installing the normal one here gives the children the SIGINT a terminal gives them.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

#: The markers a fixture gives every test that uses it, directly or through another fixture:
#: ``fmu`` needs built FMUs, ``native`` needs a C compiler; a third-party plant runs in a
#: child process (vsa_embody/cosim/isolated.py), so its tests are ``subprocess``.
FIXTURE_MARKERS = {
    "models": ("fmu", "native"),
    "engine_models": ("native",),
    "built_default": ("native",),
    "plant_fmu": ("fmu", "native"),
    "controller_fmu": ("fmu", "native"),
    "physical_fmu": ("fmu", "native"),
    "renamed_plant_fmu": ("fmu", "native", "subprocess"),
    "python_fmu_builder": ("fmu", "native"),
    "compiler_runs": ("native",),
    "c_compiler": ("native",),
}
#: tests/native/ holds the C twins and the C host: every test there needs a compiler.
NATIVE_FOLDER = HERE / "native"


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Mark every test by the fixtures it uses (before ``-m`` selects), so no test that
    builds can be run by ``make test-fast``."""
    for item in items:
        if NATIVE_FOLDER in Path(item.path).parents:
            item.add_marker("native")
        names = set(item.fixturenames)
        for fixture, marks in FIXTURE_MARKERS.items():
            if fixture in names:
                for mark in marks:
                    item.add_marker(mark)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item):
    """A test not marked ``subprocess`` may not start a child process (a compiler, a fork or
    a multiprocessing worker included): the marker then says truthfully which tests do."""
    if item.get_closest_marker("subprocess") is not None:
        yield
        return

    def refuse(*args, **_kwargs):
        raise AssertionError(f"{item.nodeid} starts a child process but is not marked "
                             "subprocess (@pytest.mark.subprocess)")

    # fmpy finds the C library with ctypes.util.find_library, which runs ldconfig once when
    # fmpy is first imported; this module imports fmpy, so no test's own import runs it.
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(subprocess.Popen, "_execute_child", refuse)  # subprocess, os.popen
        mp.setattr(_posixsubprocess, "fork_exec", refuse)       # multiprocessing's spawn
        mp.setattr(os, "fork", refuse)                          # fork, forkserver
        yield


def _no_compiler() -> str | None:
    """Why native FMUs cannot be built here (None: they can), as the builder itself says."""
    from vsa_embody.fmubuild.native import NativeBuildError, compiler
    try:
        compiler()
    except NativeBuildError as exc:
        return f"native FMUs cannot be built: {exc}"
    return None


@pytest.fixture(scope="session", autouse=True)
def unbuilt_models_folder(tmp_path_factory) -> Path:
    """``$VSA_EMBODY_MODELS`` names an empty folder for the session (in this process and
    its children), so a test that asks for no build sees the library without one, whether
    or not the checkout's ``models/`` holds a build.  Builds nothing."""
    empty = tmp_path_factory.mktemp("no-models")
    saved = os.environ.get(MODELS_ENV)
    os.environ[MODELS_ENV] = str(empty)
    yield empty
    if saved is None:
        os.environ.pop(MODELS_ENV, None)
    else:
        os.environ[MODELS_ENV] = saved


def _shared_models(tmp_path_factory, worker: str | None) -> Path:
    """This session's models folder, built once even when pytest-xdist runs several workers:
    every FMU of both kinds (native also as FMI 3) and the engine, by ``build_models`` as
    `vsa-embody build-fmus` builds them, its compile cache seeded from the one the sessions
    keep (tests/kept_cache.py).

    Without xdist the build goes into the session's own temporary folder.  With xdist, every
    worker's temporary folder has the same parent: the first worker to take the lock there
    builds into a folder named by xdist's id of this run (so a build left by an earlier run,
    as under a fixed ``--basetemp``, is never reused), the others wait and reuse it.  A marker
    file says the build finished, so a failed build is never mistaken for a finished one."""
    if worker is None:
        root = tmp_path_factory.mktemp("models")
        build_models_seeded(root)
        return root
    shared = tmp_path_factory.getbasetemp().parent
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID", "run")
    root, done = shared / f"models-{run}", shared / f"models-{run}.done"
    with open(shared / "models.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            shutil.rmtree(root, ignore_errors=True)
            root.mkdir()
            build_models_seeded(root)
            done.touch()
    return root


@pytest.fixture(scope="session")
def c_compiler() -> str:
    """The C compiler the native builders use (skips the test where there is none)."""
    why = _no_compiler()
    if why:
        pytest.skip(why)
    from vsa_embody.fmubuild.native import compiler
    return compiler()


@pytest.fixture(scope="session")
def models(tmp_path_factory, c_compiler) -> Path:
    """A models folder holding freshly built FMUs of both kinds (VsaActuator,
    EmbodimentController and PhysicalActuator in python/ and in native/, every native model
    also in native/ and as FMI 3 in native3/) and the compiled engine, built once per test
    session; every test that needs an FMU takes it from here.  Skipped without a compiler."""
    return _shared_models(tmp_path_factory, os.environ.get("PYTEST_XDIST_WORKER"))


@pytest.fixture(scope="session")
def engine_models(models) -> Path:
    """A models folder holding the freshly built compiled engine in engine/ (the session's
    build)."""
    return models


@pytest.fixture
def built_default(engine_models, monkeypatch) -> Path:
    """``$VSA_EMBODY_MODELS`` names the session's build, for this test and its children:
    the library's defaults as after ``vsa-embody build-fmus`` (the optimisers then default
    to the compiled engine)."""
    monkeypatch.setenv(MODELS_ENV, str(engine_models))
    return engine_models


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
def renamed_plant_fmu(tmp_path_factory, c_compiler) -> Path:
    """A third-party-style plant FMU with other variable names (tests/fmus/)."""
    from vsa_embody.fmubuild.python_fmus import build_python_fmu
    out = tmp_path_factory.mktemp("renamed") / "RenamedActuator.fmu"
    return build_python_fmu(HERE / "fmus" / "renamed_actuator.py", out)


@pytest.fixture(scope="session")
def python_fmu_builder(c_compiler):
    """:func:`vsa_embody.fmubuild.python_fmus.build_python_fmu`, for a test that builds its
    own pythonfmu FMU (its binary is compiled: skipped without a compiler)."""
    from vsa_embody.fmubuild.python_fmus import build_python_fmu
    return build_python_fmu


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
def in_process_fmus(monkeypatch) -> None:
    """Every FMU runs in this process (``cosim.isolation`` = never), for a test of what a
    run gives whose FMUs are not the models folder's (an SSP's, a plant of its own): in a
    child every step is a pipe round trip, seconds over a 10 000-step run on a loaded
    machine.  tests/test_isolated_plant.py tests the child process."""
    import dataclasses

    from vsa_embody import settings
    entry = dataclasses.replace(settings.REGISTRY["cosim.isolation"], default="never")
    monkeypatch.setitem(settings.REGISTRY, "cosim.isolation", entry)


@pytest.fixture
def duffing() -> Problem:
    """The paper's Duffing case (Table 1), reported cost."""
    return Problem(Motion.duffing(1.0, -2.0, 3.0), mass=1.0, x1_0=-2.0, x2_0=0.0,
                   metric=(1.0, 0.0, 4.0), horizon=100.0, cost="reported")
