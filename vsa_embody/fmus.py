"""The FMUs: where they live, how the pythonfmu ones are built, what variables they have.

Layout (one folder per implementation, same file names, so either replaces the other)::

    models/python/VsaActuator.fmu          pythonfmu build of fmu_src/python/
    models/python/EmbodimentController.fmu
    models/python/PhysicalActuator.fmu     the physical plant (motors, servo, springs)
    models/native/VsaActuator.fmu          C build of fmu_src/native/ (same interface)
    models/native/EmbodimentController.fmu
    models/native/PhysicalActuator.fmu

The models folder is ``$VSA_EMBODY_MODELS`` if set, else the project's ``models/``.  The
variables of both kinds are fixed by ``fmu_src/INTERFACE.md``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from .errors import ProblemError

#: Model names (= modelIdentifier = file stem) of our FMUs.
PLANT = "VsaActuator"
CONTROLLER = "EmbodimentController"
#: The physical plant: same inputs and outputs as PLANT plus the motors' (INTERFACE.md).
PHYSICAL_PLANT = "PhysicalActuator"
MODELS = (PLANT, CONTROLLER, PHYSICAL_PLANT)
#: Implementations of the FMUs, each in its own subfolder of the models folder.
KINDS = ("native", "python")
#: Environment variable naming the models folder.
MODELS_ENV = "VSA_EMBODY_MODELS"

_ROOT = Path(__file__).resolve().parents[1]
#: pythonfmu sources: model name -> script in fmu_src/python/.
PYTHON_SOURCES = {PLANT: "vsa_actuator.py", CONTROLLER: "embodiment_controller.py",
                  PHYSICAL_PLANT: "physical_actuator.py"}
#: Files packed into every pythonfmu FMU next to its script (imported from the resources).
PYTHON_RESOURCES = ("vsa_fmu_common.py",)
#: The package's stdlib-only equation modules, packed into every pythonfmu FMU too.
EQUATION_MODULES = (Path(__file__).resolve().with_name("equations.py"),
                    Path(__file__).resolve().parent / "designs" / "plant_equations.py")


def models_dir(path: str | os.PathLike | None = None) -> Path:
    """The models folder: ``path``, else ``$VSA_EMBODY_MODELS``, else the project's ``models/``.

    The default does not depend on the working directory, so ``vsa-embody build-fmus``
    and a later ``--engine fmu`` run from anywhere find the same FMUs.
    """
    if path is not None:
        return Path(path)
    env = os.environ.get(MODELS_ENV)
    return Path(env) if env else _ROOT / "models"


def fmu_path(model: str, fmus: str = "native",
             models: str | os.PathLike | None = None) -> Path:
    """Path of one of our FMUs, ``<models>/<fmus>/<model>.fmu``, which must exist.

    Raises ProblemError naming the missing file and how to build it.
    """
    if model not in MODELS:
        raise ProblemError(f"unknown FMU {model!r}; ours are {', '.join(MODELS)}")
    if fmus not in KINDS:
        raise ProblemError(f"unknown FMU kind {fmus!r}; choose one of {', '.join(KINDS)}")
    path = models_dir(models) / fmus / f"{model}.fmu"
    if not path.is_file():
        raise ProblemError(f"FMU {path} not found: run `vsa-embody build-fmus`, or point "
                           f"--models-dir / ${MODELS_ENV} / "
                           f"models_dir at the folder that holds {fmus}/{model}.fmu")
    return path


def python_sources() -> Path:
    """Folder of the pythonfmu FMU sources (``fmu_src/python`` of a source checkout)."""
    folder = _ROOT / "fmu_src" / "python"
    if not folder.is_dir():
        raise ProblemError(f"FMU sources {folder} not found: building the FMUs needs a "
                           "source checkout of vsa-embody")
    return folder


def build_python_fmu(script: str | os.PathLike, fmu: str | os.PathLike) -> Path:
    """Build one pythonfmu FMU from ``script`` into the file ``fmu``.

    The FMU packs the script, ``vsa_fmu_common.py`` (our FMI glue),
    ``vsa_embody/equations.py`` as ``equations.py`` and
    ``vsa_embody/designs/plant_equations.py`` as ``plant_equations.py``, so it runs
    without vsa_embody installed; it needs a host Python with pythonfmu's runtime ABI (see
    docs/fmus.md).  Capabilities: get/set and serialize FMU state, reset.  A script of your
    own (a plant with other variable names, say) can use the same resources.
    """
    from pythonfmu import FmuBuilder

    script, fmu = Path(script), Path(fmu)
    src = python_sources()
    project_files = [*EQUATION_MODULES, *(src / name for name in PYTHON_RESOURCES)]
    fmu.parent.mkdir(parents=True, exist_ok=True)
    saved_path = list(sys.path)
    stems = {script.stem} | {Path(s).stem for s in PYTHON_RESOURCES}
    # the builder imports the script, which imports its resources: let it find ours
    sys.path.insert(0, str(src))
    try:
        path = FmuBuilder.build_FMU(script, dest=fmu, project_files=project_files,
                                    canGetAndSetFMUstate=True, canSerializeFMUstate=True)
    finally:
        # the builder imports the script from its folder: forget it, so an FMU loaded
        # later in this process runs the copy packed in its own resources
        sys.path[:] = saved_path
        for name in list(sys.modules):
            if name in stems or name.startswith("_vsa_fmu_"):
                del sys.modules[name]
    return Path(path)


def build_python_fmus(out_dir: str | os.PathLike | None = None) -> list[Path]:
    """Build our pythonfmu FMUs into ``<out_dir>/python/`` and return their paths.

    ``out_dir`` is the models folder (default :func:`models_dir`); see
    :func:`build_python_fmu` for what each FMU contains.
    """
    src = python_sources()
    dest = models_dir(out_dir) / "python"
    return [build_python_fmu(src / script, dest / f"{model}.fmu")
            for model, script in PYTHON_SOURCES.items()]


# --- documentation ---------------------------------------------------------------------

def _cell(text) -> str:
    return "" if text is None else str(text).replace("|", "\\|")


def variables_table(fmu: str | os.PathLike) -> str:
    """Markdown table of an FMU's variables, read from its modelDescription.xml."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    lines = ["| name | causality | variability | type | unit | start | description |",
             "|---|---|---|---|---|---|---|"]
    for v in md.modelVariables:
        start = v.start
        lines.append("| " + " | ".join([
            f"`{v.name}`", v.causality or "", v.variability or "", v.type,
            _cell(v.unit), _cell(start), _cell(v.description)]) + " |")
    return "\n".join(lines)


