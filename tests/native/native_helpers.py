"""Helpers of the native FMU tests: drive FMUs through fmpy and compile C with cc.

Not a co-simulation master for users (that is :mod:`vsa_embody.cosim`): just
the fixed-step zero-order-hold loop the tests need, written out plainly.
"""

from __future__ import annotations

import ctypes
import re
import subprocess
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from fmpy import read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    defaultCallbacks,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

from vsa_embody import Motion, Problem
from vsa_embody.simulate.sampled import sampled_closed_loop

#: The paper's Duffing case (m = 1, phi = 3 + 2 x1 - x1^3, x1° = -2, x2° = 0, W = diag(1, 4)).
DUFFING = Problem(Motion.duffing(1.0, -2.0, 3.0))
#: An equilibrium start near the paper's optimum.
X3_0 = -0.1167
STATES = ("position", "velocity", "equilibrium", "stiffness")
RATES = ("equilibrium_rate", "stiffness_rate")
COSTS = ("cost", "cost_equilibrium", "cost_stiffness", "cost_control")


class Slave:
    """One FMU instance through fmpy, with value references by name and its log."""

    def __init__(self, fmu: Path, unzipdir: Path, name: str) -> None:
        md = read_model_description(fmu)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages: list[str] = []
        # keep the ctypes callback alive as long as the instance
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self.callbacks.freeMemory = defaultCallbacks.freeMemory
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipdir),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self.callbacks)

    def _log(self, _env, _name, _status, category, message) -> None:
        self.messages.append(f"{category.decode()}: {message.decode()}")

    def get(self, *names: str) -> list[float]:
        return list(self.fmu.getReal([self.vr[n] for n in names]))

    def set(self, **values: float) -> None:
        self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def initialize(self, **values: float) -> None:
        """setupExperiment(0), enter init, set the values, exit init."""
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        if values:
            self.set(**values)
        self.fmu.exitInitializationMode()

    def free(self) -> None:
        self.fmu.freeInstance()


def initialize_pair(actuator: Slave, controller: Slave, x3_0: float = X3_0) -> float:
    """Initialise both FMUs for the Duffing case from x3°; returns x4° (manifold)."""
    x4_0 = DUFFING.stiffness_on_manifold(x3_0)
    actuator.initialize(equilibrium_start=x3_0, stiffness_start=x4_0)
    controller.initialize(equilibrium_start=x3_0, stiffness_start=x4_0,
                          position=DUFFING.x1_0, velocity=DUFFING.x2_0,
                          equilibrium=x3_0, stiffness=x4_0)
    return x4_0


def run_pair(actuator: Slave, controller: Slave, t0: float, n: int,
             step: float) -> list[list[float]]:
    """n zero-order-hold steps from t0: x(t) -> controller -> u(t) -> actuator, step both.

    Returns, per step, the plant state and u after the step and the costs.
    """
    rows = []
    for k in range(n):
        t = t0 + k * step
        controller.set(**dict(zip(STATES, actuator.get(*STATES), strict=True)))
        actuator.set(**dict(zip(RATES, controller.get(*RATES), strict=True)))
        actuator.fmu.doStep(t, step)
        controller.fmu.doStep(t, step)
        rows.append(actuator.get(*STATES) + controller.get(*RATES, *COSTS))
    return rows


def python_zoh(x3_0: float, stop_time: float, step: float,
               max_step: float = 1e-3) -> tuple[float, float, float]:
    """The scheme of INTERFACE.md in plain Python (:mod:`vsa_embody.simulate.sampled`).

    RK4 sub-steps with a hold-compensated u held, each step's cost exact along it; returns
    (I_eq, I_k, I_u).  An independent twin of the native FMUs' arithmetic.  The C host
    announces no step to the controller (``hold_start`` stays 0), so neither does this.
    """
    res = sampled_closed_loop(DUFFING, x3_0, step=step, stop_time=stop_time, max_step=max_step,
                              hold_start=0.0)
    return res.cost_terms


def cc(args: Sequence[str], cwd: Path | None = None) -> None:
    """Run the system C compiler, failing the test with its output."""
    proc = subprocess.run(["cc", *args], capture_output=True, text=True, cwd=cwd)
    assert proc.returncode == 0, f"cc {' '.join(args)} failed:\n{proc.stdout}{proc.stderr}"


def parse_host_output(text: str) -> dict[str, float]:
    """The 'name = value' lines the C host prints."""
    return {m[1]: float(m[2]) for m in re.finditer(r"^(\w+) = (\S+)$", text, re.M)}


# --- the C equation twins through ctypes ---------------------------------------------

D = ctypes.c_double
P = ctypes.POINTER(ctypes.c_double)


def load_c_twin(source: str, out_dir: Path, signatures: dict) -> ctypes.CDLL:
    """Compile ``fmu_src/native/<source>`` alone into a shared library with its functions
    visible (-DVSA_API=), load it and declare ``signatures`` {name: (restype, argtypes)}."""
    from vsa_embody.fmubuild.native import source_dir

    src = source_dir()
    lib_path = out_dir / f"lib{Path(source).stem}.so"
    cc(["-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-shared", "-fPIC",
        "-DVSA_API=", f"-I{src}", str(src / source), "-o", str(lib_path), "-lm"])
    lib = ctypes.CDLL(str(lib_path))
    for name, (restype, argtypes) in signatures.items():
        fn = getattr(lib, name)
        fn.restype, fn.argtypes = restype, argtypes
    return lib


def arr(values) -> ctypes.Array:
    """A C double array holding ``values``."""
    values = list(values)
    return (D * len(values))(*values)


def out(n: int) -> ctypes.Array:
    """A C double array of ``n`` zeros for a function to write into."""
    return (D * n)()


def agree(c_value, py_value, rtol: float) -> bool:
    """C and Python results equal to ``rtol`` relative (exactly where Python gives 0)."""
    c_value, py_value = np.asarray(c_value, float), np.asarray(py_value, float)
    return bool(np.all(np.abs(c_value - py_value) <= rtol * np.abs(py_value)))
