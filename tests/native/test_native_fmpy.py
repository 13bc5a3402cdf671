"""The native FMUs through fmpy: contract, validation, rebuild from sources, FMI behaviour."""

from __future__ import annotations

import math
import re
import shutil
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.model_description import read_build_description
from native_helpers import (
    DUFFING,
    STATES,
    X3_0,
    Slave,
    initialize_pair,
    parse_host_output,
    run_pair,
)

from vsa_embody.contract import contract, fmu_starts, model_names

#: The co-simulation blocks (the models built as both kinds).
MODELS = model_names("python")

#: The FMUs' start stiffness: the manifold stiffness of the default case.
X3_START, X4_START = fmu_starts()["x3_0"], fmu_starts()["x4_0"]


@pytest.fixture
def pair(native_fmus: dict[str, Path], unzipped: dict[str, Path]):
    """A fresh (actuator, controller) pair of instances, freed afterwards."""
    made: list[Slave] = []

    def make(suffix: str = "") -> tuple[Slave, Slave]:
        a = Slave(native_fmus["VsaActuator"], unzipped["VsaActuator"], "actuator" + suffix)
        c = Slave(native_fmus["EmbodimentController"], unzipped["EmbodimentController"],
                  "controller" + suffix)
        made.extend((a, c))
        return a, c

    yield make
    for s in made:
        s.free()


# --- the contract -------------------------------------------------------------

@pytest.mark.parametrize("model", MODELS)
def test_fmu_is_a_source_code_fmu(native_fmus: dict[str, Path], model: str) -> None:
    with zipfile.ZipFile(native_fmus[model]) as zf:
        names = set(zf.namelist())
        build = zf.read("sources/buildDescription.xml")
    assert f"binaries/linux64/{model}.so" in names
    equations = contract(model).build.equations
    for f in ("fmi2_glue.c", "fmu_core.c", f"{equations}.c", "model.c", "config.h", "fmu.h",
              "fmu_core.h", "vsa_api.h", f"{equations}.h", "fmi2Functions.h", "fmi2FunctionTypes.h",
              "fmi2TypesPlatform.h"):
        assert f"sources/{f}" in names, f
    md = read_model_description(native_fmus[model])
    listed = md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    assert all(f"sources/{f}" in names for f in listed)
    # buildDescription.xml validates against the schema and lists the same files
    tmp = native_fmus[model].with_name(f"{model}-buildDescription.xml")
    tmp.write_bytes(build)
    (config,) = read_build_description(str(tmp), validate=True)
    assert config.modelIdentifier == model
    assert config.sourceFileSets[0].sourceFiles == listed


