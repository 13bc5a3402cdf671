"""Every default of the project, once.

The library's signatures, the CLI's help and defaults, and the FMUs' start values (through
the contract, ``fmu_src/contract/*.toml``, whose ``start = "=name"`` entries name keys of
:func:`fmu_starts`) all read their numbers from here.  The defaults are the paper's Duffing
case (Section 6, Table 1) and, for the physical plant, the antagonistic quadratic design whose
pseudo mass matrix M~ is the paper's W = diag(1, 4).
"""

from __future__ import annotations

#: The command's name, in its usage lines and one-line errors.
PROG = "vsa-embody"

#: The paper's Duffing oscillator x1'' + beta x1 + alpha x1^3 = gamma (eq. 15, Table 1).
ALPHA, BETA, GAMMA = 1.0, -2.0, 3.0
#: Harmonic oscillator frequency [rad/s] (Section 6.1).
OMEGA = 1.0
#: Output inertia m [kg], initial output position x1° [m] and velocity x2° [m/s].
MASS, X1_0, X2_0 = 1.0, -2.0, 0.0
#: Control metric W = (W11, W12, W22) (Table 1: diag(1, 4)).
METRIC = (1.0, 0.0, 4.0)
#: Cost horizon T [s] and the cost reading (see docs/math.md).
HORIZON = 100.0
COST = "reported"
#: Stabilisation gain lambda [1/s] (0: the paper's law).
STABILISATION = 0.0
#: Initial equilibrium x3° the FMUs start from [m], near the optimum of the reported cost.
FMU_EQUILIBRIUM_START = -0.1
#: Communication step of co-simulations and largest internal RK4 sub-step of the plants [s].
STEP = 1e-3
MAX_STEP = 1e-3
#: Physical plant: spring law exponent p, constant a [N/m^p], motor inertias [kg].
SPRING_EXPONENT = 2.0
SPRING_CONSTANT = 0.125
MOTOR_INERTIA = 0.5
#: Servo of the physical plant: bandwidth omega [rad/s] and damping ratio zeta.
SERVO_BANDWIDTH = 300.0
SERVO_DAMPING = 1.0
#: Number of coefficients c0 ... c7 of phi the controller FMU takes.
N_COEFFICIENTS = 8

#: Limits of accepted input: larger values are rejected up front, since
#: they make the integrators crawl or overflow instead of answering.
#: Longest horizon T [s], largest stabilisation gain lambda [1/s], largest
#: condition number of W, most communication steps of one co-simulation.
MAX_HORIZON = 1e5
MAX_STABILISATION = 1e4
MAX_METRIC_CONDITION = 1e8
MAX_COSIM_STEPS = 100_000_000
#: Fewest communication steps per horizon (a step >= T would measure nothing).
MIN_COSIM_STEPS = 10
#: The reference integrator's caps per simulation: right-hand-side evaluations and
#: wall seconds.  Reaching one is an error naming it, not a silent crawl.
REFERENCE_MAX_RHS = 20_000_000
REFERENCE_MAX_SECONDS = 600.0
#: Largest scenario file read [bytes] and the largest output-point / grid counts.
MAX_SCENARIO_BYTES = 1 << 20
MAX_N_OUT = 10_000_000
MAX_GRID_POINTS = 1_000_000
#: Progress of one long `simulate` on stderr: a line at each tenth of the horizon once
#: this many wall seconds passed since the previous line, and one every
#: PROGRESS_STALL_SECONDS while the simulated time stands still.
PROGRESS_SECONDS = 2.0
PROGRESS_STALL_SECONDS = 30.0


def fmu_starts() -> dict[str, float | bool]:
    """The values the contract's ``start = "=name"`` entries name.

    The stiffness is computed on the manifold, x4° = m phi(x1°) / (x3° - x1°), from the
    defaults above, never written as a literal.
    """
    from .model import equations as eq
    from .model.problem import COST_PRESETS

    c = list(eq.duffing_coefficients(ALPHA, BETA, GAMMA))
    c += [0.0] * (N_COEFFICIENTS - len(c))
    x4_0 = eq.manifold_stiffness(MASS, c, X1_0, FMU_EQUILIBRIUM_START)
    starts: dict[str, float | bool] = {
        "mass": MASS, "x1_0": X1_0, "x2_0": X2_0, "x3_0": FMU_EQUILIBRIUM_START, "x4_0": x4_0,
        "W11": METRIC[0], "W12": METRIC[1], "W22": METRIC[2], "max_step": MAX_STEP,
        "spring_exponent": SPRING_EXPONENT, "spring_constant": SPRING_CONSTANT,
        "motor_inertia": MOTOR_INERTIA, "bandwidth": SERVO_BANDWIDTH, "damping": SERVO_DAMPING,
        "stop_time": HORIZON, "step": STEP,
    }
    starts.update({f"c{i}": float(v) for i, v in enumerate(c)})
    w_eq, w_k, w_u = COST_PRESETS[COST]
    starts.update(w_eq=w_eq, w_k=w_k, w_u=w_u, **{"lambda": STABILISATION})
    return starts
