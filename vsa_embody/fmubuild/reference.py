"""The reference result inside every native FMU (FMI-LS-REF) and the cross-check tree.

**Inside the FMU.**  The layered standard FMI-LS-REF (``org.fmi-standard.fmi-ls-ref``,
version :data:`LS_VERSION`) puts related files under ``extra/org.fmi-standard.fmi-ls-ref/``
and describes each in that folder's ``fmi-ls-manifest.xml`` with a ``<Related>`` element
(MIME type, source relative to the manifest, role, description).  Every native FMU carries:

- ``<Model>_ref.csv``, role ``result``: the golden result of its DefaultExperiment
  (``fmu_src/golden/<Model>_ref.csv``, :mod:`vsa_embody.fmubuild.golden`), every output;
- ``<Model>_in.csv``, role ``testcase``, where the model has inputs: the inputs the
  reference result was computed with (held at their start values, so two rows: start and
  stop time).  EmbodimentController has none: its reference is its run with the inputs
  left unset, in which it advances its own prediction of the plant (an input file would
  replace that prediction; :data:`vsa_embody.fmubuild.golden.INPUTS_UNSET`);
- ``<Model>_me_ref.csv``, role ``result``, where the co-simulation reference is not the
  Model Exchange solution (EmbodimentController: :mod:`vsa_embody.fmubuild.me_reference`
  says why the others' ``_ref.csv`` serves both interfaces);
- ``documentation/fmi-ls-ref.txt``: what the files are and how to compare against them.

**The compatibility-information tree** (:func:`write_dist`, ``vsa-embody build-fmus --dist
DIR``) follows the FMI cross-check rules: for every native FMU and every platform it has a
binary for, ``DIR/fmus/<FMI version>/cs/<platform>/vsa-embody/<version>/<Model>/`` holds
``<Model>.fmu``, ``<Model>_ref.csv`` (at most :data:`MAX_REF_VARIABLES` variables and
under :data:`MAX_CSV_BYTES`), ``<Model>_in.csv`` for a model with inputs,
``<Model>_ref.opt`` (start, stop, step, relative tolerance of the comparison) and a
``ReadMe.md`` (which says, for EmbodimentController, why it has no input file).  Every FMU
with Model Exchange also has ``DIR/fmus/<FMI version>/me/<platform>/...`` with the same
files, its reference the exact solution of the model and its ``_ref.opt`` the tolerance of
a variable-step solver (:mod:`vsa_embody.fmubuild.me_reference`).
"""

from __future__ import annotations

import os
import shutil
import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from ..contract import ModelContract, contract
from ..errors import ProblemError
from .golden import INPUTS_UNSET, golden_text, held_inputs, parse_csv, to_csv, tolerance
from .me_reference import (
    agreement,
    has_model_exchange,
    me_input_description,
    me_input_name,
    me_input_table,
    me_options,
    me_readme_lines,
    me_reference_name,
    me_result,
    packs_own_reference,
    solver_tolerance,
)

#: The layered standard's name and the version of it these files follow.
LS_NAME = "org.fmi-standard.fmi-ls-ref"
LS_VERSION = "1.0.0-alpha.1"
#: Where its files go inside the FMU.
LS_FOLDER = f"extra/{LS_NAME}"
MANIFEST = "fmi-ls-manifest.xml"
DOCUMENTATION = "documentation/fmi-ls-ref.txt"
#: The cross-check rules' limits of a reference file.
MAX_REF_VARIABLES = 10
MAX_CSV_BYTES = 1_000_000
#: The tool folder of the cross-check tree.
TOOL = "vsa-embody"


def reference_name(model: str) -> str:
    return f"{model}_ref.csv"


def input_name(model: str) -> str:
    return f"{model}_in.csv"


def input_table(c: ModelContract) -> tuple[list[str], np.ndarray] | None:
    """(names, rows) of the inputs the golden result holds (their starts, at the start and
    the stop time); None for a model without inputs or whose golden run leaves them unset
    (:data:`vsa_embody.fmubuild.golden.INPUTS_UNSET`: EmbodimentController)."""
    return None if c.build.golden in INPUTS_UNSET else held_inputs(c)


