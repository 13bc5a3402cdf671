"""FMI glue shared by the pythonfmu FMUs of vsa-embody (packed into each FMU as a resource).

Standard library and pythonfmu only.  Our FMUs extend :class:`GuardedSlave`, pythonfmu's
``Fmi2Slave`` with the FMI state machine and a guard that never lets an exception reach
pythonfmu.  They declare their variables from the contract
(:meth:`GuardedSlave.declare_variables` reads ``contract.json``, generated from
``fmu_src/contract/<Model>.toml`` and packed into the FMU's resources by the build) and
report the model description generated from the same contract, so both kinds of FMU have
the same variables, value references, units and ModelStructure.  For a plant script of your
own without a contract, :func:`parameter`, :func:`input_`, :func:`output` and
:func:`complete_model_description` (a full ModelStructure) help declare its variables.
The equations are not
here: they are :mod:`equations` (``vsa_embody/model/equations.py``), loaded from the FMU's
resources by :func:`load_resource_module`.

pythonfmu turns a Python exception inside an FMI call into fmi2Fatal and discards the
instance, so the FMUs never raise: they log an error through the FMI logger and make
``do_step`` return False (pythonfmu reports that as fmi2Discard).  Every file an FMU script
imports is packed into its resources (``vsa_embody/fmubuild/python_fmus.py``): this one,
the equation modules and the contract.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import math
import os
import sys
from abc import abstractmethod
from xml.etree.ElementTree import Element, SubElement, fromstring

from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.fmi2slave import Fmi2Slave
from pythonfmu.variables import Boolean, Real


def load_resource_module(name: str, *folders: str | None):
    """Import ``<folder>/<name>.py`` from the first folder that has it, under a private name.

    The module is registered as ``_vsa_fmu_<name>_<hash of its path>``, so two FMUs, or a
    host that has its own module called ``equations``, never share a module by accident.
    """
    for folder in folders:
        if not folder:
            continue
        path = os.path.join(folder, name + ".py")
        if not os.path.isfile(path):
            continue
        key = f"_vsa_fmu_{name}_{hashlib.sha1(os.path.abspath(path).encode()).hexdigest()[:12]}"
        module = sys.modules.get(key)
        if module is None:
            spec = importlib.util.spec_from_file_location(key, path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[key] = module
            spec.loader.exec_module(module)
        return module
    raise ImportError(f"{name}.py not found in {[f for f in folders if f]}")


# --- variables from the contract -------------------------------------------------------

#: Name of the generated declarations file in the FMU's resources.
CONTRACT_FILE = "contract.json"
_CAUSALITY = {c.name: c for c in Fmi2Causality}
_VARIABILITY = {v.name: v for v in Fmi2Variability}


def load_contract(*folders: str | None) -> dict:
    """The packed contract (``contract.json``) from the first of ``folders`` that has it."""
    for folder in folders:
        if folder and os.path.isfile(os.path.join(folder, CONTRACT_FILE)):
            with open(os.path.join(folder, CONTRACT_FILE), encoding="utf-8") as f:
                return json.load(f)
    raise ImportError(f"{CONTRACT_FILE} not found in {[f for f in folders if f]}")


def load_model(slave, equations: str, here: str) -> tuple[object, dict]:
    """The equations module named ``equations`` and the model's contract, both from the
    FMU's resources (or from ``here``, the script's folder, when it runs unpacked)."""
    return (load_resource_module(equations, slave.resources, here),
            load_contract(slave.resources, here))


def variable_names(contract: dict, causality: str, type_: str | None = None) -> list[str]:
    """Names of the contract's variables of ``causality`` (and ``type_``), in
    value-reference order."""
    return [v["name"] for v in contract["variables"]
            if v["causality"] == causality and type_ in (None, v["type"])]


# --- variables of plant scripts without a contract -------------------------------------

def parameter(name: str, description: str, **kwargs) -> Real:
    """A fixed Real parameter."""
    return Real(name, causality=Fmi2Causality.parameter,
                    variability=Fmi2Variability.fixed, description=description, **kwargs)


def input_(name: str, description: str, **kwargs) -> Real:
    """A continuous Real input."""
    return Real(name, causality=Fmi2Causality.input,
                    variability=Fmi2Variability.continuous, description=description, **kwargs)


def output(name: str, description: str, getter) -> Real:
    """A continuous Real output read through ``getter`` (no setter: it is computed)."""
    return Real(name, causality=Fmi2Causality.output,
                    variability=Fmi2Variability.continuous, description=description,
                    getter=getter)


# --- model description -----------------------------------------------------------------

def complete_model_description(root: Element, variables,
                               dependencies: dict[str, list[str]]) -> Element:
    """Replace pythonfmu's ModelStructure by a full one (outputs and InitialUnknowns).

    ``variables`` are the registered variables in value-reference order (their 1-based
    position is their index in the XML); ``dependencies`` maps an output to the inputs it
    depends on directly (direct feedthrough); outputs not listed depend on no input.
    """
    variables = list(variables)
    index = {v.name: str(i + 1) for i, v in enumerate(variables)}
    old = root.find("ModelStructure")
    if old is not None:
        root.remove(old)
    structure = SubElement(root, "ModelStructure")
    outputs = [v for v in variables if v.causality == Fmi2Causality.output]
    if outputs:
        node = SubElement(structure, "Outputs")
        for v in outputs:
            deps = " ".join(index[d] for d in dependencies.get(v.name, ()))
            SubElement(node, "Unknown", {"index": index[v.name], "dependencies": deps})
        node = SubElement(structure, "InitialUnknowns")
        for v in outputs:
            SubElement(node, "Unknown", {"index": index[v.name]})
    return root


# --- checks and errors -----------------------------------------------------------------

def _first_bad(pairs) -> tuple[str, float] | None:
    """The first (name, value) of ``pairs`` whose value is not a finite number, or None."""
    for name, value in pairs:
        try:
            ok = math.isfinite(value)
        except TypeError:
            ok = False
        if not ok:
            return name, value
    return None


def first_non_finite(values: dict[str, float]) -> tuple[str, float] | None:
    """The first (name, value) that is not a finite number, or None."""
    return _first_bad(values.items())


def first_non_finite_getter(outputs) -> tuple[str, float] | None:
    """:func:`first_non_finite` of the outputs ``(name, getter)``, read in that order up
    to the first that is not finite."""
    return _first_bad((name, getter()) for name, getter in outputs)


def first_non_finite_of(names, values) -> tuple[str, float] | None:
    """:func:`first_non_finite` of ``names`` with ``values``: the outputs after every step,
    a state before the law is evaluated.  One sum first, finite only if every value is."""
    try:
        if math.isfinite(sum(values)):
            return None
    except (TypeError, OverflowError):
        pass  # not all numbers: the loop names the first that is not finite
    return _first_bad(zip(names, values, strict=True))


def fail(slave, message: str) -> bool:
    """Log ``message`` as an FMI error, remember it (the instance stops stepping) and
    return False, the value ``do_step`` returns on failure."""
    slave._error = message
    slave.log(message, Fmi2Status.error)
    return False


def step_refusal(slave, current_time: float, step_size: float,
                 inputs: dict[str, float]) -> str | None:
    """Why ``do_step`` must refuse (an earlier error, a non-finite input, a bad step), or
    None."""
    if slave._error:
        return f"{slave._error}; cannot step at t = {current_time} s before a reset"
    bad = first_non_finite(inputs)
    if bad is not None:
        return f"input {bad[0]} = {bad[1]} is not finite at t = {current_time} s"
    if not (math.isfinite(step_size) and step_size >= 0.0):
        return (f"communication step {step_size} is not a finite number >= 0 at "
                f"t = {current_time} s")
    return None


def substep_refusal(equations, current_time: float, step_size: float,
                    max_step: float) -> str | None:
    """Why a step of ``step_size`` (finite, >= 0) cannot be split into RK4 sub-steps of
    ``max_step`` by the sub-step rule of the FMU's ``equations`` module
    (``substep_count``, limit ``MAX_SUBSTEPS``), or None."""
    if equations.substep_count(step_size, max_step) >= 0:
        return None
    if not max_step > 0.0:
        return f"max_step = {max_step} must be > 0 at t = {current_time} s"
    return (f"step h = {step_size} at t = {current_time} needs {step_size / max_step:g} "
            f"RK4 sub-steps of max_step = {max_step}: not a number in (0, "
            f"{equations.MAX_SUBSTEPS:g}]")


def plant_step(slave, current_time: float, step_size: float, advance, equations) -> bool:
    """``do_step`` of a plant driven by the rates (u1, u2) = (equilibrium_rate,
    stiffness_rate) held over the step: refuse as :func:`step_refusal` and
    :func:`substep_refusal` (with the plant's ``equations`` module) say (logged, latched),
    take h = 0 as done, else return ``advance(current_time, step_size, u1, u2)``, the
    model's own step."""
    u1, u2, max_step = slave.equilibrium_rate, slave.stiffness_rate, slave.max_step
    why = (step_refusal(slave, current_time, step_size,
                        {"equilibrium_rate": u1, "stiffness_rate": u2})
           or substep_refusal(equations, current_time, step_size, max_step))
    if why is not None:
        return fail(slave, why)
    if step_size == 0.0:
        return True
    return advance(current_time, step_size, u1, u2)


def save_fields(state: dict, slave, names: tuple[str, ...]) -> dict:
    """``state`` (pythonfmu's saved variables) with the instance fields ``names`` added;
    sequences are copied as lists, since pythonfmu serialises a state as JSON."""
    for name in names:
        value = getattr(slave, name)
        state[name] = list(value) if isinstance(value, (list, tuple)) else value
    return state


# --- the guarded slave: FMI state machine and no-raise guard ----------------------------
#
# pythonfmu 0.7 turns any exception raised in our code into fmi2Fatal and then crashes
# the host on its next call, and only ``do_step`` can report failure (False, which it
# returns as fmi2Discard).  :class:`GuardedSlave` therefore owns every FMI entry point
# pythonfmu calls: it tracks the FMI 2.0 phase, refuses calls out of order, unknown value
# references, a fixed parameter set after initialisation, a foreign or corrupt FMU state,
# and turns every exception into a logged error that latches the instance (``_error``),
# so the next ``do_step`` returns False.  What pythonfmu leaves impossible: the refused
# non-step call itself still returns fmi2OK (with the error logged; getters answer NaN),
# and the GUID never reaches Python, so a wrong GUID is not detected.

#: Phases of an instance, as in the FMI 2.0 co-simulation state machine.
INSTANTIATED, INITIALISATION, STEP_COMPLETE, TERMINATED = ("instantiated", "initialisation",
                                                           "stepComplete", "terminated")
#: Key of the model identity in a saved FMU state (a foreign state lacks or differs in it).
STATE_TAG = "_vsa_fmu"


def _absorb(slave, where: str, exc: BaseException) -> None:
    """Latch an exception that must not reach pythonfmu.

    A KeyboardInterrupt (SIGINT in a host that shares our interpreter) cannot be raised
    through pythonfmu either: it is logged as "<call> interrupted (SIGINT)" and latches
    the instance, and our co-simulation master raises KeyboardInterrupt on that message.
    """
    if isinstance(exc, KeyboardInterrupt):
        _latch(slave, f"{where} interrupted (SIGINT)")
        return
    _latch(slave, f"{where} failed: {type(exc).__name__}: {exc}")


def _latch(slave, message: str) -> None:
    """Log ``message`` as an error and stop the instance from stepping until a reset."""
    if not getattr(slave, "_error", ""):
        slave._error = message
    slave.log(message, Fmi2Status.error)


def refuse_set(slave, message: str) -> None:
    """Refuse a setter's value: log ``message`` once as an error, keep the stored value,
    and latch the instance (the next ``do_step`` returns False).

    The native FMUs answer such a set with fmi2Error; pythonfmu 0.7 makes a setter
    return fmi2OK (or fmi2Fatal if it raised), so the latch is the closest it allows.
    """
    _latch(slave, message)


def _guarded_getter(kind: str, blank):
    """pythonfmu's ``get_<kind>``, with an unknown reference a logged error, not a raise."""
    inner = getattr(Fmi2Slave, f"get_{kind}")
    where = f"fmi2Get{kind.title()}"

    def get(self, vrs):
        try:
            return inner(self, vrs)
        except BaseException as exc:  # noqa: BLE001 - pythonfmu must never see it
            _absorb(self, where, exc)
            return [blank] * len(vrs)

    get.__name__ = f"get_{kind}"
    return get


def _guarded_setter(kind: str):
    """pythonfmu's ``set_<kind>``, refusing a fixed parameter after initialisation and
    with an unknown reference a logged error, not a raise."""
    inner = getattr(Fmi2Slave, f"set_{kind}")
    where = f"fmi2Set{kind.title()}"

    def set_(self, vrs, values):
        if self._phase not in (INSTANTIATED, INITIALISATION) and any(
                vr in self._fixed_parameters for vr in vrs):
            return _latch(self, f"{where}: a fixed parameter cannot change in phase "
                                f"{self._phase}")
        try:
            inner(self, vrs, values)
        except BaseException as exc:  # noqa: BLE001 - pythonfmu must never see it
            _absorb(self, where, exc)
        return None

    set_.__name__ = f"set_{kind}"
    return set_


def _safe_from_bytes(data):
    """pythonfmu's state from bytes; a corrupt one is a state the guard refuses."""
    try:
        state = Fmi2Slave._fmu_state_from_bytes(data)
    except BaseException as exc:  # noqa: BLE001 - pythonfmu must never see it
        return {"_invalid": f"corrupt serialised state ({type(exc).__name__})"}
    return state if isinstance(state, dict) else {"_invalid": "corrupt serialised state"}


#: The FMI entry points :class:`GuardedSlave` owns, each with what a model implements
#: instead (a subclass that overrides one is refused: it would bypass the guard).
GUARDED = {
    "setup_experiment": "setup()", "enter_initialization_mode": "enter_initialisation()",
    "exit_initialization_mode": "exit_initialisation()", "do_step": "step()",
    "terminate": "finish()", "_get_fmu_state": "save_state()",
    "_set_fmu_state": "restore_state()", "_fmu_state_from_bytes": "restore_state()",
    **{f"{op}_{kind}": "the variable's getter or setter" for op in ("get", "set")
       for kind in ("real", "integer", "boolean", "string")},
}


class GuardedSlave(Fmi2Slave):
    """A pythonfmu slave whose FMI entry points follow the FMI 2.0 state machine and
    never raise (see the section comment above).

    A model subclasses it as it would subclass ``Fmi2Slave``, but implements hooks in
    place of the entry points pythonfmu calls: ``step(current_time, step_size)`` (the
    model's ``do_step``, abstract), ``setup(start_time, stop_time, tolerance)``,
    ``enter_initialisation()``, ``exit_initialisation()``, ``finish()`` (terminate),
    ``save_state()`` and ``restore_state(state)`` (pythonfmu's variables by default).
    Overriding an entry point itself is a TypeError at class creation: it would bypass
    the guard.  The model declares its variables (:meth:`declare_variables`, or
    ``register_variable``) and then calls :meth:`guard_variables` last in ``__init__``.

    Reals are read and set through tables built by :meth:`guard_variables` (pythonfmu
    checks every variable's type on every call); a model that has ``_output_values()``
    (its outputs in value-reference order, as the getters read them) is probed after each
    step through it, at once.
    """

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        for name, instead in GUARDED.items():
            if name in cls.__dict__:
                raise TypeError(f"{cls.__name__} overrides {name}, which GuardedSlave "
                                f"guards: implement {instead} instead")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._phase = INSTANTIATED
        self._error = ""
        self._model_description = None

    # -- what a model declares -----------------------------------------------------------
    def declare_variables(self, contract: dict, accessors: dict) -> None:
        """Register every contract variable in value-reference order.

        ``accessors`` maps a name to ``(getter, setter)`` (setter None for outputs); a
        variable not in it is stored as an attribute holding its start value.  Every
        output needs a getter.  The slave then reports the generated model description.
        """
        for v in contract["variables"]:
            name = v["name"]
            getter, setter = accessors.get(name, (None, None))
            if getter is None:
                if v["causality"] == "output":
                    raise ValueError(f"output {name} of {contract['name']} has no getter")
                setattr(self, name, v["start"])
            kind = Boolean if v["type"] == "Boolean" else Real
            self.register_variable(kind(name, causality=_CAUSALITY[v["causality"]],
                                        variability=_VARIABILITY[v["variability"]],
                                        description=v["description"], getter=getter,
                                        setter=setter))
        self._model_description = contract["model_description"]

    def to_xml(self, model_options=None):
        """The generated model description of :meth:`declare_variables`, else
        pythonfmu's."""
        if self._model_description is not None:
            return fromstring(self._model_description.encode("utf-8"))
        return super().to_xml({} if model_options is None else model_options)

    def guard_variables(self, get_blocks: dict | None = None,
                        set_blocks: dict | None = None) -> None:
        """Build the guard's tables from the registered variables (call it last in
        ``__init__``): the Real getters and setters by value reference, the fixed
        parameters, the outputs the after-step probe reads and the state's identity.

        ``get_blocks`` and ``set_blocks`` map a tuple of variable names, as a master
        exchanges them every step, to one function that reads them all (returning their
        values in that order) or sets them all (taking the values in that order).  A call
        with exactly those references goes to it; it must do what the getters or setters
        one by one do.
        """
        variables = self.vars
        self._real_getters = {vr: v.getter for vr, v in variables.items() if isinstance(v, Real)}
        self._real_setters = {vr: v.setter for vr, v in variables.items() if isinstance(v, Real)}
        vr_of = {v.name: vr for vr, v in variables.items()}
        self._real_get_blocks = {tuple(vr_of[n] for n in names): f
                                 for names, f in (get_blocks or {}).items()}
        self._real_set_blocks = {tuple(vr_of[n] for n in names): f
                                 for names, f in (set_blocks or {}).items()}
        self._fixed_parameters = {
            vr for vr, v in variables.items() if v.causality == Fmi2Causality.parameter
            and v.variability in (Fmi2Variability.fixed, Fmi2Variability.constant)}
        self._probe_outputs = [(v.name, v.getter) for v in variables.values()
                               if v.causality == Fmi2Causality.output and isinstance(v, Real)]
        self._probe_names = [name for name, _ in self._probe_outputs]
        # the probe reads the outputs as their getters do, in order: through the model's
        # _output_values() (all at once) where it has one, else getter by getter
        self._probe_values = getattr(self, "_output_values", None)
        self._state_tag = (f"{type(self).__name__}:"
                     f"{sorted((vr, v.name) for vr, v in variables.items())}")

    # -- hooks a model implements --------------------------------------------------------
    def setup(self, start_time, stop_time=None, tolerance=None) -> None:
        """The model's setupExperiment (nothing by default)."""

    def enter_initialisation(self) -> None:
        """The model's enterInitializationMode (nothing by default)."""

    def exit_initialisation(self) -> None:
        """The model's exitInitializationMode (nothing by default)."""

    @abstractmethod
    def step(self, current_time, step_size) -> bool:
        """The model's doStep: True if it advanced, False (with an error logged) if not."""

    def finish(self) -> None:
        """The model's terminate (nothing by default)."""

    def save_state(self) -> dict:
        """The model's FMU state (pythonfmu's: every variable by its getter)."""
        return Fmi2Slave._get_fmu_state(self)

    def restore_state(self, state: dict) -> None:
        """Restore :meth:`save_state`'s state (pythonfmu's: setters, else attributes)."""
        Fmi2Slave._set_fmu_state(self, state)

    # -- the FMI entry points pythonfmu calls --------------------------------------------
    def _phase_call(self, name: str, phases, then, hook, *args):
        """``hook(*args)`` if the phase is one of ``phases`` (then move to ``then``), else a
        latched refusal; never raising."""
        if self._phase not in phases:
            return _latch(self, f"{name} not allowed in phase {self._phase}")
        try:
            result = hook(*args)
        except BaseException as exc:  # noqa: BLE001 - pythonfmu must never see it
            return _absorb(self, name, exc)
        if then is not None:
            self._phase = then
        return result

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        return self._phase_call("setup_experiment", (INSTANTIATED,), None, self.setup,
                                start_time, stop_time, tolerance)

    def enter_initialization_mode(self):
        return self._phase_call("enter_initialization_mode", (INSTANTIATED,),
                                INITIALISATION, self.enter_initialisation)

    def exit_initialization_mode(self):
        return self._phase_call("exit_initialization_mode", (INITIALISATION,),
                                STEP_COMPLETE, self.exit_initialisation)

    def terminate(self):
        return self._phase_call("terminate", (STEP_COMPLETE, INITIALISATION), TERMINATED,
                                self.finish)

    def do_step(self, current_time, step_size):
        """``step`` in phase stepComplete only, never raising, and False (logged)
        where an output is not finite after the step (as the native glue)."""
        if self._phase != STEP_COMPLETE:
            return fail(self, f"do_step not allowed in phase {self._phase}")
        try:
            if not self.step(current_time, step_size):
                return False
            bad = self._probe()
        except BaseException as exc:  # noqa: BLE001 - pythonfmu must never see it
            _absorb(self, "do_step", exc)
            return False
        if bad is not None:
            return fail(self, f"do_step: {bad[0]} = {bad[1]} is not finite after the "
                              f"step from t = {current_time} by h = {step_size} (inputs or "
                              f"parameters too extreme)")
        return True

    def _probe(self):
        """The first non-finite output after a step, or None."""
        if self._probe_values is None:
            return first_non_finite_getter(self._probe_outputs)
        return first_non_finite_of(self._probe_names, self._probe_values())

    def get_real(self, vrs):
        try:
            return self._read_reals(vrs)
        except BaseException as exc:  # noqa: BLE001 - pythonfmu must never see it
            _absorb(self, "fmi2GetReal", exc)
            return [math.nan] * len(vrs)

    def _read_reals(self, vrs):
        block = self._real_get_blocks.get(tuple(vrs))
        if block is not None:
            return list(map(float, block()))
        getters = self._real_getters
        try:
            return [float(getters[vr]()) for vr in vrs]
        except KeyError as exc:
            raise TypeError(f"Variable with valueReference={exc} is not of type Real!") from None

    def set_real(self, vrs, values):
        phase, fixed = self._phase, self._fixed_parameters
        if phase not in (INSTANTIATED, INITIALISATION) and not fixed.isdisjoint(vrs):
            late = next(vr for vr in vrs if vr in fixed)
            return _latch(self, f"fmi2SetReal: {self.vars[late].name} is a fixed "
                                f"parameter; it cannot change in phase {phase}")
        if phase == TERMINATED:
            return _latch(self, "fmi2SetReal not allowed in phase terminated")
        try:
            self._write_reals(vrs, values)
        except BaseException as exc:  # noqa: BLE001 - pythonfmu must never see it
            _absorb(self, "fmi2SetReal", exc)
        return None

    def _write_reals(self, vrs, values):
        """Set the Reals all or nothing: an unknown reference is refused before any value
        is set, and a value a setter refuses puts back the ones set before it."""
        setters = self._real_setters
        for vr in vrs:
            if vr not in setters:
                raise TypeError(f"Variable with valueReference={vr} is not a settable Real!")
        getters = self._real_getters
        old = [getters[vr]() if vr in getters else None for vr in vrs]
        block = self._real_set_blocks.get(tuple(vrs))
        done = 0
        try:
            if block is not None and len(values) == len(vrs):
                done = len(vrs)
                return block(values)
            for vr, value in zip(vrs, values, strict=False):
                done += 1
                setters[vr](value)
        except BaseException:
            for vr, value in reversed(list(zip(vrs[:done], old[:done], strict=True))):
                if value is not None:
                    setters[vr](value)
            raise
        return None

    get_integer = _guarded_getter("integer", 0)
    set_integer = _guarded_setter("integer")
    get_boolean = _guarded_getter("boolean", False)
    set_boolean = _guarded_setter("boolean")
    get_string = _guarded_getter("string", "")
    set_string = _guarded_setter("string")

    def _get_fmu_state(self):
        try:
            state = dict(self.save_state())
        except BaseException as exc:  # noqa: BLE001 - pythonfmu must never see it
            _absorb(self, "fmi2GetFMUstate", exc)
            state = {}
        state[STATE_TAG] = self._state_tag
        state["_phase"] = self._phase
        return state

    def _set_fmu_state(self, state):
        if not isinstance(state, dict) or state.get(STATE_TAG) != self._state_tag:
            why = state.get("_invalid") if isinstance(state, dict) else None
            return _latch(self, f"fmi2SetFMUstate: {why or 'not a state of this FMU'}")
        state = dict(state)
        del state[STATE_TAG]
        phase = state.pop("_phase", None)
        if phase not in (INSTANTIATED, INITIALISATION, STEP_COMPLETE, TERMINATED):
            return _latch(self, f"fmi2SetFMUstate: corrupt phase {phase!r}")
        try:
            self.restore_state(state)
        except BaseException as exc:  # noqa: BLE001 - pythonfmu must never see it
            if isinstance(exc, KeyboardInterrupt):
                return _absorb(self, "fmi2SetFMUstate", exc)
            return _latch(self, f"fmi2SetFMUstate: corrupt state ({exc})")
        self._phase = phase
        return None

    # pythonfmu calls this one on the class
    _fmu_state_from_bytes = staticmethod(_safe_from_bytes)
