"""Where our FMUs live: their names, kinds and paths in the models folder.

Layout (one folder per implementation, same file names, so either replaces the other)::

    models/python/VsaActuator.fmu          pythonfmu build of fmu_src/python/
    models/python/EmbodimentController.fmu
    models/python/PhysicalActuator.fmu     the physical plant (motors, servo, springs)
    models/native/VsaActuator.fmu          C build of fmu_src/native/ (same interface)
    models/native/EmbodimentController.fmu
    models/native/PhysicalActuator.fmu

The models folder is ``$VSA_EMBODY_MODELS`` if set, else the project's ``models/``.  The
variables of both kinds are fixed by ``fmu_src/INTERFACE.md``; which models exist and of which
kinds is their contracts' (:func:`vsa_embody.contract.model_names`).
"""

from __future__ import annotations

import os
from pathlib import Path

from ._paths import PROJECT_ROOT
from .errors import ProblemError

#: Model names (= modelIdentifier = file stem) of our FMUs.
PLANT = "VsaActuator"
CONTROLLER = "EmbodimentController"
#: The physical plant: same inputs and outputs as PLANT plus the motors' (INTERFACE.md).
PHYSICAL_PLANT = "PhysicalActuator"
#: The one-block closed loop (plant and law in one FMU), built natively only.
EMBODIED = "EmbodiedActuator"
#: Implementations of the FMUs, each in its own subfolder of the models folder.
KINDS = ("native", "python")
#: Environment variable naming the models folder.
MODELS_ENV = "VSA_EMBODY_MODELS"

def models_dir(path: str | os.PathLike | None = None) -> Path:
    """The models folder: ``path``, else ``$VSA_EMBODY_MODELS``, else the project's ``models/``.

    The default does not depend on the working directory, so ``vsa-embody build-fmus``
    and a later ``--engine fmu`` run from anywhere find the same FMUs.
    """
    if path is not None:
        return Path(path)
    env = os.environ.get(MODELS_ENV)
    return Path(env) if env else PROJECT_ROOT / "models"


def fmu_path(model: str, fmus: str = "native",
             models: str | os.PathLike | None = None) -> Path:
    """Path of one of our FMUs, ``<models>/<fmus>/<model>.fmu``, which must exist.

    Raises ProblemError naming the missing file and how to build it.
    """
    from .contract import contract, model_names

    ours = model_names()
    if model not in ours:
        raise ProblemError(f"unknown FMU {model!r}; ours are {', '.join(ours)}")
    if fmus not in KINDS:
        raise ProblemError(f"unknown FMU kind {fmus!r}; choose one of {', '.join(KINDS)}")
    kinds = contract(model).build.kinds
    if fmus not in kinds:
        built = "natively" if kinds == ("native",) else f"as {' and '.join(kinds)}"
        raise ProblemError(f"{model} is built {built} only; there is no {fmus} FMU of it")
    path = models_dir(models) / fmus / f"{model}.fmu"
    if not path.is_file():
        raise ProblemError(f"FMU {path} not found: run `vsa-embody build-fmus`, or point "
                           f"--models-dir / ${MODELS_ENV} / "
                           f"models_dir at the folder that holds {fmus}/{model}.fmu")
    return path
