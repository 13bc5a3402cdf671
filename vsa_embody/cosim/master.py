"""Co-simulation master: the actuator FMU and the controller FMU in a fixed-step loop.

At every communication point t_k = k h the master reads the plant's state x(t_k), hands it
to the controller, reads u(t_k) (direct feedthrough), hands it to the plant, and steps both
over [t_k, t_k+1] with u held (zero-order hold).  The controller integrates J inside the FMU
(each step's cost exactly along u held, second order in h), so J is read from its ``cost``
output at the horizon.

The plant can be any FMI 2.0 co-simulation FMU with the actuator's variables; a plant whose
variables are named differently is connected by a map ``{plant variable: our name}``
(:mod:`.wiring`, which also holds the name lists and the start values from a problem).
Before the plant leaves initialisation mode it receives the controller's first output u(0)
as its inputs (so a plant with internal dynamics, such as ``PhysicalActuator``, can start
consistently with it); further plant outputs (motor work, say) are recorded on request
(``plant_outputs``).
Our names are those of ``fmu_src/INTERFACE.md``.  Results are numpy structured arrays with
``time`` first, like :func:`fmpy.simulate_fmu`.  Each FMU is an :class:`.instance.FmuInstance`.

FMU errors become exceptions: a start value an FMU rejects at initialisation raises
:class:`ProblemError`; a failure while stepping (stiffness reaching zero, a non-finite
control) raises :class:`InfeasibleError` with the time and the plant's stiffness; both
carry the FMU's own log message.
"""

from __future__ import annotations

import math
import os
import time as _time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InfeasibleError, ProblemError
from ..fmus import CONTROLLER, PLANT, fmu_path
from ..model import equations as eq
from ..model.problem import Problem, check_finite
from ..settings import get
from .instance import FmuInstance, deferred_sigint
from .isolated import open_fmu
from .wiring import (
    COLUMNS,
    CONTROLLER_OUTPUTS,
    CONTROLLER_PARAMETERS,
    CONTROLS,
    COST,
    COST_TERMS,
    PLANT_INPUTS,
    PLANT_OUTPUTS,
    REPORTS,
    controller_start_values,
    plant_start_values,
    resolve_plant_map,
)

#: Options of :class:`CosimRunner` (what ``engine="fmu"`` accepts as engine options).
OPTIONS = ("step", "plant", "controller", "variable_map", "fmus", "models_dir", "max_step",
           "plant_parameters", "controller_parameters", "plant_outputs", "ordering",
           "isolation")
#: Orderings of a communication point: Gauss-Seidel (set the controller's inputs, read its
#: outputs, then step) or Jacobi (read every output, then set every input, then step: the
#: scheme of ecos's fixed-step algorithm, fmpy's simulate_ssp and libcosim).
ORDERINGS = ("gauss-seidel", "jacobi")

# Where the stepping loop finds a variable in its buffers, by name: the state buffer holds
# PLANT_OUTPUTS, the control buffer CONTROLS, the report buffer REPORTS (each in that order).
_POSITION, _EQUILIBRIUM, _STIFFNESS = (PLANT_OUTPUTS.index(n)
                                       for n in ("position", "equilibrium", "stiffness"))
_COST = REPORTS.index(COST)
#: The FMI 2.0 statuses that end a run, by value.
_STATUS_NAMES = {2: "fmi2Discard", 3: "fmi2Error", 4: "fmi2Fatal"}
_COST_TERMS = tuple(REPORTS.index(n) for n in COST_TERMS)


# --- results -------------------------------------------------------------------------------

