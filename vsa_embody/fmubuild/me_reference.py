"""The Model Exchange references: the exact solution of each native FMU's DefaultExperiment.

A Model Exchange importer integrates the FMU's derivatives with its own solver, so what it
should approach is the solution of the model's differential equations, not the result of
the FMU's co-simulation scheme.  :func:`me_result` is that solution, every output every
:data:`vsa_embody.fmubuild.golden.OUTPUT_INTERVAL` seconds, with the inputs held at their
start values (:func:`me_input_table`):

- VsaActuator and PhysicalActuator: their Python equations (eq. 10,
  :func:`vsa_embody.designs.plant_equations.power_law_rhs` with the motor-work integrands)
  integrated by scipy's DOP853 at rtol :data:`RTOL`, atol :data:`ATOL`;
- EmbodiedActuator: its golden result, which already is the scipy reference of the closed
  loop at rtol 1e-12 (:func:`vsa_embody.fmubuild.golden.golden_result`);
- EmbodimentController: with its inputs (the plant state) held, the law's u is constant and
  each cost integral grows by its integrand times t, which is the exact solution.  In Model
  Exchange the controller advances no prediction of its own (that is its co-simulation
  step), so leaving the inputs unset holds them at their starts too.

**Inside the FMU** (FMI-LS-REF) the packed ``<Model>_ref.csv`` serves both interfaces where
it is the exact solution to within the co-simulation tolerance: EmbodiedActuator's is the
scipy reference itself, and the two plants' RK4 results with their inputs at 0 agree with the
solution above to 1e-10 (tested).  EmbodimentController's co-simulation reference is its run
advancing its own prediction of the plant, which Model Exchange does not do, so it also
packs ``<Model>_me_ref.csv`` (:data:`OWN_PACKED_REFERENCE`).

**In the cross-check tree** each FMU with Model Exchange has its ``me`` folder:
``_ref.csv`` thinned from :func:`me_result`, ``_in.csv`` (:func:`me_input_table`),
``_ref.opt`` with StepSize 0 (a variable-step solver) and RelTol the solver tolerance
(:func:`solver_tolerance`), and a ReadMe; fmpy's CVode at that tolerance reaches the
relative agreement :func:`agreement` over the whole experiment
(``tests/test_me_reference.py`` replays the first seconds).
"""

from __future__ import annotations

from functools import cache

import numpy as np

from ..contract import ModelContract, contract
from .golden import OUTPUT_INTERVAL, golden_text

#: The scipy integration of the exact solutions (DOP853).
RTOL = 1e-12
ATOL = 1e-14
#: Relative tolerance of an importer's variable-step solver (the ``_ref.opt`` RelTol) by
#: the contract's ``[build] golden`` scheme, and the relative agreement |a - b| / (1 + |b|)
#: with :func:`me_result` that fmpy's CVode (BDF, atol = RelTol x nominal) reaches at it over
#: the whole DefaultExperiment, with a margin of at least 5 over what it reached
#: (docs/native-fmus.md, "The Model Exchange reference").  The closed loop EmbodiedActuator
#: is neutrally stable (lambda = 0): a solver's phase error is never pulled back, so over
#: 100 s it needs a tighter solver and a looser agreement than the open-loop plants.
SOLVER_TOLERANCES = {"embodied": 1e-10}
DEFAULT_SOLVER_TOLERANCE = 1e-8
AGREEMENTS = {"embodied": 1e-2}
DEFAULT_AGREEMENT = 1e-4
#: Schemes whose packed co-simulation reference is not the Model Exchange solution.
OWN_PACKED_REFERENCE = {"controller"}


def has_model_exchange(model: str) -> bool:
    return contract(model).model_exchange is not None


def solver_tolerance(model: str) -> float:
    return SOLVER_TOLERANCES.get(contract(model).build.golden, DEFAULT_SOLVER_TOLERANCE)


def agreement(model: str) -> float:
    return AGREEMENTS.get(contract(model).build.golden, DEFAULT_AGREEMENT)


def me_reference_name(model: str) -> str:
    return f"{model}_me_ref.csv"


def packs_own_reference(model: str) -> bool:
    """Whether ``model``'s FMU packs a Model Exchange reference besides ``_ref.csv``."""
    return has_model_exchange(model) and contract(model).build.golden in OWN_PACKED_REFERENCE


def me_input_table(c: ModelContract) -> tuple[list[str], np.ndarray] | None:
    """(names, rows) of the inputs of the Model Exchange reference: each held at its start
    (rows at the start and the stop time); None for a model without inputs."""
    inputs = [v for v in c.variables if v.causality == "input"]
    if not inputs:
        return None
    values = [float(v.start) for v in inputs]
    return (["time", *(v.name for v in inputs)],
            np.array([[c.start_time, *values], [c.stop_time, *values]]))


def _times(c: ModelContract) -> np.ndarray:
    n = int(round((c.stop_time - c.start_time) / OUTPUT_INTERVAL))
    return np.linspace(c.start_time, c.stop_time, n + 1)


def _solve(rhs, y0, t: np.ndarray) -> np.ndarray:
    """The solution of y' = rhs(y) at the times t (rows), DOP853 at RTOL/ATOL."""
    from scipy.integrate import solve_ivp
    sol = solve_ivp(lambda _t, y: rhs(y), (t[0], t[-1]), y0, method="DOP853", rtol=RTOL,
                    atol=ATOL, t_eval=t)
    if not sol.success:
        raise RuntimeError(f"the Model Exchange reference failed: {sol.message}")
    return sol.y.T


