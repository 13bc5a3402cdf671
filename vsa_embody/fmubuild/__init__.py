"""Builders of our FMUs (pythonfmu and native C) and of their generated documentation.

Build-time only: nothing in the runtime packages imports from here.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path

from ..contract import model_names
from ..errors import ProblemError
from ..fmus import KINDS, models_dir
from .cache import models_cache
from .platforms import Target
from .python_fmus import build_python_fmus


def build_models(out_dir: str | os.PathLike | None = None, kinds=KINDS, *,
                 use_cache: bool = True,
                 targets: Sequence[Target] | None = None) -> dict[str, list[Path]]:
    """Build our FMUs of each kind in ``kinds`` into ``<out_dir>/<kind>/``; returns
    {kind: [paths]}.  The models of a kind are those whose contract lists it
    (:func:`vsa_embody.contract.model_names`).  The native FMUs carry a binary for each
    of ``targets`` (default this machine's platform; :func:`platforms.resolve` gives the
    others); the engine is built for this machine only.

    The native kind also builds the FMI 3.0 FMUs (``"native3"``) and the compiled
    closed-loop engine (``"engine"``, in ``<out_dir>/engine/``), since they need the same
    C compiler.  All of these compile in one pool of ``os.cpu_count()`` threads, the
    engine (the longest) first (:func:`vsa_embody.fmubuild.native.run_jobs`: at the first
    failure the queued jobs are cancelled and it is raised once the running ones end);
    ``use_cache`` compiles through ``<out_dir>/.build-cache`` (:mod:`vsa_embody.fmubuild.cache`).
    The pythonfmu FMUs (0.1 s, their C binary through the same cache) are built before the
    pool starts, not beside it: their builder swaps ``sys.path`` while it imports the
    scripts, and an import in a compile thread then (scipy's, for the engine) fails to find
    the standard library.
    """
    for kind in kinds:
        if kind not in KINDS:
            raise ProblemError(f"unknown FMU kind {kind!r}; choose one of {', '.join(KINDS)}")
    root = models_dir(out_dir)
    jobs: list[tuple[str, Callable[[], Path]]] = []
    if "native" in kinds:
        from .engine import build_engine
        from .native import build_native_fmu
        from .native3 import FOLDER, build_native3_fmu
        cache = models_cache(root, use_cache)
        jobs.append(("engine", partial(build_engine, root, use_cache=use_cache, cache=cache)))
        # with the models with array variables (FMI 3 arrays, FMI 2 scalars) last
        jobs += [("native", partial(build_native_fmu, m, root / "native", cache=cache,
                                    targets=targets))
                 for m in model_names("native", fmi=2, arrays=True)]
        jobs += [("native3", partial(build_native3_fmu, m, root / FOLDER, cache=cache,
                                     targets=targets))
                 for m in model_names("native", fmi=3, arrays=True)]
    built: dict[str, list[Path]] = {}
    if "python" in kinds:
        built["python"] = build_python_fmus(root, use_cache=use_cache)
    if jobs:
        from .native import run_jobs
        for (kind, _job), path in zip(jobs, run_jobs([job for _kind, job in jobs]),
                                      strict=True):
            built.setdefault(kind, []).append(path)
    return {kind: built[kind] for kind in (*kinds, "native3", "engine") if kind in built}


def build_fmus(out_dir: str | os.PathLike | None = None, kinds=KINDS,
               log=None, *, use_cache: bool = True,
               targets: Sequence[Target] | None = None) -> dict[str, list[Path]]:
    """Build our FMUs of each kind in ``kinds`` into ``<out_dir>/<kind>/``.

    Returns {kind: [paths]}.  ``log``, if given, is called with a line per FMU.
    Building the native kind also builds the FMI 3.0 FMUs and the compiled closed-loop
    engine (:func:`build_models`, which also says what ``use_cache`` and ``targets`` do)
    and the SSP 1.0 packages of the closed loop into ``<out_dir>/ssp/`` (key ``"ssp"``).
    """
    built = build_models(out_dir, kinds, use_cache=use_cache, targets=targets)
    if "native" in kinds:
        from .ssp import build_ssps
        built["ssp"] = build_ssps(models_dir(out_dir), "native")
    if log is not None:
        for kind, paths in built.items():
            for path in paths:
                log(f"built {kind:7s} {path}")
    return built
