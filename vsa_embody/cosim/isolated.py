"""A third-party FMU run in a child process, so that it cannot take the master down.

:class:`IsolatedFmu` is an :class:`.instance.FmuInstance` whose FMI calls go through a pipe
to :mod:`.plant_host`, a child process started per instance (in a session of its own, with
stdout and stderr on ``/dev/null``).  A segfault, ``exit()`` or ``abort()`` in the FMU ends
the child, not the master; a call that does not answer within ``limits.plant_call_seconds``
and a SIGINT end the child too.  Either way the master raises one error naming the FMU,
the FMI call and the simulated time (:class:`~vsa_embody.errors.FmuCrashError`, exit 1), or
KeyboardInterrupt within a tenth of a second of the SIGINT, and deletes the unpacked files.

Why a pipe protocol of our own: fmpy's remoting (``fmpy.util.add_remoting``) runs a Windows
FMU on Linux under wine and a 32-bit one on 64-bit Windows, and does not offer a Linux FMU in
a Linux child; ecos and libcosim isolate FMUs with proxy-fmu (a C++ Thrift server), which
comes with their own master.  The protocol here is small (:mod:`.plant_host`): a batch of
calls out, struct-packed statuses, values and log messages back, decoded without pickle.

:func:`is_ours` tells our own FMUs (byte for byte one of the models folder's) from a third
party's: ours stay in process, for speed (:func:`open_fmu`).  The cost of the child process
is measured by ``benchmarks/isolation.py`` (docs/benchmarks.md).
"""

from __future__ import annotations

import hashlib
import os
import select
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

from ..errors import FmuCrashError, ProblemError
from ..fmus import KINDS, models_dir
from ..settings import get
from .instance import FmuInstance, sigint_pending

#: The child's program.
HOST = Path(__file__).with_name("plant_host.py")
#: How often a wait for the child looks at a pending SIGINT [s].
_POLL = 0.05
#: How long the child may take to start and announce itself (an interpreter start, ours,
#: not the plant's: the per-call limit counts from the FMU's first call).
START_SECONDS = 60.0
#: Largest response accepted from the child (a bound: the biggest expected is kilobytes).
MAX_RESPONSE = 16 << 20
#: What a wait for the child ended with, other than a response.
_ENDED, _TIMED_OUT, _INTERRUPTED = object(), object(), object()
#: The shared library's suffix by ``sys.platform`` (FMI 2.0, section 2.1.9).
_LIBRARY_SUFFIX = {"darwin": ".dylib", "win32": ".dll"}
#: How the isolation of FMUs is chosen (the registry's ``cosim.isolation``).
ISOLATIONS = ("auto", "always", "never")


def _digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def is_ours(path: str | os.PathLike, models: str | os.PathLike | None = None) -> bool:
    """Whether ``path`` is byte for byte one of our built FMUs in the models folder
    (``<models>/<kind>/*.fmu``): an SSP's copy of ours is ours, a renamed copy too; a
    file that differs in one byte is a third party's."""
    path = Path(path)
    try:
        size = path.stat().st_size
        candidates = [p for kind in KINDS for p in (models_dir(models) / kind).glob("*.fmu")
                      if p.is_file() and p.stat().st_size == size]
        if not candidates:
            return False
        mine = _digest(path)
        return any(_digest(p) == mine for p in candidates)
    except OSError:
        return False


def open_fmu(path: str | os.PathLike, label: str, *, isolation: str | None = None,
             models: str | os.PathLike | None = None) -> FmuInstance:
    """The FMU at ``path``: in process if it is ours (:func:`is_ours`), else in a child
    process (:class:`IsolatedFmu`).  ``isolation`` ``"always"`` or ``"never"`` decides for
    every FMU; None: the registry's ``cosim.isolation`` (``"auto"``)."""
    isolation = get("cosim.isolation", isolation)
    if isolation not in ISOLATIONS:
        raise ProblemError(f"unknown isolation {isolation!r}; choose one of "
                           f"{', '.join(ISOLATIONS)}")
    if isolation == "never" or (isolation == "auto" and is_ours(path, models)):
        return FmuInstance(path, label)
    return IsolatedFmu(path, label)


def _why(returncode: int | None) -> str:
    if returncode is None:
        return "it did not end"
    if returncode < 0:
        try:
            name = signal.Signals(-returncode).name
        except ValueError:
            name = f"signal {-returncode}"
        return f"killed by {name}"
    return f"it exited with status {returncode}"


