"""The FMU contract: every variable of every model once, read from ``fmu_src/contract/``.

One TOML file per model (``fmu_src/contract/<Model>.toml``) lists the model's identity, its
DefaultExperiment and its variables in value-reference order: name, value reference,
causality, variability, type, unit, start, description and, for outputs, the inputs they
depend on directly (``depends``) and the variables their initial value depends on
(``initial_depends``).  A start written ``"=name"`` is :func:`fmu_starts`
``[name]``: the paper's case, the manifold stiffness computed.

A variable that another model already declares is written once there and used here with
``like = "<Model>.<name>"``: it takes that variable's name, causality, variability, type,
unit, start and description, and states only what differs in this model (always its
value_reference, and its own ``depends``/``initial_depends``, which name this model's
variables).  Type and unit are the quantity itself and may not be restated otherwise; an
output takes no start (FMI 2: outputs are calculated).  Unknown targets, cycles and
conflicting fields are a one-line :class:`ProblemError` naming the file and the variable.

Everything else is generated from these files by ``vsa-embody build-fmus``
(:mod:`vsa_embody.fmubuild.generate`): the modelDescription.xml of every build, the C header
``fmu_src/native/<Model>/contract.h``, the pythonfmu declarations, and the variable tables of
``fmu_src/INTERFACE.md``.  The co-simulation master takes its name lists from here
(:meth:`ModelContract.names` of :func:`contract`).

The table ``[build]`` states how the model is built (:class:`BuildFacts`): its kinds, FMI
versions, C equations and headers, pythonfmu script, golden maker and sources, and the
closed-loop SSP it is the plant of.  The models are the files of the folder
(:func:`model_names`): adding a model is one TOML file here and one folder
``fmu_src/native/<Model>/`` (``config.h``, ``model.c``).

An installed wheel has no ``fmu_src/``: there :func:`contract` reads the resolved contracts the
build packs with the package (:data:`vsa_embody._paths.PACKAGED_CONTRACTS`, written by
:func:`contracts_json`), which the stale-file test keeps equal to the TOML files.
"""

from __future__ import annotations

import json
import math
import re
import sys
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from ._paths import PACKAGED_CONTRACTS, source_root
from .errors import ProblemError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

#: Implementations of the FMUs a contract's ``[build] kinds`` names (C, pythonfmu); each
#: is a subfolder of the models folder (:mod:`vsa_embody.fmus`).
KINDS = ("native", "python")
#: FMI versions a native build can have (the pythonfmu build is FMI 2.0).
FMI_VERSIONS = (2, 3)

_CAUSALITIES = ("parameter", "calculatedParameter", "input", "output", "local", "independent",
                "structuralParameter")
_VARIABILITIES = ("constant", "fixed", "tunable", "discrete", "continuous")
_TYPES = ("Real", "Integer", "Boolean", "String", "UInt64")
#: Subfolder of the contract folder holding the models with FMI 3 array variables
#: (:func:`array_model_names`): built by the same builders, their FMI 2 build with the
#: arrays written out as scalars at the structural parameters' starts.
ARRAY_FOLDER = "arrays"
#: Fields a ``like`` variable takes from its target (and may restate, except :data:`_SAME`).
_INHERITED = ("name", "causality", "variability", "type", "unit", "start", "description",
              "elements")
#: Fields that are the quantity itself: a ``like`` variable may not state them otherwise.
_SAME = ("type", "unit")


@dataclass(frozen=True)
class Variable:
    """One model variable as the contract states it (``start`` resolved)."""

    name: str
    value_reference: int
    causality: str
    variability: str
    type: str
    description: str
    unit: str | None = None
    start: float | bool | None = None
    depends: tuple[str, ...] | None = None
    initial_depends: tuple[str, ...] | None = None
    #: For a derivative variable (:meth:`ModelContract.derivatives`): its state's name.
    derivative: str | None = None
    #: Name of the FMI 3 array variable this scalar is an element of (None: a scalar in
    #: both FMI versions); see :func:`_elements`.
    array: str | None = None
    #: FMI 3 array dimensions: each the name of a structural parameter (its value is the
    #: size) or a fixed size; None for a scalar.  ``start`` of an array is a list, row-major,
    #: at the structural parameters' starts.
    dimensions: tuple[str | int, ...] | None = None

    def fields(self) -> dict:
        """The stated fields (``dimensions`` only for an array): what digests and the
        packaged contracts hold, so a scalar model's are those of a contract without arrays."""
        return {k: v for k, v in self.__dict__.items() if k != "dimensions" or v is not None}

    def shape(self, sizes: dict[str, int]) -> tuple[int, ...]:
        """The array's shape for the structural parameters' values ``sizes`` (() = scalar)."""
        return tuple(sizes[d] if isinstance(d, str) else int(d) for d in self.dimensions or ())


