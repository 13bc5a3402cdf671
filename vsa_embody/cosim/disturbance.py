"""The EmbodiedActuator FMU under an external force on the load, stepped by fmpy.

The FMU half of ``vsa-embody simulate --disturbance``: the disturbance, the run's
columns and the reference integration are
:mod:`vsa_embody.simulate.disturbance`'s; here the native ``EmbodiedActuator`` FMU (the
law inside its RK4 integrator) takes F_d at the start of every communication step.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np

from ..contract import contract
from ..errors import ProblemError
from ..model.problem import Problem, check_finite
from ..settings import get
from ..simulate.disturbance import Disturbance, DisturbedRun, disturbed_run
from .wiring import controller_start_values


def fmu_disturbed(problem: Problem, x3_0: float, disturbance: Disturbance, fmu: str | Path, *,
                  step: float | None = None, n_out: int | None = None) -> DisturbedRun:
    """The EmbodiedActuator FMU stepped by fmpy with F_d set at the start of each step.

    ``step`` is the communication step; F_d's switching times should be multiples of it
    (else the FMU sees the switch up to one step late).  None: the registry's default
    (``disturbance.step``, ``n_out``).
    """
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    step = check_finite("step", get("disturbance.step", step), positive=True)
    n_out = get("n_out", n_out)
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    if problem.fixed_stiffness:
        raise ProblemError("the EmbodiedActuator FMU runs the nominal law, not fixed_stiffness")
    # the law's parameters and the starts as the master sets them on the controller;
    # stiffness_start stays 0 (x4 from the manifold, inside the FMU) and max_step at its start
    wanted = set(contract("EmbodiedActuator").names("parameter")) - {"stiffness_start",
                                                                     "max_step"}
    params = {k: v for k, v in controller_start_values(
        problem, (problem.x1_0, problem.x2_0, x3_0, math.nan)).items() if k in wanted}
    n = int(round(problem.horizon / step))
    every = max(1, n // (int(n_out) - 1))
    out = ("position", "velocity", "equilibrium", "stiffness", "equilibrium_rate",
           "stiffness_rate", "cost")
    unzipped = extract(str(fmu))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="disturbed")
    rows, t = [], 0.0
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setReal([vr[k] for k in params], list(params.values()))
        slave.setReal([vr["stabilisation"]], [problem.stabilisation])
        slave.exitInitializationMode()
        for i in range(n + 1):
            t = i * step
            if i % every == 0 or i == n:
                rows.append([t, float(disturbance.force(t)),
                             *slave.getReal([vr[k] for k in out])])
            if i == n:
                break
            slave.setReal([vr["disturbance_force"]], [float(disturbance.force(t))])
            slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        slave.terminate()
    finally:
        slave.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    a = np.array(rows).T
    return disturbed_run(problem, a[0], a[2:6], a[6:8], a[1], float(a[8][-1]),
                         "EmbodiedActuator FMU")
