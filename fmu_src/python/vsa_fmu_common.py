"""FMI glue shared by the pythonfmu FMUs of vsa-embody (packed into each FMU as a resource).

Standard library and pythonfmu only.  What pythonfmu 0.7 cannot write itself is added here:
variable units with their ``UnitDefinitions`` and a complete ``ModelStructure`` (output
dependencies and ``InitialUnknowns``), so the model descriptions validate with fmpy.  The
equations are not here: they are :mod:`equations` (``vsa_embody/model/equations.py``), loaded from
the FMU's resources by :func:`load_resource_module`.

pythonfmu turns a Python exception inside an FMI call into fmi2Fatal and discards the
instance, so the FMUs never raise: they log an error through the FMI logger and make
``do_step`` return False (pythonfmu reports that as fmi2Discard).
"""

from __future__ import annotations

import hashlib
import importlib.util
import math
import os
import sys
from xml.etree.ElementTree import Element, SubElement

from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Boolean, Real

#: SI units used by the FMUs as exponents of (kg, m, s).
UNITS: dict[str, tuple[int, int, int]] = {
    "kg": (1, 0, 0),
    "m": (0, 1, 0),
    "s": (0, 0, 1),
    "m/s": (0, 1, -1),
    "m/s2": (0, 1, -2),
    "N": (1, 1, -2),
    "N/m": (1, 0, -2),
    "N/(m.s)": (1, 0, -3),
    "1/s": (0, 0, -1),
    "m2.s": (0, 2, 1),
    "N2.s/m2": (2, 0, -3),
    "W": (1, 2, -3),
    "J": (1, 2, -2),
}


def coefficient_unit(i: int) -> str:
    """Unit of the coefficient c_i of phi(x1) = sum c_i x1^i: m^(1-i)/s2."""
    if i == 0:
        return "m/s2"
    if i == 1:
        return "1/s2"
    if i == 2:
        return "1/(m.s2)"
    return f"1/(m{i - 1}.s2)"


for _i in range(1, 8):
    UNITS[coefficient_unit(_i)] = (0, 1 - _i, -2)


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


# --- variables with units --------------------------------------------------------------

class UnitReal(Real):
    """A pythonfmu Real that also writes ``unit`` into its ``<Real>`` element."""

    def __init__(self, name: str, unit: str | None = None, **kwargs):
        super().__init__(name, **kwargs)
        if unit is not None and unit not in UNITS:
            raise ValueError(f"unit {unit!r} of {name} has no definition in UNITS")
        self.unit = unit

    def to_xml(self) -> Element:
        node = super().to_xml()
        if self.unit is not None:
            node.find("Real").set("unit", self.unit)
        return node


def parameter(name: str, description: str, unit: str | None = None, **kwargs) -> UnitReal:
    """A fixed Real parameter."""
    return UnitReal(name, unit=unit, causality=Fmi2Causality.parameter,
                    variability=Fmi2Variability.fixed, description=description, **kwargs)


def boolean_parameter(name: str, description: str, **kwargs) -> Boolean:
    """A fixed Boolean parameter."""
    return Boolean(name, causality=Fmi2Causality.parameter,
                   variability=Fmi2Variability.fixed, description=description, **kwargs)


def input_(name: str, description: str, unit: str | None = None, **kwargs) -> UnitReal:
    """A continuous Real input."""
    return UnitReal(name, unit=unit, causality=Fmi2Causality.input,
                    variability=Fmi2Variability.continuous, description=description, **kwargs)


def output(name: str, description: str, getter, unit: str | None = None) -> UnitReal:
    """A continuous Real output read through ``getter`` (no setter: it is computed)."""
    return UnitReal(name, unit=unit, causality=Fmi2Causality.output,
                    variability=Fmi2Variability.continuous, description=description,
                    getter=getter)


# --- model description -----------------------------------------------------------------

def complete_model_description(root: Element, variables, dependencies: dict[str, list[str]]
                               ) -> Element:
    """Add UnitDefinitions and a full ModelStructure to pythonfmu's model description.

    ``variables`` are the registered variables in value-reference order (their 1-based
    position is their index in the XML); ``dependencies`` maps an output to the inputs it
    depends on directly (direct feedthrough); outputs not listed depend on no input.
    """
    variables = list(variables)
    index = {v.name: str(i + 1) for i, v in enumerate(variables)}
    used = sorted({v.unit for v in variables if getattr(v, "unit", None)})
    if used:
        units = Element("UnitDefinitions")
        for name in used:
            unit = SubElement(units, "Unit", {"name": name})
            base = {k: str(e) for k, e in zip(("kg", "m", "s"), UNITS[name], strict=True) if e}
            SubElement(unit, "BaseUnit", base)
        children = list(root)
        position = 1 + max(i for i, c in enumerate(children) if c.tag == "CoSimulation")
        root.insert(position, units)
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

def first_non_finite(values: dict[str, float]) -> tuple[str, float] | None:
    """The first (name, value) that is not a finite number, or None."""
    for name, value in values.items():
        try:
            ok = math.isfinite(value)
        except TypeError:
            ok = False
        if not ok:
            return name, value
    return None


def fail(slave, message: str) -> bool:
    """Log ``message`` as an FMI error, remember it (the instance stops stepping) and
    return False, the value ``do_step`` returns on failure."""
    slave._error = message
    slave.log(message, Fmi2Status.error)
    return False


def step_refusal(slave, current_time: float, step_size: float,
                 inputs: dict[str, float]) -> str | None:
    """Why ``do_step`` must refuse (an earlier error, a non-finite input, a bad step), or None."""
    if slave._error:
        return f"{slave._error}; cannot step at t = {current_time} s before a reset"
    bad = first_non_finite(inputs)
    if bad is not None:
        return f"input {bad[0]} = {bad[1]} is not finite at t = {current_time} s"
    if not (math.isfinite(step_size) and step_size >= 0.0):
        return (f"communication step {step_size} is not a finite number >= 0 at "
                f"t = {current_time} s")
    return None


def fast_real_access(slave) -> None:
    """Replace pythonfmu's get_real/set_real on ``slave`` by table look-ups.

    pythonfmu checks the type of every variable on every call; the FMUs call this at the
    end of ``__init__`` (after registering all variables), which keeps the same behaviour
    (TypeError for a non-Real reference) at a fraction of the cost per step.
    """
    getters = {vr: v.getter for vr, v in slave.vars.items() if isinstance(v, Real)}
    setters = {vr: v.setter for vr, v in slave.vars.items() if isinstance(v, Real)}

    def get_real(vrs):
        try:
            return [float(getters[vr]()) for vr in vrs]
        except KeyError as exc:
            raise TypeError(f"Variable with valueReference={exc} is not of type Real!") from None

    def set_real(vrs, values):
        for vr, value in zip(vrs, values, strict=False):
            setter = setters.get(vr)
            if setter is None:
                raise TypeError(f"Variable with valueReference={vr} is not a settable Real!")
            setter(value)

    slave.get_real = get_real
    slave.set_real = set_real