@dataclass
class CosimResult:
    """Result of one co-simulation, in the spirit of fmpy's ``simulate_fmu``.

    Attributes:
        result: numpy structured array with the columns :data:`COLUMNS` (``time`` first),
            then the requested ``plant_outputs``, one row per recorded communication point
            (empty when not recorded).
        J: the controller's ``cost`` at the horizon (the problem's weights).
        cost_terms: (I_eq, I_k, I_u) at the horizon, the unweighted integrals of eq. 13.
        x3_0, x4_0: initial equilibrium and stiffness.
        problem: the problem that was co-simulated.
        step: communication step h [s]; steps: number of communication steps.
        plant, controller: paths of the FMUs.
        variable_map: {our name: plant variable} used to connect the plant.
        wall_time: seconds spent in the stepping loop.
        plant_final: the requested ``plant_outputs`` at the horizon, by the plant's names.
    """

    result: np.ndarray
    J: float
    cost_terms: tuple[float, float, float]
    x3_0: float
    x4_0: float
    problem: Problem
    step: float
    steps: int
    plant: Path
    controller: Path
    variable_map: dict[str, str] = field(default_factory=dict)
    wall_time: float = 0.0
    plant_final: dict[str, float] = field(default_factory=dict)

    def cost(self, weights) -> float:
        """J at the horizon for other weights (equilibrium, stiffness, control)."""
        return float(np.dot(weights, self.cost_terms))

    def write_csv(self, filename: str | os.PathLike) -> None:
        """Write the recorded result as CSV, ``time`` first, like ``fmpy simulate``."""
        from fmpy.util import write_csv
        write_csv(str(filename), self.result)


# --- the master ----------------------------------------------------------------------------

def _check_step(step: float, horizon: float) -> float:
    step = check_finite("step", step, positive=True)
    if step > horizon:
        raise ProblemError(f"step = {step} s exceeds the horizon T = {horizon} s")
    return step


