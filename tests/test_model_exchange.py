"""Model Exchange of the native FMUs, FMI 2 and FMI 3: the states' derivatives against the
Python equations integrated by scipy, J of EmbodiedActuator through fmpy's CVode against the
scipy reference, and the calling sequence (wrong-state calls, array lengths, discards)."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Model
from scipy.integrate import solve_ivp

from vsa_embody.contract import contract, fmu_starts
from vsa_embody.designs import plant_equations as pe
from vsa_embody.model import equations as eq
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.simulate import reference

pytestmark = pytest.mark.fmu

STARTS = fmu_starts()
ME_MODELS = ("VsaActuator", "PhysicalActuator", "EmbodiedActuator")
FOLDERS = {2: "native", 3: "native3"}
#: Held inputs of the open-loop plants: non-zero, so that every derivative is exercised.
HELD = {"equilibrium_rate": 0.05, "stiffness_rate": 0.2}
HORIZON = 1.0


def me_run(models, model, version, stop, rtol=1e-10, **kw):
    return simulate_fmu(str(models / FOLDERS[version] / f"{model}.fmu"),
                        fmi_type="ModelExchange", solver="CVode", relative_tolerance=rtol,
                        stop_time=stop, **kw)


def solve(rhs, y0, stop):
    sol = solve_ivp(lambda t, y: rhs(y), (0.0, stop), y0, method="DOP853", rtol=1e-11,
                    atol=1e-12)
    assert sol.success
    return sol.y[:, -1]


@pytest.mark.parametrize("version", [2, 3])
def test_vsa_actuator_follows_eq_10(models, version):
    s = contract("VsaActuator").starts()
    u1, u2 = HELD["equilibrium_rate"], HELD["stiffness_rate"]
    x0 = [s["position_start"], s["velocity_start"], s["equilibrium_start"], s["stiffness_start"]]
    want = solve(lambda y: eq.actuator_rhs(s["mass"], *y, u1, u2), x0, HORIZON)
    res = me_run(models, "VsaActuator", version, HORIZON, start_values=HELD)
    got = [res[n][-1] for n in ("position", "velocity", "equilibrium", "stiffness")]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-7)


@pytest.fixture(scope="module")
def physical_reference():
    """The PhysicalActuator's states and motor work at HORIZON from its Python equations."""
    s = contract("PhysicalActuator").starts()
    u1, u2 = HELD["equilibrium_rate"], HELD["stiffness_rate"]
    params = pe.power_law_parameters(s["mass"], s["spring_constant"], s["spring_exponent"],
                                     (s["motor1_inertia"], s["motor2_inertia"]), s["bandwidth"],
                                     s["damping"], s["spring_feedforward"])
    y0 = pe.power_law_initial_state(params, s["position_start"], s["velocity_start"],
                                    s["equilibrium_start"], s["stiffness_start"], u1, u2)

    def rhs(z):
        dy, tau = pe.power_law_rhs(params, z[:8], u1, u2)
        return (*dy, *pe.motor_work_rates(tau, (z[4], z[5])))

    return solve(rhs, [*y0, 0.0, 0.0], HORIZON)


@pytest.mark.parametrize("version", [2, 3])
def test_physical_actuator_follows_its_plant_equations(models, physical_reference, version):
    res = me_run(models, "PhysicalActuator", version, HORIZON, start_values=HELD)
    got = [res[n][-1] for n in contract("PhysicalActuator").model_exchange.states]
    assert physical_reference[-1] > 0.01  # the motors do work
    np.testing.assert_allclose(got, physical_reference, rtol=1e-7, atol=1e-7)


def test_embodied_J_within_1e_6_over_ten_seconds(models):
    """The paper's case through fmpy's CVode at rtol 1e-10 over 10 s (the whole 100 s
    horizon: benchmarks/model_exchange_cvode.py, where CVode's own global error reaches
    1e-5 at this tolerance)."""
    p = Problem(Motion.duffing(), cost=(STARTS["w_eq"], STARTS["w_k"], STARTS["w_u"]),
                horizon=10.0)
    want = reference.simulate(p, STARTS["x3_0"], rtol=1e-10, atol=1e-12).J
    for version in (2, 3):
        res = me_run(models, "EmbodiedActuator", version, 10.0, output=["cost", "residual"])
        assert abs(res["cost"][-1] - want) <= 1e-6
        assert np.max(np.abs(res["residual"])) < 1e-6


# --- the calling sequence -------------------------------------------------------------

