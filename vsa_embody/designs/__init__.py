"""Concrete variable stiffness actuator designs (paper Section 2).

- :mod:`.base`: the generic design (kinematics lambda, energy H_s, motor inertia M).
- :mod:`.coordinates`: the change of coordinates S: q -> (r̄, k) (eq. 4-8) for any
  design, its Jacobian and inverse, Assumption 1, the pseudo mass matrix M~ (eq. 9).
- :mod:`.antagonistic`: the design library (quadratic and cubic force laws).
"""

from .antagonistic import (
    DEFAULT_POINT,
    AntagonisticCubic,
    AntagonisticPowerLaw,
    AntagonisticQuadratic,
    QuadraticCoordinates,
)
from .base import Design
from .coordinates import (
    Assumption1Report,
    NumericCoordinates,
    assumption1_measure,
    coordinates_for,
    metric_at,
    metric_entries,
    pseudo_mass_matrix,
)

__all__ = [
    "DEFAULT_POINT", "AntagonisticCubic", "AntagonisticPowerLaw", "AntagonisticQuadratic",
    "Assumption1Report", "Design", "NumericCoordinates", "QuadraticCoordinates",
    "assumption1_measure", "coordinates_for", "metric_at", "metric_entries",
    "pseudo_mass_matrix",
]
