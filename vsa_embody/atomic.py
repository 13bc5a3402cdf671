"""Files written atomically: a reader sees the old file or the new one, never half.

Each writer renders into a temporary file in the target's folder and renames
it over the target (``os.replace``), so an interrupted run loses nothing.

Only a regular file (or a new name) is ever renamed over.  A character device
(``/dev/null``) or a FIFO is written through in place; a directory, a block
device, a socket, a dangling symlink, a path under a file, an unwritable folder
or a name too long is refused with a one-line :class:`ProblemError` naming the
path.  A symlink is followed: its target is replaced, the link is kept.
:func:`check_output` and :func:`check_output_dir` run those checks before a long
run, so a bad path fails in milliseconds, not after the work.

A low layer (standard library and :mod:`vsa_embody.errors` only), so that the FMU build
(golden files) and the application's output formats (:mod:`vsa_embody.app.io`) write
through the same code.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import ProblemError


def _describe(exc: OSError) -> str:
    return exc.strerror or str(exc)


def _nearest_existing(path: Path) -> Path:
    """The longest prefix of ``path`` that exists (``path`` itself if it does)."""
    p = path
    while not os.path.lexists(p) and p != p.parent:
        p = p.parent
    return p


def _check_folder(folder: Path, what: str, name: str) -> None:
    """``folder`` (existing or to be created) must end up a writable directory."""
    base = _nearest_existing(folder)
    if not base.is_dir():
        raise ProblemError(f"{what} {name!r}: {str(base)!r} is not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise ProblemError(f"{what} {name!r}: folder {str(base)!r} is not writable")


def _check_name(target: Path, what: str, name: str) -> None:
    """The final component, and the temporary name beside it, must fit the file system."""
    base = _nearest_existing(target.parent)
    try:
        limit = os.pathconf(base, "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    # the temporary file is ".<name>.<8 random chars><suffix>"
    longest = 1 + len(os.fsencode(target.name)) + 9 + len(os.fsencode(target.suffix))
    if longest > limit:
        raise ProblemError(f"{what} {name!r}: file name too long (limit {limit} bytes)")


def resolve_output(path: str | os.PathLike, what: str = "output") -> tuple[Path, bool]:
    """Check an output file path; return (where to write, write through in place?).

    Write-through is for character devices and FIFOs; regular files and new names
    are replaced atomically.  Anything else raises :class:`ProblemError`.
    """
    name = os.fspath(path)
    if not name or "\0" in str(name):
        raise ProblemError(f"{what} path {name!r} is empty or contains NUL")
    target = Path(name)
    try:
        link = target.is_symlink()
    except OSError as exc:
        raise ProblemError(f"{what} {name!r}: {_describe(exc)}") from None
    if link:
        real = Path(os.path.realpath(target))
        if not os.path.lexists(real):
            raise ProblemError(f"{what} {name!r} is a dangling symlink (to {str(real)!r})")
        target = real
    try:
        st = os.stat(target)
    except FileNotFoundError:
        st = None
    except NotADirectoryError:
        raise ProblemError(f"{what} {name!r}: a parent of it is a file, not a folder") from None
    except OSError as exc:
        raise ProblemError(f"{what} {name!r}: {_describe(exc)}") from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise ProblemError(f"{what} {name!r} is a directory; name a file")
        if stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode):
            if not os.access(target, os.W_OK):
                raise ProblemError(f"{what} {name!r} is not writable")
            return target, True
        if not stat.S_ISREG(st.st_mode):
            raise ProblemError(f"{what} {name!r} is neither a regular file, a character "
                               f"device nor a FIFO; refusing to replace it")
    _check_folder(target.parent, what, name)
    _check_name(target, what, name)
    return target, False


def check_output(path: str | os.PathLike | None, what: str = "output") -> None:
    """Fail now, with one line, if ``path`` cannot take an output file (None: no output)."""
    if path is not None:
        resolve_output(path, what)


def check_output_dir(path: str | os.PathLike, what: str = "output folder") -> None:
    """Fail now if ``path`` cannot be (or become) a writable folder."""
    name = os.fspath(path)
    if not name or "\0" in str(name):
        raise ProblemError(f"{what} {name!r} is empty or contains NUL")
    folder = Path(name)
    if os.path.lexists(folder) and not folder.is_dir():
        raise ProblemError(f"{what} {name!r} exists and is not a folder")
    _check_folder(folder, what, name)
    try:
        limit = os.pathconf(_nearest_existing(folder), "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    if any(len(os.fsencode(part)) > limit for part in folder.parts):
        raise ProblemError(f"{what} {name!r}: a name in it is too long (limit {limit} bytes)")


def _umask() -> int:
    """The process's umask, read without changing it where Linux says it (``/proc``)."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)  # elsewhere: set and restore
    os.umask(mask)
    return mask


def output_mode(target: str | os.PathLike) -> int:
    """The permission bits a replaced output gets: those of the file it replaces, else
    0o666 less the umask, as ``open()`` would create it (``mkstemp`` makes 0o600)."""
    try:
        st = os.stat(target)
        if stat.S_ISREG(st.st_mode):
            return stat.S_IMODE(st.st_mode)
    except OSError:
        pass
    return 0o666 & ~_umask()


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = "") -> Iterator[Path]:
    """Yield a temporary path beside ``path``; move it onto ``path`` on success.

    ``path`` must be a regular file or a new name (see :func:`resolve_output`); a
    symlink is followed.  OS errors become one-line :class:`ProblemError`.
    """
    target, through = resolve_output(path)
    if through:
        raise ProblemError(f"output {os.fspath(path)!r} is a device or FIFO; it cannot be "
                           f"replaced atomically")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix or target.suffix,
                                   dir=target.parent)
        os.close(fd)
    except OSError as exc:
        raise ProblemError(f"cannot write {os.fspath(path)!r}: {_describe(exc)}") from None
    try:
        yield Path(tmp)
        os.chmod(tmp, output_mode(target))
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise ProblemError(f"cannot write {os.fspath(path)!r}: {_describe(exc)}") from None
        raise


def _write_through(target: Path, data: bytes, name: str) -> None:
    """Write ``data`` into a device or FIFO in place (a FIFO must have a reader)."""
    try:
        fd = os.open(target, os.O_WRONLY | os.O_NONBLOCK)
    except OSError as exc:
        why = "FIFO has no reader" if exc.errno == errno.ENXIO else _describe(exc)
        raise ProblemError(f"cannot write {name!r}: {why}") from None
    try:
        os.set_blocking(fd, True)
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
    except OSError as exc:
        raise ProblemError(f"cannot write {name!r}: {_describe(exc)}") from None
    finally:
        os.close(fd)


def write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path``: atomically for files, in place for devices and FIFOs."""
    target, through = resolve_output(path)
    if through:
        _write_through(target, data, os.fspath(path))
    else:
        with atomic_path(path) as tmp:
            tmp.write_bytes(data)
    return Path(path)


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` (UTF-8), see :func:`write_bytes`."""
    return write_bytes(path, text.encode("utf-8"))