def _actuator(c: ModelContract) -> np.ndarray:
    from ..model import equations as eq
    s = c.starts()
    u1, u2 = s["equilibrium_rate"], s["stiffness_rate"]
    t = _times(c)
    x = _solve(lambda y: eq.actuator_rhs(s["mass"], *y, u1, u2),
               [s["position_start"], s["velocity_start"], s["equilibrium_start"],
                s["stiffness_start"]], t)
    return np.column_stack([t, x, eq.spring_force(x[:, 0], x[:, 2], x[:, 3])])


def _physical(c: ModelContract) -> np.ndarray:
    from ..designs import plant_equations as pe
    s = c.starts()
    params = pe.power_law_parameters(s["mass"], s["spring_constant"], s["spring_exponent"],
                                     (s["motor1_inertia"], s["motor2_inertia"]),
                                     s["bandwidth"], s["damping"],
                                     bool(s["spring_feedforward"]))
    u1, u2 = s["equilibrium_rate"], s["stiffness_rate"]
    y0 = pe.power_law_initial_state(params, s["position_start"], s["velocity_start"],
                                    s["equilibrium_start"], s["stiffness_start"], u1, u2)

    def rhs(z):
        dy, tau = pe.power_law_rhs(params, z[:8], u1, u2)
        return (*dy, *pe.motor_work_rates(tau, (z[4], z[5])))

    t = _times(c)
    z = _solve(rhs, [*y0, 0.0, 0.0], t)
    rows = []
    for ti, y in zip(t, z, strict=True):
        rb, k, force, tau1, tau2, power = pe.power_law_outputs(params, y[:8], u1, u2)
        rows.append([ti, y[0], y[1], rb, k, force, y[2], y[3], y[4], y[5], tau1, tau2, power,
                     y[8], y[9], y[6], y[7]])
    return np.array(rows)


def _controller(c: ModelContract) -> np.ndarray:
    from .. import defaults as D
    from ..model import equations as eq
    s = c.starts()
    coeffs = [s[f"c{i}"] for i in range(D.N_COEFFICIENTS)]
    w = (s["W11"], s["W12"], s["W22"])
    x = (s["position"], s["velocity"], s["equilibrium"], s["stiffness"])
    u = eq.control_law(s["mass"], coeffs, *w, s["lambda"], bool(s["fixed_stiffness"]), *x)
    terms = np.array(eq.cost_terms(*w, s["equilibrium_start"], s["stiffness_start"], x[2],
                                   x[3], *u))
    weights = np.array([s["weight_equilibrium"], s["weight_stiffness"], s["weight_control"]])
    t = _times(c) - c.start_time
    one = np.ones_like(t)
    return np.column_stack([t + c.start_time, u[0] * one, u[1] * one,
                            eq.manifold_residual(s["mass"], coeffs, *x) * one,
                            (weights @ terms) * t, np.outer(t, terms)])


def _embodied(c: ModelContract) -> np.ndarray:
    from .reference import parse_csv
    return parse_csv(golden_text(c.name))[1]


MAKERS = {"actuator": _actuator, "physical": _physical, "controller": _controller,
          "embodied": _embodied}


@cache
def _cached(model: str) -> tuple[tuple[str, ...], bytes, tuple[int, ...]]:
    c = contract(model)
    if c.model_exchange is None or c.build.golden not in MAKERS:
        raise ValueError(f"{model} has no Model Exchange reference (Model Exchange models: "
                         f"golden schemes {', '.join(MAKERS)})")
    rows = np.ascontiguousarray(MAKERS[c.build.golden](c), dtype=float)
    return ("time", *c.names("output")), rows.tobytes(), rows.shape


def me_result(model: str) -> tuple[list[str], np.ndarray]:
    """(column names, rows) of the exact solution of ``model``'s DefaultExperiment under
    Model Exchange: time and every output (computed once per process)."""
    names, data, shape = _cached(model)
    return list(names), np.frombuffer(data).reshape(shape).copy()


def me_options(c: ModelContract) -> str:
    """The cross-check ``_ref.opt`` of the Model Exchange reference: StepSize 0 (the
    rules' "variable step solver"), RelTol the solver tolerance, rows every 0.1 s."""
    return (f"StartTime, {c.start_time!r}\nStopTime, {c.stop_time!r}\nStepSize, 0.0\n"
            f"RelTol, {solver_tolerance(c.name)!r}\n"
            f"OutputIntervalLength, {OUTPUT_INTERVAL!r}\n")


HOW_MADE = {
    "actuator": "eq. 10 with the inputs at their starts, integrated by scipy's DOP853 at "
                f"rtol {RTOL:g}, atol {ATOL:g}",
    "physical": "the plant's equations with the motor-work integrands, the inputs at their "
                f"starts, integrated by scipy's DOP853 at rtol {RTOL:g}, atol {ATOL:g}",
    "embodied": "the closed loop (eq. 10 under the law of eq. 14, with the cost integrands) "
                "integrated by scipy's DOP853 at rtol 1e-12, atol 1e-14: the reference "
                "result packed in the FMU",
    "controller": "the cost integrals with the inputs (the plant state) held at their "
                  "starts, where the law's u is constant and each integral is its "
                  "integrand times t (exact)",
}


def me_readme_lines(c: ModelContract) -> str:
    """What the ReadMe of a ``me`` folder says about its reference and options."""
    return (f"The reference is the exact solution of the model, not an FMU run: "
            f"{HOW_MADE[c.build.golden]}, sampled every {OUTPUT_INTERVAL:g} s.  Integrate "
            "the FMU with a variable-step solver at relative tolerance RelTol (`_ref.opt`; "
            "StepSize 0 means a variable-step solver): fmpy's CVode (BDF, absolute "
            "tolerance RelTol x nominal) reproduces every variable to a relative difference "
            f"|a - b| / (1 + |b|) within {agreement(c.name):g} over the whole experiment.\n")
