"""The resumable store of a sweep: finished points on disk, merged into tables at the end.

Each finished Dask task (one chunk of points) becomes one small JSON file
``OUT/points/<hash>.json`` holding its rows, written atomically (temporary file and
rename, :func:`vsa_embody.app.io.write_json`) as soon as it arrives, so an
interrupt or a killed process loses no finished point and leaves no half-written
file.  A point is finished when a row with its key is stored; a rerun skips it.

:func:`write_tables` merges the stored rows of the current grid, in grid order,
into ``results.parquet`` (with each column's unit and description in its field
metadata) and ``results.csv``; points not yet finished appear with status
``pending``.

Only regular files are read: an entry of ``points/`` that is a FIFO, a device, a
symlink or a folder is refused with one line before anything is opened (it is
checked with ``lstat``, and the file is opened without following links or blocking
and checked again), so a planted FIFO cannot hang a rerun nor a link to
``/dev/zero`` fill the memory.

:meth:`SweepStore.lock` holds an exclusive ``flock`` on ``OUT/.sweep.lock`` while a
sweep writes the folder: a second sweep into the same folder is refused at once.
The kernel drops the lock when the process ends, however it ends (SIGKILL too),
and the lock file is opened close-on-exec, so the Dask worker processes never hold
it.  Taking the lock first checks the folder (:meth:`SweepStore.check`): it must be,
or become, a writable folder, whose tables and ``points/`` are regular files and a
folder.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import hashlib
import json
import math
import os
import stat
from collections.abc import Iterable, Iterator
from pathlib import Path

import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from ...errors import ProblemError, VsaError
from ..io import atomic_path, check_output_dir, write_json
from .evaluate import COLUMNS, TEXT_COLUMNS, empty_row
from .spec import SweepSpec

#: Statuses that are final results (stored, not repeated by a rerun).
FINAL = ("ok", "infeasible", "invalid")
#: The lock file in the output folder (hidden: the store reads ``points/*.json`` only).
LOCK_NAME = ".sweep.lock"
#: The tables a sweep writes into its output folder.
TABLES = ("results.parquet", "results.csv")
#: Locks this process holds, by the lock file's real path: [file descriptor, depth].
_HELD: dict[str, list[int]] = {}


def _kind(mode: int) -> str:
    """What a non-regular file is, in words."""
    for test, name in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISDIR, "a folder"), (stat.S_ISLNK, "a symlink")):
        if test(mode):
            return name
    return "not a regular file"


def read_regular(path: Path) -> str:
    """The text of ``path`` if it is a regular file (not a symlink); anything else is a
    one-line ProblemError, raised before the file is opened."""
    try:
        st = os.lstat(path)
        if stat.S_ISREG(st.st_mode):
            fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
            with os.fdopen(fd, "rb") as f:
                st = os.fstat(f.fileno())  # the file opened, should the name have changed
                if stat.S_ISREG(st.st_mode):
                    return f.read().decode("utf-8")
    except OSError as exc:
        if exc.errno != errno.ELOOP:  # ELOOP: replaced by a symlink since the lstat
            raise
        st = os.lstat(path)
    raise ProblemError(f"sweep store entry {str(path)!r} is {_kind(st.st_mode)}, not a "
                       f"regular file; remove it (a rerun recomputes its points)")


class SweepStore:
    """The folder ``out`` of one sweep: ``points/`` (finished chunks) and the tables."""

    def __init__(self, out: str | Path) -> None:
        self.out = Path(out)
        self.points_dir = self.out / "points"

    def finished(self) -> dict[str, dict]:
        """Rows of every stored point by key (files that fail to parse are reported)."""
        rows: dict[str, dict] = {}
        self._check_points_dir()
        for f in self.files():
            try:
                chunk = json.loads(read_regular(f))  # a FIFO, a device: refused unopened
            except ProblemError:
                raise
            except (OSError, ValueError) as exc:
                raise VsaError(f"unreadable sweep result {f}: {exc}; delete it to recompute "
                              f"its points") from None
            if not isinstance(chunk, list) or not all(
                    isinstance(row, dict) and isinstance(row.get("key"), str) for row in chunk):
                raise VsaError(f"unreadable sweep result {f}: not a list of rows with a key; "
                               f"delete it to recompute its points")
            for row in chunk:
                if row.get("status") in FINAL:
                    rows.setdefault(row["key"], row)
        return rows

    def files(self) -> list[Path]:
        """The stored point files, sorted.

        A file being written is a hidden temporary (``.<name>.<random>.json``) until
        its rename; ``Path.glob`` matches hidden names too, so they are left out here
        and a reader running beside a live sweep never sees half a file."""
        if not self.points_dir.is_dir():
            return []
        return sorted(f for f in self.points_dir.glob("*.json") if not f.name.startswith("."))

    def _check_points_dir(self) -> None:
        try:
            st = os.lstat(self.points_dir)
        except FileNotFoundError:
            return
        except OSError as exc:
            raise ProblemError(f"sweep store {str(self.points_dir)!r}: "
                               f"{exc.strerror or exc}") from None
        if not stat.S_ISDIR(st.st_mode):
            raise ProblemError(f"sweep store {str(self.points_dir)!r} is {_kind(st.st_mode)}, "
                               f"not a folder; remove it")

    def check(self, files: Iterable[str] = ()) -> None:
        """Fail now, with one line, unless the output folder can hold this sweep: it is (or
        can become) a writable folder, ``points/`` in it is a folder, and each table and
        each of ``files`` (paths relative to it, the plots) is a regular file or absent, in
        a folder or none yet (a FIFO or a device there would block or swallow it)."""
        check_output_dir(self.out, "sweep output folder")
        self._check_points_dir()
        for name in (*TABLES, *files):
            path = self.out / name
            if path.parent != self.out:
                check_output_dir(path.parent, "sweep output folder")
            try:
                st = os.stat(path)
            except FileNotFoundError:
                continue
            except OSError as exc:
                raise ProblemError(f"sweep output {str(path)!r}: {exc.strerror or exc}") from None
            if not stat.S_ISREG(st.st_mode):
                raise ProblemError(f"sweep output {str(path)!r} is {_kind(st.st_mode)}, not a "
                                   f"regular file; remove it")

    @contextlib.contextmanager
    def lock(self, files: Iterable[str] = ()) -> Iterator[Path]:
        """Hold the output folder's lock (creating the folder) while the block runs; yields
        the lock file.  The folder is checked first (:meth:`check`, with ``files``).
        Another process holding it is a one-line ProblemError naming the folder; this
        process may take it again inside the block (the lock is counted)."""
        self.check(files)
        try:
            self.out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ProblemError(f"sweep output folder {str(self.out)!r}: cannot create it: "
                               f"{exc.strerror or exc}") from None
        path = self.out / LOCK_NAME
        key = os.path.realpath(path)
        held = _HELD.get(key)
        if held is not None:
            held[1] += 1
            try:
                yield path
            finally:
                held[1] -= 1
            return
        fd = self._acquire(path)
        _HELD[key] = [fd, 1]
        try:
            yield path
        finally:
            del _HELD[key]
            os.close(fd)  # closing the last descriptor releases the flock

    def _acquire(self, path: Path) -> int:
        flags = os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC
        try:
            fd = os.open(path, flags, 0o666)  # the umask applies
        except OSError as exc:
            if exc.errno == errno.ELOOP:
                raise ProblemError(f"sweep lock file {str(path)!r} is a symlink, not a regular "
                                   f"file; remove it") from None
            raise ProblemError(f"sweep output folder {str(self.out)!r}: cannot create its "
                               f"lock file {LOCK_NAME}: {exc.strerror or exc}") from None
        try:
            mode = os.fstat(fd).st_mode
            if not stat.S_ISREG(mode):
                raise ProblemError(f"sweep lock file {str(path)!r} is {_kind(mode)}, not a "
                                   f"regular file; remove it")
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                owner = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
                pid = f" (process {owner})" if owner.isdigit() else ""
                raise ProblemError(f"sweep output folder {str(self.out)!r} is in use: "
                                   f"another sweep{pid} holds its lock; wait for it to "
                                   f"finish or choose another output folder") from None
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        except BaseException:
            os.close(fd)
            raise
        return fd

    def save(self, rows: list[dict]) -> Path | None:
        """Store the final rows of one finished task atomically; returns the file."""
        final = [r for r in rows if r.get("status") in FINAL]
        if not final:
            return None
        name = hashlib.sha256("".join(r["key"] for r in final).encode()).hexdigest()[:20]
        return write_json(self.points_dir / f"{name}.json", final)

    def table(self, spec: SweepSpec, rows: dict[str, dict] | None = None) -> pa.Table:
        """The grid's rows in grid order (pending points included) as an Arrow table."""
        from . import joints
        rows = self.finished() if rows is None else rows
        n_joints = joints.is_joints(spec.base)  # its own columns, x3° and x4° as lists
        columns, blank = (joints.COLUMNS, joints.empty_row) if n_joints else (COLUMNS,
                                                                              empty_row)
        lists = joints.LIST_COLUMNS if n_joints else ()   # kept None: a null list
        records = []
        for p in spec.points():
            base = blank({"index": p.index, "key": p.key, "values": p.values})
            stored = rows.get(p.key)
            if stored is None:
                base["status"] = "pending"
            else:
                base.update({k: stored.get(k, base[k]) for k in columns})
            records.append({k: (math.nan if v is None and k not in lists else v)
                            for k, v in base.items()})
        fields = [pa.field("index", pa.int64(), metadata={"description": "grid position"}),
                  pa.field("key", pa.string(), metadata={"description": "point hash"})]
        fields += [pa.field(a.name, pa.float64(), metadata={"description": "axis"})
                   for a in spec.axes]
        for name, (unit, text) in columns.items():
            kind = (pa.string() if name in TEXT_COLUMNS else pa.list_(pa.float64())
                    if n_joints and name in joints.LIST_COLUMNS else pa.float64())
            fields.append(pa.field(name, kind, metadata={"unit": unit, "description": text}))
        schema = pa.schema(fields)
        return pa.Table.from_pylist(records, schema=schema)

    def write_tables(self, spec: SweepSpec, rows: dict[str, dict] | None = None
                     ) -> tuple[Path, Path, pa.Table]:
        """Write ``results.parquet`` and ``results.csv`` atomically; returns both and the
        table."""
        table = self.table(spec, rows)
        parquet, csv = self.out / "results.parquet", self.out / "results.csv"
        with atomic_path(parquet) as tmp:
            pq.write_table(table, tmp)
        with atomic_path(csv) as tmp:
            pacsv.write_csv(_csv_table(table), tmp)
        return parquet, csv, table


def _csv_table(table: pa.Table) -> pa.Table:
    """``table`` with each list column as JSON text (CSV has no lists)."""
    for i, f in enumerate(table.schema):
        if pa.types.is_list(f.type):
            text = [None if v is None else json.dumps(v) for v in table.column(i).to_pylist()]
            table = table.set_column(i, pa.field(f.name, pa.string(), metadata=f.metadata),
                                     pa.array(text, pa.string()))
    return table


__all__ = ["FINAL", "LOCK_NAME", "SweepStore", "read_regular"]
