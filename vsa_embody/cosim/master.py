"""Co-simulation master: the actuator FMU and the controller FMU in a fixed-step loop.

At every communication point t_k = k h the master reads the plant's state x(t_k), hands it
to the controller, reads u(t_k) (direct feedthrough), hands it to the plant, and steps both
over [t_k, t_k+1] with u held (zero-order hold).  The controller integrates J inside the FMU
(left rectangle rule), so J is read from its ``cost`` output at the horizon.

The plant can be any FMI 2.0 co-simulation FMU with the actuator's variables; a plant whose
variables are named differently is connected by a map ``{plant variable: our name}``.
Before the plant leaves initialisation mode it receives the controller's first output u(0)
as its inputs (so a plant with internal dynamics, such as ``PhysicalActuator``, can start
consistently with it); further plant outputs (motor work, say) are recorded on request
(``plant_outputs``).
Our names are those of ``fmu_src/INTERFACE.md``.  Results are numpy structured arrays with
``time`` first, like :func:`fmpy.simulate_fmu`.

FMU errors become exceptions: a start value an FMU rejects at initialisation raises
:class:`ProblemError`; a failure while stepping (stiffness reaching zero, a non-finite
control) raises :class:`InfeasibleError` with the time and the plant's stiffness; both
carry the FMU's own log message.
"""

from __future__ import annotations

import math
import os
import shutil
import time as _time
from collections.abc import Callable, Iterable, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..contract import contract
from ..errors import InfeasibleError, ProblemError
from ..fmus import CONTROLLER, PLANT, fmu_path
from ..model import equations as eq
from ..model.problem import Problem, check_finite

# The master's name lists, from the contract (fmu_src/contract/*.toml).
_PLANT_CONTRACT = contract(PLANT)
_CONTROLLER_CONTRACT = contract(CONTROLLER)
#: Plant variables used when present: the RK4 sub-step and the spring force.
PLANT_OPTIONAL = ("max_step", "force")
#: Our names of the plant's variables (VsaActuator), required ones in value-reference order.
PLANT_PARAMETERS = tuple(n for n in _PLANT_CONTRACT.names("parameter")
                         if n not in PLANT_OPTIONAL)
PLANT_INPUTS = _PLANT_CONTRACT.names("input")
PLANT_OUTPUTS = tuple(n for n in _PLANT_CONTRACT.names("output") if n not in PLANT_OPTIONAL)
PLANT_VARIABLES = PLANT_PARAMETERS + PLANT_INPUTS + PLANT_OUTPUTS + PLANT_OPTIONAL
_PLANT_CAUSALITY = {n: _PLANT_CONTRACT.variable(n).causality for n in PLANT_VARIABLES}

#: The controller's outputs (EmbodimentController).
CONTROLLER_OUTPUTS = _CONTROLLER_CONTRACT.names("output")
#: Number of polynomial coefficients c0, c1, ... the controller takes.
N_COEFFICIENTS = sum(1 for n in _CONTROLLER_CONTRACT.names("parameter")
                     if n[0] == "c" and n[1:].isdigit())
#: Controller parameters the master leaves at their start (not part of a Problem).
CONTROLLER_OWN = ("hold_compensation",)
#: The controller's parameters the master sets from a problem.
CONTROLLER_PARAMETERS = tuple(n for n in _CONTROLLER_CONTRACT.names("parameter")
                              if n not in CONTROLLER_OWN)
#: Columns of a recorded co-simulation, time first.
COLUMNS = ("time",) + PLANT_OUTPUTS + ("force",) + CONTROLLER_OUTPUTS

#: Options of :class:`CosimRunner` (what ``engine="fmu"`` accepts as engine options).
OPTIONS = ("step", "plant", "controller", "variable_map", "fmus", "models_dir", "max_step",
           "plant_parameters", "controller_parameters", "plant_outputs", "ordering")
#: Orderings of a communication point: Gauss-Seidel (set the controller's inputs, read its
#: outputs, then step) or Jacobi (read every output, then set every input, then step: the
#: scheme of ecos's fixed-step algorithm, fmpy's simulate_ssp and libcosim).
ORDERINGS = ("gauss-seidel", "jacobi")


