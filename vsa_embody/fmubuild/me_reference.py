"""The Model Exchange references: the exact solution of each native FMU's DefaultExperiment.

A Model Exchange importer integrates the FMU's derivatives with its own solver, so what it
should approach is the solution of the model's differential equations, not the result of
the FMU's co-simulation scheme.  :func:`me_result` is that solution, every output every
:data:`vsa_embody.fmubuild.golden.OUTPUT_INTERVAL` seconds, with the inputs of
:func:`me_input_table` (the plants': held at their starts):

- VsaActuator and PhysicalActuator: their Python equations (eq. 10,
  :func:`vsa_embody.designs.plant_equations.power_law_rhs` with the motor-work integrands)
  integrated by scipy's DOP853 at rtol :data:`RTOL`, atol :data:`ATOL`;
- EmbodiedActuator: its golden result, which already is the scipy reference of the closed
  loop at rtol 1e-12 (:func:`vsa_embody.fmubuild.golden.golden_result`);
- EmbodimentController: its inputs are the plant state along the closed loop of its own
  law from its input starts (:func:`me_input_table`), linear between rows as the
  cross-check rules interpolate an input file; its outputs are exact functions of them,
  and the cost integrals are integrated by Gauss-Legendre quadrature on each interval,
  where the integrand is smooth (exact to rounding: 8 and 16 nodes agree to 1e-14
  relative).  Its J is that of the interpolated plant state (135.98), not the closed
  loop's (141.30): the interpolation between rows 0.1 s apart is what makes the difference.

**Inside the FMU** (FMI-LS-REF) the packed ``<Model>_ref.csv`` serves both interfaces where
it is the exact solution to within the co-simulation tolerance: EmbodiedActuator's is the
scipy reference itself, and the two plants' RK4 results with their inputs at 0 agree with the
solution above to 1e-10 (tested).  EmbodimentController's co-simulation reference is its run
advancing its own prediction of the plant, which Model Exchange does not do, so it also
packs ``<Model>_me_ref.csv`` and its inputs ``<Model>_me_in.csv``
(:data:`OWN_PACKED_REFERENCE`).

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
from .golden import (
    OUTPUT_INTERVAL,
    golden_text,
    held_inputs,
    parse_csv,
    physical_row,
    physical_start,
)

#: The scipy integration of the exact solutions (DOP853).
RTOL = 1e-12
ATOL = 1e-14
#: Relative tolerance of an importer's variable-step solver (the ``_ref.opt`` RelTol) by
#: the contract's ``[build] golden`` scheme, and the relative agreement |a - b| / (1 + |b|)
#: with :func:`me_result` that fmpy's CVode (BDF, atol = RelTol x nominal) reaches at it over
#: the whole DefaultExperiment, with a margin of 7.9 or more over what it reached
#: (docs/fmus.md, "The Model Exchange reference").  The closed loop EmbodiedActuator
#: is neutrally stable (lambda = 0): a solver's phase error is never pulled back, so over
#: 100 s it needs a tighter solver and a looser agreement than the open-loop plants.
SOLVER_TOLERANCES = {"embodied": 1e-10}
DEFAULT_SOLVER_TOLERANCE = 1e-8
AGREEMENTS = {"embodied": 1e-2}
DEFAULT_AGREEMENT = 1e-4
#: Schemes whose packed co-simulation reference is not the Model Exchange solution.
OWN_PACKED_REFERENCE = {"controller"}
#: Schemes whose Model Exchange inputs are the closed loop's plant state, not held starts.
CLOSED_LOOP_INPUTS = {"controller"}
#: Nodes of the Gauss-Legendre rule of the controller's cost integrals on each interval.
GAUSS_POINTS = 8


def has_model_exchange(model: str) -> bool:
    return contract(model).model_exchange is not None


def solver_tolerance(model: str) -> float:
    return SOLVER_TOLERANCES.get(contract(model).build.golden, DEFAULT_SOLVER_TOLERANCE)


def agreement(model: str) -> float:
    return AGREEMENTS.get(contract(model).build.golden, DEFAULT_AGREEMENT)


def me_reference_name(model: str) -> str:
    return f"{model}_me_ref.csv"


def me_input_name(model: str) -> str:
    return f"{model}_me_in.csv"


def packs_own_reference(model: str) -> bool:
    """Whether ``model``'s FMU packs a Model Exchange reference besides ``_ref.csv``."""
    return has_model_exchange(model) and contract(model).build.golden in OWN_PACKED_REFERENCE


