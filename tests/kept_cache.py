"""The compile cache the test sessions keep between them, so only a session after a change
of the C sources (or the first on a machine) compiles.

One folder, :data:`KEPT_CACHE`, serves the session's models build (tests/conftest.py) and
the cross builds (tests/native/test_cross_platforms.py).  An entry is keyed by the
preprocessed sources, the flags and the toolchain (vsa_embody/fmubuild/cache.py) and read
only if its payload matches its hash, so a hit is the bytes a fresh compile gives
(tests/test_build_cache.py).

- The checkout's own cache (``models/.build-cache``, which ``make reproduce`` fills with
  every platform's objects) is merged in first, so a test session after ``make reproduce``
  compiles nothing even on a machine that never ran the tests.
- The folder is then pruned to :data:`KEPT_CACHE_LIMIT`, least recently used first (a hit
  refreshes an entry's modification time), so the entries the last sessions used stay.
- Entries enter other folders as hard links (instant, and a hit there refreshes the kept
  entry too), as copies across file systems.
"""

from __future__ import annotations

import os
import shutil
import time
from collections.abc import Iterable
from pathlib import Path

from vsa_embody.fmubuild.cache import CACHE_FOLDER, CompileCache

ROOT = Path(__file__).resolve().parents[1]
#: The kept cache: ``$VSA_EMBODY_TEST_CACHE``, by default in the user's cache folder.
KEPT_CACHE = Path(os.environ.get("VSA_EMBODY_TEST_CACHE",
                                 Path.home() / ".cache" / "vsa-embody" / "test-build-cache"))
#: The checkout's own compile cache, merged into the kept one.
CHECKOUT_CACHE = ROOT / "models" / CACHE_FOLDER
#: What the kept cache is pruned to.  One session uses about 6 MB (every FMU for this
#: machine, the cross builds, the engine), and ``make reproduce``'s five-platform build
#: about 10 MB.
KEPT_CACHE_LIMIT = 48 << 20


def link_entry(src: Path, folder: Path) -> None:
    """Put the entry ``src`` into ``folder`` under its name: a hard link, or a copy that
    keeps its modification time where no link can be made; under a temporary name that is
    then renamed, so another session reading the folder never sees half an entry."""
    partial = folder / f".{src.name}.{os.getpid()}.partial"
    try:
        try:
            os.link(src, partial)
        except OSError:
            shutil.copy2(src, partial)
        partial.replace(folder / src.name)
    finally:
        partial.unlink(missing_ok=True)


def add_missing(entries: Iterable[Path], folder: Path) -> None:
    """Link each of ``entries`` that ``folder`` lacks into it."""
    have = {p.name for p in CompileCache(folder).entries()}
    for entry in entries:
        if entry.name not in have:
            link_entry(entry, folder)


def kept_cache() -> CompileCache:
    """The kept cache, with what the checkout's cache adds, pruned to the limit.  A
    read-only home leaves it as it is (the session then compiles what it lacks)."""
    kept = CompileCache(KEPT_CACHE)
    try:
        KEPT_CACHE.mkdir(parents=True, exist_ok=True)
        add_missing(CompileCache(CHECKOUT_CACHE).entries(), KEPT_CACHE)
        kept.prune(KEPT_CACHE_LIMIT)
    except OSError:
        pass
    return kept


def build_models_seeded(root: Path) -> None:
    """``build_models(root)`` through ``root``'s compile cache seeded from the kept cache.
    Afterwards ``root``'s cache holds only the entries this build used (so the tests that
    copy a models folder copy a few MB), and the kept cache also the new ones."""
    from vsa_embody.fmubuild import build_models
    kept = kept_cache()
    cache = root / CACHE_FOLDER
    cache.mkdir(parents=True, exist_ok=True)
    add_missing(kept.entries(), cache)
    start = time.time() - 1.0   # mtime granularity: an entry used now is never older
    build_models(root)
    for entry in CompileCache(cache).entries():
        if entry.stat().st_mtime < start:
            entry.unlink()
    try:
        add_missing(CompileCache(cache).entries(), KEPT_CACHE)
    except OSError:   # a read-only home: the next session compiles again
        pass
