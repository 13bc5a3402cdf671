"""SSP 1.0 packages of the closed loop, so any SSP tool runs our system as one unit.

An ``.ssp`` is a zip holding ``SystemStructure.ssd`` (the two components, their connectors
and the six connections plant -> controller -> plant), the two FMUs under ``resources/`` and
a parameter set ``resources/paper.ssv`` for the paper's case (x3° its line-search optimum,
:mod:`vsa_embody.fmubuild.optimum`, x4° on the manifold; how each host applies it:
:data:`HOST_NOTE`).  SSP 1.0 because fmpy 0.3.32 reads only that version; the parameters are a
parameter set (bound by the SSD and shipped as a file) because fmpy's ``simulate_ssp``
ignores inline bindings and takes a ``parameter_set`` argument instead::

    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv
    ssv = read_ssv("VsaClosedLoop.ssp", resource="resources/paper.ssv")
    r = simulate_ssp("VsaClosedLoop.ssp", stop_time=100, step_size=1e-3, parameter_set=ssv)
    r["controller.cost"][-1]
"""

from __future__ import annotations

import math
import os
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, indent, register_namespace, tostring

from .. import defaults as D
from ..atomic import output_mode
from ..contract import contract as load_contract
from ..contract import model_names
from ..cosim.wiring import (
    PLANT_INPUTS,
    PLANT_OUTPUTS,
    controller_start_values,
    motion_from_parameters,
    plant_start_values,
)
from ..errors import ProblemError
from ..fmus import CONTROLLER
from ..model.problem import Problem

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
# the standard's prefixes (ssd:, ssc:, ssv:): ecos reads elements by their prefixed names
for _prefix, _uri in NS.items():
    register_namespace(_prefix, _uri)
#: The paper's line-search optimum (reported cost, variable stiffness), as stored by
#: :mod:`vsa_embody.fmubuild.optimum`: the FMUs' own start value too.
PAPER_X3_0 = D.FMU_EQUILIBRIUM_START
#: How each SSP host applies the parameter set, written into every SSD (its description)
#: and parameter set, and into docs/fmus.md.
HOST_NOTE = ("The paper's case: resources/paper.ssv, bound by the system (OMSimulator applies "
             "it on import) and inline per component as the set named 'paper' (ecos applies "
             "it only when named: EcosSimulation.init(parameter_set='paper')); fmpy's "
             "simulate_ssp applies none unless given one: parameter_set=read_ssv(ssp, "
             "resource='resources/paper.ssv').  A host that applies none runs the FMUs' "
             "own start values and default experiment, which are the same case (the "
             "line-search optimum x3_0).")
#: Plant outputs wired to the controller inputs of the same name, and back (the master's).
STATE, RATES = PLANT_OUTPUTS, PLANT_INPUTS
PARAMETER_SET = "resources/paper.ssv"
FMU_TYPE = "application/x-fmu-sharedlibrary"


def paper_problem() -> Problem:
    """The paper's Duffing case of Table 1 (variable stiffness, reported cost)."""
    from .optimum import paper_problem as problem
    return problem()


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def parameter_values(problem: Problem, x3_0: float) -> dict[str, float | bool]:
    """``component.variable`` -> value: the start values our master would set."""
    x0 = problem.initial_state(x3_0)
    values: dict[str, float | bool] = {f"plant.{k}": v
                                       for k, v in plant_start_values(problem, x0).items()}
    ctrl = controller_start_values(problem, x0)
    starts = {v.name: v.start for v in load_contract(CONTROLLER).variables}
    # a Boolean equal to the FMU's start is left out: fmpy's simulate_ssp sets a Boolean
    # parameter to (text != 0.0), so it would turn "false" into true
    values.update({f"controller.{k}": v for k, v in ctrl.items()
                   if k not in STATE and not (isinstance(v, bool) and v == starts[k])})
    return values


