"""vsa-embody: embody a desired periodic motion in a variable stiffness actuator.

The method of Visser, Stramigioli and Bicchi, "Embodying desired behavior in
variable stiffness actuators": keep the actuator on the manifold where its
spring force reproduces the desired motion (eq. 14) with the minimum-norm
control, and choose the initial equilibrium and stiffness that minimise the
cost (eq. 13).

The names below are imported on first use (PEP 562), so ``import vsa_embody`` and
the command line start without numpy and scipy: the CLI then imports them inside
its own error handling, where a SIGINT is one line and exit status 130.
"""

from __future__ import annotations

import importlib
import sys
import types

from .errors import InfeasibleError, ProblemError, VsaError

__version__ = "0.1.0"

#: Public name -> the module that defines it.
_LAZY = {
    "COST_PRESETS": ".model.problem", "Motion": ".model.problem", "Problem": ".model.problem",
    "EmbodimentResult": ".optimize.search", "linesearch": ".optimize.search",
    "minimize": ".optimize.search", "optimize": ".optimize.search", "scan": ".optimize.search",
    "SimulationResult": ".simulate.reference", "desired_mean": ".simulate.reference",
    "simulate": ".simulate.reference",
}

__all__ = [  # noqa: RUF022 - the lazy names, then the errors
    "COST_PRESETS", "EmbodimentResult", "Motion", "Problem", "SimulationResult",
    "desired_mean", "linesearch", "minimize", "optimize", "scan", "simulate",
    "InfeasibleError", "ProblemError", "VsaError",
]


#: Functions named as a subpackage: the function is what ``vsa_embody.<name>`` gives.
_SHADOWED = ("optimize", "simulate")


class _Package(types.ModuleType):
    """This package's module: importing the subpackage ``simulate`` (or ``optimize``)
    does not bind it over the function of that name, as the former eager import did not."""

    def __setattr__(self, name: str, value) -> None:
        if name in _SHADOWED and isinstance(value, types.ModuleType):
            return  # importlib binding the subpackage; it stays in sys.modules
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


def __getattr__(name: str):
    """Import a public name's module on first use and cache the name here."""
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_LAZY[name], __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})
