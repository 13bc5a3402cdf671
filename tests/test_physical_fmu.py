"""The PhysicalActuator FMUs (pythonfmu and native): contract, equations, co-simulation against
the scipy reference and the ideal plant, state, errors, and the design workflow.

The co-simulation tests drive each kind of PhysicalActuator with the unchanged pythonfmu
EmbodimentController through ``vsa_embody.cosim`` and compare with
``designs.simulate_physical`` (same design, servo, x3° and W = the design's M~).  What is
measured: max |r_FMU(t) - r_ref(t)| over the horizon, and the relative differences of the
motor work (E_abs, E_sum) and of J.  The co-simulation holds u over each communication step
while the reference lets it vary continuously, so those differences are the co-simulation
error; the tests check that it is first order in the step (halving the step halves it).
"""

from __future__ import annotations

import math
import re
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmu_state import assert_state_round_trip

from vsa_embody import InfeasibleError, Motion, Problem, ProblemError
from vsa_embody.app.workflow import (
    cosimulate_physical,
    format_workflow_table,
    physical_fmu_parameters,
    physical_workflow,
)
from vsa_embody.contract import fmu_starts
from vsa_embody.cosim.instance import FmuInstance
from vsa_embody.cosim.master import cosimulate
from vsa_embody.designs import AntagonisticCubic, AntagonisticQuadratic
from vsa_embody.designs import plant_equations as pe
from vsa_embody.simulate.physical import problem_for_design, simulate_physical

#: The FMUs' start stiffness: the manifold stiffness of the default case.
X4_START = fmu_starts()["x4_0"]

ROOT = Path(__file__).resolve().parents[1]
X3 = -0.1167  # near the paper's optimum
T = 10.0
QUADRATIC = AntagonisticQuadratic()
KINDS = ["python", "native"]
STATE_OUTPUTS = ("position", "velocity", "equilibrium", "stiffness", "force", "motor1_position",
                 "motor2_position", "motor1_velocity", "motor2_velocity", "motor1_torque",
                 "motor2_torque", "motor_power", "motor_work", "motor_work_per_motor",
                 "equilibrium_demand", "stiffness_demand")


@pytest.fixture(scope="session")
def physical_fmus(models) -> dict[str, Path]:
    """{kind: PhysicalActuator.fmu} of the session's build."""
    return {kind: models / kind / "PhysicalActuator.fmu" for kind in KINDS}


@pytest.fixture(params=KINDS)
def kind(request, physical_fmus) -> str:
    if request.param not in physical_fmus:
        pytest.skip("no C compiler (cc): native PhysicalActuator not built")
    return request.param


@pytest.fixture
def plant(kind, physical_fmus):
    inst = FmuInstance(physical_fmus[kind], f"physical-{kind}")
    yield inst
    inst.close()


@pytest.fixture(scope="module")
def duffing() -> Problem:
    """The paper's Duffing case over T with the quadratic design's M~ = diag(1, 4)."""
    return problem_for_design(Problem(Motion.duffing(), horizon=T), QUADRATIC)


@pytest.fixture(scope="module")
def reference(duffing):
    """simulate_physical of the default FMU plant (quadratic design, servo 100 rad/s)."""
    return simulate_physical(duffing, QUADRATIC, X3, bandwidth=100.0, n_out=2001)


def start(inst: FmuInstance, values: dict | None = None, stop: float = T) -> None:
    inst.start(stop)
    inst.set_values(values or {})
    inst.fmu.exitInitializationMode()


def reals(inst: FmuInstance, *names: str) -> list[float]:
    return list(inst.fmu.getReal([inst.variables[n].valueReference for n in names]))


def max_deviation(res, ref) -> float:
    """max |r_FMU - r_ref| on the reference's time grid."""
    r = res.result
    return float(np.max(np.abs(np.interp(ref.t, r["time"], r["position"])
                               - ref.outputs["position"])))


# --- the contract ------------------------------------------------------------------------

def test_packed_plant_equations_are_the_package_module(physical_fmu):
    with zipfile.ZipFile(physical_fmu) as z:
        packed = z.read("resources/plant_equations.py").decode()
    assert packed == (ROOT / "vsa_embody" / "designs" / "plant_equations.py").read_text()


