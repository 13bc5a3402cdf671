"""vsa-embody: embody a desired periodic motion in a variable stiffness actuator.

The method of Visser, Stramigioli and Bicchi, "Embodying desired behavior in
variable stiffness actuators": keep the actuator on the manifold where its
spring force reproduces the desired motion (eq. 14) with the minimum-norm
control, and choose the initial equilibrium and stiffness that minimise the
cost (eq. 13).
"""

from .errors import InfeasibleError, ProblemError, VsaError
from .model.problem import COST_PRESETS, Motion, Problem
from .optimize.search import EmbodimentResult, linesearch, minimize, optimize, scan
from .simulate.reference import SimulationResult, desired_mean, simulate

__version__ = "0.1.0"

__all__ = [
    "COST_PRESETS", "EmbodimentResult", "InfeasibleError", "Motion", "Problem",
    "ProblemError", "SimulationResult", "VsaError", "desired_mean", "linesearch",
    "minimize", "optimize", "scan", "simulate",
]