@dataclass(frozen=True)
class BuildFacts:
    """How a model is built: the ``[build]`` table of its contract.

    Paths of C files are relative to ``fmu_src/native``, the pythonfmu script to
    ``fmu_src/python`` and the golden sources to the package; the builders check that they
    exist.
    """

    #: Implementations built (:data:`KINDS`).
    kinds: tuple[str, ...]
    #: FMI versions of the native build (2 always; 3 adds ``models/native3/``).
    fmi: tuple[int, ...]
    #: Stem of the equations the native model compiles (``<equations>.c`` and ``.h``).
    equations: str | None
    #: Further headers the native model includes (beyond the common layer, its equations
    #: and its own ``config.h``).
    headers: tuple[str, ...]
    #: The pythonfmu script (kind ``python``).
    python: str | None
    #: Name of the scheme computing the golden result (:mod:`vsa_embody.fmubuild.golden`).
    golden: str
    #: Python sources the golden result is computed from (its digest hashes them).
    golden_sources: tuple[str, ...]
    #: File name of the closed-loop SSP with this model as the plant, if it is one.
    ssp: str | None = None
    #: Further C files the native model compiles (relative to ``fmu_src/native``).
    sources: tuple[str, ...] = ()


@dataclass(frozen=True)
class ModelExchange:
    """The Model Exchange interface of a native model: the ``[model_exchange]`` table.

    ``states`` are the continuous states in the order of the FMI state vector (Real
    variables of the contract, continuous, not inputs); ``depends[i]`` names what the
    derivative of ``states[i]`` depends on: states, inputs and the parameters of its
    formula.  The derivative variables themselves are not written in the contract:
    :meth:`ModelContract.derivatives` makes them, ``der(<state>)``, numbered after the
    contract's variables and the FMI 3 independent variable ``time``.
    """

    states: tuple[str, ...]
    depends: tuple[tuple[str, ...], ...]


def _strings(raw: dict, key: str, where: str, required: bool) -> tuple[str, ...] | None:
    value = raw.get(key)
    if value is None:
        if required:
            raise ProblemError(f"{where}: missing key {key!r} (a list of strings)")
        return None
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise ProblemError(f"{where}: {key} {value!r} must be a list of non-empty strings")
    if len(set(value)) != len(value):
        raise ProblemError(f"{where}: {key} {value!r} names an entry twice")
    return tuple(value)


def _string(raw: dict, key: str, where: str, required: bool) -> str | None:
    value = raw.get(key)
    if value is None:
        if required:
            raise ProblemError(f"{where}: missing key {key!r} (a string)")
        return None
    if not isinstance(value, str) or not value:
        raise ProblemError(f"{where}: {key} {value!r} must be a non-empty string")
    return value


