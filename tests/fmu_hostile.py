"""Hostile FMI call sequences on one FMU, run in a child process by test_hardening_fmus.

    python fmu_hostile.py FMU.fmu

Prints one JSON object {sequence: outcome}; outcome is "refused" when the hostile call
or the doStep after it failed with an FMI status (never fmi2Fatal), else "accepted".
The process must exit 0: a crash of the host is a failure of the FMU.
"""

from __future__ import annotations

import json
import math
import sys

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

FATAL = 4  # fmi2Fatal (fmi2OK 0, Warning 1, Discard 2, Error 3)


def main(path: str) -> dict[str, str]:
    md = read_model_description(path)
    unzip = extract(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    n_vars = len(md.modelVariables)
    out: dict[str, str] = {}

    def new():
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
        fmu.instantiate()
        return fmu

    def ready(fmu):
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()

    def attempt(name, hostile, step=True):
        fmu = new()
        try:
            try:
                hostile(fmu)
                if step:
                    fmu.doStep(0.0, 1e-3)
                    values = fmu.getReal(list(range(n_vars)))
                    if not all(math.isfinite(v) for v in values):
                        out[name] = "non-finite after fmi2OK"
                        return
                out[name] = "accepted"
            except FMICallException as exc:
                out[name] = "FATAL" if exc.status >= FATAL else "refused"
        finally:
            try:
                fmu.freeInstance()
            except FMICallException:
                pass

    attempt("step before initialisation", lambda f: None)
    attempt("invalid value reference", lambda f: (ready(f), f.setReal([10_000], [1.0])))
    attempt("get invalid value reference", lambda f: (ready(f), f.getReal([10_000])))
    attempt("fixed parameter after initialisation",
            lambda f: (ready(f), f.setReal([vr["max_step"]], [0.5])))

    def after_terminate(f):
        ready(f)
        f.doStep(0.0, 1e-3)
        f.terminate()
    attempt("step after terminate", after_terminate)

    def corrupt_state(f):
        ready(f)
        own = f.getFMUstate()
        size = len(f.serializeFMUstate(own))
        f.freeFMUstate(own)
        state = f.deSerializeFMUstate(bytes(b ^ 0x5A for b in b"\x00" * size))
        try:
            f.setFMUstate(state)
        finally:
            f.freeFMUstate(state)
    attempt("corrupt serialised state", corrupt_state)

    def tiny_max_step(f):
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.setReal([vr["max_step"]], [1e-300])
        f.exitInitializationMode()
    attempt("max_step 1e-300", tiny_max_step)

    def huge_step(f):
        ready(f)
        f.doStep(0.0, 1e300)
    attempt("huge step", huge_step, step=False)
    return out


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1])))