# --- the equations inside ------------------------------------------------------------------

def test_steps_are_the_plant_equations(plant, kind):
    """Initial state from the start values and the inputs held in initialisation mode, then
    steps of several sizes: every output is plant_equations' (bit for bit in Python)."""
    design = AntagonisticCubic(0.02, (0.3, 0.8))
    values = {**physical_fmu_parameters(design, bandwidth=60.0, damping=0.7), "mass": 1.4,
              "position_start": 0.3, "velocity_start": -0.2, "equilibrium_start": 0.5,
              "stiffness_start": 2.5, "max_step": 2e-3}
    params = pe.power_law_parameters(1.4, 0.02, 3.0, (0.3, 0.8), 60.0, 0.7, True)
    plant.start(T)
    plant.set_values(values)
    plant.set_values({"equilibrium_rate": 0.4, "stiffness_rate": -0.3})
    plant.fmu.exitInitializationMode()
    y = pe.power_law_initial_state(params, 0.3, -0.2, 0.5, 2.5, 0.4, -0.3)
    work, t = (0.0, 0.0), 0.0
    rel = 0.0 if kind == "python" else 1e-12
    for h, u in [(1e-3, (0.4, -0.3)), (0.0105, (-1.0, 0.8)), (0.05, (0.2, 0.1))]:
        plant.set_values({"equilibrium_rate": u[0], "stiffness_rate": u[1]})
        expected = (*y[:2], *pe.power_law_outputs(params, y, *u)[:3], *y[2:6],
                    *pe.power_law_outputs(params, y, *u)[3:], *work, y[6], y[7])
        assert reals(plant, *STATE_OUTPUTS) == pytest.approx(expected, rel=rel, abs=rel)
        plant.fmu.doStep(t, h)
        y, work, elapsed, status = pe.power_law_step(params, y, work, *u, h, 2e-3)
        assert status == pe.OK and elapsed == h
        t += h
    assert reals(plant, "motor_work")[0] > 0.0


# --- co-simulation with the embodiment controller ------------------------------------------

def test_cosimulation_reproduces_the_scipy_reference(kind, physical_fmus, models, duffing,
                                                     reference, capsys):
    ref = reference
    devs = {}
    for step in (2e-3, 1e-3):
        res = cosimulate_physical(duffing, QUADRATIC, X3, plant=physical_fmus[kind],
                                  models_dir=models, step=step, bandwidth=100.0)
        devs[step] = max_deviation(res, ref)
        e_abs = res.plant_final["motor_work"] / ref.motor_work - 1.0
        e_sum = res.plant_final["motor_work_per_motor"] / ref.motor_work_per_motor - 1.0
        dJ = res.J / ref.J - 1.0
        with capsys.disabled():
            print(f"\n[physical {kind}] step {step:g} s, T = {T:g} s, servo 100 rad/s: "
                  f"max|r - r_ref| = {devs[step]:.3e}, E_abs {res.plant_final['motor_work']:.4f}"
                  f" J vs {ref.motor_work:.4f} J ({e_abs:+.2e}), E_sum {e_sum:+.2e}, "
                  f"J {res.J:.6f} vs {ref.J:.6f} ({dJ:+.2e})")
        assert abs(e_abs) < 2e-3 and abs(e_sum) < 2e-3 and abs(dJ) < 2e-3
    assert devs[1e-3] < 5e-3
    assert devs[1e-3] < 0.6 * devs[2e-3]  # first order in the step: the hold's error