def status(call, *args) -> int:
    """The FMI status of call(*args): 0, or that of the FMICallException fmpy raises."""
    try:
        call(*args)
    except FMICallException as exc:
        return exc.status
    return 0


def doubles(*values, n=None):
    return (ctypes.c_double * (n or len(values)))(*values)


def instance(models, model, cls, folder="native"):
    path = str(models / folder / f"{model}.fmu")
    md = read_model_description(path)
    fmu = cls(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=model,
              instanceName=cls.__name__)
    fmu.instantiate()
    return fmu, {v.name: v.valueReference for v in md.modelVariables}


def start2(fmu):
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()


def test_me_instance_walks_the_fmi2_calling_sequence(models):
    fmu, vr = instance(models, "VsaActuator", FMU2Model)
    x, dx = doubles(n=4), doubles(n=4)
    assert status(fmu.setContinuousStates, x, 4) == 3  # before initialisation
    start2(fmu)
    assert status(fmu.enterContinuousTimeMode) == 0
    assert status(fmu.enterContinuousTimeMode) == 3  # only from event mode
    fmu.getContinuousStates(x, 4)
    assert list(x) == [-2.0, 0.0, -0.1, STARTS["x4_0"]]
    fmu.setReal([vr["equilibrium_rate"]], [0.5])
    fmu.getDerivatives(dx, 4)
    assert list(dx) == list(eq.actuator_rhs(1.0, -2.0, 0.0, -0.1, STARTS["x4_0"], 0.5, 0.0))
    der = [vr[f"der({n})"] for n in ("position", "velocity", "equilibrium", "stiffness")]
    assert fmu.getReal(der) == list(dx)
    fmu.getNominalsOfContinuousStates(x, 4)
    assert list(x) == [1.0] * 4
    assert status(fmu.getEventIndicators, None, 0) == 0
    assert status(fmu.getEventIndicators, x, 1) == 3  # there are none
    assert status(fmu.getContinuousStates, x, 3) == 3  # wrong length
    assert fmu.completedIntegratorStep() == (False, False)
    fmu.setTime(0.5)
    fmu.enterEventMode()
    assert status(fmu.setContinuousStates, x, 4) == 3  # not in event mode
    assert fmu.newDiscreteStates()[:5] == (False,) * 5  # no events
    fmu.enterContinuousTimeMode()
    assert status(fmu.setContinuousStates, doubles(-2.0, 0.0, float("nan"), 1.0), 4) == 3
    fmu.setContinuousStates(doubles(-2.0, 0.0, -0.1, -1.0), 4)
    assert status(fmu.getDerivatives, dx, 4) == 2  # stiffness <= 0: discarded, usable
    fmu.setContinuousStates(doubles(-2.0, 0.0, -0.1, 1.0), 4)
    fmu.getDerivatives(dx, 4)
    assert dx[1] == pytest.approx(1.9)
    fmu.terminate()
    fmu.freeInstance()


def test_fmu_states_stay_with_their_interface(models):
    me, _ = instance(models, "VsaActuator", FMU2Model)
    start2(me)
    me.enterContinuousTimeMode()
    state = me.getFMUstate()
    x = doubles(-1.0, 0.5, 0.0, 2.0)
    me.setContinuousStates(x, 4)
    me.setFMUstate(state)
    me.getContinuousStates(x, 4)
    assert x[0] == -2.0
    cs, _ = instance(models, "VsaActuator", FMU2Slave)
    start2(cs)
    assert status(cs.setFMUstate, state) == 3  # a Model Exchange state
    # no co-simulation step in Model Exchange
    assert me.dll.fmi2DoStep(ctypes.c_void_p(me.component), ctypes.c_double(0.0),
                             ctypes.c_double(0.1), 0) == 3
    me.freeFMUstate(state)
    me.freeInstance()
    cs.freeInstance()


