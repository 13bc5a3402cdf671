"""The log of one FMU, bounded in count and bytes: what the master keeps of its messages.

An FMU may log without end (a third-party plant logging a megabyte per step would fill the
memory of a long run), so :class:`FmuLog` keeps at most ``limits.fmu_log_messages``
messages and ``limits.fmu_log_bytes`` bytes of text: the first half of each budget for the
first messages (how the run started), the second half for the most recent (why it ended).
What falls between is counted and stands as one entry ``… N messages (M bytes) dropped``.
A message longer than half the byte budget is cut to that.  Both the in-process FMUs
(:class:`.instance.FmuInstance`) and those in a child process (:class:`.isolated.IsolatedFmu`,
whose child also drops messages of its own, reported by count and bytes) log here.

Indices are those of the messages as logged: ``len(log)`` counts every message logged,
kept or not, so a mark taken before a call (``mark = len(log)``) and ``log[mark:]`` after it
give what the call logged, as far as it is kept.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator

from ..settings import get

#: Status of the entry standing for dropped messages (fmi2OK: it is not the FMU's own).
DROPPED_STATUS = 0


class DroppedEntry(tuple):
    """A (status, text) pair that stands for dropped messages, not a message of the FMU."""


def dropped_entry(count: int, size: int) -> tuple[int, str]:
    """The (status, text) entry standing for ``count`` dropped messages of ``size`` bytes."""
    return DroppedEntry((DROPPED_STATUS,
                         f"… {count} message{'s' * (count != 1)} ({size} bytes) dropped"))


def _size(text: str) -> int:
    return len(text) if text.isascii() else len(text.encode("utf-8", "replace"))


class FmuLog:
    """(status, text) pairs an FMU logged, bounded (see the module docstring).

    ``max_messages`` and ``max_bytes`` default to the registry's ``limits.fmu_log_messages``
    and ``limits.fmu_log_bytes``.  Iterating gives the kept messages in order, with the
    dropped entry where messages were dropped; ``log[mark:]`` those from index ``mark`` on;
    :attr:`dropped` is (messages, bytes) dropped so far."""

    def __init__(self, max_messages: int | None = None, max_bytes: int | None = None) -> None:
        messages = int(get("limits.fmu_log_messages", max_messages))
        size = int(get("limits.fmu_log_bytes", max_bytes))
        self._head_count, self._head_bytes = (messages + 1) // 2, size // 2
        self._tail_count, self._tail_bytes = messages - self._head_count, size - size // 2
        self.clear()

    def clear(self) -> None:
        """Forget every message (indices start at 0 again)."""
        # entries (index of the first message, status, text, bytes kept, dropped count,
        # bytes logged); one with a dropped count stands for that many messages the child
        # process dropped, of that many bytes as logged, and counts as one entry of no bytes
        self._head: list[tuple[int, int, str, int, int, int]] = []
        self._head_used = 0
        self._head_open = True
        self._tail: deque[tuple[int, int, str, int, int, int]] = deque()
        self._tail_used = 0
        self._count = 0
        self._gap = [0, 0]  # messages and bytes dropped between the head and the tail

    # -- recording -------------------------------------------------------------------------
    def append(self, entry: tuple[int, str]) -> None:
        """Record the message ``(status, text)``."""
        status, text = entry
        size = logged = _size(text)
        if size > self._head_bytes:  # the smaller half
            cut = f" … (cut to {self._head_bytes} of {size} bytes)"
            keep = max(0, self._head_bytes - _size(cut))
            text = text.encode("utf-8", "replace")[:keep].decode("utf-8", "ignore") + cut
            size = _size(text)
        index, self._count = self._count, self._count + 1
        self._add((index, int(status), text, size, 0, logged))

    def note_dropped(self, count: int, size: int) -> None:
        """Record that ``count`` messages of ``size`` bytes were logged and dropped (by the
        child process of an isolated FMU) after those recorded so far."""
        if count <= 0:
            return
        index, self._count = self._count, self._count + count
        self._add((index, DROPPED_STATUS, "", 0, count, size))

    def _add(self, entry: tuple[int, int, str, int, int, int]) -> None:
        kept, count = entry[3], entry[4]
        last = self._tail[-1] if self._tail else self._head[-1] if self._head else None
        if count and last is not None and last[4] and (self._tail or self._head_open):
            # next to another such entry: one entry
            merged = (last[0], DROPPED_STATUS, "", 0, last[4] + count, last[5] + entry[5])
            (self._tail if self._tail else self._head)[-1] = merged
            return
        if (self._head_open and len(self._head) < self._head_count
                and self._head_used + kept <= self._head_bytes):
            self._head.append(entry)
            self._head_used += kept
            return
        self._head_open = False
        self._tail.append(entry)
        self._tail_used += kept
        # the oldest of the tail go until it fits its budgets and starts with a message
        # (dropped messages next to the gap are the gap's)
        while self._tail and (len(self._tail) > self._tail_count
                              or self._tail_used > self._tail_bytes or self._tail[0][4]):
            _index, _status, _text, kept, count, logged = self._tail.popleft()
            self._gap[0] += max(count, 1)
            self._gap[1] += logged
            self._tail_used -= kept

    # -- reading ---------------------------------------------------------------------------
    @property
    def dropped(self) -> tuple[int, int]:
        """(messages, bytes) logged and not kept, the child process's drops included."""
        count, size = self._gap
        for entry in (*self._head, *self._tail):
            if entry[4]:
                count, size = count + entry[4], size + entry[5]
        return count, size

    def __len__(self) -> int:
        return self._count

    def since(self, mark: int) -> list[tuple[int, str]]:
        """The kept messages of index ``mark`` on, in order, with a dropped entry where
        messages of those indices were dropped."""
        out: list[tuple[int, str]] = []

        def take(entries) -> None:
            for index, status, text, _kept, count, logged in entries:
                if count:
                    if index + count > mark:
                        out.append(dropped_entry(count, logged))
                elif index >= mark:
                    out.append((status, text))

        take(self._head)
        tail_start = self._tail[0][0] if self._tail else self._count
        if self._gap[0] and mark < tail_start:
            out.append(dropped_entry(*self._gap))
        take(self._tail)
        return out

    def __iter__(self) -> Iterator[tuple[int, str]]:
        return iter(self.since(0))

    def __getitem__(self, key: slice) -> list[tuple[int, str]]:
        if not isinstance(key, slice) or key.stop is not None or key.step is not None:
            raise TypeError("an FMU log is read from a mark on: log[mark:]")
        return self.since(key.start or 0)

    def __repr__(self) -> str:
        return f"FmuLog({self.since(0)!r})"
