"""Concrete variable stiffness actuator designs (paper Section 2).

- :mod:`.base`: the generic design (kinematics lambda, energy H_s, motor inertia M).
- :mod:`.coordinates`: the change of coordinates S: q -> (r̄, k) (eq. 4-8) for any
  design, its Jacobian and inverse, Assumption 1, the pseudo mass matrix M~ (eq. 9).
- :mod:`.antagonistic`: the design library (quadratic and cubic force laws).
- :mod:`.physical`: the physical plant (output mass, motors, servo) equations.
- :mod:`.simulation`: scipy closed loop of the plant under the embodiment controller,
  servo-gain sweeps and the motor-work comparison.
- :mod:`.registry`: designs by name and the summaries a CLI prints.
- :mod:`.plant_equations`: the plant's equations once, standard library only (the
  ``PhysicalActuator`` FMUs pack it).
- :mod:`.workflow`: design -> W -> optimal embodiment -> physical plant FMU -> motor work.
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
from .registry import (
    DESIGNS,
    describe_design,
    design_parameters,
    force_nonlinearity,
    format_design,
    get_design,
    metric_from_design,
)
from .simulation import (
    PhysicalResult,
    format_gain_table,
    format_work_table,
    gain_sweep,
    motor_work_comparison,
    operating_box,
    problem_for_design,
    simulate_physical,
)
from .workflow import (
    WorkflowResult,
    cosimulate_physical,
    format_workflow_table,
    physical_fmu_parameters,
    physical_workflow,
)

__all__ = [
    "DEFAULT_POINT", "DESIGNS", "AntagonisticCubic", "AntagonisticPowerLaw",
    "AntagonisticQuadratic", "Assumption1Report", "Design", "NumericCoordinates",
    "PhysicalPlant", "PhysicalResult", "PowerLawCoordinates", "QuadraticCoordinates", "Servo",
    "WorkflowResult", "cosimulate_physical", "format_workflow_table", "physical_fmu_parameters",
    "physical_workflow",
    "assumption1_measure", "coordinates_for", "describe_design", "design_parameters",
    "force_nonlinearity", "format_design", "format_gain_table", "format_work_table",
    "gain_sweep", "get_design", "metric_at", "metric_entries", "metric_from_design",
    "motor_work_comparison", "operating_box", "problem_for_design", "pseudo_mass_matrix",
    "simulate_physical",
]
