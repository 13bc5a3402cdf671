"""Bounded unpacking of the zip archives a user hands us: SSP packages and FMUs.

Before anything is read from an archive, its central directory is checked against the
registry's limits (``limits.max_archive_bytes``, ``limits.max_archive_entries``,
``limits.max_archive_ratio``): the declared uncompressed sizes, the entry count, and the
compression ratio of every entry larger than :data:`RATIO_FLOOR`.  Python's ``zipfile``
never inflates an entry past its declared size (it stops there and checks the CRC), so
the declared sizes bound what unpacking writes; :func:`_copy_entry` counts the bytes as
well.  Entry names are checked before extraction: an absolute path, a drive letter or a
``..`` part is refused, so nothing is written outside the target folder.

Every refusal is a :class:`~vsa_embody.errors.ProblemError` of one line naming the
archive and the limit or the entry.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import zipfile
from collections.abc import Iterable
from pathlib import Path, PurePosixPath

from ..errors import ProblemError
from ..settings import get

#: Entries at most this large [B] are exempt from the ratio limit: a small text file of
#: repeated characters compresses far better than 200:1 and can inflate to little.
RATIO_FLOOR = 1 << 20
_CHUNK = 1 << 16


def open_checked(path: str | os.PathLike, what: str) -> zipfile.ZipFile:
    """The archive at ``path``, opened after its central directory passed the limits.

    ``what`` names it in messages (``"SSP file"``, ``"plant FMU"``).
    """
    path = Path(path)
    try:
        z = zipfile.ZipFile(path)
    except (OSError, zipfile.BadZipFile, ValueError) as exc:
        raise ProblemError(f"{what} {path} is not a readable zip archive: "
                           f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}"
                           ) from None
    try:
        check_limits(z.infolist(), f"{what} {path}")
    except BaseException:
        z.close()
        raise
    return z


def check_limits(infos: list[zipfile.ZipInfo], where: str) -> None:
    """Refuse an archive whose entries exceed the registry's limits (one line each)."""
    max_entries = int(get("limits.max_archive_entries"))
    max_bytes = int(get("limits.max_archive_bytes"))
    max_ratio = float(get("limits.max_archive_ratio"))
    if len(infos) > max_entries:
        raise ProblemError(f"{where} has {len(infos)} entries, more than the limit of "
                           f"{max_entries} (limits.max_archive_entries)")
    total = sum(i.file_size for i in infos)
    if total > max_bytes:
        raise ProblemError(f"{where} unpacks to {total} bytes, more than the limit of "
                           f"{max_bytes} (limits.max_archive_bytes)")
    for i in infos:
        ratio = i.file_size / max(i.compress_size, 1)
        if i.file_size > RATIO_FLOOR and ratio > max_ratio:
            raise ProblemError(f"{where}: entry {i.filename!r} has compression ratio "
                               f"{ratio:.0f}, more than the limit of {max_ratio:g} "
                               f"(limits.max_archive_ratio)")


def safe_name(name: str, where: str) -> PurePosixPath:
    """An entry name or a package-relative path as a relative path inside the archive.

    Refuses (ProblemError) an empty name, an absolute path, a drive letter, a backslash
    and any ``..`` part.
    """
    pure = PurePosixPath(name)
    if (not name or "\\" in name or pure.is_absolute() or ":" in (pure.parts or ("",))[0]
            or ".." in pure.parts):
        raise ProblemError(f"{where}: {name!r} is not a relative path inside the archive "
                           f"(absolute paths, drive letters, backslashes and '..' are "
                           f"refused)")
    parts = [p for p in pure.parts if p not in ("", ".")]
    if not parts:
        raise ProblemError(f"{where}: {name!r} names no file inside the archive")
    return PurePosixPath(*parts)


def _copy_entry(z: zipfile.ZipFile, info: zipfile.ZipInfo, target: Path, where: str) -> None:
    """Unpack one entry to ``target``, never writing more than its declared size."""
    target.parent.mkdir(parents=True, exist_ok=True)
    written = 0
    with z.open(info) as src, open(target, "wb") as dst:
        while chunk := src.read(_CHUNK):
            written += len(chunk)
            if written > info.file_size:
                raise ProblemError(f"{where}: entry {info.filename!r} inflates past its "
                                   f"declared size of {info.file_size} bytes")
            dst.write(chunk)


def extract_entries(z: zipfile.ZipFile, names: Iterable[str], folder: Path,
                    where: str) -> dict[str, Path]:
    """Unpack only the entries ``names`` of ``z`` into ``folder``; {name: unpacked path}.

    Each name must be a safe relative path (:func:`safe_name`) and an entry of the archive.
    """
    by_name = {i.filename: i for i in z.infolist()}
    out: dict[str, Path] = {}
    for name in names:
        rel = safe_name(name, where)
        info = by_name.get(name) or by_name.get(str(rel))
        if info is None or info.is_dir():
            raise ProblemError(f"{where} has no file {name!r}")
        target = folder.joinpath(*rel.parts)
        try:
            _copy_entry(z, info, target, where)
        except (zipfile.BadZipFile, OSError, EOFError, NotImplementedError) as exc:
            raise ProblemError(f"{where}: entry {name!r} cannot be unpacked: "
                               f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}"
                               ) from None
        out[name] = target
    return out


def extract_fmu(path: str | os.PathLike, what: str = "FMU") -> str:
    """Unpack an FMU into a new temporary folder (its path), after the checks above.

    Every entry is unpacked (an FMU's binaries and resources are its own business), but
    only once the limits passed and every entry name is a safe relative path.  The
    caller deletes the folder (``shutil.rmtree``).
    """
    where = f"{what} {path}"
    with open_checked(path, what) as z:
        infos = z.infolist()
        for i in infos:
            safe_name(i.filename.rstrip("/") if i.is_dir() else i.filename, where)
        folder = tempfile.mkdtemp(prefix="vsa_fmu_")
        try:
            extract_entries(z, [i.filename for i in infos if not i.is_dir()], Path(folder),
                            where)
        except BaseException:
            shutil.rmtree(folder, ignore_errors=True)
            raise
    return folder