def manifest(model: str, has_inputs: bool) -> str:
    """The text of ``fmi-ls-manifest.xml`` of ``model``."""
    both = " (co-simulation and Model Exchange)" if (
        has_model_exchange(model) and not packs_own_reference(model)) else ""
    related = [("text/csv", reference_name(model), "result",
                "Outputs of the default experiment (start values, inputs at their starts)"
                + both)]
    if packs_own_reference(model):
        related.append(("text/csv", me_reference_name(model), "result",
                        "Model Exchange: outputs of the default experiment, the exact "
                        f"solution with the inputs of {me_input_name(model)}"))
        related.append(("text/csv", me_input_name(model), "testcase",
                        "Model Exchange: inputs of the default experiment (linear between "
                        f"rows), from which {me_reference_name(model)} results"))
    if has_inputs:
        related.append(("text/csv", input_name(model), "testcase",
                        f"Inputs of the default experiment, from which {reference_name(model)}"
                        " results"))
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', "<fmiReferences",
             '    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"',
             '    xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest"',
             f'    fmi-ls:fmi-ls-name="{LS_NAME}"', f'    fmi-ls:fmi-ls-version="{LS_VERSION}"',
             '    fmi-ls:fmi-ls-description="Layered Standard providing information on related'
             ' files included in an FMU.">']
    lines += [f"    <Related type={quoteattr(t)} source={quoteattr(s)} role={quoteattr(r)} "
              f"description={quoteattr(d)}/>" for t, s, r, d in related]
    return "\n".join([*lines, "</fmiReferences>"]) + "\n"


def _documentation(c: ModelContract, has_inputs: bool) -> str:
    inputs = (f" and {input_name(c.name)} the inputs it was computed with (each held at its "
              "start value)") if has_inputs else ""
    return (f"{c.name}: reference result (FMI-LS-REF, {LS_FOLDER}/{MANIFEST})\n\n"
            f"{reference_name(c.name)} is the result of the default experiment (start "
            f"{c.start_time:g} s, stop {c.stop_time:g} s, communication step {c.step_size:g} s"
            f"), every output every 0.1 s{inputs}.  It is computed without any FMU, by "
            "vsa-embody's Python twin of the scheme the FMU implements (or, for the one-block "
            "loop EmbodiedActuator, by scipy's solve_ivp at rtol 1e-12).  An importer "
            "running the default experiment at that step should reproduce it to a relative "
            f"difference |a - b| / (1 + |b|) of {tolerance(c.name):g}.\n"
            + (_me_documentation(c) if has_model_exchange(c.name) else ""))


def _me_documentation(c: ModelContract) -> str:
    if packs_own_reference(c.name):
        which = (f"{me_reference_name(c.name)} is the reference of the Model Exchange "
                 f"interface: the exact solution with the inputs of {me_input_name(c.name)} "
                 "(the plant state along the closed loop, interpolated linearly between "
                 "its rows)")
    else:
        which = (f"{reference_name(c.name)} is also the reference of the Model Exchange "
                 "interface: it is the exact solution to within the tolerance above")
    return (f"\nModel Exchange: {which}.  A variable-step solver at relative tolerance "
            f"{solver_tolerance(c.name):g} should reproduce it to "
            f"{agreement(c.name):g}.\n")