# --- variable maps -------------------------------------------------------------------------

def parse_variable_map(items: Iterable[str]) -> dict[str, str]:
    """``["plant_var=our_name", ...]`` (the CLI's ``--map``) to ``{plant_var: our_name}``."""
    result: dict[str, str] = {}
    for item in items:
        plant_var, sep, ours = str(item).partition("=")
        plant_var, ours = plant_var.strip(), ours.strip()
        if not sep or not plant_var or not ours:
            raise ProblemError(f"variable map entry {item!r} must read plant_variable=our_name")
        if plant_var in result:
            raise ProblemError(f"variable map names plant variable {plant_var!r} twice")
        result[plant_var] = ours
    return result


def _listing(variables: Mapping[str, object]) -> str:
    return ", ".join(f"{name} ({v.causality})" for name, v in variables.items())


def resolve_plant_map(variables: Mapping[str, object], variable_map: Mapping[str, str] | None,
                      fmu: str | os.PathLike = "plant") -> dict[str, str]:
    """``{our name: plant variable}`` for a plant with ``variables`` (name -> fmpy variable).

    Entries of ``variable_map`` ({plant variable: our name}) come first; every other of our
    names that the plant has under the same name maps to itself.  Raises ProblemError
    naming the variable and listing the plant's variables when a mapped plant variable does
    not exist, an our-name is unknown or used twice, a required variable is missing, or a
    variable has the wrong type or causality.
    """
    ours: dict[str, str] = {}
    for plant_var, our in dict(variable_map or {}).items():
        if our not in PLANT_VARIABLES:
            raise ProblemError(f"variable map {plant_var}={our}: {our!r} is not one of our "
                               f"plant variables ({', '.join(PLANT_VARIABLES)})")
        if plant_var not in variables:
            raise ProblemError(f"variable map {plant_var}={our}: the plant FMU {fmu} has no "
                               f"variable {plant_var!r}; its variables are: "
                               f"{_listing(variables)}")
        if our in ours:
            raise ProblemError(f"variable map gives {our!r} twice ({ours[our]!r} and "
                               f"{plant_var!r})")
        ours[our] = plant_var
    taken = set(ours.values())
    for our in PLANT_VARIABLES:
        if our not in ours and our in variables and our not in taken:
            ours[our] = our
    for our in PLANT_VARIABLES:
        if our not in ours:
            if our in PLANT_OPTIONAL:
                continue
            raise ProblemError(f"the plant FMU {fmu} has no variable for {our!r}: map one "
                               f"with {{'<plant variable>': '{our}'}} (CLI: --map "
                               f"<plant variable>={our}); its variables are: "
                               f"{_listing(variables)}")
        v = variables[ours[our]]
        if v.type != "Real":
            raise ProblemError(f"plant variable {ours[our]!r} (for {our!r}) is {v.type}, "
                               f"expected Real")
        if v.causality != _PLANT_CAUSALITY[our]:
            raise ProblemError(f"plant variable {ours[our]!r} (for {our!r}) has causality "
                               f"{v.causality}, expected {_PLANT_CAUSALITY[our]}")
    return ours


# --- start values from a problem -----------------------------------------------------------

def plant_start_values(problem: Problem, x0: tuple[float, ...]) -> dict[str, float]:
    """Our plant parameters for a problem and initial state x0 = (x1°, x2°, x3°, x4°)."""
    return dict(zip(PLANT_PARAMETERS, (problem.mass, *x0), strict=True))


