"""Co-simulation of our FMUs (or a third-party plant) through fmpy.

- :mod:`.instance`: one FMI 2.0 FMU, instantiated through fmpy, with its log and SIGINT.
- :mod:`.log`: the FMU's log, bounded in count and bytes (the first and the latest kept).
- :mod:`.wiring`: the name lists, the plant's variable map, start values from a problem.
- :mod:`.master`: the fixed-step master loop and its result.

Model names, kinds and paths of the built FMUs are :mod:`vsa_embody.fmus`, beside this package.
"""

from .master import CosimResult, CosimRunner, cosimulate
from .wiring import parse_variable_map

__all__ = ["CosimResult", "CosimRunner", "cosimulate", "parse_variable_map"]
