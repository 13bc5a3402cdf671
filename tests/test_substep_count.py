"""The plants' RK4 sub-step count under hostile max_step / h, in C and Python.

A NaN, negative, zero or tiny max_step (a deserialised state, a careless master) would
make ``(long)(h / max_step)`` undefined in C and the Python loop endless: both twins
refuse it with elapsed = -1 and the state untouched, and a native FMU refuses such a
step, also when the max_step comes from a restored state.
"""

from __future__ import annotations

import ctypes
import math
import shlex
import subprocess

import pytest

from vsa_embody.fmubuild.native import source_dir
from vsa_embody.model import equations as eq

BAD = [(1e-3, math.nan), (1e-3, -1e-3), (1e-3, 0.0), (1.0, 1e-300), (1e12, 1e-3),
       (math.nan, 1e-3), (-1e-3, 1e-3)]


@pytest.fixture(scope="module")
def twin(tmp_path_factory, c_compiler) -> ctypes.CDLL:
    """vsa_equations.c built as a shared library (UBSan's float-cast-overflow trapping)."""
    out = tmp_path_factory.mktemp("twin") / "libeq.so"
    src = source_dir()
    subprocess.run([*shlex.split(c_compiler), "-std=c99", "-O1", "-shared", "-fPIC",
                    "-DVSA_API=", f"-I{src}", "-fsanitize=float-cast-overflow",
                    "-fno-sanitize-recover=all",
                    str(src / "vsa_equations.c"), "-o", str(out), "-lm"], check=True)
    lib = ctypes.CDLL(str(out))
    lib.vsa_actuator_step.restype = ctypes.c_double
    lib.vsa_actuator_step.argtypes = [ctypes.c_double] * 5 + [ctypes.POINTER(ctypes.c_double)]
    return lib


@pytest.mark.parametrize(("h", "max_step"), BAD)
def test_bad_sub_steps_refused_in_c(twin, h, max_step):
    x = (ctypes.c_double * 4)(-2.0, 0.0, -0.1, 5.0)
    assert twin.vsa_actuator_step(1.0, 0.1, 0.1, h, max_step, x) == -1.0
    assert list(x) == [-2.0, 0.0, -0.1, 5.0]


@pytest.mark.parametrize(("h", "max_step"), BAD)
def test_bad_sub_steps_refused_in_python(h, max_step):
    assert eq.actuator_step(1.0, -2.0, 0.0, -0.1, 5.0, 0.1, 0.1, h, max_step) == (
        -2.0, 0.0, -0.1, 5.0, -1.0)


def test_good_step_still_agrees(twin):
    x = (ctypes.c_double * 4)(-2.0, 0.0, -0.1, 5.0)
    elapsed = twin.vsa_actuator_step(1.0, 0.1, 0.1, 1e-2, 1e-3, x)
    py = eq.actuator_step(1.0, -2.0, 0.0, -0.1, 5.0, 0.1, 0.1, 1e-2, 1e-3)
    assert elapsed == py[4] == 1e-2
    assert list(x) == pytest.approx(py[:4], rel=1e-14)


def test_sanitizer_flags_include_float_cast_overflow():
    """The sanitizer build (test_fmu_bad_calls) traps a float-to-integer overflow, as in
    a sub-step count of a huge h / max_step."""
    from vsa_embody.fmubuild.native import SANITIZER_FLAGS
    assert any("float-cast-overflow" in f for f in SANITIZER_FLAGS)


@pytest.mark.parametrize("model", ["VsaActuator", "PhysicalActuator", "EmbodiedActuator"])
def test_restored_hostile_max_step_is_refused(models, model):
    """A stepping state whose max_step bytes are NaN, <= 0 (-0.0 included), tiny or inf:
    fmi2SetFMUstate refuses it (not finite), or the next doStep does (vsa_substep_count),
    never a negative max_step taken as zero sub-steps with fmi2OK."""
    import struct

    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave

    path = str(models / "native" / f"{model}.fmu")
    md = read_model_description(path)
    unzip = extract(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    mark = struct.pack("<d", 1.2345678901234e-4)
    for bad in (math.nan, -1e-3, -0.0, 0.0, 1e-300, math.inf):
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=model,
                        instanceName="restored")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([vr["max_step"]], [struct.unpack("<d", mark)[0]])
        fmu.exitInitializationMode()
        own = fmu.getFMUstate()
        raw = bytes(fmu.serializeFMUstate(own))
        fmu.freeFMUstate(own)
        assert raw.count(mark) == 1
        state = fmu.deSerializeFMUstate(raw.replace(mark, struct.pack("<d", bad)))
        try:
            fmu.setFMUstate(state)
        except FMICallException:
            assert not math.isfinite(bad)  # refused as corrupt: the instance keeps its own
            fmu.freeFMUstate(state)
            fmu.freeInstance()
            continue
        fmu.freeFMUstate(state)
        with pytest.raises(FMICallException):
            fmu.doStep(0.0, 1e-2)
        fmu.freeInstance()