def _parameter_set(parent: Element | None, values: dict[str, float | bool],
                   name: str) -> Element:
    attrs = {"version": "1.0", "name": name, "description": HOST_NOTE}
    root = (Element(_q("ssv", "ParameterSet"), attrs) if parent is None
            else SubElement(parent, _q("ssv", "ParameterSet"), attrs))
    params = SubElement(root, _q("ssv", "Parameters"))
    for key, value in values.items():
        p = SubElement(params, _q("ssv", "Parameter"), {"name": key})
        if isinstance(value, bool):
            SubElement(p, _q("ssv", "Boolean"), {"value": "true" if value else "false"})
        else:
            SubElement(p, _q("ssv", "Real"), {"value": repr(float(value))})
    return root


def ssv_xml(values: dict[str, float | bool], name: str = "paper") -> bytes:
    """An SSP 1.0 parameter set (.ssv) of the values."""
    root = _parameter_set(None, values, name)
    indent(root)
    return tostring(root, encoding="utf-8", xml_declaration=True)


def _connectors(parent: Element, contract, names_kinds) -> None:
    conns = SubElement(parent, _q("ssd", "Connectors"))
    units = {v.name: v.unit for v in contract.variables}
    for name, kind in names_kinds:
        c = SubElement(conns, _q("ssd", "Connector"), {"name": name, "kind": kind})
        SubElement(c, _q("ssc", "Real"), {"unit": units[name]} if units.get(name) else {})


def ssd_xml(plant: str, stop_time: float,
            values: dict[str, float | bool] | None = None) -> bytes:
    """SystemStructure.ssd of the closed loop with the plant model ``plant``.

    The parameter set is bound twice: by file (``resources/paper.ssv``, the system's
    binding, names ``component.variable``) and inline per component as a set named
    ``paper`` (what ecos reads: ``EcosSimulation.init(parameter_set="paper")``).
    """
    values = {} if values is None else values
    root = Element(_q("ssd", "SystemStructureDescription"),
                   {"version": "1.0", "name": f"{plant}ClosedLoop", "description": HOST_NOTE})
    system = SubElement(root, _q("ssd", "System"), {"name": "closed_loop"})
    bindings = SubElement(system, _q("ssd", "ParameterBindings"))    # before Elements
    SubElement(bindings, _q("ssd", "ParameterBinding"),
               {"type": "application/x-ssp-parameter-set", "source": PARAMETER_SET})
    elements = SubElement(system, _q("ssd", "Elements"))
    plant_contract, ctrl_contract = load_contract(plant), load_contract(CONTROLLER)
    for name, model, contract, kinds in (
            ("plant", plant, plant_contract,
             [(n, "input") for n in RATES] + [(n, "output") for n in STATE]),
            ("controller", CONTROLLER, ctrl_contract,
             [(n, "input") for n in STATE] + [(n, "output") for n in RATES]
             + [("cost", "output"), ("residual", "output")])):
        comp = SubElement(elements, _q("ssd", "Component"),
                          {"name": name, "type": FMU_TYPE,
                           "source": f"resources/{model}.fmu"})
        _connectors(comp, contract, kinds)
        own = {k.split(".", 1)[1]: v for k, v in values.items() if k.startswith(name + ".")}
        if own:
            binding = SubElement(SubElement(comp, _q("ssd", "ParameterBindings")),
                                 _q("ssd", "ParameterBinding"))
            _parameter_set(SubElement(binding, _q("ssd", "ParameterValues")), own, "paper")
    connections = SubElement(system, _q("ssd", "Connections"))
    for n in STATE:
        SubElement(connections, _q("ssd", "Connection"),
                   {"startElement": "plant", "startConnector": n,
                    "endElement": "controller", "endConnector": n})
    for n in RATES:
        SubElement(connections, _q("ssd", "Connection"),
                   {"startElement": "controller", "startConnector": n,
                    "endElement": "plant", "endConnector": n})
    SubElement(root, _q("ssd", "DefaultExperiment"),
               {"startTime": "0.0", "stopTime": repr(float(stop_time))})
    indent(root)
    return tostring(root, encoding="utf-8", xml_declaration=True)


