"""Concrete variable stiffness actuator designs (paper Section 2).

- :mod:`.base`: the generic design (kinematics lambda, energy H_s, motor inertia M).
- :mod:`.coordinates`: the change of coordinates S: q -> (r̄, k) (eq. 4-8) for any
  design, its Jacobian and inverse, Assumption 1, the pseudo mass matrix M~ (eq. 9).
- :mod:`.antagonistic`: the design library (quadratic and cubic force laws).
- :mod:`.qbmove`: the qbmove, a real VSA (antagonistic exponential springs, rotary).
- :mod:`.physical`: the physical plant (output mass, motors, servo) equations.
- :mod:`.registry`: designs by name and the summaries a CLI prints.
- :mod:`.plant_equations`: the plant's equations once, standard library only (the
  ``PhysicalActuator`` FMUs pack it).

Maths only: the closed loop of the physical plant is :mod:`vsa_embody.simulate.physical`,
the design workflow (optimum -> physical plant FMU -> motor work) :mod:`vsa_embody.app.workflow`.
"""

from .antagonistic import (
    DEFAULT_POINT,
    AntagonisticCubic,
    AntagonisticPowerLaw,
    AntagonisticQuadratic,
    PowerLawCoordinates,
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
from .physical import PhysicalPlant, Servo
from .qbmove import ExponentialCoordinates, QbMove
from .registry import (
    DESIGNS,
    describe_design,
    design_parameters,
    force_nonlinearity,
    format_design,
    get_design,
    metric_from_design,
)

__all__ = [
    "DEFAULT_POINT", "DESIGNS", "AntagonisticCubic", "AntagonisticPowerLaw",
    "AntagonisticQuadratic", "Assumption1Report", "Design", "NumericCoordinates",
    "ExponentialCoordinates", "PhysicalPlant", "PowerLawCoordinates", "QbMove",
    "QuadraticCoordinates", "Servo",


    "assumption1_measure", "coordinates_for", "describe_design", "design_parameters",
    "force_nonlinearity", "format_design",
    "get_design", "metric_at", "metric_entries", "metric_from_design",
    "pseudo_mass_matrix",

]
