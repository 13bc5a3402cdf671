"""The compile cache of the native builds: objects and shared libraries by content hash.

An entry's key is a SHA-256 of everything that determines the compiled bytes:

- the compiler's identity (:func:`compiler_identity`: ``--version``, ``-dumpmachine``, the
  linker's ``--version`` and the few environment variables the driver and linker read), taken
  once per process and compiler;
- the command line, with the folder of the sources replaced by a placeholder (the file's
  base name stays: it is written into the object's symbol table);
- for an object, the *preprocessed* translation unit (``cc -E -P`` with the same flags and
  ``-I``), in which comments, line markers and the folder's path do not appear, so an
  edit of a comment reuses the entry (a description edited in a contract does not quite:
  it changes the model's GUID, which ``fmu_core.c`` compiles in, so that one unit per
  model compiles again);
- for a library, the keys of its objects in link order.

An entry is one file, ``<folder>/<key>``: a header line with the SHA-256 and file mode of the
payload, then the payload.  It is written under a unique temporary name and renamed, so two
builds into one folder (threads or processes) never see half an entry; a missing entry, or
one whose payload does not match its header, is a miss and is compiled and written again.
A build never evicts anything: delete the folder to reclaim it (``make clean`` does for the
project's ``models/``).  A hit refreshes the entry's modification time, so the oldest entries
are the least recently used, and :meth:`CompileCache.prune` deletes those first (the test
suite keeps its cache between sessions that way).

Builds with debug information (a ``-g`` flag) bypass the cache: DWARF records the staging
folder's path, so no two fresh compiles agree and a stored binary could not be the one a
fresh compile gives.
"""

from __future__ import annotations

import functools
import hashlib
import os
import subprocess
import threading
import uuid
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

#: Folder of the cache inside a models folder.
CACHE_FOLDER = ".build-cache"
#: First bytes of every entry (bump the number when the key or the format changes).
MAGIC = b"vsa-embody build cache 1"
#: Environment variables that change what the driver or the linker produce without
#: showing in the preprocessed source (CPATH and friends do show there).
TOOLCHAIN_ENV: tuple[str, ...] = ("GCC_EXEC_PREFIX", "COMPILER_PATH", "LIBRARY_PATH",
                                  "LD_RUN_PATH")
#: Stands for the staged sources folder in a command line that enters a key.
SOURCES_PLACEHOLDER = "<sources>"

_locks_guard = threading.Lock()
_locks: dict[str, threading.Lock] = {}


def digest(*parts: str | bytes) -> str:
    """SHA-256 (hex) of ``parts``, each length-prefixed so no two sequences collide."""
    h = hashlib.sha256()
    for part in parts:
        data = part.encode() if isinstance(part, str) else part
        h.update(len(data).to_bytes(8, "little"))
        h.update(data)
    return h.hexdigest()


def _output(cmd: Sequence[str]) -> str:
    """stdout and stderr of ``cmd`` with its exit status (an error is part of the identity)."""
    try:
        proc = subprocess.run(list(cmd), capture_output=True, text=True)
    except OSError as exc:
        return f"{cmd!r}: {exc}"
    return f"{proc.returncode}\n{proc.stdout}{proc.stderr}"


@functools.cache
def compiler_identity(cc: tuple[str, ...]) -> str:
    """What identifies the toolchain of the compiler command ``cc``, taken once per process.

    The compiler's ``--version`` and ``-dumpmachine``, the ``--version`` of the linker it
    runs (``-print-prog-name=ld``) and :data:`TOOLCHAIN_ENV`.  A toolchain change that none of
    these show (a new C runtime's start files, say) needs the cache folder deleted.
    """
    ld = _output([*cc, "-print-prog-name=ld"]).partition("\n")[2].strip() or "ld"
    env = "\n".join(f"{name}={os.environ.get(name, '')}" for name in TOOLCHAIN_ENV)
    return "\n--\n".join([_output([*cc, "--version"]), _output([*cc, "-dumpmachine"]),
                          _output([ld, "--version"]), env])


def cacheable(flags: Sequence[str]) -> bool:
    """Whether a build with ``flags`` may use the cache (not with debug information)."""
    return not any(f.startswith("-g") and f != "-g0" for f in flags)


