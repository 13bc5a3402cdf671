"""SSP 1.0 packages of the closed loop, so any SSP tool runs our system as one unit.

An ``.ssp`` is a zip holding ``SystemStructure.ssd`` (the two components, their connectors
and the six connections plant -> controller -> plant), the two FMUs under ``resources/`` and
a parameter set ``resources/paper.ssv`` for the paper's case (x3° = -0.14110, x4° on the
manifold).  SSP 1.0 because fmpy 0.3.32 reads only that version; the parameters are a
parameter set (bound by the SSD and shipped as a file) because fmpy's ``simulate_ssp``
ignores inline bindings and takes a ``parameter_set`` argument instead::

    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv
    ssv = read_ssv("VsaClosedLoop.ssp", resource="resources/paper.ssv")
    r = simulate_ssp("VsaClosedLoop.ssp", stop_time=100, step_size=1e-3, parameter_set=ssv)
    r["controller.cost"][-1]
"""

from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, indent, register_namespace, tostring

from ..contract import contract as load_contract
from ..contract import model_names
from ..cosim.wiring import (
    N_COEFFICIENTS,
    PLANT_INPUTS,
    PLANT_OUTPUTS,
    controller_start_values,
    plant_start_values,
)
from ..errors import ProblemError
from ..fmus import CONTROLLER
from ..model.problem import Motion, Problem

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
# the standard's prefixes (ssd:, ssc:, ssv:): ecos reads elements by their prefixed names
for _prefix, _uri in NS.items():
    register_namespace(_prefix, _uri)
#: The paper's line-search optimum (reported cost, variable stiffness).
PAPER_X3_0 = -0.14110
#: Plant outputs wired to the controller inputs of the same name, and back (the master's).
STATE, RATES = PLANT_OUTPUTS, PLANT_INPUTS
PARAMETER_SET = "resources/paper.ssv"
FMU_TYPE = "application/x-fmu-sharedlibrary"


def paper_problem() -> Problem:
    """The paper's Duffing case of Table 1 (variable stiffness, reported cost)."""
    return Problem(Motion.duffing())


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
    attrs = {"version": "1.0", "name": name}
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
                   {"version": "1.0", "name": f"{plant}ClosedLoop"})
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
              problem: Problem | None = None, x3_0: float = PAPER_X3_0) -> Path:
    """Write one .ssp (atomically: a temporary file renamed into place)."""
    problem = paper_problem() if problem is None else problem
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

@dataclass
class SspCase:
    """What an SSP of ours holds: the problem, the start, the two FMUs (extracted)."""

    problem: Problem
    x3_0: float
    x4_0: float
    plant: Path
    controller: Path
    folder: tempfile.TemporaryDirectory


def load_ssp(path: str | os.PathLike) -> SspCase:
    """Read an SSP written by :func:`write_ssp` (validated against the SSP 1.0 schema).

    The problem comes from its parameter set and DefaultExperiment; ProblemError for a
    file that is not one of ours.
    """
    from fmpy.ssp.ssd import read_ssd, read_ssv

    path = Path(path)
    if not path.is_file():
        raise ProblemError(f"SSP file {path} not found")
    try:
        ssd = read_ssd(str(path))
        ssv = read_ssv(str(path), resource=PARAMETER_SET)
        stop = float(ET.fromstring(zipfile.ZipFile(path).read("SystemStructure.ssd"))
                     .find(_q("ssd", "DefaultExperiment")).get("stopTime"))
    except Exception as exc:  # fmpy and zipfile raise plain exceptions on bad files
        raise ProblemError(f"SSP file {path} is not a closed loop of vsa-embody: "
                           f"{str(exc).splitlines()[0]}") from None
    sources = {c.name: c.source for c in ssd.system.elements}
    if set(sources) != {"plant", "controller"}:
        raise ProblemError(f"SSP file {path} must have components plant and controller, "
                           f"has {', '.join(sorted(sources))}")
    v: dict[str, float | bool] = {}
    for p in ssv.parameters:
        v[p.name] = (p.value == "true") if p.type == "Boolean" else float(p.value)
    c = [v.get(f"controller.c{i}", 0.0) for i in range(N_COEFFICIENTS)]
    try:
        problem = Problem(Motion.polynomial(c), mass=v["plant.mass"],
                          x1_0=v["plant.position_start"], x2_0=v["plant.velocity_start"],
                          metric=(v["controller.W11"], v["controller.W12"],
                                  v["controller.W22"]),
                          horizon=stop, cost=(v["controller.weight_equilibrium"],
                                              v["controller.weight_stiffness"],
                                              v["controller.weight_control"]),
                          fixed_stiffness=bool(v.get("controller.fixed_stiffness", False)),
                          stabilisation=v["controller.lambda"])
    except KeyError as exc:
        raise ProblemError(f"SSP file {path}: parameter set {PARAMETER_SET} lacks {exc}") \
            from None
    folder = tempfile.TemporaryDirectory(prefix="vsa_ssp_")
    with zipfile.ZipFile(path) as z:
        z.extractall(folder.name)
    return SspCase(problem, float(v["plant.equilibrium_start"]),
                   float(v["plant.stiffness_start"]), Path(folder.name) / sources["plant"],
                   Path(folder.name) / sources["controller"], folder)
