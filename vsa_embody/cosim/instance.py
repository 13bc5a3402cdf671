"""One FMI 2.0 co-simulation FMU, extracted and instantiated through fmpy, with its log.

:class:`FmuInstance` is what the master steps: it reads the model description, instantiates
the FMU with a logger of its own (so two FMUs' messages stay apart), hands out the raw FMI
functions for the stepping loop, and frees everything on ``close()``.  pythonfmu FMUs run
Python in our interpreter, where a KeyboardInterrupt inside an FMI call becomes fmi2Fatal:
:func:`deferred_sigint` holds SIGINT back while FMUs run, and :meth:`FmuInstance.interrupted`
reads the SIGINT our pythonfmu glue logged (:data:`SIGINT_MESSAGE`).
"""

from __future__ import annotations

import math
import os
import shutil
from collections.abc import Iterable, Mapping
from contextlib import contextmanager
from pathlib import Path

from ..errors import ProblemError
from .archive import extract_fmu
from .log import DroppedEntry, FmuLog

#: How our pythonfmu glue logs a SIGINT it caught inside an FMI call.
SIGINT_MESSAGE = "interrupted (SIGINT)"

#: The flags of the :func:`deferred_sigint` blocks now running (innermost last).
_DEFERRED: list[list[bool]] = []


def sigint_pending() -> bool:
    """Whether a SIGINT arrived that a :func:`deferred_sigint` block holds back: a wait
    for an FMU in a child process (:mod:`.isolated`) ends on it at once."""
    return any(flag[0] for flag in _DEFERRED)


def variable_listing(variables: Mapping[str, object]) -> str:
    """``name (causality), ...`` of fmpy model variables, for error messages."""
    return ", ".join(f"{name} ({v.causality})" for name, v in variables.items())


@contextmanager
def deferred_sigint():
    """Yield a flag that SIGINT sets while the block runs; then raise KeyboardInterrupt.

    pythonfmu FMUs run Python in our interpreter: a KeyboardInterrupt raised inside one
    of their calls becomes fmi2Fatal (and a crash later).  So during a co-simulation
    SIGINT only sets the flag; the stepping loop and the end of the block raise it
    from our own code.  Outside the main thread, or under a custom SIGINT handler,
    nothing changes.
    """
    import signal
    import threading
    flag = [False]
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        yield flag
        return

    def handler(_signum, _frame) -> None:
        flag[0] = True

    previous = signal.signal(signal.SIGINT, handler)
    _DEFERRED.append(flag)
    try:
        yield flag
    except BaseException:
        signal.signal(signal.SIGINT, previous)
        _DEFERRED.remove(flag)
        if flag[0]:
            raise KeyboardInterrupt from None
        raise
    signal.signal(signal.SIGINT, previous)
    _DEFERRED.remove(flag)
    if flag[0]:
        raise KeyboardInterrupt