def write_ssp(target: str | os.PathLike, plant_fmu: Path, controller_fmu: Path, plant: str,
              problem: Problem | None = None, x3_0: float | None = None) -> Path:
    """Write one .ssp (atomically: a temporary file renamed into place).  ``x3_0`` defaults
    to the stored optimum as it is now, which a build that has just computed it has moved
    since this process started (the FMUs' start value, read the same way)."""
    problem = paper_problem() if problem is None else problem
    x3_0 = D.fmu_equilibrium_start() if x3_0 is None else x3_0
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, suffix=".ssp.tmp")
    os.close(fd)
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            values = parameter_values(problem, x3_0)
            z.writestr("SystemStructure.ssd", ssd_xml(plant, problem.horizon, values))
            z.write(plant_fmu, f"resources/{plant}.fmu")
            z.write(controller_fmu, f"resources/{CONTROLLER}.fmu")
            z.writestr(PARAMETER_SET, ssv_xml(values))
        os.chmod(tmp, output_mode(target))
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


def ssp_names() -> dict[str, str]:
    """{plant model: SSP file name} of the closed loops: the models whose contract's
    ``[build] ssp`` names one."""
    return {m: load_contract(m).build.ssp for m in model_names()
            if load_contract(m).build.ssp is not None}


def build_ssps(models_dir: str | os.PathLike, kind: str = "native") -> list[Path]:
    """The closed-loop SSPs (:func:`ssp_names`) from the built FMUs of ``kind``, into
    ``models/ssp/``."""
    models = Path(models_dir)
    ctrl = models / kind / f"{CONTROLLER}.fmu"
    out = []
    for plant, name in ssp_names().items():
        out.append(write_ssp(models / "ssp" / name, models / kind / f"{plant}.fmu", ctrl,
                             plant))
    return out


# --- reading one back (``vsa-embody simulate --ssp``) ----------------------------------
#
# A package is read as the master can run it, or refused with one line:
# - the archive passes the limits of :mod:`vsa_embody.cosim.archive`, and only the SSD,
#   the parameter sets it binds and the two component FMUs it names are read or unpacked;
#   a component's source is a relative path inside the package;
# - parameters: the SSD's bindings (the system's and each component's) win over the
#   FMU's start values; two bindings of one parameter that disagree, or a binding the
#   master's single problem cannot honour (plant.mass != controller.mass), are refused;
# - connections: wired exactly as the SSD says (a plant output to each controller input,
#   a controller control to each plant input); what our master cannot realise is refused.

#: The components a closed loop of ours holds.
COMPONENTS = ("plant", "controller")
#: Relative and absolute tolerance of "a binding agrees with the value the master sets".
_TOLERANCE = 1e-12


@dataclass
class SspCase:
    """What an SSP holds as our master runs it: the problem, the start, the two FMUs
    (unpacked into ``folder``), the plant's wiring and the bound parameters the problem
    does not cover.

    ``variable_map`` is ``{plant variable: our name}`` from the SSD's connections (our
    name: the controller input a plant output feeds, or the control a plant input takes);
    ``plant_parameters`` and ``controller_parameters`` are further bound start values.
    """

    problem: Problem
    x3_0: float
    x4_0: float
    plant: Path
    controller: Path
    folder: tempfile.TemporaryDirectory
    variable_map: dict[str, str]
    plant_parameters: dict[str, float]
    controller_parameters: dict[str, float]


def _first_line(exc: BaseException) -> str:
    text = str(exc)
    return text.splitlines()[0] if text else type(exc).__name__