class CosimRunner:
    """Co-simulation of one problem, reusing the instantiated FMUs across runs (via reset).

    Args:
        problem: the problem (motion, mass, metric, horizon, cost, control law).
        step: communication step h [s] (None: the registry's ``step``).
        plant: plant FMU path (default: our VsaActuator of kind ``fmus``).
        controller: controller FMU path (default: our EmbodimentController).
        variable_map: {plant variable: our name} for a plant named differently.
        fmus: which of our FMU implementations, ``"native"`` (C) or ``"python"``
            (pythonfmu); None: the registry's ``fmus``, ``"native"``.
        models_dir: models folder (default ``$VSA_EMBODY_MODELS`` or ``./models``).
        max_step: the plant's largest internal RK4 sub-step (default: the FMU's).
        plant_parameters, controller_parameters: extra start values by the FMU's own
            variable names, applied after those derived from the problem.
        ordering: ``"gauss-seidel"`` (default) or ``"jacobi"`` (:data:`ORDERINGS`).
        isolation: which FMUs run in a child process (:func:`.isolated.open_fmu`):
            ``"auto"`` (None, the registry's ``cosim.isolation``) those that are not byte
            for byte ours, ``"always"``, ``"never"``.
        plant_outputs: further plant outputs (the plant's own names, e.g. ``motor_work``
            of ``PhysicalActuator``) to record as extra columns and to report at the
            horizon in :attr:`CosimResult.plant_final`.

    ``cost(x3_0)`` is the engine of ``CostEvaluator(engine="fmu")``.  Use it as a context
    manager, or call ``close()``, to free the FMUs and delete their extracted files.
    """

    def __init__(self, problem: Problem, *, step: float | None = None,
                 plant: str | os.PathLike | None = None,
                 controller: str | os.PathLike | None = None,
                 variable_map: Mapping[str, str] | None = None, fmus: str | None = None,
                 models_dir: str | os.PathLike | None = None, max_step: float | None = None,
                 plant_parameters: Mapping[str, float] | None = None,
                 controller_parameters: Mapping[str, float] | None = None,
                 plant_outputs: Iterable[str] = (), ordering: str = "gauss-seidel",
                 isolation: str | None = None, **unknown) -> None:
        if unknown:
            raise ProblemError(f"unknown co-simulation option(s) {', '.join(sorted(unknown))}; "
                               f"the fmu engine takes {', '.join(OPTIONS)}")
        if not isinstance(problem, Problem):
            raise ProblemError(f"problem must be a Problem, got {problem!r}")
        if ordering not in ORDERINGS:
            raise ProblemError(f"unknown ordering {ordering!r}; choose one of "
                               f"{', '.join(ORDERINGS)}")
        self.ordering = ordering
        self.problem = problem
        self.step = _check_step(get("step", step), problem.horizon)
        fmus = get("fmus", fmus)
        plant_path = Path(plant) if plant is not None else fmu_path(PLANT, fmus, models_dir)
        ctrl_path = (Path(controller) if controller is not None
                     else fmu_path(CONTROLLER, fmus, models_dir))
        self.max_step = None if max_step is None else check_finite("max_step", max_step,
                                                                   positive=True)
        self._slaves: list[FmuInstance] = []
        try:
            self.plant = open_fmu(plant_path, "plant", isolation=isolation, models=models_dir)
            self._slaves.append(self.plant)
            self.controller = open_fmu(ctrl_path, "controller", isolation=isolation,
                                       models=models_dir)
            self._slaves.append(self.controller)
            self.variable_map = resolve_plant_map(self.plant.variables, variable_map,
                                                  plant_path)
            if self.max_step is not None and "max_step" not in self.variable_map:
                raise ProblemError(f"max_step given but the plant FMU {plant_path} has no "
                                   f"max_step parameter (map one with <plant var>=max_step)")
            self.controller.require([*CONTROLLER_PARAMETERS, *PLANT_OUTPUTS,
                                     *CONTROLLER_OUTPUTS])
            self.plant_parameters = self._extra(self.plant, plant_parameters)
            self.controller_parameters = self._extra(self.controller, controller_parameters)
            if isinstance(plant_outputs, str):
                plant_outputs = [plant_outputs]
            self.plant_outputs = tuple(dict.fromkeys(plant_outputs))
            self.plant.require(self.plant_outputs)
            taken = set(COLUMNS)
            for name in self.plant_outputs:
                v = self.plant.variables[name]
                if v.type != "Real" or name in taken:
                    raise ProblemError(f"plant output {name!r} cannot be recorded: "
                                       + ("it is not Real" if v.type != "Real" else
                                          "a column of that name exists already"))
        except BaseException:
            self.close()
            raise
        vm = self.variable_map
        self._plant_out = self.plant.vrs(vm[n] for n in PLANT_OUTPUTS)
        self._plant_in = self.plant.vrs(vm[n] for n in PLANT_INPUTS)
        self._ctrl_in = self.controller.vrs(PLANT_OUTPUTS)
        self._ctrl_u = self.controller.vrs(CONTROLS)
        self._ctrl_reports = self.controller.vrs(REPORTS)
        self._force = self.plant.vrs([vm["force"]]) if "force" in vm else None
        self._extra_out = self.plant.vrs(self.plant_outputs)

    @staticmethod
    def _extra(slave: FmuInstance, values: Mapping[str, float] | None) -> dict[str, float]:
        values = dict(values or {})
        slave.require(values)
        return values

    # -- runs ------------------------------------------------------------------------
    def cost(self, x3_0: float) -> float:
        """J at x3° (x4° from the manifold); raises InfeasibleError where infeasible."""
        return self.run(x3_0, record=False).J

    def run(self, x3_0: float, x4_0: float | None = None, *, record: bool = True,
            output_interval: float | None = None,
            progress: Callable[[float, int, float], None] | None = None) -> CosimResult:
        """Co-simulate over the problem's horizon from (x1°, x2°, x3°, x4°).

        ``record`` keeps a row every ``output_interval`` seconds (default: every step,
        rounded to a whole number of steps), plus the horizon.  A SIGINT during the run
        is raised as KeyboardInterrupt from here, never inside an FMU (see
        :func:`.instance.deferred_sigint`).  ``progress(t, steps, wall_seconds)``, if given, is
        called every 4096 communication steps.
        """
        with deferred_sigint() as self._sigint:
            return self._run(x3_0, x4_0, record=record, output_interval=output_interval,
                             progress=progress)

    def _run(self, x3_0: float, x4_0: float | None, *, record: bool,
             output_interval: float | None,
             progress: Callable[[float, int, float], None] | None = None) -> CosimResult:
        problem = self.problem
        x0 = problem.initial_state(x3_0, x4_0)
        T, h = problem.horizon, self.step
        n = max(1, math.ceil(T / h - 1e-9))
        every = 1
        if output_interval is not None:
            every = max(1, round(check_finite("output_interval", output_interval,
                                              positive=True) / h))
        plant, ctrl = self.plant, self.controller
        self._initialise(x0)

        from ctypes import c_double, c_int, c_size_t, c_void_p

        from fmpy.fmi2 import fmi2Real

        # buffers, in the order of the name lists (the slots above read them by name)
        state = (fmi2Real * len(PLANT_OUTPUTS))()    # plant outputs = controller inputs
        u = (fmi2Real * len(CONTROLS))()             # controls = plant inputs
        reports = (fmi2Real * len(REPORTS))()        # the controller's other outputs
        force = (fmi2Real * 1)()
        n_extra = len(self.plant_outputs)
        extra = (fmi2Real * max(n_extra, 1))()
        # the raw functions take ctypes objects only (see FmuInstance.raw)
        pc, cc = c_void_p(plant.fmu.component), c_void_p(ctrl.fmu.component)
        one = c_size_t(1)
        n_state, n_u, n_reports = (c_size_t(len(names))
                                   for names in (PLANT_OUTPUTS, CONTROLS, REPORTS))
        n_x = c_size_t(n_extra)
        t_now, t_step, new_step = c_double(), c_double(), c_int(1)  # fmi2True
        p_get, p_set, p_step = (plant.raw(f) for f in ("fmi2GetReal", "fmi2SetReal",
                                                        "fmi2DoStep"))
        c_get, c_set, c_step = (ctrl.raw(f) for f in ("fmi2GetReal", "fmi2SetReal",
                                                       "fmi2DoStep"))
        p_out, p_in, c_in, c_u, c_reports = (self._plant_out, self._plant_in, self._ctrl_in,
                                             self._ctrl_u, self._ctrl_reports)
        f_vr, x_vr = self._force, self._extra_out
        rows: list[tuple[float, ...]] = []

        def sample(t: float) -> int:
            status = c_get(cc, c_reports, n_reports, reports)
            if f_vr is not None:
                status = max(status, p_get(pc, f_vr, one, force))
                tau = force[0]
            else:
                tau = eq.spring_force(state[_POSITION], state[_EQUILIBRIUM],
                                      state[_STIFFNESS])
            if n_extra:
                status = max(status, p_get(pc, x_vr, n_x, extra))
            rows.append((t, *state, tau, *u, *reports, *extra[:n_extra]))  # COLUMNS
            return status

        marks = [len(s.messages) for s in self._slaves]
        t, failed = 0.0, ""
        started = _time.perf_counter()
        # every call's status is checked: fmi2OK = 0 and fmi2Warning = 1 go on, fmi2Discard,
        # fmi2Error and fmi2Fatal end the run (the FMU has logged why)
        # the ordering decides only whether the controller's outputs are read before its
        # inputs are set (Jacobi: every output read before any input is set, so the
        # controller's inputs are one step old when its outputs are read) or after
        # (Gauss-Seidel); the two exchanges are bound once, so the loop is one for both
        read_u = (c_get, c_u, n_u, u, "controller fmi2GetReal")
        set_x = (c_set, c_in, n_state, state, "controller fmi2SetReal")
        (f1, vr1, n1, b1, what1), (f2, vr2, n2, b2, what2) = (
            (read_u, set_x) if self.ordering == "jacobi" else (set_x, read_u))
        sigint = self._sigint
        for k in range(n):
            t = k * h
            dt = min(h, T - t)
            if sigint[0]:
                raise KeyboardInterrupt
            if progress is not None and k & 4095 == 0:
                progress(t, k, _time.perf_counter() - started)
            t_now.value, t_step.value = t, dt
            if (status := p_get(pc, p_out, n_state, state)) > 1:
                failed = "plant fmi2GetReal"
            elif (status := f1(cc, vr1, n1, b1)) > 1:
                failed = what1
            elif (status := f2(cc, vr2, n2, b2)) > 1:
                failed = what2
            elif (status := p_set(pc, p_in, n_u, u)) > 1:
                failed = "plant fmi2SetReal"
            elif record and k % every == 0 and (status := sample(t)) > 1:
                failed = "fmi2GetReal (recording)"
            elif (status := c_step(cc, t_now, t_step, new_step)) > 1:
                failed = "controller fmi2DoStep"
            elif (status := p_step(pc, t_now, t_step, new_step)) > 1:
                failed = "plant fmi2DoStep"
            if failed:
                raise self._stepping_failure(failed, t, t + dt, marks, status)
        t = T
        if (p_get(pc, p_out, n_state, state) > 1 or c_set(cc, c_in, n_state, state) > 1
                or c_get(cc, c_u, n_u, u) > 1
                or c_get(cc, c_reports, n_reports, reports) > 1
                or (record and sample(T) > 1)
                or (n_extra and p_get(pc, x_vr, n_x, extra) > 1)):
            raise self._stepping_failure("fmi2GetReal at the horizon", T, T, marks)
        wall = _time.perf_counter() - started
        for s in self._slaves:
            s.terminate()
        J = float(reports[_COST])
        terms = tuple(float(reports[i]) for i in _COST_TERMS)
        self._raise_if_interrupted()
        if not math.isfinite(J):
            raise InfeasibleError(f"co-simulation from x3_0 = {x0[2]} gave a non-finite "
                                  f"cost J = {J}", T, J)
        dtype = [(name, np.float64) for name in COLUMNS + self.plant_outputs]
        result = np.array(rows, dtype=dtype) if rows else np.zeros(0, dtype=dtype)
        final = {name: float(extra[i]) for i, name in enumerate(self.plant_outputs)}
        return CosimResult(result=result, J=J, cost_terms=terms, x3_0=x0[2], x4_0=x0[3],
                           problem=problem, step=h, steps=n, plant=plant.path,
                           controller=ctrl.path, variable_map=dict(self.variable_map),
                           wall_time=wall, plant_final=final)

    def _initialise(self, x0: tuple[float, ...]) -> None:
        """Reset, set the start values, leave initialisation; ProblemError if rejected.

        The plant enters initialisation mode and gets its start values, then the
        controller is initialised, and its first output u(0) is set as the plant's inputs
        before the plant leaves initialisation mode.
        """

        vm = self.variable_map
        plant_values = {vm[k]: v for k, v in plant_start_values(self.problem, x0).items()}
        if self.max_step is not None:
            plant_values[vm["max_step"]] = self.max_step
        plant_values.update(self.plant_parameters)
        ctrl_values = controller_start_values(self.problem, x0, self.step)
        ctrl_values.update(self.controller_parameters)
        plant, ctrl = self.plant, self.controller
        mark = len(plant.messages)
        with plant.rejection(mark):
            plant.start(self.problem.horizon)
            plant.set_values(plant_values)
        with ctrl.rejection(len(ctrl.messages)):
            ctrl.start(self.problem.horizon)
            ctrl.set_values(ctrl_values)
            ctrl.fmu.exitInitializationMode()
            u0 = list(ctrl.fmu.getReal(list(self._ctrl_u)))
        with plant.rejection(mark):
            if all(math.isfinite(v) for v in u0):
                plant.fmu.setReal(list(self._plant_in), u0)
            plant.fmu.exitInitializationMode()

    def _raise_if_interrupted(self) -> None:
        """A pythonfmu FMU that caught our SIGINT logs it (it may not raise): raise it here."""
        if any(slave.interrupted() for slave in self._slaves):
            raise KeyboardInterrupt

    def _stepping_failure(self, call: str, t: float, t_end: float,
                          marks: list[int], status: int = 3) -> InfeasibleError:
        """The InfeasibleError for the FMU ``call`` that failed in [t, t_end] with
        ``status`` (fmi2Discard 2, fmi2Error 3, fmi2Fatal 4).  After fmi2Fatal no FMU
        is called again (FMI 2.0, section 2.1.3): the stiffness is not asked for."""
        self._raise_if_interrupted()
        label = _STATUS_NAMES.get(status, f"status {status}")
        if status >= 4:
            for slave in self._slaves:
                slave.fatal = True
            stiffness = math.nan
            errors = [m for slave, mark in zip(self._slaves, marks, strict=True)
                      for s, m in slave.messages[mark:] if s >= 2]
            return InfeasibleError(f"co-simulation failed in [{t:.6g}, {t_end:.6g}] s: {call} "
                                   f"returned {label}"
                                   + (f": {errors[-1]}" if errors else " without a message"),
                                   t_end, stiffness)
        stiffness = self.plant.get_real(self.variable_map["stiffness"])
        for slave, mark in zip(self._slaves, marks, strict=True):
            errors = slave.errors_since(mark) or [
                m for s, m in slave.messages[mark:] if s >= 2]
            if errors:
                return InfeasibleError(f"co-simulation failed in [{t:.6g}, {t_end:.6g}] s: "
                                       f"{slave.label} FMU: {errors[-1]}", t_end, stiffness)
        return InfeasibleError(f"co-simulation failed in [{t:.6g}, {t_end:.6g}] s: {call} "
                               f"returned {label} without a message (plant stiffness x4 = "
                               f"{stiffness:.6g})", t_end, stiffness)

    # -- resources -------------------------------------------------------------------
    def close(self) -> None:
        """Free the FMU instances and delete their extracted files (idempotent)."""
        for slave in self._slaves:
            slave.close()
        self._slaves = []

    def __enter__(self) -> CosimRunner:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def cosimulate(problem: Problem, x3_0: float, x4_0: float | None = None, *,
               step: float | None = None, plant: str | os.PathLike | None = None,
               controller: str | os.PathLike | None = None,
               variable_map: Mapping[str, str] | None = None, fmus: str | None = None,
               models_dir: str | os.PathLike | None = None, max_step: float | None = None,
               output_interval: float | None = None,
               plant_parameters: Mapping[str, float] | None = None,
               controller_parameters: Mapping[str, float] | None = None,
               plant_outputs: Iterable[str] = (),
               output_file: str | os.PathLike | None = None,
               ordering: str = "gauss-seidel",
               progress: Callable[[float, int, float], None] | None = None) -> CosimResult:
    """Co-simulate the plant and controller FMUs once from (x1°, x2°, x3°, x4°).

    ``x4_0`` defaults to the manifold stiffness.  See :class:`CosimRunner` for the options;
    ``output_file`` also writes the result as CSV (time first, like ``fmpy simulate``);
    ``progress`` is :meth:`CosimRunner.run`'s.
    """
    with CosimRunner(problem, step=step, plant=plant, controller=controller,
                     variable_map=variable_map, fmus=fmus, models_dir=models_dir,
                     max_step=max_step, plant_parameters=plant_parameters,
                     controller_parameters=controller_parameters,
                     plant_outputs=plant_outputs, ordering=ordering) as runner:
        result = runner.run(x3_0, x4_0, output_interval=output_interval, progress=progress)
    if output_file is not None:
        result.write_csv(output_file)
    return result
