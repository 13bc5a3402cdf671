"""Both kinds of every FMU under the same hostile and random FMI call sequences.

Each kind runs tests/fmu_bad_call_battery.py (a fixed battery) and tests/fmu_random_calls.py
(hypothesis-drawn sequences) in a child process, so a host crash shows as a failed test
instead of killing the suite; each battery runs once per session.  Invariants:
the host survives, nothing is fmi2Fatal, a hostile sequence is refused (extreme but finite
parameters, and the controller's huge step, may be taken if every Real stays finite), and
the native and the pythonfmu FMU answer every sequence alike.
"""

from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent
#: Examples per random-sequence run (VSA_FUZZ_EXAMPLES raises it for a longer local run).
EXAMPLES = int(os.environ.get("VSA_FUZZ_EXAMPLES", "60"))


@functools.cache
def _run_battery(fmu: Path) -> tuple[tuple[str, str], ...]:
    proc = subprocess.run([sys.executable, str(HERE / "fmu_bad_call_battery.py"), str(fmu)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return tuple(json.loads(proc.stdout.strip().splitlines()[-1]).items())


def _battery(models, kind: str, model: str) -> dict[str, str]:
    """{sequence: outcome} of the battery on one FMU (a fresh dict: callers pop from it)."""
    return dict(_run_battery(models / kind / f"{model}.fmu"))


@pytest.mark.subprocess
@pytest.mark.parametrize("kind", ["native", "python"])
@pytest.mark.parametrize("model", ["VsaActuator", "PhysicalActuator"])
def test_hostile_sequences_are_refused_by_both_kinds(models, kind, model):
    outcome = _battery(models, kind, model)
    _check_extreme(outcome)
    assert outcome and all(v == "refused" for v in outcome.values()), outcome


def _check_extreme(outcome: dict[str, str]) -> None:
    """Extreme but finite parameters may be taken, if every Real stays finite; pop them."""
    extreme = {k: outcome.pop(k) for k in list(outcome) if k.startswith("extreme")}
    assert len(extreme) == 3 and set(extreme.values()) <= {"accepted", "refused"}, extreme


@pytest.mark.subprocess
@pytest.mark.parametrize("kind", ["native", "python"])
def test_hostile_sequences_are_refused_by_both_controllers(models, kind):
    """The same battery on EmbodimentController, with its rule on lambda and the weights."""
    outcome = _battery(models, kind, "EmbodimentController")
    _check_extreme(outcome)
    rule = {k: outcome.pop(k) for k in list(outcome) if k.startswith(("lambda", "weight_"))}
    # one RK4 prediction and a closed-form step cost, no sub-step loop: a huge step may be
    # taken as long as every output stays finite
    assert outcome.pop("huge step") in ("accepted", "refused")
    assert outcome and all(v == "refused" for v in outcome.values()), outcome
    assert len(rule) == 5, rule
    assert all(v == "refused" for v in rule.values()), rule


@pytest.mark.subprocess
@pytest.mark.parametrize("model", ["VsaActuator", "PhysicalActuator", "EmbodimentController"])
def test_both_kinds_answer_the_battery_alike(models, model):
    """Sequence by sequence, the native and the pythonfmu FMU give the same outcome."""
    native, python = _battery(models, "native", model), _battery(models, "python", model)
    assert native.keys() == python.keys()
    differ = {k: (native[k], python[k]) for k in native if native[k] != python[k]}
    assert not differ, differ


@pytest.mark.subprocess
def test_sigint_during_a_pythonfmu_optimisation_exits_130(models):
    """SIGINT while pythonfmu FMUs step: rc 130 and one line, no crash, no wrong cause."""
    import signal
    proc = subprocess.Popen([sys.executable, "-m", "vsa_embody", "optimize", "-v", "--engine",
                             "fmu", "--fmus", "python", "--models-dir", str(models),
                             "--horizon", "5"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    first = proc.stderr.readline()  # the first simulation is done: the FMUs are stepping
    assert "simulation 1" in first, first
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, (proc.returncode, err)
    assert err.strip() == "vsa-embody: interrupted", err


@pytest.mark.parametrize("kind", ["native", "python"])
@pytest.mark.parametrize("case", [{"position": 1e308}, {"mass": 5e-324}])
def test_controller_never_steps_ok_into_non_finite_outputs(models, kind, case):
    """Finite but extreme inputs or parameters: the step is refused, not fmi2OK with NaN."""
    import math

    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave
    path = models / kind / "EmbodimentController.fmu"
    md = read_model_description(path)
    var = {v.name: v for v in md.modelVariables}
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), instanceName="c",
                    modelIdentifier=md.coSimulation.modelIdentifier)
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        for when in ("parameter", "input"):
            if when == "input":
                fmu.exitInitializationMode()
            for name, value in case.items():
                if var[name].causality == when:
                    fmu.setReal([var[name].valueReference], [value])
        try:
            fmu.doStep(0.0, 1e-3)
        except FMICallException as exc:
            assert exc.status in (2, 3)  # fmi2Discard (pythonfmu) or fmi2Error (native)
        else:
            values = fmu.getReal(outputs)
            assert all(math.isfinite(v) for v in values), values
    finally:
        fmu.freeInstance()


@pytest.mark.subprocess
@pytest.mark.parametrize("kind", ["native", "python"])
@pytest.mark.parametrize("model", ["VsaActuator", "EmbodimentController", "PhysicalActuator"])
def test_random_call_sequences(models, kind, model):
    """Random sequences: never fmi2Fatal, every output finite after an fmi2OK doStep."""
    proc = subprocess.run([sys.executable, str(HERE / "fmu_random_calls.py"),
                           str(models / kind / f"{model}.fmu"), str(EXAMPLES)],
                          capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONHASHSEED": "0"})
    assert proc.returncode == 0 and proc.stdout.strip().endswith("ok"), \
        proc.stdout[-1500:] + proc.stderr[-2500:]


@pytest.mark.subprocess
def test_physical_actuator_under_sanitizers(models, c_compiler, tmp_path):
    """PhysicalActuator rebuilt with ASan + UBSan (float-cast-overflow included) survives
    the hostile sequences and a short fuzz in a Python host, with no sanitizer report."""
    import re
    import shlex
    import zipfile

    from vsa_embody.fmubuild.native import SANITIZER_FLAGS, compile_binary
    asan = subprocess.run([*shlex.split(c_compiler), "-print-file-name=libasan.so"],
                          capture_output=True, text=True).stdout.strip()
    if not os.path.isabs(asan):
        pytest.skip("no libasan.so to preload")
    folder = tmp_path / "PhysicalActuator"
    with zipfile.ZipFile(models / "native" / "PhysicalActuator.fmu") as zf:
        zf.extractall(folder)
    binary = next((folder / "binaries").rglob("PhysicalActuator.so"))
    binary.unlink()
    compile_binary(folder / "sources", "PhysicalActuator", binary, flags=SANITIZER_FLAGS)
    fmu = tmp_path / "PhysicalActuator.fmu"
    with zipfile.ZipFile(fmu, "w") as zf:
        for path in folder.rglob("*"):
            zf.write(path, path.relative_to(folder))
    env = dict(os.environ, LD_PRELOAD=asan, ASAN_OPTIONS="detect_leaks=0:exitcode=23",
               UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1")
    report = re.compile(r"AddressSanitizer|UndefinedBehaviorSanitizer|runtime error")
    for script, extra in (("fmu_bad_call_battery.py", []), ("fmu_random_calls.py", ["30"])):
        proc = subprocess.run([sys.executable, str(HERE / script), str(fmu), *extra],
                              capture_output=True, text=True, timeout=300, env=env)
        assert not report.search(proc.stderr), proc.stderr[-4000:]
        assert proc.returncode == 0, proc.stdout[-1000:] + proc.stderr[-3000:]