def _stop_time(ssd_bytes: bytes, path: Path) -> float:
    """The DefaultExperiment's stopTime (the horizon); startTime must be 0."""
    root = ET.fromstring(ssd_bytes)
    exp = root.find(_q("ssd", "DefaultExperiment"))
    if exp is None or exp.get("stopTime") is None:
        raise ProblemError(f"SSP file {path} has no DefaultExperiment stopTime: the horizon "
                           f"of the run comes from it")
    try:
        start, stop = float(exp.get("startTime", "0")), float(exp.get("stopTime"))
    except ValueError:
        raise ProblemError(f"SSP file {path}: DefaultExperiment times "
                           f"{exp.get('startTime')!r}, {exp.get('stopTime')!r} are not "
                           f"numbers") from None
    if start != 0.0:
        raise ProblemError(f"SSP file {path}: DefaultExperiment startTime = {start:g}; our "
                           f"master starts at 0")
    return stop


def _bound_values(ssd, path: Path) -> dict[str, float | bool]:
    """``component.variable`` -> value from every parameter binding of the SSD.

    Two bindings of one parameter with different values are refused.
    """
    values: dict[str, float | bool] = {}
    origin: dict[str, str] = {}

    def add(name: str, p, where: str) -> None:
        try:
            value: float | bool = ((p.value == "true") if p.type == "Boolean"
                                   else float(p.value))
        except (TypeError, ValueError):
            raise ProblemError(f"SSP file {path}: parameter {name} = {p.value!r} "
                               f"({where}) is not a number") from None
        if name in values and values[name] != value:
            raise ProblemError(f"SSP file {path}: parameter {name} is bound twice with "
                               f"different values, {values[name]!r} ({origin[name]}) and "
                               f"{value!r} ({where})")
        values[name], origin[name] = value, where

    def sets(binding):
        where = binding.source or "inline"
        for pset in binding.parameterValues:
            for p in pset.parameters:
                yield p, where

    for b in ssd.system.parameterBindings:
        for p, where in sets(b):
            add(p.name, p, f"system binding {where}")
    for comp in ssd.system.elements:
        for b in getattr(comp, "parameterBindings", []):
            for p, where in sets(b):
                add(f"{comp.name}.{p.name}", p, f"{comp.name} binding {where}")
    return values


def _fmu_starts(md, component: str) -> dict[str, float | bool]:
    """``component.variable`` -> start value of the FMU's parameters (its defaults)."""
    out: dict[str, float | bool] = {}
    for v in md.modelVariables:
        if v.causality != "parameter" or v.start is None:
            continue
        try:
            out[f"{component}.{v.name}"] = ((str(v.start).lower() in ("true", "1"))
                                            if v.type == "Boolean" else float(v.start))
        except ValueError:
            continue
    return out