def stage_reference(model: str, root: str | os.PathLike) -> None:
    """Write ``model``'s reference files into the staged FMU folder ``root`` (its
    ``extra/`` and ``documentation/``): the golden result is the stored file where it is
    current, else computed now (:func:`vsa_embody.fmubuild.golden.golden_text`)."""
    c = contract(model)
    root = Path(root)
    folder = root / LS_FOLDER
    folder.mkdir(parents=True, exist_ok=True)
    (folder / reference_name(model)).write_text(golden_text(model), encoding="utf-8")
    table = input_table(c)
    if table is not None:
        (folder / input_name(model)).write_text(to_csv(*table), encoding="utf-8")
    if packs_own_reference(model):
        (folder / me_reference_name(model)).write_text(to_csv(*me_result(model)),
                                                       encoding="utf-8")
        (folder / me_input_name(model)).write_text(to_csv(*me_input_table(c)),
                                                   encoding="utf-8")
    (folder / MANIFEST).write_text(manifest(model, table is not None), encoding="utf-8")
    (root / DOCUMENTATION).parent.mkdir(parents=True, exist_ok=True)
    (root / DOCUMENTATION).write_text(_documentation(c, table is not None), encoding="utf-8")


def read_packed(fmu: str | os.PathLike) -> dict[str, str]:
    """{file name: text} of the files under the FMU's ``extra/org.fmi-standard.fmi-ls-ref``."""
    with zipfile.ZipFile(fmu) as zf:
        return {n[len(LS_FOLDER) + 1:]: zf.read(n).decode("utf-8") for n in zf.namelist()
                if n.startswith(LS_FOLDER + "/") and not n.endswith("/")}


def reference_variables(c: ModelContract) -> list[str]:
    """The variables of the cross-check ``_ref.csv``: at most :data:`MAX_REF_VARIABLES`
    outputs, ``cost`` first where the model has it (the number the project is about),
    then the others in the contract's order; of a model with arrays its scalar outputs, the
    variables both of its FMI versions name alike."""
    outputs = [v.name for v in c.variables if v.causality == "output" and not v.dimensions]
    ordered = (["cost"] if "cost" in outputs else []) + [n for n in outputs if n != "cost"]
    return ordered[:MAX_REF_VARIABLES]


def thinned_reference(model: str, interface: str = "cs") -> str:
    """The cross-check ``_ref.csv`` of ``model``: time and :func:`reference_variables`,
    every row of the golden result (``interface`` "cs") or of the Model Exchange solution
    ("me", :func:`vsa_embody.fmubuild.me_reference.me_result`); ProblemError if it would
    reach :data:`MAX_CSV_BYTES`."""
    names, rows = parse_csv(golden_text(model)) if interface == "cs" else me_result(model)
    keep = reference_variables(contract(model))
    index = [0, *(names.index(n) for n in keep)]
    text = to_csv(["time", *keep], rows[:, index])
    if len(text.encode()) >= MAX_CSV_BYTES:
        raise ProblemError(f"{model}: the reference CSV would be {len(text.encode())} bytes, "
                           f"over the cross-check limit {MAX_CSV_BYTES}")
    return text


def options(c: ModelContract) -> str:
    """The cross-check ``_ref.opt`` of a co-simulation run of the default experiment; the
    relative tolerance is the agreement an importer should reach (:func:`golden.tolerance`)."""
    return (f"StartTime, {c.start_time!r}\nStopTime, {c.stop_time!r}\n"
            f"StepSize, {c.step_size!r}\nRelTol, {tolerance(c.name)!r}\n")


#: The cross-check rules' names of the two interface types, and their words in a ReadMe.
INTERFACES = {"cs": "co-simulation", "me": "Model Exchange"}


