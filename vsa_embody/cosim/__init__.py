"""Co-simulation of our FMUs (or a third-party plant) through fmpy.

- :mod:`vsa_embody.fmus` (beside this package): model names, kinds and paths of the built FMUs.
- :mod:`.master`: the fixed-step master, variable maps, start values from a problem.
"""

from .master import CosimResult, CosimRunner, cosimulate, parse_variable_map

__all__ = ["CosimResult", "CosimRunner", "cosimulate", "parse_variable_map"]