def _wiring(ssd, mds: dict[str, object], path: Path) -> dict[str, str]:
    """``{plant variable: our name}`` from the SSD's connections, or ProblemError.

    Each controller input (the state x) must be fed by one plant output, each control u by
    the controller to one plant input, every connection must join existing variables
    output -> input between the two components, without a transformation.
    """
    variables = {c: {v.name: v for v in md.modelVariables} for c, md in mds.items()}
    feeds: dict[str, str] = {}     # controller input -> plant output
    takes: dict[str, str] = {}     # control -> plant input
    used: dict[str, str] = {}      # plant variable -> the connection that uses it
    if not ssd.system.connections:
        raise ProblemError(f"SSP file {path} has no connections; the closed loop needs "
                           f"plant -> controller for {', '.join(STATE)} and controller -> "
                           f"plant for {', '.join(RATES)}")
    for c in ssd.system.connections:
        text = (f"{c.startElement}.{c.startConnector} -> {c.endElement}."
                f"{c.endConnector}")
        where = f"SSP file {path}: connection {text}"
        for element, connector, causality in ((c.startElement, c.startConnector, "output"),
                                              (c.endElement, c.endConnector, "input")):
            if element not in variables:
                raise ProblemError(f"{where}: {element or 'the system'} is not one of the "
                                   f"components {', '.join(COMPONENTS)}")
            v = variables[element].get(connector)
            if v is None:
                raise ProblemError(f"{where}: the {element} FMU has no variable "
                                   f"{connector!r}")
            if v.causality != causality:
                raise ProblemError(f"{where}: {element}.{connector} is {v.causality}, "
                                   f"not an {causality}")
        lt = getattr(c, "linearTransformation", None)
        if lt is not None and (lt.factor != 1.0 or lt.offset != 0.0):
            raise ProblemError(f"{where}: our master connects values unchanged, not through "
                               f"a linear transformation (factor {lt.factor:g}, offset "
                               f"{lt.offset:g})")
        if c.startElement == c.endElement:
            raise ProblemError(f"{where}: our master connects the plant and the controller "
                               f"to each other, not a component to itself")
        if c.startElement == "plant":
            plant_var, ours, table = c.startConnector, c.endConnector, feeds
            if ours not in STATE:
                raise ProblemError(f"{where}: the controller's inputs are {', '.join(STATE)}")
        else:
            plant_var, ours, table = c.endConnector, c.startConnector, takes
            if ours not in RATES:
                raise ProblemError(f"{where}: the plant takes the controls "
                                   f"{', '.join(RATES)}, not {ours!r}")
        if ours in table:
            raise ProblemError(f"{where}: controller.{ours} is in another connection too "
                               f"(with plant.{table[ours]}); our master joins one "
                               f"controller variable to one plant variable")
        if plant_var in used:
            raise ProblemError(f"{where}: plant.{plant_var} is in another connection too "
                               f"({used[plant_var]}); our master joins one plant variable "
                               f"to one controller variable")
        table[ours], used[plant_var] = plant_var, text
    for names, table, direction in ((STATE, feeds, "plant -> controller.{}"),
                                    (RATES, takes, "controller.{} -> plant")):
        missing = [n for n in names if n not in table]
        if missing:
            raise ProblemError(f"SSP file {path}: no connection "
                               f"{', '.join(direction.format(n) for n in missing)}; the "
                               f"closed loop needs all of {', '.join(names)}")
    return {plant_var: ours for ours, plant_var in {**feeds, **takes}.items()}


def _problem(v: dict[str, float | bool], stop: float, path: Path) -> Problem:
    motion = motion_from_parameters(lambda name: v.get(f"controller.{name}", 0.0))
    try:
        return Problem(motion, mass=v["plant.mass"],
                       x1_0=v["plant.position_start"], x2_0=v["plant.velocity_start"],
                       metric=(v["controller.W11"], v["controller.W12"],
                               v["controller.W22"]),
                       horizon=stop, cost=(v["controller.weight_equilibrium"],
                                           v["controller.weight_stiffness"],
                                           v["controller.weight_control"]),
                       fixed_stiffness=bool(v.get("controller.fixed_stiffness", False)),
                       stabilisation=v["controller.lambda"])
    except KeyError as exc:
        raise ProblemError(f"SSP file {path}: neither a parameter binding nor the FMU "
                           f"gives {exc.args[0]}") from None


def _derived(problem: Problem, x3_0: float, x4_0: float) -> dict[str, float | bool]:
    """``component.variable`` -> what the master sets from the problem and the start."""
    x0 = problem.initial_state(x3_0, x4_0)
    out: dict[str, float | bool] = {f"plant.{k}": v
                                    for k, v in plant_start_values(problem, x0).items()}
    out.update({f"controller.{k}": v
                for k, v in controller_start_values(problem, x0).items()})
    return out


def _agrees(a: float | bool, b: float | bool) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return bool(a) == bool(b)
    return math.isclose(float(a), float(b), rel_tol=_TOLERANCE, abs_tol=_TOLERANCE)


