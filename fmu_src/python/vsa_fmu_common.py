"""FMI glue shared by the pythonfmu FMUs of vsa-embody (packed into each FMU as a resource).

Standard library and pythonfmu only.  Our FMUs declare their variables from the contract
(:func:`declare_variables` reads ``contract.json``, generated from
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
``do_step`` return False (pythonfmu reports that as fmi2Discard).
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import math
import os
import sys
from xml.etree.ElementTree import Element, SubElement, fromstring

from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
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


def declare_variables(slave, contract: dict, accessors: dict) -> None:
    """Register every contract variable on ``slave`` in value-reference order.

    ``accessors`` maps a name to ``(getter, setter)`` (setter None for outputs); a variable
    not in it is stored as an attribute of ``slave`` holding its start value.  Every output
    needs a getter.  The slave then reports the generated model description.
    """
    for v in contract["variables"]:
        name = v["name"]
        getter, setter = accessors.get(name, (None, None))
        if getter is None:
            if v["causality"] == "output":
                raise ValueError(f"output {name} of {contract['name']} has no getter")
            setattr(slave, name, v["start"])
        kind = Boolean if v["type"] == "Boolean" else Real
        slave.register_variable(kind(name, causality=_CAUSALITY[v["causality"]],
                                     variability=_VARIABILITY[v["variability"]],
                                     description=v["description"], getter=getter,
                                     setter=setter))
    description = contract["model_description"]
    slave.to_xml = lambda model_options=None: fromstring(description.encode("utf-8"))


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


#: Most RK4 sub-steps one ``do_step`` of a plant takes (as VSA_MAX_SUBSTEPS in C).
MAX_SUBSTEPS = 1e8


def step_refusal(slave, current_time: float, step_size: float,
                 inputs: dict[str, float], max_step: float | None = None) -> str | None:
    """Why ``do_step`` must refuse (an earlier error, a non-finite input, a bad step, a
    ``max_step`` that is not > 0 or needs more than :data:`MAX_SUBSTEPS`), or None."""
    if slave._error:
        return f"{slave._error}; cannot step at t = {current_time} s before a reset"
    bad = first_non_finite(inputs)
    if bad is not None:
        return f"input {bad[0]} = {bad[1]} is not finite at t = {current_time} s"
    if not (math.isfinite(step_size) and step_size >= 0.0):
        return (f"communication step {step_size} is not a finite number >= 0 at "
                f"t = {current_time} s")
    if max_step is not None and not (max_step > 0.0 and step_size / max_step <= MAX_SUBSTEPS):
        return (f"step h = {step_size} at t = {current_time} needs {step_size / max_step:g} "
                f"RK4 sub-steps of max_step = {max_step}: not a number in (0, "
                f"{MAX_SUBSTEPS:g}]") if max_step > 0.0 else (
                f"max_step = {max_step} must be > 0 at t = {current_time} s")
    return None


def plant_step(slave, current_time: float, step_size: float, advance) -> bool:
    """``do_step`` of a plant driven by the rates (u1, u2) = (equilibrium_rate,
    stiffness_rate) held over the step: refuse as :func:`step_refusal` says (logged,
    latched), take h = 0 as done, else return ``advance(current_time, step_size, u1,
    u2)``, the model's own step."""
    u1, u2, max_step = slave.equilibrium_rate, slave.stiffness_rate, slave.max_step
    why = step_refusal(slave, current_time, step_size,
                       {"equilibrium_rate": u1, "stiffness_rate": u2}, max_step=max_step)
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