@pytest.mark.subprocess
@pytest.mark.skipif(shutil.which("cmake") is None, reason="fmpy compile needs cmake")
def test_fmpy_rebuild_from_sources_gives_same_results(
        unzipped: dict[str, Path], host: Path,
        tmp_path_factory: pytest.TempPathFactory) -> None:
    """fmpy.build.build_platform_binary (what `fmpy compile` calls) rebuilds both binaries."""
    import subprocess

    from fmpy.build import build_platform_binary

    root = tmp_path_factory.mktemp("rebuilt")
    dirs = {}
    for model in MODELS:
        dirs[model] = root / model
        shutil.copytree(unzipped[model], dirs[model], ignore=shutil.ignore_patterns("*.so"))
        build_platform_binary(dirs[model], build_dir=None)
        assert (dirs[model] / "binaries" / "linux64" / f"{model}.so").is_file()
    runs = []
    for d in (unzipped, dirs):
        proc = subprocess.run([str(host), str(d["VsaActuator"]), str(d["EmbodimentController"]),
                               str(X3_0), "100", "1e-3"], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        runs.append(parse_host_output(proc.stdout))
    for key in ("J", "I_eq", "I_k", "I_u"):
        assert runs[1][key] == pytest.approx(runs[0][key], rel=1e-12), key


# --- closed loop through fmpy ---------------------------------------------------

@pytest.mark.subprocess
def test_fmpy_closed_loop_equals_c_host(pair, host: Path, unzipped: dict[str, Path]) -> None:
    import subprocess

    a, c = pair()
    initialize_pair(a, c)
    rows = run_pair(a, c, 0.0, 5000, 1e-3)
    proc = subprocess.run([str(host), str(unzipped["VsaActuator"]),
                           str(unzipped["EmbodimentController"]), str(X3_0), "5", "1e-3"],
                          capture_output=True, text=True)
    out = parse_host_output(proc.stdout)
    assert rows[-1][6:] == pytest.approx([out["J"], out["I_eq"], out["I_k"], out["I_u"]],
                                         rel=1e-13)
    # the trajectory stays near the desired motion's manifold
    h = c.get("residual")[0]
    assert abs(h) < 0.1


def test_outputs_in_initialization_mode_show_start_values(pair) -> None:
    a, c = pair()
    a.fmu.setupExperiment(startTime=0.0)
    a.fmu.enterInitializationMode()
    a.set(position_start=0.5, velocity_start=-0.25, equilibrium_start=1.5, stiffness_start=2.0)
    assert a.get(*STATES, "force") == [0.5, -0.25, 1.5, 2.0, 2.0]
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.enterInitializationMode()
    h, = c.get("residual")
    x1, x3, x4 = -2.0, X3_START, X4_START
    assert h == pytest.approx(x4 * (x3 - x1) - (3 + 2 * x1 - x1 ** 3), abs=1e-12)


def test_state_roundtrip_gives_identical_continuation(pair) -> None:
    a, c = pair()
    initialize_pair(a, c)
    run_pair(a, c, 0.0, 1000, 1e-3)
    t1 = 1000 * 1e-3
    states = [s.fmu.getFMUstate() for s in (a, c)]
    blobs = [s.fmu.serializeFMUstate(st) for s, st in zip((a, c), states, strict=True)]
    first = run_pair(a, c, t1, 1000, 1e-3)
    # restore from the in-memory state
    for s, st in zip((a, c), states, strict=True):
        s.fmu.setFMUstate(st)
    second = run_pair(a, c, t1, 1000, 1e-3)
    # restore from the serialised bytes into fresh instances
    a2, c2 = pair("-copy")
    restored = [s.fmu.deSerializeFMUstate(b) for s, b in zip((a2, c2), blobs, strict=True)]
    for s, st in zip((a2, c2), restored, strict=True):
        s.fmu.setFMUstate(st)
    third = run_pair(a2, c2, t1, 1000, 1e-3)
    assert first == second == third  # bit-identical
    assert first[0] != first[-1]
    for s, st in zip((a, c), states, strict=True):
        s.fmu.freeFMUstate(st)
    for s, st in zip((a2, c2), restored, strict=True):
        s.fmu.freeFMUstate(st)


def test_reset_restarts_from_start_values(pair) -> None:
    a, c = pair()
    initialize_pair(a, c, -0.3)
    first = run_pair(a, c, 0.0, 500, 1e-3)
    for s in (a, c):
        s.fmu.reset()
    # after reset the start values are the modelDescription ones again
    a.fmu.setupExperiment(startTime=0.0)
    a.fmu.enterInitializationMode()
    assert a.get("equilibrium_start", "stiffness_start") == [X3_START, X4_START]
    a.fmu.exitInitializationMode()
    for s in (a, c):
        s.fmu.reset()
    initialize_pair(a, c, -0.3)
    assert run_pair(a, c, 0.0, 500, 1e-3) == first


def test_instances_are_independent(pair) -> None:
    a1, c1 = pair("-1")
    a2, c2 = pair("-2")
    initialize_pair(a1, c1, -0.1)
    initialize_pair(a2, c2, -0.3)
    mixed1, mixed2 = [], []
    for k in range(300):  # interleaved steps
        mixed1 += run_pair(a1, c1, k * 1e-3, 1, 1e-3)
        mixed2 += run_pair(a2, c2, k * 1e-3, 1, 1e-3)
    a3, c3 = pair("-3")
    initialize_pair(a3, c3, -0.3)
    assert run_pair(a3, c3, 0.0, 300, 1e-3) == mixed2
    assert mixed1 != mixed2


def test_variable_communication_step(pair) -> None:
    """Steps of different sizes; one step of 0.01 is ceil(0.01/max_step) = 10 RK4 sub-steps."""
    a, _ = pair()
    a.initialize(equilibrium_start=-0.5, stiffness_start=2.0)
    a.set(equilibrium_rate=0.3, stiffness_rate=-0.1)
    a.fmu.doStep(0.0, 0.01)
    a.fmu.doStep(0.01, 0.0025)
    b, _ = pair("-b")
    b.initialize(equilibrium_start=-0.5, stiffness_start=2.0)
    b.set(equilibrium_rate=0.3, stiffness_rate=-0.1)
    for k in range(10):
        b.fmu.doStep(k * 1e-3, 1e-3)
    b.fmu.doStep(0.01, 0.0025)
    assert a.get(*STATES) == pytest.approx(b.get(*STATES), rel=1e-14)
    # x3 and x4 are integrated exactly (u held)
    assert a.get("equilibrium", "stiffness") == pytest.approx(
        [-0.5 + 0.3 * 0.0125, 2.0 - 0.1 * 0.0125], rel=1e-13)


# --- errors ---------------------------------------------------------------------

def expect_fmi_error(slave: Slave, call, *pattern: str) -> None:
    before = len(slave.messages)
    with pytest.raises(FMICallException):
        call()
    logged = " ".join(slave.messages[before:])
    for p in pattern:
        assert re.search(p, logged), f"{p!r} not in log {logged!r}"


def test_out_of_order_calls_are_errors(pair) -> None:
    a, c = pair()
    expect_fmi_error(a, lambda: a.fmu.doStep(0.0, 1e-3), "fmi2DoStep must not be called")
    expect_fmi_error(c, lambda: c.fmu.exitInitializationMode(),
                     "fmi2ExitInitializationMode must not be called in state 'instantiated'")
    expect_fmi_error(a, lambda: a.fmu.getReal([12345]), "must not be called")
    initialize_pair(a, c)
    expect_fmi_error(a, lambda: a.fmu.getReal([12345]), "no Real variable with value reference")
    expect_fmi_error(c, lambda: c.set(mass=2.0), "fixed parameter mass cannot be set")
    expect_fmi_error(c, lambda: c.fmu.doStep(1.0, 1e-3), "differs from the FMU time")
    # the refused calls left the instances usable
    run_pair(a, c, 0.0, 10, 1e-3)


def test_non_finite_input_is_an_error(pair) -> None:
    a, c = pair()
    initialize_pair(a, c)
    expect_fmi_error(a, lambda: a.set(stiffness_rate=math.inf), r"stiffness_rate = inf at t = 0")
    # the controller accepts any input (tests/test_controller_inputs.py) and discards the step
    c.set(velocity=math.nan)
    c.fmu.doStep(0.0, 1e-3)       # before the first step: the start values, with a warning
    c.set(velocity=math.nan)
    expect_fmi_error(c, lambda: c.fmu.doStep(1e-3, 1e-3), r"velocity = nan is not finite")
    # the plant is now in the error state: only get/reset/free/state calls
    expect_fmi_error(a, lambda: a.fmu.doStep(0.0, 1e-3), "state 'error'")
    a.fmu.reset()


def test_stiffness_reaching_zero_is_an_error(pair) -> None:
    a, c = pair()
    a.initialize(stiffness_start=0.5)
    a.set(stiffness_rate=-10.0)
    for k in range(49):
        a.fmu.doStep(k * 1e-3, 1e-3)
    expect_fmi_error(a, lambda: a.fmu.doStep(0.049, 1e-2),
                     r"stiffness x4 = -?[\d.e+-]+ .*at t = 0\.05")
    # the outputs show the offending state (x4 = 0.01 - 10 t <= 0 at the sub-step end)
    assert a.get("stiffness")[0] <= 0.0
    c.initialize()
    c.fmu.doStep(0.0, 1e-3)
    c.set(stiffness=0.0)          # accepted; the step is discarded naming value and time
    expect_fmi_error(c, lambda: c.fmu.doStep(1e-3, 1e-3), r"stiffness x4 = 0 <= 0.*")


@pytest.mark.parametrize("which, values, pattern", [
    (1, dict(equilibrium_start=-2.0, position_start=-2.0),
     r"equilibrium_start = position_start = -2"),
    (1, dict(W12=2.5), r"W = \[\[1, 2.5\], \[2.5, 4\]\] must be positive definite"),
    (1, dict(W11=0.0), r"must be positive definite"),
    (1, dict(mass=-1.0), r"mass = -1 must be > 0"),
    (0, dict(stiffness_start=-1.0), r"stiffness_start = -1 at t = 0 must be > 0"),
    (0, dict(mass=0.0), r"mass = 0 must be > 0"),
    (0, dict(max_step=0.0), r"max_step = 0 must be > 0"),
])
def test_initialisation_errors(pair, which: int, values: dict, pattern: str) -> None:
    """Bad parameters of the controller (1) or the actuator (0) fail exitInitializationMode."""
    slave = pair()[which]
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    slave.set(**values)
    expect_fmi_error(slave, slave.fmu.exitInitializationMode, pattern)


def test_fixed_stiffness_case(pair) -> None:
    """fixed_stiffness = true: u2 = 0 and u1 = -m L_f h / x4 (the paper's comparison)."""
    _, c = pair()
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.enterInitializationMode()
    c.fmu.setBoolean([c.vr["fixed_stiffness"]], [True])
    c.set(position=-1.5, velocity=0.7, equilibrium=0.2, stiffness=3.0)
    c.fmu.exitInitializationMode()
    u1, u2 = c.get("equilibrium_rate", "stiffness_rate")
    from vsa_embody.model import equations as eq

    assert (u1, u2) == pytest.approx(eq.fixed_stiffness_control(
        1.0, DUFFING.motion.coefficients, 0.0, -1.5, 0.7, 0.2, 3.0), rel=1e-15)
    assert u2 == 0.0
    assert c.fmu.getBoolean([c.vr["fixed_stiffness"]]) == [True]
