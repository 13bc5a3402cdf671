"""Hostile FMI call sequences on one FMU, run in a child process by test_fmu_bad_calls.

    python fmu_bad_call_battery.py FMU.fmu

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
#: Finite values that overflow or underflow the equations when every parameter takes one.
EXTREME = (1e308, -1e308, 5e-324)
#: The controller's rule, the same for both kinds: lambda and the weights finite, >= 0.
RULE_CASES = (("lambda", -1.0), ("lambda", math.inf), ("weight_equilibrium", -1.0),
              ("weight_stiffness", math.nan), ("weight_control", -1e-300))


def main(path: str) -> dict[str, str]:
    md = read_model_description(path)
    unzip = extract(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    # the co-simulation Reals both kinds share: not the native build's Model Exchange
    # derivatives der(<state>), which a degenerate state discards
    reals = [v.valueReference for v in md.modelVariables
             if v.type == "Real" and v.derivative is None]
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
            except FMICallException as exc:
                out[name] = "FATAL" if exc.status >= FATAL else "refused"
                return
            try:  # accepted: every Real must then be finite
                values = fmu.getReal(reals)
                finite = all(math.isfinite(v) for v in values)
                out[name] = "accepted" if finite else "non-finite after fmi2OK"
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
    fixed = vr.get("max_step", vr["mass"])  # a fixed parameter every model has
    attempt("fixed parameter after initialisation",
            lambda f: (ready(f), f.setReal([fixed], [0.5])))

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

    def set_in_initialisation(name, value):
        def hostile(f):
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
            f.setReal([vr[name]], [value])
            f.exitInitializationMode()
        return hostile
    if "max_step" in vr:  # the plants
        attempt("max_step 1e-300", set_in_initialisation("max_step", 1e-300))
    for name, value in RULE_CASES:  # the controller: lambda and weights finite and >= 0
        if name in vr:
            attempt(f"{name} = {value}", set_in_initialisation(name, value))

    parameters = [v.valueReference for v in md.modelVariables
                  if v.causality == "parameter" and v.type == "Real"]
    for value in EXTREME:  # every Real parameter at once: refused, or finite outputs
        def extreme(f, value=value):
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
            f.setReal(parameters, [value] * len(parameters))
            f.exitInitializationMode()
        attempt(f"extreme parameters {value:g}", extreme)

    def huge_step(f):
        ready(f)
        f.doStep(0.0, 1e300)
    attempt("huge step", huge_step, step=False)
    return out


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1])))