def _build(data: dict, path: Path) -> BuildFacts:
    """The checked ``[build]`` table of the contract ``path``."""
    where = f"contract {path}, [build]"
    raw = data.get("build")
    if not isinstance(raw, dict):
        raise ProblemError(f"contract {path}: missing table [build] (kinds, fmi, equations, "
                           "golden, golden_sources, ...)")
    unknown = set(raw) - set(BuildFacts.__dataclass_fields__)
    if unknown:
        raise ProblemError(f"{where}: unknown keys {', '.join(sorted(unknown))}")
    kinds = _strings(raw, "kinds", where, required=True)
    bad = [k for k in kinds if k not in KINDS]
    if not kinds or bad:
        raise ProblemError(f"{where}: kinds {list(kinds)!r} must be some of {', '.join(KINDS)}")
    fmi = raw.get("fmi")
    if (not isinstance(fmi, list)
            or not all(type(v) is int and v in FMI_VERSIONS for v in fmi)
            or len(set(fmi)) != len(fmi) or 2 not in fmi):
        raise ProblemError(f"{where}: fmi {fmi!r} must be a list of FMI versions out of "
                           f"{list(FMI_VERSIONS)} that holds 2")
    if 3 in fmi and "native" not in kinds:
        raise ProblemError(f"{where}: fmi 3 is built natively only; kinds {list(kinds)!r} "
                           "lack native")
    native, python = "native" in kinds, "python" in kinds
    facts = BuildFacts(
        kinds=kinds, fmi=tuple(fmi),
        equations=_string(raw, "equations", where, required=native),
        headers=_strings(raw, "headers", where, required=False) or (),
        python=_string(raw, "python", where, required=python),
        golden=_string(raw, "golden", where, required=True),
        golden_sources=_strings(raw, "golden_sources", where, required=True),
        ssp=_string(raw, "ssp", where, required=False),
        sources=_strings(raw, "sources", where, required=False) or ())
    for key, kind in (("equations", "native"), ("python", "python")):
        if getattr(facts, key) is not None and kind not in kinds:
            raise ProblemError(f"{where}: {key} is for kind {kind}, which kinds "
                               f"{list(kinds)!r} lack")
    if facts.headers and not native:
        raise ProblemError(f"{where}: headers are for kind native, which kinds "
                           f"{list(kinds)!r} lack")
    if not facts.golden_sources:
        raise ProblemError(f"{where}: golden_sources must name the Python sources of the "
                           "golden result")
    if facts.ssp is not None and not facts.ssp.endswith(".ssp"):
        raise ProblemError(f"{where}: ssp {facts.ssp!r} must be a file name ending in .ssp")
    return facts


def build_fault(c: ModelContract, key: str, message: str) -> str:
    """A one-line fault of the fact ``key`` of ``c``'s ``[build]`` table, naming its file."""
    return f"contract {c.source}, [build] {key}: {message}"


@dataclass(frozen=True)
class ModelContract:
    """A model's identity, DefaultExperiment and variables in value-reference order."""

    name: str
    description: str
    author: str
    version: str
    license: str
    start_time: float
    stop_time: float
    step_size: float
    variables: tuple[Variable, ...]
    build: BuildFacts
    source: Path
    model_exchange: ModelExchange | None = None

    def derivatives(self) -> tuple[Variable, ...]:
        """The derivative variables ``der(<state>)`` of the Model Exchange states, in state
        order: local, continuous, the state's unit over seconds, with value references
        from ``len(variables) + 1`` on (``len(variables)`` is the FMI 3 ``time``).  Their
        ``depends`` are the states and inputs of :attr:`ModelExchange.depends` (the
        knowns of continuous-time mode); their ``initial_depends`` the parameters and
        inputs, with each state replaced by its own ``initial_depends``."""
        me = self.model_exchange
        if me is None:
            return ()
        base = len(self.variables) + 1
        out = []
        for k, (state, deps) in enumerate(zip(me.states, me.depends, strict=True)):
            s = self.variable(state)
            initial: list[str] = []
            for d in deps:
                v = self.variable(d)
                extra = ((d,) if v.causality in ("parameter", "input")
                         else v.initial_depends or ())
                initial += [e for e in extra if e not in initial]
            order = {v.name: v.value_reference for v in self.variables}
            out.append(Variable(
                name=f"der({state})", value_reference=base + k, causality="local",
                variability="continuous", type="Real",
                description=f"time derivative of {state} (Model Exchange)",
                unit=derivative_unit(s.unit),
                depends=tuple(sorted((d for d in deps if self.variable(d).causality
                                      != "parameter"), key=order.__getitem__)),
                initial_depends=tuple(sorted(initial, key=order.__getitem__)),
                derivative=state))
        return tuple(out)

    def variable(self, name: str) -> Variable:
        """The variable called ``name``; ProblemError if the model has none."""
        for v in self.variables:
            if v.name == name:
                return v
        raise ProblemError(f"{self.name} has no variable {name!r}")

    def names(self, causality: str | None = None) -> tuple[str, ...]:
        """Names of the variables (of one causality), in value-reference order."""
        return tuple(v.name for v in self.variables
                     if causality is None or v.causality == causality)

    def starts(self) -> dict[str, float | bool]:
        """{name: start} of every variable that has a start value."""
        return {v.name: v.start for v in self.variables if v.start is not None}


def _resolve(value, where: str, starts: dict[str, float | bool]):
    if isinstance(value, str) and value.startswith("="):
        key = value[1:]
        if key not in starts:
            raise ProblemError(f"{where}: start {value!r} names no entry of "
                               f"fmu_starts() ({', '.join(sorted(starts))})")
        return starts[key]
    return value


