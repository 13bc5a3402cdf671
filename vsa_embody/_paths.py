"""Where the package and its source checkout are on disk (one place for every module)."""

from __future__ import annotations

from pathlib import Path

#: The ``vsa_embody`` package folder.
PACKAGE_DIR = Path(__file__).resolve().parent
#: The source checkout holding the package (``fmu_src/``, ``models/``, ``docs/`` ...); for an
#: installed wheel this is site-packages, where those folders do not exist.
PROJECT_ROOT = PACKAGE_DIR.parent

#: The resolved contracts of every model, packed with the package as package data: generated
#: from ``fmu_src/contract/`` by ``vsa-embody build-fmus`` (a test fails when stale) and read
#: where that folder is absent, as in an installed wheel (:mod:`vsa_embody.contract`).
PACKAGED_CONTRACTS = PACKAGE_DIR / "contracts.json"

#: Environment variable naming another source checkout to build from (tests build a copy).
SOURCE_ENV = "VSA_EMBODY_SOURCE"


def source_root() -> Path:
    """The source checkout the builders read: ``$VSA_EMBODY_SOURCE`` if set, else
    :data:`PROJECT_ROOT`."""
    import os

    env = os.environ.get(SOURCE_ENV)
    return Path(env) if env else PROJECT_ROOT
