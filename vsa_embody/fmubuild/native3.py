"""Build the FMI 3.0 co-simulation FMUs of the native models whose contract's ``[build] fmi``
holds 3, from the same ``model.c``.

Each model is compiled against ``fmu_src/native/common/fmi3_glue.c`` instead of
``fmi2_glue.c`` (the model API of ``fmu.h`` is the same; see the glue's header comment),
with the FMI 3.0 headers of the installed fmpy next to the FMI 2.0 ones that ``fmu.h``
includes for the model's scalar types.  The FMU holds ``sources/`` (with a generated
``buildDescription.xml``), ``binaries/<arch-os>/<id>.<suffix>`` for each platform built
(:mod:`vsa_embody.fmubuild.platforms`) and the FMI 3.0 model description of
:func:`vsa_embody.fmubuild.generate.model_description_fmi3`.  They go to
``<models>/native3/``.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Sequence
from pathlib import Path

from ..contract import contract, model_names
from .cache import CompileCache, models_cache
from .generate import build_description, model_description_fmi3
from .native import (
    NativeBuildError,
    _check_model,
    build_each,
    c_files2,
    fmi_headers_dir,
    host_target,
    package_fmu,
    source_dir,
    stage_sources,
)
from .platforms import Target

#: FMI 3.0 headers copied from fmpy into every FMI 3 FMU's ``sources/``.
FMI3_HEADERS: tuple[str, ...] = ("fmi3Functions.h", "fmi3FunctionTypes.h",
                                 "fmi3PlatformTypes.h")
#: The FMI 3 layer, replacing ``fmi2_glue.c``.
GLUE3 = "fmi3_glue.c"
#: Folder of the FMI 3 FMUs inside the models folder.
FOLDER = "native3"


def c_files3(model: str) -> tuple[str, ...]:
    """Names of the C files of the FMI 3 build of ``model`` (flat, in ``sources/``)."""
    return tuple(GLUE3 if name == "fmi2_glue.c" else name for name in c_files2(model))


def stage_sources3(model: str, dest: str | os.PathLike) -> Path:
    """The FMI 2 staging of :func:`stage_sources` with the FMI 3 glue and headers added
    and the FMI 2 glue removed; ``buildDescription.xml`` lists the FMI 3 files."""
    dest = stage_sources(model, dest)
    (dest / "fmi2_glue.c").unlink()
    shutil.copy2(source_dir() / "common" / GLUE3, dest / GLUE3)
    headers = fmi_headers_dir()
    for h in FMI3_HEADERS:
        if not (headers / h).is_file():
            raise NativeBuildError(f"fmpy at {headers} lacks the FMI 3.0 header {h}")
        shutil.copy2(headers / h, dest / h)
    (dest / "buildDescription.xml").write_text(
        build_description(contract(model), c_files3(model), "3.0"), encoding="utf-8")
    return dest


def build_native3_fmu(model: str, out_dir: str | os.PathLike, *, cc: str | None = None,
                      cache: CompileCache | None = None,
                      targets: Sequence[Target] | None = None) -> Path:
    """Build ``<out_dir>/<model>.fmu`` (FMI 3.0) with sources and a binary for each of
    ``targets`` (default this machine's, compiled by ``cc``), compiled through ``cache``,
    if given."""
    _check_model(model)
    if 3 not in contract(model).build.fmi:
        raise NativeBuildError(f"{model} has no FMI 3.0 build: its contract's [build] fmi is "
                               f"{list(contract(model).build.fmi)}")
    return package_fmu(model, out_dir, stage=stage_sources3,
                       description=model_description_fmi3(contract(model)),
                       fmi=3, targets=targets or [host_target(cc)], c_files=c_files3(model),
                       cache=cache)


def build_native3_fmus(out_dir: str | os.PathLike | None = None, *,
                       cc: str | None = None, use_cache: bool = True,
                       targets: Sequence[Target] | None = None) -> list[Path]:
    """Build the FMI 3.0 FMUs of the native models with FMI 3 into ``<out_dir>/native3/``
    (through the cache ``<out_dir>/.build-cache`` if ``use_cache``; ``targets`` as for
    :func:`build_native3_fmu`)."""
    from ..fmus import models_dir
    root = models_dir(out_dir)
    return build_each(build_native3_fmu, model_names("native", fmi=3), root / FOLDER, cc=cc,
                      cache=models_cache(root, use_cache), targets=targets)
