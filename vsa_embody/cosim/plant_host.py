"""The child process that hosts one third-party FMI 2.0 co-simulation FMU.

Run as a script, ``python -I plant_host.py REQUESTS RESPONSES`` (two inherited pipe file
descriptors), by :class:`vsa_embody.cosim.isolated.IsolatedFmu`; it imports the standard
library only (ctypes), so it starts in a few milliseconds.  Its stdout and stderr are the
parent's choice (``/dev/null``): what the FMU prints never reaches the master's output.

Protocol: first the child announces that it runs, with an empty response (``u32`` 0),
so that the per-call limit starts with the FMU's first call, not with the interpreter's
start (tenths of a second on a loaded machine); then one exchange per request, in order:

- request: ``u32`` length, then a pickle of a list of calls ``(name, args)`` (from the
  trusted parent);
- response: ``u32`` length, then per call ``i32`` status, ``u32`` count and ``count``
  doubles (the values of a get), then ``u32`` count and ``u64`` bytes of the log messages
  dropped (logged during the request before those passed on), then ``u32`` count of log
  messages and, for each, ``i32`` status, ``u32`` length and UTF-8 text.  The parent
  decodes it with ``struct`` only, never with pickle, because a hostile FMU may write
  anything to this pipe.

A batch stops at the first call whose status is fmi2Discard or worse.  After ``free`` the
process exits.  The FMU's log is kept to :data:`MAX_MESSAGES` messages of at most
:data:`MAX_MESSAGE_BYTES` bytes per request, so a chatty FMU cannot fill the pipe; the
parent counts the dropped ones into its own bounded log (:mod:`vsa_embody.cosim.log`).
"""

from __future__ import annotations

import ctypes
import os
import pickle
import struct
import sys

#: Most log messages passed on per request (the last ones are kept) and most bytes of one.
MAX_MESSAGES = 64
MAX_MESSAGE_BYTES = 2048
#: Largest request accepted from the parent (a bound, not an expected size).
MAX_REQUEST = 64 << 20

_LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int,
                           ctypes.c_char_p, ctypes.c_char_p)
_ALLOCATE = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t)
_FREE = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
_STEP_FINISHED = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int)


class _Callbacks(ctypes.Structure):
    _fields_ = [("logger", _LOGGER), ("allocateMemory", _ALLOCATE), ("freeMemory", _FREE),
                ("stepFinished", _STEP_FINISHED), ("componentEnvironment", ctypes.c_void_p)]


def _read_exact(fd: int, n: int) -> bytes:
    chunks, left = [], n
    while left:
        chunk = os.read(fd, left)
        if not chunk:
            raise EOFError
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