def test_cubic_design_reproduces_its_reference(physical_fmus, models):
    """p = 3: the FMU's closed-form S against the reference with the same S (and the numeric
    S the design library uses by default, which agrees to ~1e-10).  The native FMU: the
    pythonfmu one steps plant_equations bit for bit on a cubic design, and the native one
    to 1e-12 (test_steps_are_the_plant_equations), so this holds for both."""
    kind = "native"
    d = AntagonisticCubic()
    prob = problem_for_design(Problem(Motion.duffing(), horizon=T), d)
    ref = simulate_physical(prob, d, X3, coordinates=d.closed_form_coordinates(), n_out=2001,
                            bandwidth=100.0)
    res = cosimulate_physical(prob, d, X3, plant=physical_fmus[kind], models_dir=models,
                              bandwidth=100.0)
    assert max_deviation(res, ref) < 3e-2
    assert res.plant_final["motor_work"] == pytest.approx(ref.motor_work, rel=2e-3)
    assert res.J == pytest.approx(ref.J, rel=2e-3)
    force = res.result["force"]
    lin = res.result["stiffness"] * (res.result["equilibrium"] - res.result["position"])
    assert np.max(np.abs(force - lin)) > 1e-3  # the cubic's force is not linear in r


def test_stiffer_servo_approaches_the_ideal_plant(physical_fmus, models, duffing, capsys):
    """The native FMU: the pythonfmu one steps plant_equations bit for bit and the native
    one to 1e-12 (test_steps_are_the_plant_equations; the servo gains are parameters of those
    equations), and the pythonfmu one's co-simulation is checked against the reference in
    test_cosimulation_reproduces_the_scipy_reference."""
    kind = "native"
    ideal = cosimulate(duffing, X3, step=1e-3, models_dir=models)  # VsaActuator
    devs = []
    for w in (30.0, 100.0, 300.0):
        res = cosimulate_physical(duffing, QUADRATIC, X3, bandwidth=w,
                                  plant=physical_fmus[kind], models_dir=models)
        devs.append(float(np.max(np.abs(res.result["position"] - ideal.result["position"]))))
    with capsys.disabled():
        print(f"\n[physical {kind}] max|r - r_ideal| at servo 30, 100, 300 rad/s: "
              + ", ".join(f"{d:.3e}" for d in devs))
    assert all(b < 0.5 * a for a, b in zip(devs, devs[1:])), devs


def test_workflow_reports_motor_work_of_three_embodiments(physical_fmus, models, built_default,
                                                          capsys):
    kind = "native" if "native" in physical_fmus else "python"  # the faster one
    res = physical_workflow("antagonistic-quadratic",
                            {"motor_inertia": 0.5, "spring_constant": 0.125},
                            Problem(Motion.duffing(), horizon=T), plant=physical_fmus[kind],
                            models_dir=models)
    assert res.metric == pytest.approx((1.0, 0.0, 4.0), abs=1e-12)
    by = {r["case"]: r for r in res.rows}
    assert list(by) == ["optimal", "first guess", "fixed stiffness"]
    assert by["optimal"]["J_ideal"] <= by["first guess"]["J_ideal"]
    assert by["fixed stiffness"]["x3_0"] != by["optimal"]["x3_0"]
    for r in res.rows:
        assert r["J_fmu"] == pytest.approx(r["J_ideal"], rel=0.02)  # servo + hold departures
        assert r["motor_work_per_motor"] >= r["motor_work"] > 0.0
    # the workflow's claim, measured: the optimum needs less motor work than the first guess
    assert by["optimal"]["motor_work"] < by["first guess"]["motor_work"]
    text = format_workflow_table(res)
    assert "E_abs" in text and "optimal vs first guess" in text
    with capsys.disabled():
        print(f"\n[workflow] {kind} PhysicalActuator, Duffing, T = {T:g} s\n{text}")


# --- FMU state -----------------------------------------------------------------------------

def test_state_round_trip_and_reset(plant):
    start(plant, {"stiffness_start": 3.0})
    plant.set_values({"equilibrium_rate": 0.3, "stiffness_rate": -0.2})
    # bit for bit, motor work included
    assert_state_round_trip(plant.fmu, lambda: reals(plant, *STATE_OUTPUTS), 5, 10)
    start(plant)  # resets: start values and motor work are back
    assert reals(plant, "stiffness", "motor_work") == [X4_START, 0.0]


# --- errors ----------------------------------------------------------------------------------

def _fails(plant: FmuInstance, call) -> str:
    mark = len(plant.messages)
    with pytest.raises(FMICallException):
        call()
    errors = plant.errors_since(mark)
    assert errors, "the failure was not logged"
    return errors[-1]