def controller_start_values(problem: Problem, x0: tuple[float, ...]) -> dict[str, float]:
    """The controller's parameters and inputs for a problem and initial state x0."""
    c = problem.motion.coefficients
    if len(c) > N_COEFFICIENTS:
        raise ProblemError(f"the controller FMU takes phi of degree <= {N_COEFFICIENTS - 1} "
                           f"(c0..c{N_COEFFICIENTS - 1}), got {len(c)} coefficients")
    w = problem.weights
    values: dict[str, float] = {"mass": problem.mass}
    values.update({f"c{i}": (c[i] if i < len(c) else 0.0) for i in range(N_COEFFICIENTS)})
    values.update(W11=problem.metric[0], W12=problem.metric[1], W22=problem.metric[2])
    values["lambda"] = problem.stabilisation
    values["fixed_stiffness"] = problem.fixed_stiffness
    values.update(weight_equilibrium=w[0], weight_stiffness=w[1], weight_control=w[2],
                  equilibrium_start=x0[2], stiffness_start=x0[3], position_start=x0[0],
                  velocity_start=x0[1])
    values.update(zip(PLANT_OUTPUTS, x0, strict=True))
    return values


# --- one FMU instance ----------------------------------------------------------------------

#: How our pythonfmu glue logs a SIGINT it caught inside an FMI call.
SIGINT_MESSAGE = "interrupted (SIGINT)"


@contextmanager
def _deferred_sigint():
    """Yield a flag that SIGINT sets while the block runs; then raise KeyboardInterrupt.

    pythonfmu FMUs run Python in our interpreter: a KeyboardInterrupt raised inside one
    of their calls becomes fmi2Fatal (and a crash later).  So during a co-simulation
    SIGINT only sets the flag; the stepping loop and the end of the block raise it
    from our own code.  Outside the main thread, or under a custom SIGINT handler,
    nothing changes.
    """
    import signal
    import threading
    flag = [False]
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        yield flag
        return

    def handler(_signum, _frame) -> None:
        flag[0] = True

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield flag
    except BaseException:
        signal.signal(signal.SIGINT, previous)
        if flag[0]:
            raise KeyboardInterrupt from None
        raise
    signal.signal(signal.SIGINT, previous)
    if flag[0]:
        raise KeyboardInterrupt