class _RemoteSlave:
    """The part of :class:`fmpy.fmi2.FMU2Slave` that the master and FmuInstance call,
    answered by the child: a status above fmi2Warning raises fmpy's FMICallException."""

    component = None

    def __init__(self, owner: IsolatedFmu) -> None:
        self._owner = owner

    def _one(self, function: str, name: str, *args):
        from fmpy.fmi1 import FMICallException
        self._owner._cache.clear()
        status, values = self._owner.exchange([(name, args)], function)[0]
        if status > 1:
            raise FMICallException(function, status)
        return values

    def setupExperiment(self, tolerance=None, startTime=0.0, stopTime=None):  # noqa: N802
        return self._one("fmi2SetupExperiment", "setup", float(startTime),
                         None if stopTime is None else float(stopTime))

    def enterInitializationMode(self):  # noqa: N802
        return self._one("fmi2EnterInitializationMode", "plain",
                         "fmi2EnterInitializationMode")

    def exitInitializationMode(self):  # noqa: N802
        return self._one("fmi2ExitInitializationMode", "plain", "fmi2ExitInitializationMode")

    def terminate(self):
        return self._one("fmi2Terminate", "plain", "fmi2Terminate")

    def reset(self):
        return self._one("fmi2Reset", "plain", "fmi2Reset")

    def getReal(self, vr):  # noqa: N802
        return self._one("fmi2GetReal", "get_real", tuple(int(v) for v in vr))

    def setReal(self, vr, value):  # noqa: N802
        return self._one("fmi2SetReal", "set_values", "Real", tuple(int(v) for v in vr),
                         tuple(float(v) for v in value))

    def setInteger(self, vr, value):  # noqa: N802
        return self._one("fmi2SetInteger", "set_values", "Integer",
                         tuple(int(v) for v in vr), tuple(int(v) for v in value))

    def setBoolean(self, vr, value):  # noqa: N802
        return self._one("fmi2SetBoolean", "set_values", "Boolean",
                         tuple(int(v) for v in vr), tuple(int(bool(v)) for v in value))

    def freeInstance(self):  # noqa: N802
        self._owner.shutdown()