def fast_real_access(slave, get_blocks: dict | None = None,
                     set_blocks: dict | None = None) -> None:
    """Replace pythonfmu's get_real/set_real on ``slave`` by table look-ups.

    pythonfmu checks the type of every variable on every call; the FMUs call this at the
    end of ``__init__`` (after registering all variables), which keeps the same behaviour
    (TypeError for a non-Real reference) at a fraction of the cost per step.

    ``get_blocks`` and ``set_blocks`` map a tuple of variable names, as a master exchanges
    them every step, to one function that reads them all (returning their values in that
    order) or sets them all (taking the values in that order).  A call with exactly those
    references goes to it; it must do what the getters or setters one by one do.
    """
    getters = {vr: v.getter for vr, v in slave.vars.items() if isinstance(v, Real)}
    setters = {vr: v.setter for vr, v in slave.vars.items() if isinstance(v, Real)}
    vr_of = {v.name: vr for vr, v in slave.vars.items()}
    get_block = {tuple(vr_of[n] for n in names): f for names, f in (get_blocks or {}).items()}
    set_block = {tuple(vr_of[n] for n in names): f for names, f in (set_blocks or {}).items()}

    def get_real(vrs):
        block = get_block.get(tuple(vrs))
        if block is not None:
            return list(map(float, block()))
        try:
            return [float(getters[vr]()) for vr in vrs]
        except KeyError as exc:
            raise TypeError(f"Variable with valueReference={exc} is not of type Real!") from None

    def set_real(vrs, values):
        block = set_block.get(tuple(vrs))
        if block is not None and len(values) == len(vrs):
            return block(values)
        for vr, value in zip(vrs, values, strict=False):
            setter = setters.get(vr)
            if setter is None:
                raise TypeError(f"Variable with valueReference={vr} is not a settable Real!")
            setter(value)
        return None

    slave.get_real = get_real
    slave.set_real = set_real
    guard(slave)  # every FMU calls this last in __init__: the state machine comes with it


# --- FMI state machine and no-raise guard ----------------------------------------------
#
# pythonfmu 0.7 turns any exception raised in our code into fmi2Fatal and then crashes
# the host on its next call, and only ``do_step`` can report failure (False, which it
# returns as fmi2Discard).  :func:`guard` therefore wraps every FMI entry point of an
# instance: it tracks the FMI 2.0 phase, refuses calls out of order, unknown value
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


def _fixed_parameters(slave) -> set[int]:
    return {vr for vr, v in slave.vars.items()
            if v.causality == Fmi2Causality.parameter
            and v.variability in (Fmi2Variability.fixed, Fmi2Variability.constant)}


