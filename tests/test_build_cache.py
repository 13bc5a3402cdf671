"""The compile cache of the native builds (vsa_embody/fmubuild/cache.py).

A binary taken from the cache is the one a fresh compile gives, byte for byte; an edit that
leaves the preprocessed code alone compiles nothing, one that changes it compiles exactly the
translation units it reaches; a damaged entry is a miss.  The build jobs stop at the first
failure.
"""

from __future__ import annotations

import functools
import shutil
import zipfile
from pathlib import Path

import pytest

from vsa_embody.fmubuild.cache import CACHE_FOLDER, MAGIC, CompileCache, cacheable
from vsa_embody.fmubuild.native import (
    RELEASE_FLAGS,
    SANITIZER_FLAGS,
    build_native_fmu,
    c_files2,
    platform_folder,
    run_compiler,
    shared_library_command,
)

ROOT = Path(__file__).resolve().parents[1]
MODEL = "VsaActuator"


def _binary(fmu: Path) -> bytes:
    folder, suffix = platform_folder()
    with zipfile.ZipFile(fmu) as z:
        return z.read(f"binaries/{folder}/{MODEL}{suffix}")


def _seeded_cache(models: Path, tmp_path: Path) -> CompileCache:
    """A copy of the session build's cache."""
    shutil.copytree(models / CACHE_FOLDER, tmp_path / "cache")
    return CompileCache(tmp_path / "cache")


@pytest.mark.subprocess
def test_a_cached_binary_is_a_fresh_compile(models, tmp_path, compiler_runs):
    """The session's binary (linked from cached objects) and a rebuild that takes the whole
    library from the cache are both what the one-shot command gives from the FMU's sources."""
    with zipfile.ZipFile(models / "native" / f"{MODEL}.fmu") as z:
        z.extractall(tmp_path / "fmu")
    fresh = tmp_path / "fresh.so"
    c_files = c_files2(MODEL)
    run_compiler(shared_library_command(tmp_path / "fmu" / "sources", c_files, fresh), MODEL)
    assert _binary(models / "native" / f"{MODEL}.fmu") == fresh.read_bytes()
    cache = _seeded_cache(models, tmp_path)
    compiler_runs.clear()
    rebuilt = build_native_fmu(MODEL, tmp_path / "out", cache=cache)
    assert compiler_runs == []
    assert _binary(rebuilt) == fresh.read_bytes()


@pytest.mark.subprocess
def test_only_a_change_of_the_compiled_code_recompiles(models, tmp_path, monkeypatch,
                                                       compiler_runs):
    """In a copy of the sources: a comment and an unused #define compile nothing; a changed
    constant in model.c compiles model.c alone (the other objects come from the cache)."""
    src = tmp_path / "src"
    shutil.copytree(ROOT / "fmu_src", src / "fmu_src")
    monkeypatch.setenv("VSA_EMBODY_SOURCE", str(src))
    cache = _seeded_cache(models, tmp_path)
    session = _binary(models / "native" / f"{MODEL}.fmu")

    config = src / "fmu_src" / "native" / MODEL / "config.h"
    text = config.read_text(encoding="utf-8")
    config.write_text(text.replace('#include "contract.h"',
                                   '#include "contract.h"\n/* an edited comment */\n'
                                   '#define VSA_UNUSED_MARKER 1', 1), encoding="utf-8")
    assert _binary(build_native_fmu(MODEL, tmp_path / "a", cache=cache)) == session
    assert compiler_runs == []

    model_c = src / "fmu_src" / "native" / MODEL / "model.c"
    text = model_c.read_text(encoding="utf-8")
    assert text.count("VSA_MAX_SUBSTEPS);") == 1
    model_c.write_text(text.replace("VSA_MAX_SUBSTEPS);", "1.0e7);"), encoding="utf-8")
    changed = _binary(build_native_fmu(MODEL, tmp_path / "b", cache=cache))
    assert compiler_runs.compiled() == ["model.c"]
    assert len(compiler_runs.links()) == 1
    assert changed != session


def test_a_damaged_entry_is_a_miss(tmp_path):
    cache = CompileCache(tmp_path / "cache")
    src = tmp_path / "lib.so"
    src.write_bytes(b"\x7fELF payload\n with lines")
    src.chmod(0o751)
    dest = tmp_path / "dest.so"
    assert not cache.fetch("k", dest) and not dest.exists()  # missing
    cache.store("k", src)
    assert [p.name for p in cache.folder.iterdir()] == ["k"]  # no partial file left
    assert cache.fetch("k", dest)
    assert dest.read_bytes() == src.read_bytes() and dest.stat().st_mode & 0o777 == 0o751
    entry = cache.path("k")
    good = entry.read_bytes()
    assert good.startswith(MAGIC)
    dest.unlink()
    for damaged in (good[:-1] + b"X", good[:-3], good.split(b"\n", 1)[0], b"", b"junk\n1"):
        entry.write_bytes(damaged)
        assert not cache.fetch("k", dest) and not dest.exists(), damaged


def test_debug_builds_bypass_the_cache():
    """-g records the staging folder's path, so no stored binary could be a fresh one."""
    assert cacheable(RELEASE_FLAGS)
    assert not cacheable(SANITIZER_FLAGS)
    assert cacheable([*RELEASE_FLAGS, "-g0"])


def test_the_first_failing_job_cancels_the_queued_ones():
    """run_jobs: a failure raises, and jobs still queued behind it never start."""
    from vsa_embody.fmubuild.native import NativeBuildError, run_jobs

    started = []

    def fail():
        raise NativeBuildError("compiling X failed")

    def job(i):
        started.append(i)
        return i

    with pytest.raises(NativeBuildError, match="compiling X failed"):
        run_jobs([fail, *(functools.partial(job, i) for i in range(5))], workers=1)
    assert started == []
    assert run_jobs([functools.partial(job, i) for i in range(5)], workers=2) == list(range(5))


def test_prune_drops_the_least_recently_used_entries(tmp_path):
    """A hit refreshes an entry's modification time, and prune deletes the oldest first
    until the rest fit; the temporaries of a store under way and folders are not entries."""
    import os

    cache = CompileCache(tmp_path / "cache")
    src = tmp_path / "obj.o"
    for age, key in enumerate(("new", "mid", "old")):
        src.write_bytes(key.encode() * 100)
        cache.store(key, src)
        os.utime(cache.path(key), (1e9 - age * 100, 1e9 - age * 100))
    (cache.folder / ".partial-of-a-store").write_bytes(b"x" * 10_000)
    (cache.folder / "subfolder").mkdir()
    assert cache.fetch("old", tmp_path / "out.o")          # used now: the newest
    assert sorted(p.name for p in cache.entries()) == ["mid", "new", "old"]
    size = cache.path("new").stat().st_size
    assert cache.prune(3 * size) == []
    assert [p.name for p in cache.prune(2 * size)] == ["mid"]
    assert [p.name for p in cache.prune(0)] == ["new", "old"]
    assert (cache.folder / ".partial-of-a-store").exists()
    assert CompileCache(tmp_path / "absent").prune(0) == []
