"""Build the pythonfmu FMUs from ``fmu_src/python/``.

Each FMU packs its script, our FMI glue (``vsa_fmu_common.py``) and the package's
stdlib-only equation modules, so it runs without vsa_embody installed.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from .._paths import PACKAGE_DIR, PROJECT_ROOT
from ..cosim.fmus import CONTROLLER, PHYSICAL_PLANT, PLANT, models_dir
from ..errors import ProblemError

#: pythonfmu sources: model name -> script in fmu_src/python/.
PYTHON_SOURCES = {PLANT: "vsa_actuator.py", CONTROLLER: "embodiment_controller.py",
                  PHYSICAL_PLANT: "physical_actuator.py"}
#: Files packed into every pythonfmu FMU next to its script (imported from the resources).
PYTHON_RESOURCES = ("vsa_fmu_common.py",)
#: The package's stdlib-only equation modules, packed into every pythonfmu FMU too.
EQUATION_MODULES = (PACKAGE_DIR / "model" / "equations.py",
                    PACKAGE_DIR / "designs" / "plant_equations.py")


def python_sources() -> Path:
    """Folder of the pythonfmu FMU sources (``fmu_src/python`` of a source checkout)."""
    folder = PROJECT_ROOT / "fmu_src" / "python"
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