class IsolatedFmu(FmuInstance):
    """An FMU instance in a child process; the same interface as :class:`FmuInstance`.

    ``raw(name)`` gives the stepping loop functions with the raw FMI signatures (ctypes
    arguments, an int status) that answer through the pipe.  The per-call limit is
    ``call_seconds`` (None: the registry's ``limits.plant_call_seconds``).
    """

    def __init__(self, path: str | os.PathLike, label: str, *,
                 call_seconds: float | None = None) -> None:
        import shutil
        self._describe(path, label)
        md = self.model_description
        self.call_seconds = float(get("limits.plant_call_seconds", call_seconds))
        self.time: float | None = None   # the last communication point the FMU reached
        self._queue: list = []     # fmi2SetReal calls sent with the next exchange
        self._queued_failure: str | None = None  # a queued call that failed, last exchange
        self._cache: dict = {}     # values fetched after the last step, by value references
        self._wanted: dict = {}    # the value references read since the last step
        self.fmu = None
        self._proc: subprocess.Popen | None = None
        self._fds: tuple[int, int] = (-1, -1)
        library = Path(self.unzipdir, "binaries", _platform(),
                       md.coSimulation.modelIdentifier + _LIBRARY_SUFFIX.get(sys.platform,
                                                                              ".so"))
        if not library.is_file():
            shutil.rmtree(self.unzipdir, ignore_errors=True)
            raise ProblemError(f"{label} FMU {self.path} has no binary for this platform "
                               f"(binaries/{_platform()}/{library.name})")
        try:
            self._start()
            self.fmu = _RemoteSlave(self)
            resources = Path(self.unzipdir, "resources").as_uri()
            status, _ = self.call([("load", (str(library), label, md.guid, resources))],
                                  "fmi2Instantiate")[0]
            if status:
                raise ProblemError(f"{label} FMU {self.path} could not be instantiated"
                                   f"{self.last_message(0)}")
        except BaseException:
            self.fmu = None
            self.shutdown()
            shutil.rmtree(self.unzipdir, ignore_errors=True)
            raise

    # -- the child ----------------------------------------------------------------------
    def _start(self) -> None:
        requests_r, requests_w = os.pipe()
        responses_r, responses_w = os.pipe()
        try:
            self._proc = subprocess.Popen(
                [sys.executable, "-I", str(HOST), str(requests_r), str(responses_w)],
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                pass_fds=(requests_r, responses_w), start_new_session=True,
                cwd=self.unzipdir)
        except BaseException:
            for fd in (requests_w, responses_r):
                os.close(fd)
            raise
        finally:
            os.close(requests_r)
            os.close(responses_w)
        self._fds = (requests_w, responses_r)
        try:
            body = self._receive(START_SECONDS)   # the child's announcement (plant_host.py)
        except ValueError:
            body = None
        if body is _INTERRUPTED:
            self._kill()
            raise KeyboardInterrupt
        if body != b"":
            self._kill()
            why = (f"no answer within {START_SECONDS:g} s" if body is _TIMED_OUT
                   else "it exited" if body is _ENDED else "it answered garbled data")
            raise self._failure("the start of its child process", why)

    def _kill(self) -> int | None:
        """End the child and its process group at once; its exit status."""
        proc, self._proc = self._proc, None
        for fd in self._fds:
            if fd >= 0:
                os.close(fd)
        self._fds = (-1, -1)
        if proc is None:
            return None
        if proc.poll() is None:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except OSError:
                pass
        try:
            return proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            return None

    def shutdown(self) -> None:
        """Free the instance in the child (briefly waited for) and end it."""
        if self._proc is not None and self._proc.poll() is None and self.fmu is not None:
            try:
                self.call([("free", ())], "fmi2FreeInstance", limit=min(1.0,
                                                                        self.call_seconds))
            except (FmuCrashError, KeyboardInterrupt):
                pass
        self._kill()

    def _failure(self, function: str, why: str) -> FmuCrashError:
        when = (f"at t = {self.time:.6g} s" if self.time is not None
                else "before the first step")
        self.fmu = None
        return FmuCrashError(f"the {self.label} FMU {self.path} failed in {function} {when}: "
                             f"{why}")

    def call(self, calls: list, function: str, *, limit: float | None = None) -> list:
        """Send a batch of calls, wait for the answer: [(status, values)] per call done.

        The child's death, no answer within the limit, or a SIGINT (pending or raised)
        ends the child: FmuCrashError or KeyboardInterrupt.
        """
        import pickle
        if self._proc is None:
            raise self._failure(function, "its process has ended")

        limit = self.call_seconds if limit is None else limit
        request = pickle.dumps(calls, protocol=pickle.HIGHEST_PROTOCOL)
        try:
            os.write(self._fds[0], struct.pack("<I", len(request)) + request)
            body = self._receive(limit)
        except BrokenPipeError:
            body = _ENDED
        except ValueError:
            self._kill()
            raise self._failure(function, "it answered garbled data") from None
        except BaseException:  # KeyboardInterrupt raised in the wait
            self._kill()
            raise
        if body is _INTERRUPTED:
            self._kill()
            raise KeyboardInterrupt
        if body is _TIMED_OUT:
            self._kill()
            raise self._failure(function, f"no answer within {limit:g} s "
                                          f"(limits.plant_call_seconds); its process was "
                                          f"ended")
        if body is _ENDED:
            proc = self._proc
            try:
                code = proc.wait(timeout=1.0) if proc is not None else None
            except subprocess.TimeoutExpired:
                code = None
            self._kill()
            raise self._failure(function, _why(code))
        try:
            return self._decode(body, len(calls))
        except (struct.error, ValueError):
            self._kill()
            raise self._failure(function, "it answered garbled data") from None

    def _receive(self, limit: float) -> bytes | object:
        """The next response, or :data:`_ENDED` if the child closed its end,
        :data:`_TIMED_OUT` when the limit passed, :data:`_INTERRUPTED` on a pending
        SIGINT.  Reads what the pipe holds at once (a response is one write of the child's),
        so a response usually costs one wait."""
        fd = self._fds[1]
        deadline = time.monotonic() + limit
        buffer, need = b"", 4
        while len(buffer) < need:
            left = deadline - time.monotonic()
            if sigint_pending():
                return _INTERRUPTED
            if left <= 0:
                return _TIMED_OUT
            ready, _, _ = select.select([fd], [], [], min(left, _POLL))
            if not ready:
                continue
            chunk = os.read(fd, max(need - len(buffer), 1 << 16))
            if not chunk:
                return _ENDED
            buffer += chunk
            if need == 4 and len(buffer) >= 4:
                (size,) = struct.unpack_from("<I", buffer)
                if size > MAX_RESPONSE:
                    raise ValueError("response too large")
                need = 4 + size
        if len(buffer) > need:  # more than the child was asked for: not our protocol
            raise ValueError("unexpected data")
        return buffer[4:]

    def _decode(self, body: bytes, n_calls: int) -> list:
        out, at = [], 0
        for _ in range(n_calls):
            status, count = struct.unpack_from("<iI", body, at)
            at += 8
            values = list(struct.unpack_from(f"<{count}d", body, at))
            at += 8 * count
            out.append((status, values))
            if status > 1:
                break
        n_dropped, dropped_bytes, n_log = struct.unpack_from("<IQI", body, at)
        at += struct.calcsize("<IQI")
        self.messages.note_dropped(n_dropped, dropped_bytes)
        for _ in range(n_log):
            status, size = struct.unpack_from("<iI", body, at)
            at += 8
            text = body[at:at + size].decode("utf-8", "replace")
            at += size
            self.messages.append((status, text))
        return out

    # -- what the master calls ---------------------------------------------------------------
    def raw(self, name: str):
        """The FMI function ``name`` answered by the child, with the raw signature.

        One exchange per communication step where the master only steps: an
        fmi2SetReal is sent with the next call that needs an answer, and fmi2DoStep brings
        back the values of every fmi2GetReal made since the step before (fetched right
        after the step, before any input is set), which the next identical fmi2GetReal
        returns.  A queued fmi2SetReal that fails is reported by that next call's status,
        and :meth:`failed_call` names it.
        """
        if name == "fmi2GetReal":
            def get_real(_component, vr, n, buffer) -> int:
                key = tuple(vr[:n.value])
                self._wanted.setdefault(key, None)
                hit = self._cache.get(key)
                if hit is None:
                    hit = self.exchange([("get_real", (key,))], name)[0]
                status, values = hit
                buffer[:len(values)] = values
                return status
            return get_real
        if name == "fmi2SetReal":
            def set_real(_component, vr, n, buffer) -> int:
                k = n.value
                self._queue.append(("set_values", ("Real", tuple(vr[:k]), tuple(buffer[:k]))))
                self._cache.clear()
                return 0
            return set_real
        if name == "fmi2DoStep":
            def do_step(_component, t, h, new_step) -> int:
                self.time = t.value
                wanted = list(self._wanted)
                results = self.exchange([("do_step", (t.value, h.value, bool(new_step.value))),
                                         *(("get_real", (key,)) for key in wanted)], name)
                status = results[0][0]
                if status <= 1:
                    self.time = t.value + h.value
                self._cache = dict(zip(wanted, results[1:]))
                self._wanted = {}
                return status
            return do_step
        raise ProblemError(f"no isolated raw function {name}")

    def exchange(self, calls: list, function: str) -> list:
        """:meth:`call` with the queued fmi2SetReal calls sent first: the results of
        ``calls``, or one failing result if a queued call failed (then
        :meth:`failed_call` names it)."""
        queued, self._queue = self._queue, []
        self._queued_failure = None
        if not queued:
            return self.call(calls, function)
        results = self.call(queued + calls, function)
        failed = [r for r in results[:len(queued)] if r[0] > 1]
        if failed:
            self._queued_failure = "fmi2SetReal"
        return failed if failed else results[len(queued):]

    def failed_call(self) -> str | None:
        """``"fmi2SetReal"`` if a queued fmi2SetReal failed in the last exchange (its status
        came back as that of the call it travelled with), else None."""
        return self._queued_failure

    def start(self, stop_time: float) -> None:
        self.time = 0.0
        super().start(stop_time)

    def get_real(self, name: str) -> float:
        if self.fmu is None:
            return float("nan")
        return super().get_real(name)

    def close(self) -> None:
        """Terminate and free the instance in the child, end it, delete the files."""
        import shutil
        if self.fatal:
            self._kill()
        elif self.fmu is not None:
            try:
                self.terminate()
            except Exception:
                pass
        self.shutdown()
        self.fmu = None
        shutil.rmtree(self.unzipdir, ignore_errors=True)


def _platform() -> str:
    """The FMI 2.0 platform folder of this machine (``binaries/<platform>``)."""
    import platform
    bits = "64" if sys.maxsize > 2 ** 32 else "32"
    system = {"Linux": "linux", "Darwin": "darwin", "Windows": "win"}.get(platform.system(),
                                                                          "linux")
    return system + bits