@pytest.mark.parametrize("values, words", [
    ({"spring_exponent": 1.0}, ["spring_exponent = 1", "must be > 1"]),
    ({"bandwidth": 0.0}, ["bandwidth = 0", "must be > 0"]),
    ({"motor2_inertia": -0.5}, ["motor2_inertia = -0.5", "must be > 0"]),
    ({"spring_constant": 0.0}, ["spring_constant = 0", "must be > 0"]),
    ({"stiffness_start": -1.0}, ["stiffness_start = -1", "> 0"]),
])
def test_bad_parameters_are_clear_errors(kind, physical_fmus, models, duffing, values, words):
    with pytest.raises(ProblemError) as info:
        cosimulate_physical(duffing.with_(horizon=0.1), QUADRATIC, X3,
                            plant=physical_fmus[kind], models_dir=models,
                            plant_parameters=values)
    message = str(info.value)
    assert "plant FMU" in message and all(w in message for w in words), message


def test_stiffness_demand_reaching_zero_is_a_clear_error(kind, physical_fmus, models):
    """The problem of test_cosim's stiffness-crossing case: the manifold stiffness must
    cross zero near t = 1 s; on the physical plant the demand k_d gets there first."""
    problem = Problem(Motion.polynomial([1.0, 0.0, -4.0]), x1_0=0.0, x2_0=0.0, horizon=5.0,
                      metric=(1.0, 0.0, 1.0))
    with pytest.raises(InfeasibleError) as info:
        cosimulate_physical(problem, QUADRATIC, 2.0, plant=physical_fmus[kind],
                            models_dir=models)
    err, message = info.value, str(info.value)
    assert "plant FMU" in message and "stiffness demand k_d =" in message
    assert "reaches <= 0" in message and "stiffness_rate = -" in message
    assert 0.9 < err.time < 1.05 and f"{err.time:.6g}" in message
    t_logged = float(re.search(r"at t = ([0-9.e+-]+)", message).group(1))
    assert err.time - 1e-3 - 1e-9 <= t_logged <= err.time


def test_motors_crossing_is_a_clear_error(plant):
    """Motors driven together fast (stiffness_rate -10 at the start: q1' = +20, q2' = -20 m/s
    over a gap of 0.04 m) keep going when the demand stops: q2 <= q1 is an error."""
    plant.start(1.0)
    plant.set_values({"stiffness_start": 0.01, "stiffness_rate": -10.0})
    plant.fmu.exitInitializationMode()
    assert reals(plant, "motor1_velocity", "motor2_velocity") == pytest.approx([20.0, -20.0])
    plant.set_values({"stiffness_rate": 0.0})
    message = _fails(plant, lambda: plant.fmu.doStep(0.0, 0.01))
    assert "motor positions q1 =" in message and "reach q2 <= q1" in message
    t = float(re.search(r"at t = ([0-9.e+-]+)", message).group(1))
    q1, q2 = reals(plant, "motor1_position", "motor2_position")
    assert q2 > q1 and 0.0 <= t < 0.01  # the last valid state is kept
    assert math.isfinite(reals(plant, "stiffness")[0])


def test_non_finite_input_is_an_error(plant):
    start(plant)
    plant.fmu.doStep(0.0, 0.01)
    mark = len(plant.messages)
    try:
        plant.set_values({"equilibrium_rate": float("nan")})
        plant.fmu.doStep(0.01, 0.01)
    except FMICallException:
        pass
    else:
        pytest.fail("a non-finite input did not fail")
    assert any("equilibrium_rate = nan" in m and "t = 0.01" in m
               for m in plant.errors_since(mark)), plant.messages[mark:]


def test_physical_fmu_parameters_need_a_power_law_design():
    from vsa_embody.designs import Design

    class Other(Design):
        inertia = (1.0, 1.0)
        kinematics = jacobian_q = jacobian_r = energy = lambda *a: 0.0
        energy_gradient = energy_hessian = parameters = lambda *a: {}

    with pytest.raises(ProblemError, match="antagonistic power-law"):
        physical_fmu_parameters(Other())
    with pytest.raises(ProblemError, match="servo bandwidth"):
        physical_fmu_parameters(QUADRATIC, bandwidth=-1.0)