def preprocess(cmd: Sequence[str]) -> bytes | None:
    """stdout of the preprocessor command ``cmd`` (``cc -E -P ...``); None if it fails,
    so the caller compiles without the cache and the compiler reports the error."""
    proc = subprocess.run(list(cmd), capture_output=True)
    return proc.stdout if proc.returncode == 0 else None


class CompileCache:
    """The entries under ``folder`` (created on the first store)."""

    def __init__(self, folder: str | os.PathLike) -> None:
        self.folder = Path(folder)

    def __repr__(self) -> str:
        return f"CompileCache({str(self.folder)!r})"

    def path(self, key: str) -> Path:
        """Where the entry ``key`` is stored."""
        return self.folder / key

    def fetch(self, key: str, dest: str | os.PathLike) -> bool:
        """Write the entry ``key`` to ``dest`` (with its file mode); False if it is missing
        or corrupt (then ``dest`` is untouched)."""
        try:
            data = self.path(key).read_bytes()
        except OSError:
            return False
        header, sep, payload = data.partition(b"\n")
        fields = header.split(b" ")
        if not sep or header[:len(MAGIC)] != MAGIC or len(fields) < 2:
            return False
        try:
            sha, mode = fields[-2].decode(), int(fields[-1], 8)
        except ValueError:
            return False
        if hashlib.sha256(payload).hexdigest() != sha:
            return False
        dest = Path(dest)
        dest.write_bytes(payload)
        os.chmod(dest, mode)
        self.touch(key)
        return True

    def touch(self, *keys: str) -> None:
        """Mark the entries ``keys`` used now (their modification time, which :meth:`prune`
        goes by); a missing entry or a read-only cache is left as it is."""
        for key in keys:
            try:
                os.utime(self.path(key))
            except OSError:
                pass

    def entries(self) -> list[Path]:
        """The stored entries: the regular files, not the temporaries of a store under way."""
        try:
            return [p for p in self.folder.iterdir()
                    if not p.name.startswith(".") and p.is_file()]
        except OSError:
            return []

    def prune(self, max_bytes: int) -> list[Path]:
        """Delete the least recently used entries (the oldest modification times: a hit
        refreshes an entry's) until the rest take at most ``max_bytes``; returns the deleted
        paths.  An entry another build deletes meanwhile is skipped, and one it is reading
        stays readable until closed, so pruning beside a build is safe (a pruned entry is a
        miss for the next build)."""
        sized = []
        for path in self.entries():
            try:
                info = path.stat()
            except OSError:
                continue
            sized.append((info.st_mtime, path.name, info.st_size, path))
        total, deleted = sum(size for _t, _n, size, _p in sized), []
        for _mtime, _name, size, path in sorted(sized):
            if total <= max_bytes:
                break
            try:
                path.unlink()
            except OSError:
                continue
            total -= size
            deleted.append(path)
        return deleted

    def store(self, key: str, src: str | os.PathLike) -> None:
        """Store the file ``src`` as the entry ``key``, atomically (temporary name, rename)."""
        src = Path(src)
        payload = src.read_bytes()
        mode = src.stat().st_mode & 0o7777
        header = b"%s %s %o\n" % (MAGIC, hashlib.sha256(payload).hexdigest().encode(), mode)
        self.folder.mkdir(parents=True, exist_ok=True)
        partial = self.folder / f".{key}.{os.getpid()}.{uuid.uuid4().hex[:8]}.partial"
        try:
            partial.write_bytes(header + payload)
            partial.replace(self.path(key))
        finally:
            partial.unlink(missing_ok=True)


def models_cache(models: str | os.PathLike, use: bool = True) -> CompileCache | None:
    """The cache of the models folder ``models`` (``<models>/.build-cache``); None if not
    ``use``."""
    return CompileCache(Path(models) / CACHE_FOLDER) if use else None


@contextmanager
def key_lock(key: str) -> Iterator[None]:
    """Hold this process's lock of ``key``, so concurrent builds compile a shared translation
    unit once and the others take it from the cache."""
    with _locks_guard:
        lock = _locks.setdefault(key, threading.Lock())
    with lock:
        yield