def _golden_rows(model: str) -> np.ndarray:
    """The rows of ``model``'s golden result (the stored file where it is current)."""
    return parse_csv(golden_text(model))[1]


#: The one-block loop whose stored reference holds the plant state of the controller's case.
LOOP_MODEL = "EmbodiedActuator"


def _same_case(c: ModelContract) -> bool:
    """Whether LOOP_MODEL's default experiment is the closed loop of ``c``'s law from its
    input starts: the same law, weights and start state, no null-space input."""
    s, loop = c.starts(), contract(LOOP_MODEL)
    t = loop.starts()
    shared = (t.keys() & s.keys()) - {"stiffness_start", "equilibrium_start",
                                      "position_start", "velocity_start"}
    x0 = _golden_rows(LOOP_MODEL)[0, 1:5]
    return (loop.start_time == c.start_time and loop.stop_time == c.stop_time
            and all(s[k] == t[k] for k in shared) and s["lambda"] == t["stabilisation"]
            and not s["fixed_stiffness"]
            and not any(s[k] for k in s if k.startswith("v_"))
            and list(x0) == [s["position"], s["velocity"], s["equilibrium"], s["stiffness"]]
            and (s["equilibrium_start"], s["stiffness_start"]) == (x0[2], x0[3]))


@cache
def _closed_loop(model: str) -> tuple[bytes, tuple[int, ...]]:
    """[t, x1, x2, x3, x4] rows of the closed loop of ``model``'s law from its input starts,
    every OUTPUT_INTERVAL seconds: the plant state of LOOP_MODEL's stored reference where it
    is the same case (:func:`_same_case`; it is by default), else the scipy reference at
    rtol 1e-12 (as LOOP_MODEL's is made)."""
    from .. import defaults as D
    from ..model.problem import Motion, Problem
    from ..simulate.reference import simulate
    c = contract(model)
    if _same_case(c):
        rows = np.ascontiguousarray(_golden_rows(LOOP_MODEL)[:, :5])
        return rows.tobytes(), rows.shape
    s = c.starts()
    problem = Problem(Motion.polynomial([s[f"c{i}"] for i in range(D.N_COEFFICIENTS)]),
                      mass=s["mass"], x1_0=s["position"], x2_0=s["velocity"],
                      metric=(s["W11"], s["W12"], s["W22"]),
                      horizon=c.stop_time - c.start_time,
                      cost=(s["weight_equilibrium"], s["weight_stiffness"],
                            s["weight_control"]),
                      fixed_stiffness=bool(s["fixed_stiffness"]), stabilisation=s["lambda"])
    r = simulate(problem, s["equilibrium"], s["stiffness"], n_out=len(_times(c)), rtol=1e-12,
                 atol=1e-14)
    rows = np.ascontiguousarray(np.column_stack([r.t + c.start_time, *r.x]))
    return rows.tobytes(), rows.shape


def me_input_table(c: ModelContract) -> tuple[list[str], np.ndarray] | None:
    """(names, rows) of the inputs of the Model Exchange reference; None for a model without
    inputs.  The plants' inputs are held at their starts (rows at the start and the stop
    time); the controller's are the plant state along the closed loop of its own law from
    those starts (:data:`CLOSED_LOOP_INPUTS`), every OUTPUT_INTERVAL seconds, which an
    importer interpolates linearly between rows (the cross-check rules)."""
    held = held_inputs(c)
    if held is None or c.build.golden not in CLOSED_LOOP_INPUTS:
        return held
    data, shape = _closed_loop(c.name)
    return held[0], np.frombuffer(data).reshape(shape).copy()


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
    params, u1, u2, y0 = physical_start(c)

    def rhs(z):
        dy, tau = pe.power_law_rhs(params, z[:8], u1, u2)
        return (*dy, *pe.motor_work_rates(tau, (z[4], z[5])))

    t = _times(c)
    z = _solve(rhs, [*y0, 0.0, 0.0], t)
    return np.array([physical_row(params, ti, y[:8], (y[8], y[9]), u1, u2)
                     for ti, y in zip(t, z, strict=True)])