class FmuInstance:
    """One extracted, instantiated FMI 2.0 co-simulation FMU that records its log.

    ``fmu`` is the :class:`fmpy.fmi2.FMU2Slave`; ``messages`` the (status, text) pairs the
    FMU logged, bounded in count and bytes (:class:`.log.FmuLog`); ``variables`` its model
    variables by name.  ``close()`` frees the instance and deletes the extracted files.
    """

    def __init__(self, path: str | os.PathLike, label: str) -> None:
        from fmpy import calloc, free
        from fmpy.fmi2 import (
            FMU2Slave,
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        self._describe(path, label)
        md, self.fmu = self.model_description, None
        try:
            self._logger = fmi2CallbackLoggerTYPE(self._log)
            callbacks = fmi2CallbackFunctions()
            callbacks.logger = self._logger
            callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            # No fmpy logger proxy: it keeps one global target for all FMUs, so messages
            # could not be told apart.  Messages arrive unformatted (printf arguments of
            # a third-party FMU are not expanded); ours carry none.
            self._callbacks = callbacks
            self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.unzipdir,
                                 modelIdentifier=md.coSimulation.modelIdentifier,
                                 instanceName=label)
            self.fmu.instantiate(callbacks=callbacks, loggingOn=True)
        except Exception as exc:
            self.fmu = None
            shutil.rmtree(self.unzipdir, ignore_errors=True)
            raise ProblemError(f"{label} FMU {self.path} could not be instantiated: {exc}"
                               f"{self.last_message(0)}") from None

    def _describe(self, path: str | os.PathLike, label: str) -> None:
        """Unpack the FMU within the archive limits and read its model description:
        ``path``, ``label``, ``unzipdir``, ``model_description``, ``variables``,
        ``messages``; ProblemError (one line) for a file that is no FMI 2.0 co-simulation
        FMU, with the unpacked files deleted."""
        from fmpy import read_model_description

        self.path = Path(path)
        self.label = label
        if not self.path.is_file():
            raise ProblemError(f"{label} FMU {self.path} not found")
        # unpacked within the archive limits first, so fmpy reads only checked files
        unzipdir = extract_fmu(self.path, f"{label} FMU")
        try:
            md = read_model_description(unzipdir)
        except Exception as exc:  # fmpy raises plain exceptions on bad files
            shutil.rmtree(unzipdir, ignore_errors=True)
            raise ProblemError(f"{label} FMU {self.path} is not a readable FMU: "
                               f"{str(exc).splitlines()[0] if str(exc) else exc!r}") from None
        if md.fmiVersion != "2.0" or md.coSimulation is None:
            shutil.rmtree(unzipdir, ignore_errors=True)
            raise ProblemError(f"{label} FMU {self.path} must be an FMI 2.0 co-simulation FMU "
                               f"(it is FMI {md.fmiVersion}"
                               f"{'' if md.coSimulation else ', without co-simulation'})")
        self.model_description = md
        self.variables = {v.name: v for v in md.modelVariables}
        self.messages = FmuLog()
        self.used = False        # an experiment was started: reset before the next one
        self.terminated = True
        self.fatal = False       # it returned fmi2Fatal: no further call (FMI 2.0, 2.1.3)
        self.unzipdir = unzipdir

    def _log(self, _env, _instance, status, _category, message) -> None:
        text = message.decode("utf-8", "replace") if message else ""
        self.messages.append((int(status), text))

    def last_message(self, since: int) -> str:
        """``": <message>"`` of the last error (else the last message) logged since index
        ``since``, or ``""``: the tail of an error message naming what the FMU said."""
        kept = self.messages[since:]
        bad = ([m for s, m in kept if s >= 2]
               or [e[1] for e in kept if not isinstance(e, DroppedEntry)])
        return f": {bad[-1]}" if bad else ""

    def errors_since(self, mark: int) -> list[str]:
        """Messages logged with status error or worse since index ``mark``."""
        return [m for s, m in self.messages[mark:] if s >= 3]

    def interrupted(self) -> bool:
        """Whether the FMU logged a SIGINT it caught (a pythonfmu FMU may not raise it)."""
        return any(m.endswith(SIGINT_MESSAGE) for _s, m in self.messages)

    @contextmanager
    def rejection(self, mark: int):
        """Turn a failing FMI call in the block, or an error the FMU logged since ``mark``,
        into the ProblemError saying that this FMU rejected its start values."""
        from fmpy.fmi1 import FMICallException

        try:
            yield
        except FMICallException as exc:
            raise ProblemError(f"the {self.label} FMU {self.path} rejected its start "
                               f"values ({exc}){self.last_message(mark)}") from None
        errors = self.errors_since(mark)
        if errors:
            raise ProblemError(f"the {self.label} FMU {self.path} rejected its start "
                               f"values: {errors[-1]}")

    def require(self, names: Iterable[str]) -> None:
        """Raise ProblemError naming the first of ``names`` this FMU does not have."""
        for name in names:
            if name not in self.variables:
                raise ProblemError(f"the {self.label} FMU {self.path} has no variable "
                                   f"{name!r}; its variables are: "
                                   f"{variable_listing(self.variables)}")

    def raw(self, name: str):
        """The FMI function ``name`` straight from the FMU's library, without fmpy's
        per-call wrapper and without ctypes argument conversion: the stepping loop checks
        the status itself and passes ctypes objects only (the component as ``c_void_p``,
        counts as ``c_size_t``, times as ``c_double``, arrays of ``fmi2Real``).  Declared
        ``argtypes`` made every call about twice as slow (2.0 against 1.0 µs measured for
        an ``fmi2GetReal`` of four values)."""
        from ctypes import c_int

        f = self.fmu.dll[name]  # a fresh function object: fmpy's own keeps its argtypes
        f.restype = c_int
        f.argtypes = None
        return f

    def failed_call(self) -> str | None:
        """The FMI call that failed in this FMU's last exchange if it was not the one whose
        status reported it; None in process, where every call answers for itself."""
        return None

    def vrs(self, names: Iterable[str]):
        """ctypes array of the value references of ``names``."""
        from fmpy.fmi2 import fmi2ValueReference
        refs = [self.variables[n].valueReference for n in names]
        return (fmi2ValueReference * len(refs))(*refs)

    def start(self, stop_time: float) -> None:
        """(Reset and) set up an experiment over [0, stop_time]; enter initialisation."""
        if self.used:
            self.fmu.reset()
        self.used, self.terminated = True, False
        self.fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
        self.fmu.enterInitializationMode()

    def set_values(self, values: Mapping[str, float]) -> None:
        """Set variables by name, by their FMI type."""
        for name, value in values.items():
            v = self.variables[name]
            if v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            elif v.type == "Integer":
                self.fmu.setInteger([v.valueReference], [int(value)])
            else:
                self.fmu.setReal([v.valueReference], [float(value)])

    def terminate(self) -> None:
        """End the experiment (the instance stays, for a reset)."""
        if not self.terminated:
            self.terminated = True
            self.fmu.terminate()

    def get_real(self, name: str) -> float:
        """One Real value by name (NaN if the FMU cannot give it)."""
        try:
            return float(self.fmu.getReal([self.variables[name].valueReference])[0])
        except Exception:
            return math.nan

    def close(self) -> None:
        """Terminate, free the instance and delete the extracted files."""
        if self.fmu is not None and not self.fatal:
            try:
                self.terminate()
            except Exception:
                pass
            try:
                self.fmu.freeInstance()
            except Exception:
                pass
            self.fmu = None
        shutil.rmtree(self.unzipdir, ignore_errors=True)