def _read(path: Path, files: dict[Path, dict]) -> dict:
    """The TOML of ``path`` (read once per :func:`parse_contract` call, into ``files``)."""
    if path not in files:
        try:
            files[path] = tomllib.loads(path.read_text(encoding="utf-8"))
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise ProblemError(f"contract {path}: {exc}") from None
    return files[path]


def _like(raw: dict, where: str, path: Path, files: dict[Path, dict],
          trail: tuple[str, ...] = ()) -> dict:
    """``raw`` with the fields of its ``like`` target filled in (targets resolved in turn).

    ``trail`` holds the ``Model.name`` of the variables on the way, to name a cycle.
    """
    target = raw.get("like")
    if target is None:
        return raw
    if not isinstance(target, str) or target.count(".") != 1 or "" in target.split("."):
        raise ProblemError(f"{where}: like {target!r} must be \"<Model>.<variable>\"")
    model, name = target.split(".")
    trail = trail + (f"{path.stem}.{raw.get('name', name)}",)
    if target in trail:
        raise ProblemError(f"{where}: like cycle {' -> '.join(trail + (target,))}")
    file = path.parent / f"{model}.toml"
    if not file.is_file():
        raise ProblemError(f"{where}: like {target!r} names no contract ({file} does not exist)")
    found = [(i, v) for i, v in enumerate(_read(file, files).get("variable", []))
             if v.get("name", str(v.get("like", "")).partition(".")[2]) == name]
    if not found:
        raise ProblemError(f"{where}: like {target!r}: {file} has no variable {name!r}")
    i, base = found[0]
    base = _like(base, f"contract {file}, variable {i} ({name})", file, files, trail)
    for key in _SAME:
        if key in raw and raw[key] != base.get(key):
            raise ProblemError(f"{where}: {key} {raw[key]!r} conflicts with {base.get(key)!r} "
                               f"of like {target!r}")
    merged = {k: base[k] for k in _INHERITED if k in base}
    merged.update((k, v) for k, v in raw.items() if k != "like")
    if merged.get("causality") == "output" and "start" not in raw:
        merged.pop("start", None)
    return merged


def _model_exchange(data: dict, path: Path,
                    variables: list[Variable]) -> ModelExchange | None:
    """The checked ``[model_exchange]`` table of the contract ``path``, or None."""
    raw = data.get("model_exchange")
    if raw is None:
        return None
    where = f"contract {path}, [model_exchange]"
    if not isinstance(raw, dict) or set(raw) - {"states", "depends"}:
        raise ProblemError(f"{where}: a table of states (a list of names) and depends "
                           "(a table: state = [names])")
    by_name = {v.name: v for v in variables}
    states = _strings(raw, "states", where, required=True)
    for name in states:
        v = by_name.get(name)
        if (v is None or v.type != "Real" or v.variability != "continuous"
                or v.causality in ("input", "parameter")):
            raise ProblemError(f"{where}: state {name!r} must be a continuous Real variable "
                               "of the contract that is not an input or a parameter")
    depends = raw.get("depends")
    if not isinstance(depends, dict) or set(depends) != set(states):
        raise ProblemError(f"{where}: depends must have one entry per state "
                           f"({', '.join(states)})")
    lists = []
    for name in states:
        deps = _strings(depends, name, f"{where} depends", required=True)
        for d in deps:
            v = by_name.get(d)
            if v is None or (v.causality not in ("input", "parameter") and d not in states):
                raise ProblemError(f"{where}: der({name}) depends on {d!r}, which is not a "
                                   "state, an input or a parameter of the contract")
            if d in states and v.initial_depends is None:
                raise ProblemError(f"{where}: state {d!r} needs initial_depends (its "
                                   "derivatives' initial dependencies come from it)")
        lists.append(deps)
    return ModelExchange(states=states, depends=tuple(lists))


