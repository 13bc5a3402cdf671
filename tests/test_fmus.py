"""The pythonfmu FMUs on their own: feedthrough, accuracy, state, errors (the contract is
tests/test_contract.py)."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmu_state import assert_state_round_trip

from vsa_embody.contract import fmu_starts
from vsa_embody.cosim.instance import FmuInstance
from vsa_embody.model import equations as eq

#: The FMUs' start stiffness: the manifold stiffness of the default case.
X4_START = fmu_starts()["x4_0"]

ROOT = Path(__file__).resolve().parents[1]
DUFFING = eq.duffing_coefficients(1.0, -2.0, 3.0)


# --- helpers --------------------------------------------------------------------------

def start(inst: FmuInstance, values: dict | None = None, stop: float = 10.0) -> None:
    """Set up, set start values, leave initialisation."""
    inst.start(stop)
    inst.set_values(values or {})
    inst.fmu.exitInitializationMode()


def reals(inst: FmuInstance, *names: str) -> list[float]:
    return inst.fmu.getReal([inst.variables[n].valueReference for n in names])


def set_reals(inst: FmuInstance, **values: float) -> None:
    inst.fmu.setReal([inst.variables[n].valueReference for n in values], list(values.values()))


@pytest.fixture()
def plant(plant_fmu):
    inst = FmuInstance(plant_fmu, "plant")
    yield inst
    inst.close()


@pytest.fixture()
def controller(controller_fmu):
    inst = FmuInstance(controller_fmu, "controller")
    yield inst
    inst.close()


# --- the contract ---------------------------------------------------------------------

def test_controller_declares_its_direct_feedthrough(controller_fmu):
    md = read_model_description(str(controller_fmu))
    deps = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.outputs}
    state = sorted(["position", "velocity", "equilibrium", "stiffness"])
    assert deps["equilibrium_rate"] == deps["stiffness_rate"] == state
    assert deps["residual"] == state  # h = x4 (x3 - x1)/m - phi(x1, x2)
    assert deps["cost"] == []


def test_packed_equations_are_the_package_equations(models):
    for model in ("VsaActuator", "EmbodimentController"):
        with zipfile.ZipFile(models / "python" / f"{model}.fmu") as z:
            packed = z.read("resources/equations.py").decode()
        assert packed == (ROOT / "vsa_embody" / "model" / "equations.py").read_text()


# --- standalone use -------------------------------------------------------------------

def test_plant_matches_the_analytic_oscillation(plant_fmu):
    """Inputs held at zero: x1 = x3 + (x1° - x3) cos(sqrt(k/m) t), to RK4 accuracy."""
    errors = {}
    for max_step in (1e-2, 1e-3):
        res = simulate_fmu(str(plant_fmu), stop_time=10.0, step_size=1e-2,
                           output_interval=1e-2, start_values={"max_step": max_step})
        k, x3, x1_0 = X4_START, -0.1, -2.0
        exact = x3 + (x1_0 - x3) * [math.cos(math.sqrt(k) * t) for t in res["time"]][-1]
        errors[max_step] = abs(res["position"][-1] - exact)
        force = eq.spring_force(res["position"], res["equilibrium"], res["stiffness"])
        assert abs(res["force"] - force).max() < 1e-12
    assert errors[1e-3] < 1e-10
    assert errors[1e-3] < errors[1e-2] / 1000  # ten RK4 sub-steps: ~1e4 smaller


@pytest.mark.subprocess
def test_fmus_run_without_vsa_embody(models, tmp_path):
    """The FMUs carry their own equations: simulate them where vsa_embody cannot import."""
    script = textwrap.dedent(f"""
        import sys
        sys.modules["vsa_embody"] = None  # any import of vsa_embody now fails
        from fmpy import simulate_fmu
        r = simulate_fmu({str(models / "python" / "VsaActuator.fmu")!r}, stop_time=1.0)
        print(r["position"][-1], flush=True)
        c = simulate_fmu({str(models / "python" / "EmbodimentController.fmu")!r},
                         stop_time=1.0, start_values={{"velocity": 0.5}})
        print(c["equilibrium_rate"][-1], c["cost_control"][-1], flush=True)
        # pythonfmu's export library can abort while the interpreter finalises after its
        # FMUs ran (heap corruption in its C++ layer, rarely, after every result is out):
        # end without finalisation, so the exit status speaks of the runs alone
        import os
        os._exit(0)
    """)
    out = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.split()
    assert math.isfinite(float(lines[0])) and float(lines[0]) > -2.0
    # inputs never set after the start: the controller predicts the plant from them, one
    # RK4 step per 1e-3 s step with the hold-compensated law held (docs/math.md)
    x, hold = [-2.0, 0.5, -0.1, X4_START], 0.0
    for _ in range(1000):
        u = eq.held_control(1.0, DUFFING, 1.0, 0.0, 4.0, 0.0, False, hold, *x)
        x, hold = list(eq.actuator_step(1.0, *x, *u, 1e-3, 1e-3)[:4]), 1e-3
    u1 = eq.held_control(1.0, DUFFING, 1.0, 0.0, 4.0, 0.0, False, hold, *x)[0]
    assert float(lines[1]) == pytest.approx(u1, rel=1e-9)
    assert float(lines[2]) > 0.0


# --- the controller's law -------------------------------------------------------------

@pytest.mark.parametrize("fixed", [False, True])
def test_controller_outputs_are_the_equations(controller, fixed):
    c = (0.5, -1.5, 0.25, -0.75, 0.1, 0.0, 0.0, 0.02)
    params = {"mass": 1.7, **{f"c{i}": ci for i, ci in enumerate(c)}, "W11": 2.0,
              "W12": 0.3, "W22": 5.0, "lambda": 0.7, "fixed_stiffness": fixed,
              "equilibrium_start": 0.4, "stiffness_start": 2.5, "position": -0.3,
              "hold_compensation": False}
    start(controller, params)
    x = (-0.3, 0.8, 0.45, 2.2)
    set_reals(controller, position=x[0], velocity=x[1], equilibrium=x[2], stiffness=x[3])
    u = reals(controller, "equilibrium_rate", "stiffness_rate")
    if fixed:
        expected = eq.fixed_stiffness_control(1.7, c, 0.7, *x)
    else:
        expected = eq.nominal_control(1.7, c, 2.0, 0.3, 5.0, 0.7, *x)
    assert u == pytest.approx(list(expected), rel=1e-14, abs=1e-15)
    h = reals(controller, "residual")[0]
    assert h == pytest.approx(eq.manifold_residual(1.7, c, *x), rel=1e-14)
    for k in range(3):  # each step's cost along u held, the inputs set before every step
        set_reals(controller, position=x[0], velocity=x[1], equilibrium=x[2], stiffness=x[3])
        controller.fmu.doStep(0.25 * k, 0.25)
    step_cost = eq.held_cost_integrals(2.0, 0.3, 5.0, 0.4, 2.5, x[2], x[3], *expected, 0.25)
    got = reals(controller, "cost_equilibrium", "cost_stiffness", "cost_control", "cost")
    assert got[:3] == pytest.approx([3 * t for t in step_cost], rel=1e-14)
    assert got[3] == pytest.approx(got[0] + got[1], rel=1e-14)  # default weights (1, 1, 0)


@pytest.mark.parametrize("fixed", [False, True])
def test_controller_holds_the_midpoint_law_by_default(controller, fixed):
    start(controller, {"fixed_stiffness": fixed})
    x = (-1.1, 0.8, 0.05, 3.2)
    set_reals(controller, position=x[0], velocity=x[1], equilibrium=x[2], stiffness=x[3])
    args = (1.0, DUFFING, 1.0, 0.0, 4.0, 0.0, fixed)
    # before the first step the hold is unknown: the plain law
    assert reals(controller, "equilibrium_rate", "stiffness_rate") == pytest.approx(
        list(eq.control_law(*args, *x)), rel=1e-14, abs=1e-15)
    controller.fmu.doStep(0.0, 0.01)
    set_reals(controller, position=x[0], velocity=x[1], equilibrium=x[2], stiffness=x[3])
    assert reals(controller, "equilibrium_rate", "stiffness_rate") == pytest.approx(
        list(eq.held_control(*args, 0.01, *x)), rel=1e-14, abs=1e-15)
    # inputs not set since the step (a Jacobi master): the law at the state predicted one
    # RK4 step ahead with the control held over the step (docs/math.md)
    controller.fmu.doStep(0.01, 0.01)
    u = eq.held_control(*args, 0.01, *x)
    predicted = eq.actuator_step(1.0, *x, *u, 0.01, 0.01)[:4]
    assert reals(controller, "equilibrium_rate", "stiffness_rate") == pytest.approx(
        list(eq.held_control(*args, 0.01, *predicted)), rel=1e-14, abs=1e-15)


# --- FMU state and reset --------------------------------------------------------------

def test_plant_state_round_trip(plant):
    start(plant)
    set_reals(plant, equilibrium_rate=0.3, stiffness_rate=-0.2)
    names = ("position", "velocity", "equilibrium", "stiffness")
    assert_state_round_trip(plant.fmu, lambda: reals(plant, *names), 10, 20)


def test_controller_state_round_trip_restores_the_cost(controller):
    start(controller)
    set_reals(controller, velocity=0.5)
    for k in range(5):
        controller.fmu.doStep(k * 0.1, 0.1)
    saved = controller.fmu.getFMUstate()
    cost_5 = reals(controller, "cost_control")[0]
    for k in range(5, 10):
        controller.fmu.doStep(k * 0.1, 0.1)
    cost_10 = reals(controller, "cost_control")[0]
    assert cost_10 > cost_5 > 0.0
    controller.fmu.setFMUstate(saved)
    assert reals(controller, "cost_control")[0] == cost_5
    for k in range(5, 10):  # the hold (last step size) is part of the state
        controller.fmu.doStep(k * 0.1, 0.1)
    assert reals(controller, "cost_control")[0] == cost_10
    controller.fmu.freeFMUstate(saved)


def test_reset_returns_to_the_start(plant):
    start(plant, {"position_start": 1.0})
    plant.fmu.doStep(0.0, 0.5)
    assert reals(plant, "position")[0] != 1.0
    start(plant)  # resets: the parameters are back at their start values too
    assert reals(plant, "position", "stiffness") == [-2.0, X4_START]


# --- errors are FMI errors, not crashes ------------------------------------------------

def _step_fails(inst: FmuInstance, t: float = 0.0, dt: float = 0.1) -> str:
    mark = len(inst.messages)
    with pytest.raises(FMICallException) as info:
        inst.fmu.doStep(t, dt)
    assert info.value.status == 2  # pythonfmu: a do_step returning False is fmi2Discard
    errors = inst.errors_since(mark)
    assert errors, "the failure was not logged"
    return errors[-1]


@pytest.mark.parametrize("values, words", [
    ({"mass": float("nan")}, ["mass = nan", "not finite", "t = 0"]),
    ({"mass": -1.0}, ["mass = -1.0", "> 0"]),
    ({"max_step": 0.0}, ["max_step = 0.0", "> 0"]),
    ({"stiffness_start": -0.5}, ["stiffness_start = -0.5", "x4 > 0"]),
    ({"velocity_start": float("inf")}, ["velocity_start = inf", "not finite"]),
])
def test_plant_rejects_bad_parameters(plant, values, words):
    mark = len(plant.messages)
    start(plant, values)
    logged = plant.errors_since(mark)
    assert logged and all(w in logged[0] for w in words), logged
    assert all(w in _step_fails(plant) for w in words)
    start(plant)  # a reset recovers
    plant.fmu.doStep(0.0, 0.1)


def test_plant_rejects_non_finite_input(plant):
    start(plant)
    plant.fmu.doStep(0.0, 0.5)
    set_reals(plant, equilibrium_rate=float("nan"))
    message = _step_fails(plant, 0.5)
    assert "equilibrium_rate = nan" in message and "t = 0.5" in message


def test_plant_stops_when_stiffness_reaches_zero(plant):
    start(plant, {"stiffness_start": 1.0})
    set_reals(plant, stiffness_rate=-4.0)  # x4 = 1 - 4 t reaches 0 at t = 0.25
    message = _step_fails(plant, 0.0, 1.0)
    t = float(re.search(r"at t = ([0-9.e+-]+) s", message).group(1))
    assert "stiffness x4 =" in message and "<= 0" in message
    assert 0.25 <= t <= 0.25 + 1e-3  # the first sub-step past zero
    assert reals(plant, "stiffness")[0] <= 0.0
    assert "cannot step" in _step_fails(plant, 1.0)  # stays failed until reset


@pytest.mark.parametrize("values, words", [
    ({"W22": -4.0}, ["metric W", "not positive definite"]),
    ({"W12": 3.0}, ["metric W", "not positive definite"]),
    ({"mass": 0.0}, ["mass = 0.0", "> 0"]),
    ({"c3": float("nan")}, ["c3 = nan", "not finite"]),
    ({"equilibrium_start": -2.0}, ["x3° = -2.0", "x1° = -2.0", "undefined"]),
])
def test_controller_rejects_bad_parameters(controller, values, words):
    mark = len(controller.messages)
    start(controller, values)
    logged = controller.errors_since(mark)
    assert logged and all(w in logged[0] for w in words), logged
    _step_fails(controller)


@pytest.mark.parametrize("inputs, words", [
    ({"stiffness": -0.1}, ["stiffness x4 = -0.1", "<= 0", "t = 0.3"]),
    ({"stiffness": 0.0}, ["stiffness x4 = 0", "<= 0"]),
    ({"velocity": float("inf")}, ["velocity = inf", "not finite", "t = 0.3"]),
])
def test_controller_rejects_bad_inputs(controller, inputs, words):
    start(controller)
    for k in range(3):
        controller.fmu.doStep(0.1 * k, 0.1)
    set_reals(controller, **inputs)
    u = reals(controller, "equilibrium_rate", "stiffness_rate")
    assert u == [0.0, 0.0]  # no control for an invalid state, and never NaN
    message = _step_fails(controller, 0.30000000000000004)
    assert all(w in message for w in words), message