def model_summary(fmu: str | os.PathLike) -> str:
    """One paragraph on an FMU: identity, capabilities and DefaultExperiment."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    cs = md.coSimulation
    ex = md.defaultExperiment
    caps = [name for name in ("canGetAndSetFMUstate", "canSerializeFMUstate")
            if getattr(cs, name, False)]
    experiment = (f"startTime {ex.startTime}, stopTime {ex.stopTime}, stepSize {ex.stepSize}"
                  if ex is not None else "none")
    return (f"FMI {md.fmiVersion} co-simulation, modelIdentifier `{cs.modelIdentifier}`, "
            f"generated by {md.generationTool}. Capabilities: {', '.join(caps) or 'none'}, "
            f"reset. DefaultExperiment: {experiment}.")


def update_docs(doc: str | os.PathLike, fmus: list[str | os.PathLike]) -> bool:
    """Regenerate the generated blocks of ``doc`` from built FMUs; True if it changed.

    A block sits between ``<!-- BEGIN generated: <Model> -->`` and
    ``<!-- END generated: <Model> -->`` and holds the FMU's summary and variables table.
    """
    doc = Path(doc)
    text = doc.read_text(encoding="utf-8")
    new = text
    for fmu in fmus:
        model = Path(fmu).stem
        begin, end = f"<!-- BEGIN generated: {model} -->", f"<!-- END generated: {model} -->"
        if begin not in new or end not in new:
            raise ProblemError(f"{doc} has no generated block for {model} ({begin} ... {end})")
        head, rest = new.split(begin, 1)
        _, tail = rest.split(end, 1)
        block = f"{model_summary(fmu)}\n\n{variables_table(fmu)}\n"
        new = f"{head}{begin}\n{block}{end}{tail}"
    if new != text:
        doc.write_text(new, encoding="utf-8")
    return new != text


def build_fmus(out_dir: str | os.PathLike | None = None, kinds=KINDS,
               log=None) -> dict[str, list[Path]]:
    """Build our FMUs of each kind in ``kinds`` into ``<out_dir>/<kind>/``.

    Returns {kind: [paths]}.  ``log``, if given, is called with a line per FMU.
    """
    from .native import build_native_fmus
    builders = {"python": build_python_fmus, "native": build_native_fmus}
    built: dict[str, list[Path]] = {}
    for kind in kinds:
        if kind not in builders:
            raise ProblemError(f"unknown FMU kind {kind!r}; choose one of {', '.join(KINDS)}")
        built[kind] = builders[kind](out_dir)
        if log is not None:
            for path in built[kind]:
                log(f"built {kind:6s} {path}")
    return built
