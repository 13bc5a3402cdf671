"""Simulators of the closed loop, all on :mod:`vsa_embody.model`.

- :mod:`.reference`: one ``solve_ivp`` run (the independent cross-check of every FMU);
  :func:`simulate` is its entry point, exported here.
- :mod:`.batch`: many candidates in one integrator (the scan).
- :mod:`.sampled`: the sample-and-hold scheme a co-simulation master realises.
- :mod:`.physical`: the physical plant (motors, servo, springs) under the controller.
- :mod:`.compiled`: the compiled closed-loop engine, through ctypes.

The exported names are imported on first use, so importing one simulator does not load
scipy through another.
"""

from __future__ import annotations

from .._lazy import lazy_names

_LAZY = {"SimulationResult": ".reference", "desired_mean": ".reference",
         "simulate": ".reference"}

__all__ = ["SimulationResult", "desired_mean", "simulate"]


__getattr__, __dir__ = lazy_names(__name__, _LAZY)
