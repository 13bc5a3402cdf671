"""Builders of our FMUs (pythonfmu and native C) and of their generated documentation.

Build-time only: nothing in the runtime packages imports from here.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..cosim.fmus import KINDS, models_dir
from ..errors import ProblemError
from .native import build_native_fmus
from .python_fmus import build_python_fmus


def build_fmus(out_dir: str | os.PathLike | None = None, kinds=KINDS,
               log=None) -> dict[str, list[Path]]:
    """Build our FMUs of each kind in ``kinds`` into ``<out_dir>/<kind>/``.

    Returns {kind: [paths]}.  ``log``, if given, is called with a line per FMU.
    Building the native kind also builds the compiled closed-loop engine into
    ``<out_dir>/engine/`` (key ``"engine"``), since it needs the same C compiler, and the
    SSP 1.0 packages of the closed loop into ``<out_dir>/ssp/`` (key ``"ssp"``).
    """
    builders = {"python": build_python_fmus, "native": build_native_fmus}
    built: dict[str, list[Path]] = {}
    for kind in kinds:
        if kind not in builders:
            raise ProblemError(f"unknown FMU kind {kind!r}; choose one of {', '.join(KINDS)}")
        built[kind] = builders[kind](out_dir)
        if log is not None:
            for path in built[kind]:
                log(f"built {kind:6s} {path}")
    if "native" in kinds:
        from .native3 import build_native3_fmus
        built["native3"] = build_native3_fmus(out_dir)
        if log is not None:
            for path in built["native3"]:
                log(f"built native3 {path}")
        from .engine import build_engine
        built["engine"] = [build_engine(out_dir)]
        if log is not None:
            log(f"built engine {built['engine'][0]}")
        from .ssp import build_ssps
        built["ssp"] = build_ssps(models_dir(out_dir), "native")
        if log is not None:
            for path in built["ssp"]:
                log(f"built ssp    {path}")
    return built