class Host:
    """The FMU's library, its instance and the log of the current request."""

    def __init__(self) -> None:
        self.lib = None
        self.functions: dict[str, object] = {}
        self.component = None
        self.log: list[tuple[int, bytes, int]] = []  # status, text cut, bytes logged
        self.dropped = [0, 0]  # messages and bytes of this request not passed on
        libc = ctypes.CDLL(None)
        libc.calloc.restype = ctypes.c_void_p
        libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
        libc.free.argtypes = [ctypes.c_void_p]
        self._callbacks = _Callbacks(_LOGGER(self._logged),
                                     _ALLOCATE(lambda n, size: libc.calloc(n, size)),
                                     _FREE(lambda p: libc.free(p)),
                                     _STEP_FINISHED(0), None)

    def _logged(self, _env, _name, status, _category, message) -> None:
        text = message or b""
        self.log.append((int(status), text[:MAX_MESSAGE_BYTES], len(text)))
        if len(self.log) > 2 * MAX_MESSAGES:
            self._drop(len(self.log) - MAX_MESSAGES)

    def _drop(self, n: int) -> None:
        """Drop the ``n`` oldest messages of this request, counting them."""
        self.dropped[0] += n
        self.dropped[1] += sum(size for _s, _t, size in self.log[:n])
        del self.log[:n]

    def fn(self, name: str):
        f = self.functions.get(name)
        if f is None:
            f = self.functions[name] = getattr(self.lib, name)
            f.restype = ctypes.c_int
        return f

    # -- the calls ------------------------------------------------------------------
    def load(self, library: str, instance: str, guid: str, resources: str) -> tuple[int, list]:
        self.lib = ctypes.CDLL(library)
        instantiate = self.lib.fmi2Instantiate
        instantiate.restype = ctypes.c_void_p
        instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                                ctypes.c_char_p, ctypes.POINTER(_Callbacks), ctypes.c_int,
                                ctypes.c_int]
        self.component = instantiate(instance.encode(), 1, guid.encode(), resources.encode(),
                                     ctypes.byref(self._callbacks), 0, 1)
        return (0 if self.component else 3), []

    def plain(self, name: str) -> tuple[int, list]:
        """fmi2EnterInitializationMode, ExitInitializationMode, Terminate, Reset."""
        return self.fn(name)(ctypes.c_void_p(self.component)), []

    def setup(self, start: float, stop: float | None) -> tuple[int, list]:
        f = self.fn("fmi2SetupExperiment")
        return f(ctypes.c_void_p(self.component), 0, ctypes.c_double(0.0),
                 ctypes.c_double(start), int(stop is not None),
                 ctypes.c_double(0.0 if stop is None else stop)), []

    def get_real(self, vrs: tuple[int, ...]) -> tuple[int, list]:
        n = len(vrs)
        values = (ctypes.c_double * n)()
        status = self.fn("fmi2GetReal")(ctypes.c_void_p(self.component),
                                        (ctypes.c_uint * n)(*vrs), ctypes.c_size_t(n), values)
        return status, list(values)

    def set_values(self, kind: str, vrs: tuple[int, ...], values: tuple) -> tuple[int, list]:
        n = len(vrs)
        ctype = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int}[kind]
        status = self.fn(f"fmi2Set{kind}")(ctypes.c_void_p(self.component),
                                           (ctypes.c_uint * n)(*vrs), ctypes.c_size_t(n),
                                           (ctype * n)(*values))
        return status, []

    def do_step(self, t: float, h: float, new_step: bool) -> tuple[int, list]:
        return self.fn("fmi2DoStep")(ctypes.c_void_p(self.component), ctypes.c_double(t),
                                     ctypes.c_double(h), int(new_step)), []

    def free(self) -> tuple[int, list]:
        if self.component:
            f = self.lib.fmi2FreeInstance
            f.restype = None
            f(ctypes.c_void_p(self.component))
            self.component = None
        return 0, []

    def run(self, calls: list) -> bytes:
        out = []
        for name, args in calls:
            status, values = getattr(self, name)(*args)
            out.append(struct.pack(f"<iI{len(values)}d", status, len(values), *values))
            if status > 1:
                break
        if len(self.log) > MAX_MESSAGES:
            self._drop(len(self.log) - MAX_MESSAGES)
        log, self.log = self.log, []
        out.append(struct.pack("<IQI", *self.dropped, len(log)))
        self.dropped = [0, 0]
        for status, text, _size in log:
            out.append(struct.pack("<iI", status, len(text)) + text)
        return b"".join(out)


def main(argv: list[str]) -> int:
    requests, responses = int(argv[1]), int(argv[2])
    host = Host()
    _write_all(responses, struct.pack("<I", 0))   # running: see the protocol above
    while True:
        try:
            (size,) = struct.unpack("<I", _read_exact(requests, 4))
            if size > MAX_REQUEST:
                return 2
            calls = pickle.loads(_read_exact(requests, size))
        except EOFError:  # the parent has gone: free nothing, just end
            return 0
        body = host.run(calls)
        _write_all(responses, struct.pack("<I", len(body)) + body)
        if calls and calls[-1][0] == "free":
            return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