def derivative_unit(unit: str | None) -> str:
    """The unit of a time derivative: ``unit`` over seconds, written as the contract writes
    units (``m`` -> ``m/s``, ``N/m`` -> ``N/(m.s)``, ``m2.s`` -> ``m2``)."""
    powers: dict[str, int] = {}
    num, _, den = (unit or "1").partition("/")
    for sign, text in ((1, num), (-1, den)):
        for factor in filter(None, text.strip("()").split(".")):
            m = re.fullmatch(r"([A-Za-z]+|1)(-?\d+)?", factor)
            if not m:
                raise ProblemError(f"unit {unit!r}: cannot read the factor {factor!r}")
            if m.group(1) != "1":
                powers[m.group(1)] = powers.get(m.group(1), 0) + sign * int(m.group(2) or 1)
    powers["s"] = powers.get("s", 0) - 1

    def product(items: list[tuple[str, int]]) -> str:
        return ".".join(f"{a}{p if p != 1 else ''}" for a, p in items)

    up = [(a, p) for a, p in powers.items() if p > 0]
    down = [(a, -p) for a, p in powers.items() if p < 0]
    text = product(up) or "1"
    if down:
        text += "/" + (f"({product(down)})" if len(down) > 1 else product(down))
    return text


def _elements(v: Variable, names, where: str) -> list[Variable]:
    """The scalars of an array entry (``elements = ["a", "b", ...]``): ``v`` is the FMI 3
    array; FMI 2 and the pythonfmu build see one scalar per element, named by ``names``,
    with consecutive value references from ``v``'s (the first element's is the array's).
    """
    if (not isinstance(names, list) or len(names) < 2
            or not all(isinstance(n, str) and n for n in names)):
        raise ProblemError(f"{where}: elements {names!r} must be a list of at least two "
                           "variable names")
    if v.causality != "parameter" or v.type != "Real":
        raise ProblemError(f"{where}: an array (elements) must be a Real parameter, got "
                           f"{v.causality} {v.type}")
    return [Variable(**{**v.__dict__, "name": n, "value_reference": v.value_reference + j,
                        "description": f"element {j} of the FMI 3 array {v.name}: "
                                       f"{v.description}", "array": v.name})
            for j, n in enumerate(names)]


def parse_contract(path: str | Path) -> ModelContract:
    """Read and check one contract file; ProblemError names the file and the fault.

    ``like`` entries are resolved against the contract files next to ``path``.
    """

    path = Path(path)
    files: dict[Path, dict] = {}
    data = _read(path, files)
    starts = fmu_starts()
    model = data.get("model", {})
    experiment = data.get("experiment", {})
    variables: list[Variable] = []
    seen: set[str] = set()
    for i, raw in enumerate(data.get("variable", [])):
        where = f"contract {path}, variable {i} ({raw.get('name', raw.get('like', '?'))})"
        unknown = (set(raw) - {f for f in Variable.__dataclass_fields__} - {"like", "elements"}
                   | {"derivative", "array"} & set(raw))  # derivative variables are generated
        if unknown:
            raise ProblemError(f"{where}: unknown keys {', '.join(sorted(unknown))}")
        raw = dict(_like(raw, where, path, files))
        elements = raw.pop("elements", None)
        try:
            start = raw.get("start")
            v = Variable(**{**raw, "start": tuple(_resolve(e, where, starts) for e in start)
                            if isinstance(start, list) else _resolve(start, where, starts),
                            "depends": None if raw.get("depends") is None
                            else tuple(raw["depends"]),
                            "initial_depends": None if raw.get("initial_depends") is None
                            else tuple(raw["initial_depends"]),
                            "dimensions": None if raw.get("dimensions") is None
                            else tuple(raw["dimensions"])})
        except TypeError as exc:
            raise ProblemError(f"{where}: {exc}") from None
        if v.value_reference != len(variables):
            raise ProblemError(f"{where}: value_reference {v.value_reference} must be "
                               f"{len(variables)} (variables are listed in value-reference "
                               "order from 0, an array's elements one each)")
        if (v.causality not in _CAUSALITIES or v.variability not in _VARIABILITIES
                or v.type not in _TYPES):
            raise ProblemError(f"{where}: causality {v.causality!r}, variability "
                               f"{v.variability!r} or type {v.type!r} is not FMI's")
        for e in [v] if elements is None else _elements(v, elements, where):
            if e.name in seen:
                raise ProblemError(f"{where}: name {e.name!r} given twice")
            seen.add(e.name)
            variables.append(e)
    _check_dimensions(variables, path)
    for v in variables:
        for dep in (v.depends or ()) + (v.initial_depends or ()):
            if dep not in seen:
                raise ProblemError(f"contract {path}: {v.name} depends on unknown {dep!r}")
    if model.get("name") not in (None, path.stem):
        raise ProblemError(f"contract {path}: [model] name {model['name']!r} must be the file's "
                           f"stem {path.stem!r}")
    build = _build(data, path)
    model_exchange = _model_exchange(data, path, variables)
    try:
        return ModelContract(
            name=model["name"], description=model["description"], author=model["author"],
            version=model["version"], license=model["license"],
            start_time=float(_resolve(experiment["start_time"], str(path), starts)),
            stop_time=float(_resolve(experiment["stop_time"], str(path), starts)),
            step_size=float(_resolve(experiment["step_size"], str(path), starts)),
            variables=tuple(variables), build=build, source=path,
            model_exchange=model_exchange)
    except KeyError as exc:
        raise ProblemError(f"contract {path}: missing {exc}") from None


