"""Random FMI call sequences on one FMU, in a child process of test_fmu_bad_calls.

    python fmu_random_calls.py FMU.fmu MAX_EXAMPLES

Hypothesis draws sequences of FMI calls with hostile arguments; the invariants are that
no call returns fmi2Fatal and that after a doStep answered fmi2OK every output is
finite.  Prints "ok" and exits 0, or prints the falsifying sequence and exits 1; a
crash of this host process is a failure too.
"""

from __future__ import annotations

import math
import sys

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

FATAL = 4

REALS = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                  st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e308, -1e308, 5e-324, 1e-3]))


def run(path: str, max_examples: int) -> None:
    md = read_model_description(path)
    unzip = extract(path)
    n = len(md.modelVariables)
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    reals = [v.valueReference for v in md.modelVariables if v.type == "Real"]
    calls = st.one_of(
        st.tuples(st.just("setup")),
        st.tuples(st.just("enter")),
        st.tuples(st.just("exit")),
        st.tuples(st.just("step"), st.sampled_from([1e-3, 0.0, -1.0, 1e300, math.nan, 0.1])),
        st.tuples(st.just("set"), st.one_of(st.sampled_from(reals), st.integers(0, 10 * n)),
                  REALS),
        st.tuples(st.just("get"), st.integers(0, 10 * n)),
        st.tuples(st.just("terminate")),
        st.tuples(st.just("reset")),
        st.tuples(st.just("state")),
        st.tuples(st.just("bytes"), st.binary(max_size=64)),
    )

    @settings(max_examples=max_examples, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(st.lists(calls, max_size=12))
    def sequence(seq):
        # a fresh FMU2Slave each time: fmpy's freeInstance also unloads the library
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fuzz")
        fmu.instantiate()
        t = 0.0
        try:
            for call in seq:
                try:
                    name = call[0]
                    if name == "setup":
                        fmu.setupExperiment(startTime=0.0)
                    elif name == "enter":
                        fmu.enterInitializationMode()
                    elif name == "exit":
                        fmu.exitInitializationMode()
                    elif name == "step":
                        fmu.doStep(t, call[1])
                        values = fmu.getReal(outputs)
                        bad = [v for v in values if not math.isfinite(v)]
                        assert not bad, f"non-finite output {bad} after fmi2OK doStep"
                        t += call[1]
                    elif name == "set":
                        fmu.setReal([call[1]], [call[2]])
                    elif name == "get":
                        fmu.getReal([call[1]])
                    elif name == "terminate":
                        fmu.terminate()
                    elif name == "reset":
                        fmu.reset()
                        t = 0.0
                    elif name == "state":
                        state = fmu.getFMUstate()
                        try:
                            fmu.setFMUstate(state)
                        finally:  # pythonfmu: a state leaked until exit can crash there
                            fmu.freeFMUstate(state)
                    elif name == "bytes":
                        state = fmu.deSerializeFMUstate(call[1])
                        try:
                            fmu.setFMUstate(state)
                        finally:
                            fmu.freeFMUstate(state)
                except FMICallException as exc:
                    assert exc.status < FATAL, f"{call} returned fmi2Fatal"
        finally:
            fmu.freeInstance()

    sequence()


if __name__ == "__main__":
    run(sys.argv[1], int(sys.argv[2]))
    print("ok")
