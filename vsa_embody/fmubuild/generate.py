"""Everything generated from the FMU contract (:mod:`vsa_embody.contract`).

From each ``fmu_src/contract/<Model>.toml``:

- the FMI 2.0 ``modelDescription.xml`` of each kind (:func:`model_description`), written into
  every FMU at build time and never kept in the source tree;
- the C header ``fmu_src/native/<Model>/contract.h`` (:func:`c_header`): identity, GUID,
  DefaultExperiment, the value references and the start values of the native model;
- the pythonfmu declarations (:func:`python_declarations`), packed into the FMU as
  ``contract.json``;
- the variable tables of ``fmu_src/INTERFACE.md`` (:func:`variables_table`,
  :func:`model_summary`), the one document that holds them (the other pages link to it);
- the resolved contracts packed with the package for installed wheels
  (``vsa_embody/contracts.json``, :func:`vsa_embody.contract.contracts_json`).

:func:`generated_files` is the set of files kept in the source tree; ``vsa-embody build-fmus``
writes them (:func:`write_generated`) and a test fails when one is stale
(:func:`stale_files`).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import re
import uuid
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

from .._paths import PACKAGED_CONTRACTS, PROJECT_ROOT, source_root
from ..contract import (
    ARRAY_FOLDER,
    ModelContract,
    Variable,
    contracts_json,
    parse_contract,
    structural_sizes,
)
from ..errors import ProblemError
from ..fmus import KINDS  # each kind gets its own generationTool, capabilities, GUID

#: The one command that regenerates every generated file (named by the stale-file test).
REGENERATE = "vsa-embody build-fmus"

_BASE = ("kg", "m", "s")
#: SI units the contract may use, as exponents of (kg, m, s); products and quotients of
#: these with integer powers (``N/(m.s)``, ``1/(m3.s2)``, ``m2.s``) are parsed.
_ATOMS: dict[str, tuple[int, int, int]] = {
    "kg": (1, 0, 0), "m": (0, 1, 0), "s": (0, 0, 1), "N": (1, 1, -2), "J": (1, 2, -2),
    "W": (1, 2, -3), "1": (0, 0, 0),
}


# --- units -----------------------------------------------------------------------------

def _product(text: str, unit: str) -> list[int]:
    total = [0, 0, 0]
    for factor in text.strip("()").split("."):
        m = re.fullmatch(r"([A-Za-z]+|1)(-?\d+)?", factor)
        if not m or m.group(1) not in _ATOMS:
            raise ProblemError(f"unit {unit!r}: factor {factor!r} is not one of "
                               f"{', '.join(_ATOMS)} with an integer power")
        power = int(m.group(2) or 1)
        for i, e in enumerate(_ATOMS[m.group(1)]):
            total[i] += power * e
    return total


def base_units(unit: str) -> dict[str, int]:
    """Exponents of kg, m, s of a unit string such as ``N/(m.s)``; ProblemError if unknown."""
    num, _, den = unit.partition("/")
    exps = _product(num, unit)
    if den:
        for i, e in enumerate(_product(den, unit)):
            exps[i] -= e
    return {b: e for b, e in zip(_BASE, exps, strict=True) if e}


# --- identity --------------------------------------------------------------------------

def contract_digest(c: ModelContract) -> str:
    """SHA-256 of everything the contract states (resolved starts included)."""
    payload = json.dumps({"model": [c.name, c.description, c.author, c.version, c.license],
                          "experiment": [c.start_time, c.stop_time, c.step_size],
                          "variables": [{k: x for k, x in v.fields().items()
                                         if k != "derivative"} for v in c.variables],
                          **({} if c.model_exchange is None
                             else {"model_exchange": c.model_exchange.__dict__})},
                         sort_keys=True)
    return hashlib.sha256(payload.encode("utf-8")).hexdigest()


def guid(c: ModelContract, kind: str) -> str:
    """A GUID that changes whenever the contract changes (and differs between the kinds)."""
    return "{" + str(uuid.uuid5(uuid.NAMESPACE_URL,
                                f"vsa-embody/{kind}/{c.name}/{contract_digest(c)}")) + "}"


def _number(value: float | bool) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(float(value))


# --- modelDescription.xml --------------------------------------------------------------

_KIND_ATTRIBUTES = {
    "native": ('generationTool="vsa-embody native C FMU"',
               {"needsExecutionTool": "false", "canHandleVariableCommunicationStepSize": "true",
                "canInterpolateInputs": "false", "maxOutputDerivativeOrder": "0",
                "canRunAsynchronuously": "false", "canBeInstantiatedOnlyOncePerProcess": "false",
                "canNotUseMemoryManagementFunctions": "false", "canGetAndSetFMUstate": "true",
                "canSerializeFMUstate": "true", "providesDirectionalDerivative": "false"},
               (("logStatusError", "Errors: refused calls and invalid values (always on)"),
                ("logStatusWarning", "Warnings"), ("logCalls", "Every FMI function call"))),
    "python": ('generationTool="vsa-embody pythonfmu FMU"',
               {"needsExecutionTool": "true", "canHandleVariableCommunicationStepSize": "true",
                "canInterpolateInputs": "false", "canBeInstantiatedOnlyOncePerProcess": "false",
                "canNotUseMemoryManagementFunctions": "true", "canGetAndSetFMUstate": "true",
                "canSerializeFMUstate": "true"},
               (("logStatusWarning", "Log messages with fmi2Warning status."),
                ("logStatusDiscard", "Log messages with fmi2Discard status."),
                ("logStatusError", "Log messages with fmi2Error status."),
                ("logStatusFatal", "Log messages with fmi2Fatal status."),
                ("logAll", "Log all messages."))),
}


def _attributes(v: Variable, with_unit: bool) -> tuple[str, str]:
    """The attributes of ``v`` as FMI 2.0 and 3.0 both write them: (name, valueReference,
    causality, variability, initial; unit if ``with_unit`` and start)."""
    initial = {"parameter": ' initial="exact"', "output": ' initial="calculated"',
               "structuralParameter": ' initial="exact"'}.get(v.causality, "")
    head = (f'name={quoteattr(v.name)} valueReference="{v.value_reference}" '
            f'causality="{v.causality}" variability="{v.variability}"{initial}')
    value = f" unit={quoteattr(v.unit)}" if v.unit and with_unit else ""
    if v.start is not None and v.causality != "output":
        starts = v.start if isinstance(v.start, tuple) else (v.start,)
        text = " ".join(str(int(e)) if v.type == "UInt64" else _number(e) for e in starts)
        value += f' start="{text}"'
    return head, value


#: Value references of the FMI 2 scalars of an array: element k (row-major) of the array
#: with value reference v has v + k * ELEMENT_STRIDE (k = 0 is the array's own reference).
ELEMENT_STRIDE = 1 << 16


def scalar_variables(c: ModelContract) -> tuple[list[Variable], dict[str, list[str]]]:
    """The variables of the FMI 2 build of ``c`` and {contract name: its scalars' names}.

    A scalar is itself; an array is written out at the structural parameters' starts
    (:func:`vsa_embody.contract.structural_sizes`) as ``name[i]`` / ``name[i,j,...]``
    (1-based, as FMI's structured names write them; the description keeps the flat naming
    convention, whose names are any strings), element k (row-major) with value reference
    ``v + k * ELEMENT_STRIDE``; structural parameters are FMI 3 only and left out."""
    sizes = structural_sizes(c)
    out: list[Variable] = []
    elements: dict[str, list[str]] = {}
    for v in c.variables:
        if v.causality == "structuralParameter":
            elements[v.name] = []
            continue
        if not v.dimensions:
            out.append(v)
            elements[v.name] = [v.name]
            continue
        names = []
        for k, idx in enumerate(itertools.product(*(range(d) for d in v.shape(sizes)))):
            name = f"{v.name}[{','.join(str(i + 1) for i in idx)}]"
            out.append(replace(v, name=name, dimensions=None,
                               value_reference=v.value_reference + k * ELEMENT_STRIDE,
                               start=None if v.start is None else v.start[k]))
            names.append(name)
        elements[v.name] = names
    return out, elements


def _variable_xml(v: Variable, index: int, state_index: int | None = None) -> str:
    head, value = _attributes(v, with_unit=True)
    if state_index is not None:
        value += f' derivative="{state_index}"'
    return (f"    <!-- {index} --><ScalarVariable {head} "
            f"description={quoteattr(v.description)}>\n      <{v.type}{value}/></ScalarVariable>")


def _units_categories_experiment(c: ModelContract, units: list[str],
                                 categories: tuple[tuple[str, str], ...]) -> list[str]:
    """The UnitDefinitions, LogCategories and DefaultExperiment elements and the opening
    ``<ModelVariables>``: the same in FMI 2.0 and FMI 3.0 model descriptions."""
    lines: list[str] = []
    if units:
        lines += ["", "  <UnitDefinitions>"]
        for u in units:
            base = " ".join(f'{b}="{e}"' for b, e in base_units(u).items())
            lines.append(f"    <Unit name={quoteattr(u)}><BaseUnit {base}/></Unit>")
        lines.append("  </UnitDefinitions>")
    lines += ["", "  <LogCategories>"]
    lines += [f'    <Category name="{n}" description={quoteattr(d)}/>' for n, d in categories]
    lines += ["  </LogCategories>", "",
              f'  <DefaultExperiment startTime="{c.start_time:g}" stopTime="{c.stop_time:g}" '
              f'stepSize="{c.step_size:g}"/>', "", "  <ModelVariables>"]
    return lines


#: The ModelExchange attributes of the native FMI 2.0 model descriptions.
_FMI2_ME = {"needsExecutionTool": "false", "completedIntegratorStepNotNeeded": "true",
            "canBeInstantiatedOnlyOncePerProcess": "false",
            "canNotUseMemoryManagementFunctions": "false", "canGetAndSetFMUstate": "true",
            "canSerializeFMUstate": "true", "providesDirectionalDerivative": "false"}


def has_model_exchange(c: ModelContract, kind: str) -> bool:
    """True if the ``kind`` build of ``c`` holds the Model Exchange interface: the native
    build of a contract with a ``[model_exchange]`` table."""
    return kind == "native" and c.model_exchange is not None


def _interface_xml(element: str, c: ModelContract, attributes: dict[str, str],
                   source_files: tuple[str, ...]) -> list[str]:
    """One ``<ModelExchange>`` or ``<CoSimulation>`` element (FMI 2.0 or 3.0)."""
    lines = [f'  <{element} modelIdentifier="{c.name}"'
             + "".join(f'\n    {k}="{val}"' for k, val in attributes.items())
             + (">" if source_files else "/>")]
    if source_files:
        lines.append("    <SourceFiles>")
        lines += [f'      <File name="{escape(f)}"/>' for f in source_files]
        lines += ["    </SourceFiles>", f"  </{element}>"]
    return lines


def _dependencies(names, number: dict[str, int]) -> str:
    return " ".join(str(number[d]) for d in names)


def model_description(c: ModelContract, kind: str,
                      source_files: tuple[str, ...] = ()) -> str:
    """The FMI 2.0 modelDescription.xml of ``c`` for ``kind``: co-simulation, and Model
    Exchange too where :func:`has_model_exchange` (the states' derivatives ``der(<state>)``
    then follow the contract's variables, with their ``<Derivatives>`` and
    ``<InitialUnknowns>`` dependencies)."""
    if kind not in _KIND_ATTRIBUTES:
        raise ProblemError(f"unknown FMU kind {kind!r}; choose one of {', '.join(KINDS)}")
    tool, cosim, categories = _KIND_ATTRIBUTES[kind]
    derivatives = c.derivatives() if has_model_exchange(c, kind) else ()
    variables, elements = scalar_variables(c)
    index = {v.name: i + 1 for i, v in enumerate((*variables, *derivatives))}
    units = sorted({v.unit for v in c.variables + derivatives if v.unit})
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f"<!-- {c.name}, {kind}: generated from fmu_src/contract/{c.name}.toml by "
             f"`{REGENERATE}`; do not edit. -->",
             "<fmiModelDescription",
             '  fmiVersion="2.0"',
             f"  modelName={quoteattr(c.name)}",
             f'  guid="{guid(c, kind)}"',
             f"  description={quoteattr(c.description)}",
             f"  author={quoteattr(c.author)}",
             f"  version={quoteattr(c.version)}",
             f"  license={quoteattr(c.license)}",
             f"  {tool}",
             '  variableNamingConvention="flat"',
             '  numberOfEventIndicators="0">', ""]
    if derivatives:
        lines += _interface_xml("ModelExchange", c, _FMI2_ME, source_files) + [""]
    lines += _interface_xml("CoSimulation", c, cosim, source_files)
    lines += _units_categories_experiment(c, units, categories)
    lines += [_variable_xml(v, i + 1) for i, v in enumerate(variables)]
    lines += [_variable_xml(v, len(variables) + k + 1, index[v.derivative])
              for k, v in enumerate(derivatives)]
    lines += ["  </ModelVariables>", "", "  <ModelStructure>"]
    outputs = [v for v in variables if v.causality == "output"]

    def indices(names):
        return " ".join(str(index[e]) for d in names for e in elements.get(d, [d]))

    if outputs:
        lines.append("    <Outputs>")
        for v in outputs:
            deps = indices(v.depends or ())
            lines.append(f'      <Unknown index="{index[v.name]}" dependencies="{deps}"/>')
        lines.append("    </Outputs>")
    if derivatives:
        lines.append("    <Derivatives>")
        for v in derivatives:
            deps = _dependencies(v.depends, index)
            lines.append(f'      <Unknown index="{index[v.name]}" dependencies="{deps}"/>')
        lines.append("    </Derivatives>")
    if outputs or derivatives:
        lines.append("    <InitialUnknowns>")
        for v in outputs + list(derivatives):
            deps = ("" if v.initial_depends is None else ' dependencies="'
                    + indices(v.initial_depends) + '"')
            lines.append(f'      <Unknown index="{index[v.name]}"{deps}/>')
        lines.append("    </InitialUnknowns>")
    lines += ["  </ModelStructure>", "", "</fmiModelDescription>", ""]
    return "\n".join(lines)


# --- C header --------------------------------------------------------------------------

def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def c_header(c: ModelContract) -> str:
    """``contract.h`` of the native model: identity, GUID, experiment, value references,
    start values (``START_<name>``) and the names by value reference."""
    guard = re.sub(r"(?<!^)(?=[A-Z])", "_", c.name).upper() + "_CONTRACT_H"
    lines = ["/*", f" * contract.h - the {c.name} contract for the native C FMU.",
             f" * Generated from fmu_src/contract/{c.name}.toml by `{REGENERATE}`;",
             " * do not edit.", " */", f"#ifndef {guard}", f"#define {guard}", "",
             f"#define MODEL_IDENTIFIER_STRING {_c_string(c.name)}",
             f'#define MODEL_GUID "{guid(c, "native")}"', "",
             "/* DefaultExperiment of modelDescription.xml. */",
             f"#define DEFAULT_START_TIME {c.start_time!r}",
             f"#define DEFAULT_STOP_TIME {c.stop_time!r}",
             f"#define DEFAULT_STEP_SIZE {c.step_size!r}", "",
             "/* Value references (one numbering across all types). */",
             "typedef enum {"]
    for i, v in enumerate(c.variables):
        sep = "," if i < len(c.variables) - 1 else ""
        unit = f" [{v.unit}]" if v.unit else ""
        text = v.description.replace("*/", "* /")
        lines.append(f"    vr_{v.name} = {v.value_reference}{sep} /* {v.causality} {v.type}{unit}: "
                     f"{text} */")
    lines += ["} ValueReference;", "", f"#define N_VARIABLES {len(c.variables)}", ""]
    arrays = [(v, n) for v, n in zip(c.variables, fmi3_sizes(c), strict=True)
              if v.array is not None and n]
    if arrays:
        lines.append("/* Arrays: the first element's value reference (the FMI 3 array's) and the "
                     "size. */")
        for v, n in arrays:
            lines += [f"#define vr_{v.array} vr_{v.name}", f"#define SIZE_{v.array} {n}"]
        lines.append("")
    lines.append("/* Start values. */")
    for v in c.variables:
        if isinstance(v.start, tuple):  # an array at the structural parameters' starts
            values = ", ".join(repr(float(e)) for e in v.start)
            lines.append(f"#define START_{v.name}_INIT {{{values}}}")
        elif v.type == "UInt64" and v.start is not None:
            lines.append(f"#define START_{v.name} {int(v.start)}")
        elif v.start is not None:
            value = ("1" if v.start else "0") if isinstance(v.start, bool) else repr(
                float(v.start))
            lines.append(f"#define START_{v.name} {value}")
    names = ", ".join(_c_string(v.name) for v in c.variables)
    sizes = ", ".join(str(n) for n in fmi3_sizes(c))
    inputs = ", ".join("1" if v.causality == "input" else "0" for v in c.variables)
    parameters = ", ".join("1" if v.causality == "parameter" else "0" for v in c.variables)
    derivatives = c.derivatives()
    if derivatives:
        states = ", ".join(f"vr_{v.derivative}" for v in derivatives)
        lines += ["", "/* Model Exchange: the continuous states in state-vector order, and",
                  " * the value references of their derivatives der(<state>):",
                  " * DERIVATIVE_VR0 + k for state k (after the contract's variables and",
                  " * FMI 3's time at N_VARIABLES). */",
                  f"#define N_STATES {len(derivatives)}",
                  f"#define STATE_VR_INIT {{{states}}}",
                  f"#define DERIVATIVE_VR0 {derivatives[0].value_reference}"]
    lines += ["", "/* Variable names by value reference, as an array initialiser. */",
              f"#define VARIABLE_NAMES_INIT {{{names}}}",
              "/* 1 where the variable is an input (the master's value), by value reference. */",
              f"#define VARIABLE_IS_INPUT_INIT {{{inputs}}}",
              "/* 1 where the variable is a parameter, by value reference. */",
              f"#define VARIABLE_IS_PARAMETER_INIT {{{parameters}}}",
              "/* FMI 3: number of values of the variable with this value reference (1 a",
              " * scalar, n an array of n elements, whose further elements are 0: they are",
              " * FMI 2's scalars only), by value reference. */",
              f"#define VARIABLE_FMI3_SIZE_INIT {{{sizes}}}", "",
              f"#endif /* {guard} */", ""]
    return "\n".join(lines)


# --- pythonfmu declarations ------------------------------------------------------------

def python_declarations(c: ModelContract) -> str:
    """``contract.json`` of the pythonfmu FMU: the variables to register, in value-reference
    order, and the model description the FMU reports (the same generator as native)."""
    return json.dumps({"name": c.name, "description": c.description, "author": c.author,
                       "version": c.version, "license": c.license,
                       "experiment": [c.start_time, c.stop_time, c.step_size],
                       "variables": [{"name": v.name, "causality": v.causality,
                                      "variability": v.variability, "type": v.type,
                                      "start": v.start, "description": v.description,
                                      "array": v.array}
                                     for v in c.variables],
                       "model_description": model_description(c, "python")},
                      indent=1, ensure_ascii=False)


# --- documentation ---------------------------------------------------------------------

def _cell(text) -> str:
    if isinstance(text, bool):
        return "true" if text else "false"
    return "" if text is None else str(text).replace("|", "\\|")


def variables_table(c: ModelContract) -> str:
    """Markdown table of the model's variables, with the Model Exchange derivatives of the
    native build last."""
    lines = ["| name | causality | variability | type | unit | start | description |",
             "|---|---|---|---|---|---|---|"]
    for v in c.variables + c.derivatives():
        start = None if v.causality == "output" else v.start
        if isinstance(start, tuple):  # an array: its start at the structural parameters'
            start = " ".join(f"{e:.10g}" for e in start)
        elif start is not None and not isinstance(start, bool):
            start = f"{start:.10g}"
        shape = f" [{', '.join(str(d) for d in v.dimensions)}]" if v.dimensions else ""
        lines.append("| " + " | ".join([
            f"`{v.name}`{shape}", v.causality, v.variability, v.type, _cell(v.unit),
            _cell(start), _cell(v.description)]) + " |")
    return "\n".join(lines)


#: How :func:`model_summary` names each kind.
_KIND_NAMES = {"native": "native C", "python": "pythonfmu"}


def model_summary(c: ModelContract) -> str:
    """One paragraph on a model: identity, capabilities and DefaultExperiment."""
    kinds = " and ".join(_KIND_NAMES[k] for k in KINDS if k in c.build.kinds)
    kinds += " only" if len(c.build.kinds) == 1 else ""
    fmi3 = ("; also FMI 3.0 co-simulation, native C (`models/native3/`)."
            if 3 in c.build.fmi else ".")
    sizes = structural_sizes(c)
    if sizes:  # FMI 3 arrays sized by structural parameters, FMI 2 scalars at their starts
        at = ", ".join(f"{k} = {v}" for k, v in sizes.items())
        fmi3 += (" FMI 3.0 arrays of the dimensions in brackets (structural parameters "
                 f"{', '.join(f'`{k}`' for k in sizes)}); the FMI 2.0 build writes each "
                 f"element as a scalar `name[i,j]` at {at}.")
    me = c.model_exchange
    if me is not None and "native" in c.build.kinds:
        fmi3 += (" The native FMUs also hold Model Exchange (FMI 2.0 and 3.0), states "
                 + ", ".join(f"`{s}`" for s in me.states) + ", derivatives `der(<state>)` "
                 f"(value references {c.derivatives()[0].value_reference} on).")
    return (f"FMI 2.0 co-simulation, modelIdentifier `{c.name}`, {kinds}{fmi3} "
            "Capabilities: canGetAndSetFMUstate, canSerializeFMUstate, reset. "
            f"DefaultExperiment: startTime {c.start_time:g}, stopTime {c.stop_time:g}, "
            f"stepSize {c.step_size:g}.")


def replace_blocks(text: str, blocks: dict[str, str], where: str) -> str:
    """``text`` with each ``<!-- BEGIN generated: NAME -->`` ... ``END`` block replaced."""
    for name, body in blocks.items():
        begin, end = f"<!-- BEGIN generated: {name} -->", f"<!-- END generated: {name} -->"
        if begin not in text or end not in text:
            continue
        head, rest = text.split(begin, 1)
        _, tail = rest.split(end, 1)
        text = f"{head}{begin}\n{body}\n{end}{tail}"
    if not any(f"<!-- BEGIN generated: {n} -->" in text for n in blocks):
        raise ProblemError(f"{where} has no generated block")
    return text


#: The file of the source tree that holds the generated variable tables: one place, so a
#: table is never read stale in a second copy (README.md and docs/ link to it).
DOC_FILES = ("fmu_src/INTERFACE.md",)


def generated_files(root: str | Path | None = None) -> dict[Path, str]:
    """{path: content} of every generated file kept in the source tree under ``root``."""
    root = Path(root) if root is not None else source_root()
    contracts = [parse_contract(path)
                 for path in sorted((root / "fmu_src" / "contract").glob("*.toml"))]
    arrays = [parse_contract(path) for path in
              sorted((root / "fmu_src" / "contract" / ARRAY_FOLDER).glob("*.toml"))]
    files: dict[Path, str] = {}
    for c in (*contracts, *arrays):
        files[root / "fmu_src" / "native" / c.name / "contract.h"] = c_header(c)
    blocks = {c.name: f"{model_summary(c)}\n\n{variables_table(c)}"
              for c in (*contracts, *arrays)}
    for doc in DOC_FILES:
        path = root / doc
        files[path] = replace_blocks(path.read_text(encoding="utf-8"), blocks, str(path))
    packaged = root / PACKAGED_CONTRACTS.relative_to(PROJECT_ROOT)
    if packaged.parent.is_dir():  # a copy of the tree without the package has none
        files[packaged] = contracts_json(tuple(contracts))
    return files


def stale_files(root: str | Path | None = None) -> list[Path]:
    """Generated files whose content differs from what the contract gives, and the stored
    optimum if it was computed from other inputs (:mod:`vsa_embody.fmubuild.optimum`)."""
    from . import optimum
    return ([optimum.optimum_path()] if optimum.stale() else []) + [
        p for p, text in generated_files(root).items()
        if not p.is_file() or p.read_text(encoding="utf-8") != text]


def write_generated(root: str | Path | None = None) -> list[Path]:
    """Write the stale generated files (atomically); return those written.

    Nothing is written (and ``[]`` returned) outside a source checkout, where the documents
    do not exist.
    """
    root = Path(root) if root is not None else source_root()
    if not all((root / doc).is_file() for doc in DOC_FILES):
        return []
    from .optimum import write_optimum
    written = [path for path in [write_optimum()] if path is not None]  # the starts first
    for path, text in generated_files(root).items():
        if path.is_file() and path.read_text(encoding="utf-8") == text:
            continue
        tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
        written.append(path)
    return written


# --- FMI 3.0 modelDescription.xml ------------------------------------------------------

#: FMI 3 type element of each contract type.
_FMI3_TYPES = {"Real": "Float64", "Boolean": "Boolean", "Integer": "Int32", "String": "String",
               "UInt64": "UInt64"}

_FMI3_COSIM = {"needsExecutionTool": "false", "canHandleVariableCommunicationStepSize": "true",
               "canBeInstantiatedOnlyOncePerProcess": "false", "canGetAndSetFMUState": "true",
               "canSerializeFMUState": "true", "providesDirectionalDerivative": "false",
               "providesAdjointDerivatives": "false", "hasEventMode": "false",
               "maxOutputDerivativeOrder": "0", "providesIntermediateUpdate": "false",
               "canReturnEarlyAfterIntermediateUpdate": "false"}


#: The ModelExchange attributes of the native FMI 3.0 model descriptions.
_FMI3_ME = {"needsExecutionTool": "false", "canBeInstantiatedOnlyOncePerProcess": "false",
            "canGetAndSetFMUState": "true", "canSerializeFMUState": "true",
            "providesDirectionalDerivative": "false", "providesAdjointDerivatives": "false",
            "needsCompletedIntegratorStep": "false", "providesEvaluateDiscreteStates": "false"}


def fmi3_sizes(c: ModelContract) -> list[int]:
    """Per value reference, the number of values of the FMI 3 variable it names: 1 for a
    scalar, n for the first element of an array of n (the array's value reference), 0 for
    its further elements (FMI 2 scalars only)."""
    sizes = []
    for i, v in enumerate(c.variables):
        if v.array is None:
            sizes.append(1)
        elif i > 0 and c.variables[i - 1].array == v.array:
            sizes.append(0)
        else:
            sizes.append(sum(1 for w in c.variables if w.array == v.array))
    return sizes


def _variable_xml3(v: Variable, vr: dict[str, int] | None = None,
                   state_vr: int | None = None) -> str:
    """One FMI 3 variable; an array's ``<Dimension>`` elements name the structural
    parameters by value reference (``vr``) or state a fixed size; a derivative names its
    state's value reference (``state_vr``)."""
    head, value = _attributes(v, with_unit=v.type == "Real")
    if state_vr is not None:
        value += f' derivative="{state_vr}"'
    text = f"    <{_FMI3_TYPES[v.type]} {head}{value} description={quoteattr(v.description)}"
    if not v.dimensions:
        return text + "/>"
    dims = "".join(f'<Dimension valueReference="{vr[d]}"/>' if isinstance(d, str)
                   else f'<Dimension start="{d}"/>' for d in v.dimensions)
    return f"{text}>{dims}</{_FMI3_TYPES[v.type]}>"


def _array_xml3(elements: list[Variable]) -> str:
    """One FMI 3 array variable of its scalar ``elements`` (same causality, type, start
    kind): the first element's value reference, the array's name and description."""
    first = elements[0]
    description = first.description.split(": ", 1)[1]
    head, _ = _attributes(Variable(**{**first.__dict__, "name": first.array,
                                      "start": None}), with_unit=False)
    unit = f" unit={quoteattr(first.unit)}" if first.unit else ""
    start = " ".join(_number(e.start) for e in elements) if first.start is not None else None
    value = unit + (f' start="{start}"' if start is not None else "")
    return (f"    <{_FMI3_TYPES[first.type]} {head}{value} "
            f"description={quoteattr(description)}>\n"
            f'      <Dimension start="{len(elements)}"/>\n'
            f"    </{_FMI3_TYPES[first.type]}>")


def _variables_xml3(c: ModelContract) -> list[str]:
    """The FMI 3 ModelVariables: scalars as they are, each array's elements as one."""
    lines: list[str] = []
    vr = {v.name: v.value_reference for v in c.variables}  # the structural parameters'
    for i, (v, n) in enumerate(zip(c.variables, fmi3_sizes(c), strict=True)):
        if v.array is None:
            lines.append(_variable_xml3(v, vr))
        elif n:
            lines.append(_array_xml3(list(c.variables[i:i + n])))
    return lines


def model_description_fmi3(c: ModelContract) -> str:
    """The FMI 3.0 modelDescription.xml of the native build of ``c``: co-simulation, and
    Model Exchange where the contract has a ``[model_exchange]`` table.

    Same variables, units, starts, descriptions and DefaultExperiment as the FMI 2.0 one
    (:func:`model_description`); the instantiationToken is the native GUID, which the
    model's ``contract.h`` states.  Dependencies are value references, as FMI 3 wants.
    FMI 3 requires an independent variable: ``time``, value reference ``N_VARIABLES``
    (after the contract's), read by the FMI 3 glue; the derivatives ``der(<state>)``
    follow it.
    """
    derivatives = c.derivatives() if has_model_exchange(c, "native") else ()
    units = sorted({v.unit for v in c.variables + derivatives if v.unit} | {"s"})  # time: s
    vr = {v.name: v.value_reference for v in c.variables + derivatives}
    _, _, categories = _KIND_ATTRIBUTES["native"]
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f"<!-- {c.name}, native FMI 3.0: generated from fmu_src/contract/{c.name}.toml "
             f"by `{REGENERATE}`; do not edit. -->",
             "<fmiModelDescription",
             '  fmiVersion="3.0"',
             f"  modelName={quoteattr(c.name)}",
             f'  instantiationToken="{guid(c, "native")}"',
             f"  description={quoteattr(c.description)}",
             f"  author={quoteattr(c.author)}",
             f"  version={quoteattr(c.version)}",
             f"  license={quoteattr(c.license)}",
             '  generationTool="vsa-embody native C FMU (FMI 3.0)"',
             '  variableNamingConvention="flat">', ""]
    if derivatives:
        lines += _interface_xml("ModelExchange", c, _FMI3_ME, ()) + [""]
    lines += _interface_xml("CoSimulation", c, _FMI3_COSIM, ())
    lines += _units_categories_experiment(c, units, categories)
    lines += _variables_xml3(c)
    lines += [f'    <Float64 name="time" valueReference="{len(c.variables)}" '
              'causality="independent" variability="continuous" unit="s" '
              'description="simulation time (FMI 3 independent variable)"/>']
    lines += [_variable_xml3(v, state_vr=vr[v.derivative]) for v in derivatives]
    lines += ["  </ModelVariables>", "", "  <ModelStructure>"]
    outputs = [v for v in c.variables if v.causality == "output"]
    for v in outputs:
        deps = _dependencies(v.depends or (), vr)
        lines.append(f'    <Output valueReference="{vr[v.name]}" dependencies="{deps}"/>')
    for v in derivatives:
        lines.append(f'    <ContinuousStateDerivative valueReference="{vr[v.name]}" '
                     f'dependencies="{_dependencies(v.depends, vr)}"/>')
    for v in outputs + list(derivatives):
        deps = ("" if v.initial_depends is None else ' dependencies="'
                + " ".join(str(vr[d]) for d in v.initial_depends) + '"')
        lines.append(f'    <InitialUnknown valueReference="{vr[v.name]}"{deps}/>')
    lines += ["  </ModelStructure>", "", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def build_description(c: ModelContract, source_files: Sequence[str], fmi: str) -> str:
    """``sources/buildDescription.xml`` of the FMI ``fmi`` ("2.0" or "3.0") build: the C
    files to compile.  Both use the FMI 3.0 format, which FMI 2.0.4 adopts."""
    files = "\n".join(f'      <SourceFile name="{escape(f)}"/>' for f in source_files)
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n'
            f"<!-- generated by `{REGENERATE}`; do not edit. -->\n"
            f'<fmiBuildDescription fmiVersion="3.0">\n'
            f'  <BuildConfiguration modelIdentifier="{c.name}" description="{c.name} as a '
            f'shared library (FMI {fmi})">\n'
            f'    <SourceFileSet language="C99">\n{files}\n    </SourceFileSet>\n'
            f'    <Library name="m" description="C maths library"/>\n'
            f"  </BuildConfiguration>\n</fmiBuildDescription>\n")
