"""Exceptions of vsa-embody.

``ProblemError`` is bad input (a usage error, CLI exit status 2);
``InfeasibleError`` is a well-formed problem that has no valid solution, such
as a start with non-positive stiffness or a run whose stiffness reaches zero
(CLI exit status 1).  Both carry a one-line message naming the offending value.
"""

from __future__ import annotations


class VsaError(Exception):
    """Base class of the errors this package raises on purpose."""


class ProblemError(VsaError, ValueError):
    """An input value is malformed or out of range."""


class InfeasibleError(VsaError):
    """The requested embodiment leaves the valid set x4 > 0 (Remark 1).

    ``time`` is the simulation time at which it happened (0 for an infeasible
    start) and ``value`` the offending value, where one applies.
    """

    def __init__(self, message: str, time: float | None = None,
                 value: float | None = None) -> None:
        super().__init__(message)
        self.time = time
        self.value = value


class FmuCrashError(VsaError):
    """A third-party FMU in its child process crashed, exited or did not answer in time
    (:mod:`vsa_embody.cosim.isolated`): a failure of that FMU, CLI exit status 1."""