def _check_dimensions(variables: list[Variable], path: Path) -> None:
    """Each dimension names a structural UInt64 parameter (or is a size >= 1), and each
    array's start has as many entries as its shape at the parameters' starts."""
    structural = {v.name: v for v in variables if v.causality == "structuralParameter"}
    for v in structural.values():
        if v.type != "UInt64" or not isinstance(v.start, int) or v.start < 1:
            raise ProblemError(f"contract {path}: structural parameter {v.name} must be a "
                               f"UInt64 with a start >= 1, got {v.type} {v.start!r}")
    sizes = {name: v.start for name, v in structural.items()}
    for v in variables:
        for d in v.dimensions or ():
            if not (d in sizes if isinstance(d, str) else type(d) is int and d >= 1):
                raise ProblemError(f"contract {path}: {v.name} has dimension {d!r}: neither "
                                   f"a structural parameter ({', '.join(sizes) or 'none'}) "
                                   "nor a size >= 1")
        if v.dimensions and v.start is not None:
            count = math.prod(v.shape(sizes))
            if not isinstance(v.start, tuple) or len(v.start) != count:
                raise ProblemError(f"contract {path}: {v.name} needs a start of {count} "
                                   f"entries (shape {v.shape(sizes)}), got {v.start!r}")


def structural_sizes(c: ModelContract) -> dict[str, int]:
    """{structural parameter: its start} of ``c``: the sizes of its FMI 2 build."""
    return {v.name: int(v.start) for v in c.variables if v.causality == "structuralParameter"}


def array_model_names() -> tuple[str, ...]:
    """The models with array variables, sorted: the stems of
    ``fmu_src/contract/arrays/*.toml`` (:data:`ARRAY_FOLDER`).  They are not among
    :func:`model_names`, whose models every scalar test and tool runs."""
    return tuple(sorted(p.stem for p in (contract_dir() / ARRAY_FOLDER).glob("*.toml")))


def contract_dir() -> Path:
    """Folder of the contract files: ``fmu_src/contract`` of the source checkout."""
    return source_root() / "fmu_src" / "contract"


def model_names(kind: str | None = None, fmi: int | None = None, *,
                arrays: bool = False) -> tuple[str, ...]:
    """The models, sorted: the stems of ``fmu_src/contract/*.toml`` or, where that folder is
    absent (an installed wheel), the packaged contracts' names; with ``arrays`` the models
    with array variables (:func:`array_model_names`) after them.  ``kind`` and ``fmi`` keep
    those built as that kind (:data:`KINDS`) and with that FMI version."""
    folder = contract_dir()
    if folder.is_dir():
        names = sorted(p.stem for p in folder.glob("*.toml"))
    elif PACKAGED_CONTRACTS.is_file():
        names = sorted(_packaged(str(PACKAGED_CONTRACTS)))
    else:
        names = []
    if arrays:
        names += array_model_names()
    if kind is None and fmi is None:
        return tuple(names)
    return tuple(m for m in names
                 if (kind is None or kind in contract(m).build.kinds)
                 and (fmi is None or fmi in contract(m).build.fmi))


def contract(model: str) -> ModelContract:
    """The contract of ``model`` (read once per file): from ``fmu_src/contract/`` of the
    source checkout, or, where that has none (an installed wheel), from the packaged copy."""
    path = contract_dir() / f"{model}.toml"
    if not path.is_file() and (contract_dir() / ARRAY_FOLDER / f"{model}.toml").is_file():
        path = contract_dir() / ARRAY_FOLDER / f"{model}.toml"
    if not path.is_file() and PACKAGED_CONTRACTS.is_file():
        packaged = _packaged(str(PACKAGED_CONTRACTS))
        if model in packaged:
            return packaged[model]
    return _contract_at(str(path), model)


