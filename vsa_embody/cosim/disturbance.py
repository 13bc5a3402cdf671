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


def communication_points(horizon: float, step: float, n_out: int,
                         switches=()) -> tuple[np.ndarray, np.ndarray]:
    """(times, recorded): the communication points of a disturbed FMU run and which of
    them are output points.

    The output points are the reference's, ``linspace(0, T, n_out)``; the multiples of
    ``step`` below T and the force's ``switches`` inside (0, T) are added so that no step
    is longer than ``step`` and each switch starts a step.  An added time within 1e-9 of
    an output point (or of another added time) is that point, so both runs share one grid
    at any horizon.
    """
    out = np.linspace(0.0, horizon, n_out)
    tol = 1e-9 * max(1.0, horizon)
    inner = [float(t) for t in switches if tol < t < horizon - tol]
    candidates = np.sort(np.concatenate([np.arange(math.ceil(horizon / step)) * step,
                                         np.asarray(inner, float)]))
    if candidates.size:
        keep = np.concatenate([[True], np.diff(candidates) > tol])
        candidates = candidates[keep]
    at = np.searchsorted(out, candidates)
    nearest = np.minimum(np.abs(out[np.clip(at, 0, n_out - 1)] - candidates),
                         np.abs(out[np.clip(at - 1, 0, n_out - 1)] - candidates))
    extra = candidates[nearest > tol]
    times = np.concatenate([out, extra])
    order = np.argsort(times, kind="stable")
    recorded = np.concatenate([np.ones(n_out, bool), np.zeros(extra.size, bool)])
    return times[order], recorded[order]


def fmu_disturbed(problem: Problem, x3_0: float, disturbance: Disturbance, fmu: str | Path, *,
                  step: float | None = None, n_out: int | None = None,
                  restore: tuple[float, float] = (0.0, 0.0)) -> DisturbedRun:
    """The EmbodiedActuator FMU stepped by fmpy with F_d set at the start of each step.

    ``step`` is the longest communication step; F_d's switching times are communication
    points too (:func:`communication_points`), so the FMU sees each switch when it
    happens.  The run records the reference's output grid, ``n_out`` points from 0 to T,
    whatever the horizon.  None: the registry's default (``disturbance.step``, ``n_out``).
    ``restore`` = (``restore_gain``, ``restore_energy``): the restore strategy's κ and E_d
    (``strategies.fmu_law``; (0, 0): the law of phi itself).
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
        problem, (problem.x1_0, problem.x2_0, x3_0, math.nan), restore=restore).items()
        if k in wanted}
    most = get("limits.max_cosim_steps")
    if problem.horizon / step > most:
        raise ProblemError(f"a disturbed run over T = {problem.horizon:g} s in steps of "
                           f"{step:g} s takes more than {most} communication steps")
    points, recorded = communication_points(problem.horizon, step, int(n_out),
                                            disturbance.breakpoints(problem.horizon))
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
        for i, t in enumerate(points):
            if recorded[i]:
                rows.append([t, float(disturbance.force(t)),
                             *slave.getReal([vr[k] for k in out])])
            if i == len(points) - 1:
                break
            slave.setReal([vr["disturbance_force"]], [float(disturbance.force(t))])
            slave.doStep(currentCommunicationPoint=t, communicationStepSize=points[i + 1] - t)
        slave.terminate()
    finally:
        slave.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    a = np.array(rows).T
    return disturbed_run(problem, a[0], a[2:6], a[6:8], a[1], float(a[8][-1]),
                         "EmbodiedActuator FMU")
