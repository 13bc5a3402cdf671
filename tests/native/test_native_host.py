"""The native FMUs in a C host with no Python in the process (tests/native/host.c).

The host runs the paper's Duffing closed loop at a fixed communication step
with u held over each step.  Its J differs from the scipy reference by the
co-simulation error.  With the controller's default hold compensation
(``equations.held_control``) that error is second order in the step (the cost of
each step is integrated exactly along the held control); with the plain law
held (hold_compensation = false) it is first order and reaches +1.47 % at
1e-3 s over 100 s, because the nonlinear orbit accumulates a phase error.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from native_helpers import DUFFING, X3_0, cc, parse_host_output, python_zoh

from vsa_embody.contract import model_names
from vsa_embody.fmubuild.native import SANITIZER_FLAGS, compile_binary, fmi_headers_dir
from vsa_embody.simulate.reference import simulate

#: Every test here runs the C host as a child process.
pytestmark = pytest.mark.subprocess
#: The co-simulation blocks (the models built as both kinds).
MODELS = model_names("python")

HOST_SOURCE = Path(__file__).with_name("host.c")
SANITIZER_REPORT = re.compile(r"AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|"
                              r"runtime error")


def run_host(host: Path, dirs: dict[str, Path], *args: str, bad_sequence: bool = False,
             env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """host [--bad-sequence] ACTUATOR_DIR CONTROLLER_DIR args..."""
    cmd = [str(host), *(["--bad-sequence"] if bad_sequence else []),
           str(dirs["VsaActuator"]), str(dirs["EmbodimentController"]), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)


@pytest.fixture(scope="module")
def reference_J() -> float:
    return simulate(DUFFING, X3_0).J


def test_host_closed_loop_matches_reference(host: Path, unzipped: dict[str, Path],
                                            reference_J: float) -> None:
    proc = run_host(host, unzipped, str(X3_0), "100", "1e-3")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    out = parse_host_output(proc.stdout)
    assert out["steps"] == 100000
    assert out["x4_0"] == pytest.approx(DUFFING.stiffness_on_manifold(X3_0), rel=1e-15)
    # reported preset: J = I_eq + I_k (no control term)
    assert out["J"] == pytest.approx(out["I_eq"] + out["I_k"], rel=1e-15)
    rel = (out["J"] - reference_J) / reference_J
    print(f"native host J = {out['J']:.10g}, reference J = {reference_J:.10g}, "
          f"relative difference {rel:+.3%}")
    assert abs(rel) < 0.01


def test_host_converges_to_reference(host: Path, unzipped: dict[str, Path],
                                     reference_J: float) -> None:
    """At a 10x smaller step the error drops further."""
    proc = run_host(host, unzipped, str(X3_0), "100", "1e-4")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    rel = (parse_host_output(proc.stdout)["J"] - reference_J) / reference_J
    print(f"step 1e-4: relative difference {rel:+.3%}")
    assert abs(rel) < 0.001


def test_host_matches_python_twin_of_the_scheme(host: Path, unzipped: dict[str, Path]) -> None:
    """Same scheme in plain Python on equations.py: the C arithmetic is the same."""
    proc = run_host(host, unzipped, str(X3_0), "20", "1e-3")
    out = parse_host_output(proc.stdout)
    i_eq, i_k, i_u = python_zoh(X3_0, 20.0, 1e-3)
    assert out["I_eq"] == pytest.approx(i_eq, rel=1e-12)
    assert out["I_k"] == pytest.approx(i_k, rel=1e-12)
    assert out["I_u"] == pytest.approx(i_u, rel=1e-12)


def test_host_bad_call_sequence_is_refused(host: Path, unzipped: dict[str, Path]) -> None:
    proc = run_host(host, unzipped, bad_sequence=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "NOT REFUSED" not in proc.stdout
    m = re.search(r"bad-sequence: (\d+) of (\d+) calls refused", proc.stdout)
    assert m and m[1] == m[2] and int(m[2]) >= 15
    # every refusal came with a message from the FMU's logger, naming the problem
    assert "must not be called in state 'instantiated'" in proc.stdout
    assert re.search(r"stiffness x4 = -?[\d.e+-]+ .* at t = [\d.e+-]+", proc.stdout)
    assert "stiffness_rate = nan at t = 0" in proc.stdout
    assert proc.stderr == ""


@pytest.fixture(scope="module")
def sanitized(unzipped: dict[str, Path], tmp_path_factory: pytest.TempPathFactory):
    """Host and both FMU binaries rebuilt from the FMU sources with ASan + UBSan."""
    root = tmp_path_factory.mktemp("sanitized")
    dirs = {}
    for model in MODELS:
        dirs[model] = root / model
        shutil.copytree(unzipped[model], dirs[model])
        binary = next((dirs[model] / "binaries").rglob(f"{model}.so"))
        binary.unlink()
        compile_binary(dirs[model] / "sources", model, binary, flags=SANITIZER_FLAGS)
    exe = root / "host"
    cc([*SANITIZER_FLAGS, f"-I{fmi_headers_dir()}", str(HOST_SOURCE), "-o", str(exe),
        "-ldl", "-lm"])
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:exitcode=23",
               UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1")
    return exe, dirs, env


@pytest.mark.parametrize("mode", ["closed-loop", "bad-sequence"])
def test_sanitizers_report_nothing(sanitized, mode: str) -> None:
    exe, dirs, env = sanitized
    bad = mode == "bad-sequence"
    args = () if bad else (str(X3_0), "100", "1e-3")
    proc = run_host(exe, dirs, *args, bad_sequence=bad, env=env)
    assert not SANITIZER_REPORT.search(proc.stderr), proc.stderr[-4000:]
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    assert proc.stderr == ""