@cache
def _contract_at(path_text: str, model: str) -> ModelContract:
    path = Path(path_text)
    if not path.is_file():
        raise ProblemError(f"no contract for {model!r} at {path}; the models with one are "
                           f"{', '.join(model_names())}")
    return parse_contract(path)


def clear_contract_cache() -> None:
    """Forget the contracts read so far (after their start values changed on disk)."""
    _contract_at.cache_clear()


def contracts_json(contracts: tuple[ModelContract, ...]) -> str:
    """The packaged form of ``contracts``: JSON of the resolved fields, by model name."""
    models = {}
    for c in contracts:
        fields = {k: v for k, v in c.__dict__.items()
                  if k not in ("variables", "build", "source", "model_exchange")}
        build = {k: v for k, v in c.build.__dict__.items() if k != "sources" or v}
        models[c.name] = {**fields, "variables": [v.fields() for v in c.variables],
                          "build": build}
        if c.model_exchange is not None:
            models[c.name]["model_exchange"] = c.model_exchange.__dict__
    return json.dumps({"generated": "from fmu_src/contract/*.toml by `vsa-embody build-fmus`; "
                                    "do not edit", "models": models},
                      indent=1, ensure_ascii=False) + "\n"


@cache
def _packaged(path_text: str) -> dict[str, ModelContract]:
    """{model: contract} of the packaged file (:func:`contracts_json`)."""
    path = Path(path_text)
    try:
        models = json.loads(path.read_text(encoding="utf-8"))["models"]
        return {name: ModelContract(**{
            **m, "source": path,
            "model_exchange": None if m.get("model_exchange") is None else ModelExchange(
                states=tuple(m["model_exchange"]["states"]),
                depends=tuple(tuple(d) for d in m["model_exchange"]["depends"])),
            "build": BuildFacts(**{k: tuple(v) if isinstance(v, list) else v
                                   for k, v in m["build"].items()}),
            "variables": tuple(Variable(**{
                **v, **{k: None if v[k] is None else tuple(v[k])
                        for k in ("depends", "initial_depends")}}) for v in m["variables"])})
            for name, m in models.items()}
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ProblemError(f"packaged contracts {path}: {exc}") from None


def fmu_starts() -> dict[str, float | bool]:
    """The values the contract's ``start = "=name"`` entries name.

    x3° is the paper's line-search optimum (:func:`vsa_embody.defaults.fmu_equilibrium_start`,
    computed by :mod:`vsa_embody.fmubuild.optimum`); the stiffness is computed on the
    manifold, x4° = m phi(x1°) / (x3° - x1°), from the defaults (:mod:`vsa_embody.defaults`),
    never written as a literal.
    """
    from . import defaults as D
    from .model import equations as eq
    from .model.problem import COST_PRESETS

    c = list(eq.duffing_coefficients(D.ALPHA, D.BETA, D.GAMMA))
    c += [0.0] * (D.N_COEFFICIENTS - len(c))
    x3_0 = D.fmu_equilibrium_start()
    x4_0 = eq.manifold_stiffness(D.MASS, c, D.X1_0, D.X2_0, x3_0)
    starts: dict[str, float | bool] = {
        "mass": D.MASS, "x1_0": D.X1_0, "x2_0": D.X2_0, "x3_0": x3_0,
        "x4_0": x4_0, "W11": D.METRIC[0], "W12": D.METRIC[1], "W22": D.METRIC[2],
        "max_step": D.MAX_STEP, "spring_exponent": D.SPRING_EXPONENT,
        "spring_constant": D.SPRING_CONSTANT, "motor_inertia": D.MOTOR_INERTIA,
        "bandwidth": D.SERVO_BANDWIDTH, "damping": D.SERVO_DAMPING,
        "stop_time": D.HORIZON, "step": D.STEP,
        "alpha": D.ALPHA, "beta": D.BETA, "gamma": D.GAMMA,
    }
    starts.update({f"c{i}": float(v) for i, v in enumerate(c)})
    starts.update({f"c{i}_{j}": 0.0 for i in range(D.N_VELOCITY_ROWS)
                   for j in range(1, D.N_VELOCITY_POWERS + 1)})  # the Duffing case: phi(x1)
    w_eq, w_k, w_u = COST_PRESETS[D.COST]
    starts.update(w_eq=w_eq, w_k=w_k, w_u=w_u, **{"lambda": D.STABILISATION})
    return starts