def _controller(c: ModelContract) -> np.ndarray:
    """The controller fed the inputs of :func:`me_input_table`, linear between rows: u and
    h at each row, the cost integrals by Gauss-Legendre quadrature of :data:`GAUSS_POINTS`
    nodes on each interval (the integrand, the law at a state linear in t, is smooth
    there: the quadrature is exact to rounding)."""
    from .. import defaults as D
    from ..model import equations as eq
    s = c.starts()
    coeffs = [s[f"c{i}"] for i in range(D.N_COEFFICIENTS)]
    w = (s["W11"], s["W12"], s["W22"])
    weights = np.array([s["weight_equilibrium"], s["weight_stiffness"], s["weight_control"]])
    law = (s["mass"], coeffs, *w, s["lambda"], bool(s["fixed_stiffness"]))

    def terms(x):
        u = eq.control_law(*law, *x)
        return eq.cost_terms(*w, s["equilibrium_start"], s["stiffness_start"], x[2], x[3], *u)

    table = me_input_table(c)
    assert table is not None
    x = table[1]
    nodes, node_weights = np.polynomial.legendre.leggauss(GAUSS_POINTS)
    integrals, rows = np.zeros(3), []
    for i in range(len(x)):
        u = eq.control_law(*law, *x[i, 1:])
        rows.append([x[i, 0], *u, eq.manifold_residual(s["mass"], coeffs, *x[i, 1:]),
                     weights @ integrals, *integrals])
        if i + 1 < len(x):
            h = x[i + 1, 0] - x[i, 0]
            for a, b in zip(nodes, node_weights, strict=True):
                f = (1 - a) / 2
                integrals = integrals + b * h / 2 * np.array(
                    terms(f * x[i, 1:] + (1 - f) * x[i + 1, 1:]))
    return np.array(rows)


def _embodied(c: ModelContract) -> np.ndarray:
    return _golden_rows(c.name)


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
    "controller": "the outputs with the inputs of the input file (the plant state along "
                  "the closed loop of the controller's law from its starts, the scipy "
                  "reference at rtol 1e-12) interpolated linearly between its rows, the "
                  f"cost integrals by {GAUSS_POINTS}-point Gauss-Legendre quadrature on "
                  "each interval (exact to rounding: the integrand is smooth there); the "
                  "cost therefore is that of the interpolated plant state, not the closed "
                  "loop's J",
}


def me_input_description(c: ModelContract) -> str:
    """What the ReadMe of a ``me`` folder says the input file holds."""
    if c.build.golden in CLOSED_LOOP_INPUTS:
        return ("the inputs: the plant state along the closed loop of the controller's law "
                "from its starts, every 0.1 s; interpolate linearly between rows.")
    return "the inputs, held at their start values."


def me_readme_lines(c: ModelContract) -> str:
    """What the ReadMe of a ``me`` folder says about its reference and options."""
    return (f"The reference is the exact solution of the model, not an FMU run: "
            f"{HOW_MADE[c.build.golden]}, sampled every {OUTPUT_INTERVAL:g} s.  Integrate "
            "the FMU with a variable-step solver at relative tolerance RelTol (`_ref.opt`; "
            "StepSize 0 means a variable-step solver): fmpy's CVode (BDF, absolute "
            "tolerance RelTol x nominal) reproduces every variable to a relative difference "
            f"|a - b| / (1 + |b|) within {agreement(c.name):g} over the whole experiment.\n")


def interpolating_me_instance(fmu: str, signals: np.ndarray):
    """A Model Exchange instance of ``fmu`` (fmpy) that sets the input file's values,
    interpolated linearly as the cross-check rules ask, whenever the solver sets the time.

    fmpy's ``simulate_fmu`` applies an input file only at output points (its CVode
    right-hand side sets the time and the states, not the inputs), which holds each input
    over an output interval; pass this instance as its ``fmu_instance`` to replay a me
    folder as the rules mean it."""
    from fmpy import extract, read_model_description
    from fmpy.simulation import Input, instantiate_fmu

    md = read_model_description(fmu)
    instance = instantiate_fmu(extract(fmu), md, fmi_type="ModelExchange")
    stimulus, set_time = Input(instance, md, signals), instance.setTime

    def set_time_and_inputs(t: float) -> None:
        set_time(t)
        stimulus.apply(t)

    instance.setTime = set_time_and_inputs
    return instance
