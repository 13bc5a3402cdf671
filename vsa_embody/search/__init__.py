"""Optimisers over the initial equilibrium x3° (eq. 13): line search, scan, Brent.

- :mod:`.search`: the methods and :class:`EmbodimentResult`.
- :mod:`.engines`: how one candidate's cost is evaluated (reference, batch, fmu).
- :mod:`.motion`: the desired motion's range and mean (search interval, first guess).
"""

from .methods import EmbodimentResult, default_bounds, linesearch, minimize, optimize, scan

__all__ = ["EmbodimentResult", "default_bounds", "linesearch", "minimize", "optimize", "scan"]