def test_the_controllers_states_are_its_cost_integrals(models):
    ctrl, vr = instance(models, "EmbodimentController", FMU2Model, "native")
    start2(ctrl)
    ctrl.enterContinuousTimeMode()
    x = (-1.5, 0.3, -0.2, 4.0)
    names = ("position", "velocity", "equilibrium", "stiffness")
    ctrl.setReal([vr[n] for n in names], list(x))
    c = [STARTS[f"c{i}"] for i in range(8)]
    u = eq.control_law(1.0, c, STARTS["W11"], STARTS["W12"], STARTS["W22"],
                       STARTS["lambda"], False, *x)
    assert ctrl.getReal([vr["equilibrium_rate"], vr["stiffness_rate"]]) == pytest.approx(
        list(u), rel=1e-14)
    dz = doubles(n=3)
    ctrl.getDerivatives(dz, 3)
    want = eq.cost_terms(STARTS["W11"], STARTS["W12"], STARTS["W22"], STARTS["x3_0"],
                         STARTS["x4_0"], x[2], x[3], *u)
    assert list(dz) == pytest.approx(list(want), rel=1e-14)
    ctrl.setReal([vr["equilibrium"]], [x[0]])  # x3 = x1: no control, discarded
    assert status(ctrl.getDerivatives, dz, 3) == 2
    assert ctrl.getReal([vr["equilibrium_rate"]]) == [0.0]
    ctrl.freeInstance()


def test_me_instance_walks_the_fmi3_calling_sequence(models):
    fmu, vr = instance(models, "EmbodiedActuator", FMU3Model, "native3")
    x, dx = doubles(n=7), doubles(n=7)
    assert fmu.getNumberOfContinuousStates() == 7 and fmu.getNumberOfEventIndicators() == 0
    fmu.enterInitializationMode(startTime=0.0)
    fmu.getContinuousStates(x, 7)
    assert list(x)[:4] == [-2.0, 0.0, STARTS["x3_0"], STARTS["x4_0"]]
    fmu.exitInitializationMode()
    assert fmu.updateDiscreteStates()[:5] == (False,) * 5
    assert status(fmu.setContinuousStates, x, 7) == 3  # event mode
    fmu.enterContinuousTimeMode()
    fmu.getContinuousStateDerivatives(dx, 7)
    states = contract("EmbodiedActuator").model_exchange.states
    assert fmu.getFloat64([vr[f"der({n})"] for n in states]) == list(dx)
    assert dx[0] == 0.0 and dx[1] == pytest.approx(STARTS["x4_0"] * 1.9)
    assert fmu.completedIntegratorStep() == (False, False)
    fmu.setTime(1.0)
    assert fmu.getFloat64([vr["time"]]) == [1.0]
    fmu.enterEventMode()
    fmu.terminate()
    fmu.freeInstance()


def test_the_model_exchange_loop_of_plant_and_controller_gives_the_reference_J(models):
    """VsaActuator and EmbodimentController, both Model Exchange, integrated together by
    scipy (the host's solver): the plant's outputs feed the controller's inputs, the
    controller's rates the plant's, and the cost integrals are the controller's states;
    J is the continuous one, with no communication step."""
    plant, pv = instance(models, "VsaActuator", FMU2Model)
    ctrl, cv = instance(models, "EmbodimentController", FMU2Model)
    for fmu in (plant, ctrl):
        start2(fmu)
        fmu.enterContinuousTimeMode()
    names = ("position", "velocity", "equilibrium", "stiffness")
    rates = ("equilibrium_rate", "stiffness_rate")
    x, z = doubles(n=4), doubles(n=3)
    dx, dz = doubles(n=4), doubles(n=3)
    plant.getContinuousStates(x, 4)

    def rhs(t, y):
        x[:], z[:] = y[:4], y[4:]
        for fmu in (plant, ctrl):
            fmu.setTime(t)
        plant.setContinuousStates(x, 4)
        ctrl.setContinuousStates(z, 3)
        ctrl.setReal([cv[n] for n in names], plant.getReal([pv[n] for n in names]))
        plant.setReal([pv[n] for n in rates], ctrl.getReal([cv[n] for n in rates]))
        plant.getDerivatives(dx, 4)
        ctrl.getDerivatives(dz, 3)
        return [*dx, *dz]

    horizon = 2.0
    sol = solve_ivp(rhs, (0.0, horizon), [*x, 0.0, 0.0, 0.0], method="DOP853", rtol=1e-10,
                    atol=1e-12)
    rhs(horizon, sol.y[:, -1])
    J = ctrl.getReal([cv["cost"]])[0]
    p = Problem(Motion.duffing(), cost=(STARTS["w_eq"], STARTS["w_k"], STARTS["w_u"]),
                horizon=horizon)
    want = reference.simulate(p, STARTS["x3_0"], rtol=1e-12, atol=1e-14).J
    assert J > 0 and abs(J - want) <= 1e-9
    for fmu in (plant, ctrl):
        fmu.terminate()
        fmu.freeInstance()