class FmuInstance:
    """One extracted, instantiated FMI 2.0 co-simulation FMU that records its log.

    ``fmu`` is the :class:`fmpy.fmi2.FMU2Slave`; ``messages`` the (status, text) pairs the
    FMU logged; ``variables`` its model variables by name.  ``close()`` frees the instance
    and deletes the extracted files.
    """

    def __init__(self, path: str | os.PathLike, label: str) -> None:
        from fmpy import calloc, extract, free, read_model_description
        from fmpy.fmi2 import (
            FMU2Slave,
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        self.path = Path(path)
        self.label = label
        if not self.path.is_file():
            raise ProblemError(f"{label} FMU {self.path} not found")
        try:
            md = read_model_description(str(self.path))
        except Exception as exc:  # fmpy raises plain exceptions on bad files
            raise ProblemError(f"{label} FMU {self.path} is not a readable FMU: {exc}") from None
        if md.fmiVersion != "2.0" or md.coSimulation is None:
            raise ProblemError(f"{label} FMU {self.path} must be an FMI 2.0 co-simulation FMU "
                               f"(it is FMI {md.fmiVersion}"
                               f"{'' if md.coSimulation else ', without co-simulation'})")
        self.model_description = md
        self.variables = {v.name: v for v in md.modelVariables}
        self.messages: list[tuple[int, str]] = []
        self.used = False        # an experiment was started: reset before the next one
        self.terminated = True
        self.unzipdir = extract(str(self.path))
        self.fmu = None
        try:
            self._logger = fmi2CallbackLoggerTYPE(self._log)
            callbacks = fmi2CallbackFunctions()
            callbacks.logger = self._logger
            callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            # No fmpy logger proxy: it keeps one global target for all FMUs, so messages
            # could not be told apart.  Messages arrive unformatted (printf arguments of
            # a third-party FMU are not expanded); ours carry none.
            self._callbacks = callbacks
            self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.unzipdir,
                                 modelIdentifier=md.coSimulation.modelIdentifier,
                                 instanceName=label)
            self.fmu.instantiate(callbacks=callbacks, loggingOn=True)
        except Exception as exc:
            self.fmu = None
            shutil.rmtree(self.unzipdir, ignore_errors=True)
            raise ProblemError(f"{label} FMU {self.path} could not be instantiated: {exc}"
                               f"{self._last_message(0)}") from None

    def _log(self, _env, _instance, status, _category, message) -> None:
        text = message.decode("utf-8", "replace") if message else ""
        self.messages.append((int(status), text))

    def _last_message(self, since: int) -> str:
        bad = [m for s, m in self.messages[since:] if s >= 2] or \
              [m for _s, m in self.messages[since:]]
        return f": {bad[-1]}" if bad else ""

    def errors_since(self, mark: int) -> list[str]:
        """Messages logged with status error or worse since index ``mark``."""
        return [m for s, m in self.messages[mark:] if s >= 3]

    def require(self, names: Iterable[str]) -> None:
        """Raise ProblemError naming the first of ``names`` this FMU does not have."""
        for name in names:
            if name not in self.variables:
                raise ProblemError(f"the {self.label} FMU {self.path} has no variable "
                                   f"{name!r}; its variables are: {_listing(self.variables)}")

    def raw(self, name: str):
        """The FMI function ``name`` straight from the FMU's library, without fmpy's
        per-call wrapper and without ctypes argument conversion: the stepping loop checks
        the status itself and passes ctypes objects only (the component as ``c_void_p``,
        counts as ``c_size_t``, times as ``c_double``, arrays of ``fmi2Real``).  Declared
        ``argtypes`` made every call about twice as slow (2.0 against 1.0 µs measured for
        an ``fmi2GetReal`` of four values)."""
        from ctypes import c_int

        f = self.fmu.dll[name]  # a fresh function object: fmpy's own keeps its argtypes
        f.restype = c_int
        f.argtypes = None
        return f

    def vrs(self, names: Iterable[str]):
        """ctypes array of the value references of ``names``."""
        from fmpy.fmi2 import fmi2ValueReference
        refs = [self.variables[n].valueReference for n in names]
        return (fmi2ValueReference * len(refs))(*refs)

    def start(self, stop_time: float) -> None:
        """(Reset and) set up an experiment over [0, stop_time]; enter initialisation."""
        if self.used:
            self.fmu.reset()
        self.used, self.terminated = True, False
        self.fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
        self.fmu.enterInitializationMode()

    def set_values(self, values: Mapping[str, float]) -> None:
        """Set variables by name, by their FMI type."""
        for name, value in values.items():
            v = self.variables[name]
            if v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            elif v.type == "Integer":
                self.fmu.setInteger([v.valueReference], [int(value)])
            else:
                self.fmu.setReal([v.valueReference], [float(value)])

    def terminate(self) -> None:
        """End the experiment (the instance stays, for a reset)."""
        if not self.terminated:
            self.terminated = True
            self.fmu.terminate()

    def get_real(self, name: str) -> float:
        """One Real value by name (NaN if the FMU cannot give it)."""
        try:
            return float(self.fmu.getReal([self.variables[name].valueReference])[0])
        except Exception:
            return math.nan

    def close(self) -> None:
        """Terminate, free the instance and delete the extracted files."""
        if self.fmu is not None:
            try:
                self.terminate()
            except Exception:
                pass
            try:
                self.fmu.freeInstance()
            except Exception:
                pass
            self.fmu = None
        shutil.rmtree(self.unzipdir, ignore_errors=True)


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
        step: communication step h [s].
        plant: plant FMU path (default: our VsaActuator of kind ``fmus``).
        controller: controller FMU path (default: our EmbodimentController).
        variable_map: {plant variable: our name} for a plant named differently.
        fmus: which of our FMU implementations, ``"native"`` (C, the default) or
            ``"python"`` (pythonfmu).
        models_dir: models folder (default ``$VSA_EMBODY_MODELS`` or ``./models``).
        max_step: the plant's largest internal RK4 sub-step (default: the FMU's).
        plant_parameters, controller_parameters: extra start values by the FMU's own
            variable names, applied after those derived from the problem.
        ordering: ``"gauss-seidel"`` (default) or ``"jacobi"`` (:data:`ORDERINGS`).
        plant_outputs: further plant outputs (the plant's own names, e.g. ``motor_work``
            of ``PhysicalActuator``) to record as extra columns and to report at the
            horizon in :attr:`CosimResult.plant_final`.

    ``cost(x3_0)`` is the engine of ``CostEvaluator(engine="fmu")``.  Use it as a context
    manager, or call ``close()``, to free the FMUs and delete their extracted files.
    """

    def __init__(self, problem: Problem, *, step: float = 1e-3,
                 plant: str | os.PathLike | None = None,
                 controller: str | os.PathLike | None = None,
                 variable_map: Mapping[str, str] | None = None, fmus: str = "native",
                 models_dir: str | os.PathLike | None = None, max_step: float | None = None,
                 plant_parameters: Mapping[str, float] | None = None,
                 controller_parameters: Mapping[str, float] | None = None,
                 plant_outputs: Iterable[str] = (), ordering: str = "gauss-seidel",
                 **unknown) -> None:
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
        self.step = _check_step(step, problem.horizon)
        plant_path = Path(plant) if plant is not None else fmu_path(PLANT, fmus, models_dir)
        ctrl_path = (Path(controller) if controller is not None
                     else fmu_path(CONTROLLER, fmus, models_dir))
        self.max_step = None if max_step is None else check_finite("max_step", max_step,
                                                                   positive=True)
        self._slaves: list[FmuInstance] = []
        try:
            self.plant = FmuInstance(plant_path, "plant")
            self._slaves.append(self.plant)
            self.controller = FmuInstance(ctrl_path, "controller")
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
        self._ctrl_u = self.controller.vrs(CONTROLLER_OUTPUTS[:2])
        self._ctrl_rest = self.controller.vrs(CONTROLLER_OUTPUTS[2:])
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
        :func:`_deferred_sigint`).  ``progress(t, steps, wall_seconds)``, if given, is
        called every 4096 communication steps.
        """
        with _deferred_sigint() as self._sigint:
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

        state = (fmi2Real * 4)()            # plant outputs = controller inputs
        u = (fmi2Real * 2)()                # controller outputs = plant inputs
        rest = (fmi2Real * 5)()
        force = (fmi2Real * 1)()
        n_extra = len(self.plant_outputs)
        extra = (fmi2Real * max(n_extra, 1))()
        # the raw functions take ctypes objects only (see FmuInstance.raw)
        pc, cc = c_void_p(plant.fmu.component), c_void_p(ctrl.fmu.component)
        one, two, four, five = (c_size_t(k) for k in (1, 2, 4, 5))
        n_x = c_size_t(n_extra)
        t_now, t_step, new_step = c_double(), c_double(), c_int(1)  # fmi2True
        p_get, p_set, p_step = (plant.raw(f) for f in ("fmi2GetReal", "fmi2SetReal",
                                                        "fmi2DoStep"))
        c_get, c_set, c_step = (ctrl.raw(f) for f in ("fmi2GetReal", "fmi2SetReal",
                                                       "fmi2DoStep"))
        p_out, p_in, c_in, c_u, c_rest = (self._plant_out, self._plant_in, self._ctrl_in,
                                          self._ctrl_u, self._ctrl_rest)
        f_vr, x_vr = self._force, self._extra_out
        rows: list[tuple[float, ...]] = []

        def sample(t: float) -> int:
            status = c_get(cc, c_rest, five, rest)
            if f_vr is not None:
                status = max(status, p_get(pc, f_vr, one, force))
                tau = force[0]
            else:
                tau = eq.spring_force(state[0], state[2], state[3])
            if n_extra:
                status = max(status, p_get(pc, x_vr, n_x, extra))
            rows.append((t, *state, tau, *u, *rest, *extra[:n_extra]))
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
        read_u = (c_get, c_u, two, u, "controller fmi2GetReal")
        set_x = (c_set, c_in, four, state, "controller fmi2SetReal")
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
            if p_get(pc, p_out, four, state) > 1:
                failed = "plant fmi2GetReal"
            elif f1(cc, vr1, n1, b1) > 1:
                failed = what1
            elif f2(cc, vr2, n2, b2) > 1:
                failed = what2
            elif p_set(pc, p_in, two, u) > 1:
                failed = "plant fmi2SetReal"
            elif record and k % every == 0 and sample(t) > 1:
                failed = "fmi2GetReal (recording)"
            elif c_step(cc, t_now, t_step, new_step) > 1:
                failed = "controller fmi2DoStep"
            elif p_step(pc, t_now, t_step, new_step) > 1:
                failed = "plant fmi2DoStep"
            if failed:
                raise self._stepping_failure(failed, t, t + dt, marks)
        t = T
        if (p_get(pc, p_out, four, state) > 1 or c_set(cc, c_in, four, state) > 1
                or c_get(cc, c_u, two, u) > 1 or c_get(cc, c_rest, five, rest) > 1
                or (record and sample(T) > 1)
                or (n_extra and p_get(pc, x_vr, n_x, extra) > 1)):
            raise self._stepping_failure("fmi2GetReal at the horizon", T, T, marks)
        wall = _time.perf_counter() - started
        for s in self._slaves:
            s.terminate()
        J = float(rest[1])
        terms = (float(rest[2]), float(rest[3]), float(rest[4]))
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
        ctrl_values = controller_start_values(self.problem, x0)
        ctrl_values.update(self.controller_parameters)
        plant, ctrl = self.plant, self.controller
        mark = len(plant.messages)
        with self._rejection(plant, mark):
            plant.start(self.problem.horizon)
            plant.set_values(plant_values)
        with self._rejection(ctrl, len(ctrl.messages)):
            ctrl.start(self.problem.horizon)
            ctrl.set_values(ctrl_values)
            ctrl.fmu.exitInitializationMode()
            u0 = list(ctrl.fmu.getReal(list(self._ctrl_u)))
        with self._rejection(plant, mark):
            if all(math.isfinite(v) for v in u0):
                plant.fmu.setReal(list(self._plant_in), u0)
            plant.fmu.exitInitializationMode()

    @staticmethod
    @contextmanager
    def _rejection(slave: FmuInstance, mark: int):
        """Turn a failing FMI call, or an error the FMU logged since ``mark``, into the
        ProblemError saying that ``slave`` rejected its start values."""
        from fmpy.fmi1 import FMICallException

        try:
            yield
        except FMICallException as exc:
            raise ProblemError(f"the {slave.label} FMU {slave.path} rejected its start "
                               f"values ({exc}){slave._last_message(mark)}") from None
        errors = slave.errors_since(mark)
        if errors:
            raise ProblemError(f"the {slave.label} FMU {slave.path} rejected its start "
                               f"values: {errors[-1]}")

    def _raise_if_interrupted(self) -> None:
        """A pythonfmu FMU that caught our SIGINT logs it (it may not raise): raise it here."""
        for slave in self._slaves:
            if any(m.endswith(SIGINT_MESSAGE) for _s, m in slave.messages):
                raise KeyboardInterrupt

    def _stepping_failure(self, call: str, t: float, t_end: float,
                          marks: list[int]) -> InfeasibleError:
        """The InfeasibleError for the FMU ``call`` that failed in [t, t_end]."""
        self._raise_if_interrupted()
        stiffness = self.plant.get_real(self.variable_map["stiffness"])
        for slave, mark in zip(self._slaves, marks, strict=True):
            errors = slave.errors_since(mark) or [
                m for s, m in slave.messages[mark:] if s >= 2]
            if errors:
                return InfeasibleError(f"co-simulation failed in [{t:.6g}, {t_end:.6g}] s: "
                                       f"{slave.label} FMU: {errors[-1]}", t_end, stiffness)
        return InfeasibleError(f"co-simulation failed in [{t:.6g}, {t_end:.6g}] s: {call} "
                               f"returned an error without a message (plant stiffness x4 = "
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
               step: float = 1e-3, plant: str | os.PathLike | None = None,
               controller: str | os.PathLike | None = None,
               variable_map: Mapping[str, str] | None = None, fmus: str = "native",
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
