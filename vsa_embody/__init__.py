"""vsa-embody: embody a desired periodic motion in a variable stiffness actuator.

The method of Visser, Stramigioli and Bicchi, "Embodying desired behavior in
variable stiffness actuators": keep the actuator on the manifold where its
spring force reproduces the desired motion (eq. 14) with the minimum-norm
control, and choose the initial equilibrium and stiffness that minimise the
cost (eq. 13).

The names below are imported on first use (PEP 562), so ``import vsa_embody`` and
the command line start without numpy and scipy: the CLI then imports them inside
its own error handling, where a SIGINT is one line and exit status 130.

One closed-loop run is :func:`vsa_embody.simulate.simulate`; the subpackage
:mod:`vsa_embody.simulate` holds it beside the other simulators.
"""

from __future__ import annotations

from ._lazy import lazy_names
from .errors import InfeasibleError, ProblemError, VsaError

__version__ = "0.1.0"

#: Public name -> the module that defines it.
_LAZY = {
    "COST_PRESETS": ".model.problem", "Motion": ".model.problem", "Problem": ".model.problem",
    "EmbodimentResult": ".search.methods", "linesearch": ".search.methods",
    "minimize": ".search.methods", "optimize": ".search.methods", "scan": ".search.methods",
    "SimulationResult": ".simulate.reference", "desired_mean": ".simulate.reference",
}

#: Cost engines of the adapters, by name: ``"module:factory"`` (an entry point's form), the
#: factory taking ``(problem, **engine_options)`` (:mod:`vsa_embody.search.engines`).  The
#: root sits above every layer, so it may name an adapter; the search, a core layer, reads
#: this table and imports the factory only when an optimiser uses the engine.
ENGINE_PLUGINS: dict[str, str] = {"fmu": "vsa_embody.cosim:CosimRunner"}

__all__ = [  # noqa: RUF022 - the lazy names, then the errors
    "COST_PRESETS", "EmbodimentResult", "Motion", "Problem", "SimulationResult",
    "desired_mean", "linesearch", "minimize", "optimize", "scan",
    "InfeasibleError", "ProblemError", "VsaError",
]


__getattr__, __dir__ = lazy_names(__name__, _LAZY)