def load_ssp(path: str | os.PathLike) -> SspCase:
    """Read an SSP 1.0 closed loop of a plant and our controller, as :func:`write_ssp`
    writes one; ProblemError (one line) for a package the master cannot run as it says.

    The problem comes from the parameter bindings (over the FMUs' start values) and the
    DefaultExperiment; the wiring from the connections (see the notes above).
    """
    from fmpy import read_model_description
    from fmpy.ssp.ssd import read_ssd

    from ..cosim.archive import extract_entries, open_checked, safe_name

    path = Path(path)
    if not path.is_file():
        raise ProblemError(f"SSP file {path} not found")
    if not zipfile.is_zipfile(path):
        raise ProblemError(f"SSP file {path} is not a closed loop of vsa-embody: not a zip "
                           f"archive")
    with open_checked(path, "SSP file") as z:
        try:
            ssd_bytes = z.read("SystemStructure.ssd")
            ssd = read_ssd(str(path))      # validates against the SSP 1.0 schema
        except Exception as exc:  # fmpy and zipfile raise plain exceptions on bad files
            raise ProblemError(f"SSP file {path} is not a closed loop of vsa-embody: "
                               f"{_first_line(exc)}") from None
        stop = _stop_time(ssd_bytes, path)
        sources = {c.name: c.source for c in ssd.system.elements}
        if sorted(sources) != sorted(COMPONENTS):
            raise ProblemError(f"SSP file {path} must have components plant and controller, "
                               f"has {', '.join(sorted(map(str, sources)))}")
        for name, source in sources.items():
            if not source or source.startswith(("file:", "http:", "https:")):
                raise ProblemError(f"SSP file {path}: component {name} source {source!r} "
                                   f"must be a file inside the package")
            safe_name(source, f"SSP file {path}: component {name} source")
        folder = tempfile.TemporaryDirectory(prefix="vsa_ssp_")
        try:
            files = {}
            for name in COMPONENTS:
                files[name] = extract_entries(z, [sources[name]], Path(folder.name) / name,
                                              f"SSP file {path}")[sources[name]]
            case = _case(ssd, files, stop, path, folder, read_model_description)
        except BaseException:
            folder.cleanup()
            raise
    return case


def _case(ssd, files: dict[str, Path], stop: float, path: Path,
          folder: tempfile.TemporaryDirectory, read_model_description) -> SspCase:
    """The SspCase of a read SSD and its unpacked component FMUs."""
    from ..cosim.archive import open_checked

    mds = {}
    for name, fmu in files.items():
        open_checked(fmu, f"SSP file {path}: {name} FMU").close()   # the limits, first
        try:
            mds[name] = read_model_description(str(fmu))
        except Exception as exc:  # fmpy raises plain exceptions on bad files
            raise ProblemError(f"SSP file {path}: the {name} FMU is not a readable FMU: "
                               f"{_first_line(exc)}") from None
    variable_map = _wiring(ssd, mds, path)
    bound = _bound_values(ssd, path)
    values = {**_fmu_starts(mds["plant"], "plant"),
              **_fmu_starts(mds["controller"], "controller"), **bound}
    problem = _problem(values, stop, path)
    try:
        x3_0, x4_0 = float(values["plant.equilibrium_start"]), float(
            values["plant.stiffness_start"])
    except KeyError as exc:
        raise ProblemError(f"SSP file {path}: neither a parameter binding nor the FMU "
                           f"gives {exc.args[0]}") from None
    derived = _derived(problem, x3_0, x4_0)
    extra: dict[str, dict[str, float]] = {"plant": {}, "controller": {}}
    for key, value in bound.items():
        component, _, var = key.partition(".")
        if component not in extra:
            raise ProblemError(f"SSP file {path}: parameter {key} names no component "
                               f"({', '.join(COMPONENTS)})")
        if key in derived:
            if not _agrees(derived[key], value):
                raise ProblemError(f"SSP file {path}: {key} = {value!r} disagrees with the "
                                   f"{derived[key]!r} our master sets from the plant's "
                                   f"parameters; bind one value to both components")
        else:
            v = {m.name: m for m in mds[component].modelVariables}.get(var)
            if v is None or v.causality != "parameter":
                raise ProblemError(f"SSP file {path}: parameter binding {key}: the "
                                   f"{component} FMU has no parameter {var!r}")
            extra[component][var] = float(value)
    return SspCase(problem, x3_0, x4_0, files["plant"], files["controller"], folder,
                   variable_map, extra["plant"], extra["controller"])
