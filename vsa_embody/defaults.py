"""The paper's constants and a named view of the settings registry.

The defaults themselves live once, in :mod:`vsa_embody.settings`; the names here
(``HORIZON``, ``STEP``, ``MAX_HORIZON``, ...) read them from it for the modules that
use a constant.  The physical plant's design constants are the antagonistic quadratic
design whose pseudo mass matrix M~ is the paper's W = diag(1, 4).  The FMUs' start
values (through the contract, ``fmu_src/contract/*.toml``, whose ``start = "=name"``
entries name keys of :func:`vsa_embody.contract.fmu_starts`) are computed from these.
"""

from __future__ import annotations

from .settings import default

#: The command's name, in its usage lines and one-line errors.
PROG = "vsa-embody"

_ = default
#: The paper's Duffing oscillator x1'' + beta x1 + alpha x1^3 = gamma (eq. 15, Table 1).
ALPHA, BETA, GAMMA = _("alpha"), _("beta"), _("gamma")
#: Harmonic oscillator frequency [rad/s] (Section 6.1).
OMEGA = _("omega")
#: Van der Pol and Rayleigh oscillators' mu [1/s] (limit cycles, beyond the paper).
MU = _("mu")
#: Output inertia m [kg], initial output position x1° [m] and velocity x2° [m/s].
MASS, X1_0, X2_0 = _("mass"), _("x1_0"), _("x2_0")
#: Control metric W = (W11, W12, W22) (Table 1: diag(1, 4)).
METRIC = tuple(_("metric"))
#: Cost horizon T [s] and the cost reading (see docs/math.md).
HORIZON = _("horizon")
COST = _("cost")
#: Stabilisation gain lambda [1/s] (0: the paper's law).
STABILISATION = _("stabilisation")
#: Communication step of co-simulations and largest internal RK4 sub-step of the plants [s].
STEP = _("step")
MAX_STEP = _("max_step")
#: Servo of the physical plant: bandwidth omega [rad/s] and damping ratio zeta.
SERVO_BANDWIDTH = _("bandwidth")
SERVO_DAMPING = _("damping")

#: Initial equilibrium x3° the FMUs start from [m], near the optimum of the reported cost.
FMU_EQUILIBRIUM_START = -0.1
#: Physical plant: spring law exponent p, constant a [N/m^p], motor inertias [kg].
SPRING_EXPONENT = 2.0
SPRING_CONSTANT = 0.125
MOTOR_INERTIA = 0.5
#: Number of coefficients c0 ... c7 of phi the controller FMU takes.
N_COEFFICIENTS = 8
#: The velocity terms c{i}_{j} of phi (coefficient of x1^i x2^j) the law's FMUs take:
#: powers x1^0 ... x1^3 times x2^1 ... x2^3, so phi's table there is 8 x 4.
N_VELOCITY_ROWS = 4
N_VELOCITY_POWERS = 3

#: Limits of accepted input (see the registry's ``limits.*``).
MAX_HORIZON = _("limits.max_horizon")
MAX_STABILISATION = _("limits.max_stabilisation")
MAX_METRIC_CONDITION = _("limits.max_metric_condition")
MAX_COSIM_STEPS = _("limits.max_cosim_steps")
MIN_COSIM_STEPS = _("limits.min_cosim_steps")
MAX_SUBSTEPS = _("limits.max_substeps")
REFERENCE_MAX_RHS = _("limits.reference_max_rhs")
REFERENCE_MAX_SECONDS = _("limits.reference_max_seconds")
MAX_SCENARIO_BYTES = _("limits.max_scenario_bytes")
MAX_N_OUT = _("limits.max_n_out")
MAX_GRID_POINTS = _("limits.max_grid_points")
PROGRESS_SECONDS = _("limits.progress_seconds")
PROGRESS_STALL_SECONDS = _("limits.progress_stall_seconds")
del _