def guard(slave) -> None:
    """Wrap ``slave``'s FMI entry points in the state machine and no-raise guard above."""
    tag = f"{type(slave).__name__}:{sorted((vr, v.name) for vr, v in slave.vars.items())}"
    fixed = _fixed_parameters(slave)
    outputs = [(v.name, v.getter) for v in slave.vars.values()
               if v.causality == Fmi2Causality.output and isinstance(v, Real)]
    names = [name for name, _ in outputs]
    # the probe reads the outputs as their getters do, in order: through the model's
    # _output_values() (all at once) where it has one, else getter by getter
    output_values = getattr(slave, "_output_values", None)

    def probe():
        """The first non-finite output after a step, or None."""
        if output_values is None:
            return first_non_finite_getter(outputs)
        return first_non_finite_of(names, output_values())
    slave._phase = INSTANTIATED
    allowed = {  # method -> phases it may be called in
        "setup_experiment": {INSTANTIATED},
        "enter_initialization_mode": {INSTANTIATED},
        "exit_initialization_mode": {INITIALISATION},
        "do_step": {STEP_COMPLETE},
        "terminate": {STEP_COMPLETE, INITIALISATION},
    }
    after = {"enter_initialization_mode": INITIALISATION,
             "exit_initialization_mode": STEP_COMPLETE, "terminate": TERMINATED}

    def phase_call(name: str):
        inner, phases, then = getattr(slave, name), allowed[name], after.get(name)

        def call(*args):
            if slave._phase not in phases:
                return _latch(slave, f"{name} not allowed in phase {slave._phase}")
            try:
                result = inner(*args)
            except BaseException as exc:  # noqa: BLE001 - pythonfmu must never see it
                return _absorb(slave, name, exc)
            if then is not None:
                slave._phase = then
            return result

        setattr(slave, name, call)

    for name in allowed:
        if name != "do_step":
            phase_call(name)
    inner_step = slave.do_step

    def do_step(current_time, step_size):
        """``do_step`` in phase stepComplete only, never raising, and False (logged)
        where an output is not finite after the step (as the native glue)."""
        if slave._phase not in allowed["do_step"]:
            return fail(slave, f"do_step not allowed in phase {slave._phase}")
        try:
            if not inner_step(current_time, step_size):
                return False
            bad = probe()
        except BaseException as exc:  # noqa: BLE001 - pythonfmu must never see it
            _absorb(slave, "do_step", exc)
            return False
        if bad is not None:
            return fail(slave, f"do_step: {bad[0]} = {bad[1]} is not finite after the "
                               f"step from t = {current_time} by h = {step_size} (inputs or "
                               f"parameters too extreme)")
        return True

    slave.do_step = do_step

    get_real, set_real = slave.get_real, slave.set_real

    def safe_get_real(vrs):
        try:
            return get_real(vrs)
        except BaseException as exc:  # noqa: BLE001
            _absorb(slave, "fmi2GetReal", exc)
            return [math.nan] * len(vrs)

    def safe_set_real(vrs, values):
        if slave._phase not in (INSTANTIATED, INITIALISATION) and not fixed.isdisjoint(vrs):
            late = next(vr for vr in vrs if vr in fixed)
            return _latch(slave, f"fmi2SetReal: {slave.vars[late].name} is a fixed "
                                 f"parameter; it cannot change in phase {slave._phase}")
        if slave._phase == TERMINATED:
            return _latch(slave, "fmi2SetReal not allowed in phase terminated")
        try:
            set_real(vrs, values)
        except BaseException as exc:  # noqa: BLE001
            _absorb(slave, "fmi2SetReal", exc)
        return None

    slave.get_real, slave.set_real = safe_get_real, safe_set_real
    for kind in ("integer", "boolean", "string"):
        _guard_accessors(slave, kind, fixed)

    get_state, set_state = slave._get_fmu_state, slave._set_fmu_state

    def safe_get_state():
        try:
            state = dict(get_state())
        except BaseException as exc:  # noqa: BLE001
            _absorb(slave, "fmi2GetFMUstate", exc)
            state = {}
        state[STATE_TAG] = tag
        state["_phase"] = slave._phase
        return state

    def safe_set_state(state):
        if not isinstance(state, dict) or state.get(STATE_TAG) != tag:
            why = state.get("_invalid") if isinstance(state, dict) else None
            return _latch(slave, f"fmi2SetFMUstate: {why or 'not a state of this FMU'}")
        state = dict(state)
        del state[STATE_TAG]
        phase = state.pop("_phase", None)
        if phase not in (INSTANTIATED, INITIALISATION, STEP_COMPLETE, TERMINATED):
            return _latch(slave, f"fmi2SetFMUstate: corrupt phase {phase!r}")
        try:
            set_state(state)
        except BaseException as exc:  # noqa: BLE001
            if isinstance(exc, KeyboardInterrupt):
                return _absorb(slave, "fmi2SetFMUstate", exc)
            return _latch(slave, f"fmi2SetFMUstate: corrupt state ({exc})")
        slave._phase = phase
        return None

    slave._get_fmu_state, slave._set_fmu_state = safe_get_state, safe_set_state
    cls = type(slave)
    if not getattr(cls, "_vsa_guarded", False):  # pythonfmu calls this one on the class
        cls._fmu_state_from_bytes = staticmethod(_safe_from_bytes(cls._fmu_state_from_bytes))
        cls._vsa_guarded = True


def _safe_from_bytes(inner):
    def from_bytes(data):
        try:
            state = inner(data)
        except BaseException as exc:  # noqa: BLE001
            return {"_invalid": f"corrupt serialised state ({type(exc).__name__})"}
        return state if isinstance(state, dict) else {"_invalid": "corrupt serialised state"}
    return from_bytes


def _guard_accessors(slave, kind: str, fixed: set[int]) -> None:
    """Non-Real getters and setters: unknown references are logged errors, not raises."""
    getter, setter = getattr(slave, f"get_{kind}"), getattr(slave, f"set_{kind}")
    blank = {"integer": 0, "boolean": False, "string": ""}[kind]

    def safe_get(vrs):
        try:
            return getter(vrs)
        except BaseException as exc:  # noqa: BLE001
            _absorb(slave, f"fmi2Get{kind.title()}", exc)
            return [blank] * len(vrs)

    def safe_set(vrs, values):
        if slave._phase not in (INSTANTIATED, INITIALISATION) and any(vr in fixed for vr in vrs):
            return _latch(slave, f"fmi2Set{kind.title()}: a fixed parameter cannot change in "
                                 f"phase {slave._phase}")
        try:
            setter(vrs, values)
        except BaseException as exc:  # noqa: BLE001
            _absorb(slave, f"fmi2Set{kind.title()}", exc)
        return None

    setattr(slave, f"get_{kind}", safe_get)
    setattr(slave, f"set_{kind}", safe_set)