def _readme(c: ModelContract, fmi: str, interface: str, platform: str, tested: str,
            has_inputs: bool) -> str:
    held = "the inputs, held at their start values." if interface == "cs" else \
        me_input_description(c)
    inputs = f"- `{input_name(c.name)}`: {held}\n" if has_inputs else ""
    if not has_inputs and c.names("input"):
        inputs = ("- no input file: the reference is the run with the inputs "
                  f"({', '.join(c.names('input'))}) left unset, in which the block advances "
                  "its own prediction of them from its start state; setting them, even to "
                  "their start values, replaces that prediction.\n")
    if interface == "cs":
        opt = ("start, stop, communication step; RelTol is the relative agreement "
               "|a - b| / (1 + |b|) an importer should reach.\n\n")
    else:
        opt = ("start, stop, StepSize 0 (a variable-step solver), RelTol the relative "
               "tolerance to give that solver, OutputIntervalLength the time between two "
               "rows.\n\n" + me_readme_lines(c) + "\n")
    return (f"# {c.name} (FMI {fmi}, {INTERFACES[interface]}, {platform})\n\n"
            f"{c.description}\n\n"
            f"Exported by vsa-embody {c.version}: a hand-written C FMU built from the sources it "
            "carries (`sources/`), with binaries for x86_64 and aarch64 Linux, x86_64 Windows "
            "and x86_64 and aarch64 macOS.\n\n"
            f"- `{c.name}.fmu`: the FMU (co-simulation and Model Exchange where it has both); "
            f"it also carries its full reference result as FMI-LS-REF (`{LS_FOLDER}/`).\n"
            f"- `{reference_name(c.name)}`: the result of the default experiment, "
            f"{', '.join(reference_variables(c))}.\n{inputs}"
            f"- `{c.name}_ref.opt`: {opt}"
            f"Tested on this platform: {tested}\n")


def _interfaces(fmu: Path) -> tuple[set[str], list[str]]:
    """(binary folders, interface types "cs"/"me") of the FMU ``fmu``."""
    with zipfile.ZipFile(fmu) as zf:
        folders = {n.split("/")[1] for n in zf.namelist()
                   if n.startswith("binaries/") and n.count("/") == 2}
        description = zf.read("modelDescription.xml").decode("utf-8")
    kinds = [k for k, tag in (("cs", "<CoSimulation"), ("me", "<ModelExchange"))
             if tag in description]
    return folders, kinds


def folder_files(c: ModelContract, interface: str) -> dict[str, str]:
    """{file name: text} of a cross-check folder of ``c`` for ``interface`` ("cs", "me"),
    all but the FMU and the ReadMe."""
    if interface == "cs":
        table, opt = input_table(c), options(c)
    else:
        table, opt = me_input_table(c), me_options(c)
    files = {reference_name(c.name): thinned_reference(c.name, interface),
             f"{c.name}_ref.opt": opt}
    if table is not None:
        files[input_name(c.name)] = to_csv(*table)
    return files


def write_dist(models: str | os.PathLike, dist: str | os.PathLike,
               tested: dict[str, str] | None = None) -> list[Path]:
    """Write the cross-check tree of the native FMUs of the models folder ``models``
    (``native/`` FMI 2, ``native3/`` FMI 3) into ``dist``, a ``cs`` and, for an FMU with
    Model Exchange, an ``me`` folder per platform; returns the model folders.

    ``tested`` maps a platform tuple to a sentence saying what was tested there (default
    :data:`vsa_embody.fmubuild.platforms.TESTED`)."""
    from .platforms import PLATFORMS, TESTED
    tested = TESTED if tested is None else tested
    models, dist = Path(models), Path(dist)
    written: list[Path] = []
    for fmi, version, sub in ((2, "2.0", "native"), (3, "3.0", "native3")):
        for fmu in sorted((models / sub).glob("*.fmu")):
            c = contract(fmu.stem)
            folders, kinds = _interfaces(fmu)
            for kind in kinds:
                files = folder_files(c, kind)
                for p in PLATFORMS:
                    if p.folder(fmi) not in folders:
                        continue
                    out = (dist / "fmus" / version / kind / p.folder(fmi) / TOOL / c.version
                           / c.name)
                    out.mkdir(parents=True, exist_ok=True)
                    shutil.copyfile(fmu, out / fmu.name)
                    for name, text in files.items():
                        (out / name).write_text(text, encoding="utf-8")
                    (out / "ReadMe.md").write_text(
                        _readme(c, version, kind, p.folder(fmi), tested.get(p.name, "nothing"),
                                input_name(c.name) in files), encoding="utf-8")
                    written.append(out)
    return written
