"""The native PhysicalActuator: its C equations (vsa_physical.c) against
vsa_embody.designs.plant_equations through ctypes, and the native FMU against the pythonfmu
one in the same co-simulation.

(Contract, validation, the comparison with the scipy reference, state and errors run for
both kinds in tests/test_physical_fmu.py.)
"""

from __future__ import annotations

import ctypes
import math
import struct
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from native_helpers import D, P, agree, arr, load_c_twin, out

from vsa_embody import Motion, Problem
from vsa_embody.app.workflow import cosimulate_physical
from vsa_embody.cosim.wiring import COLUMNS
from vsa_embody.designs import AntagonisticCubic
from vsa_embody.designs import plant_equations as pe
from vsa_embody.simulate.physical import problem_for_design

RTOL = 1e-14
INT = ctypes.c_int


class Params(ctypes.Structure):
    """VsaPlantParams of vsa_physical.h."""

    _fields_ = [("mass", D), ("a", D), ("p", D), ("inertia", D * 2), ("kp", D * 2),
                ("kd", D * 2), ("feedforward", INT), ("law", INT)]


PP = ctypes.POINTER(Params)


@pytest.fixture(scope="module")
def lib(tmp_path_factory: pytest.TempPathFactory) -> ctypes.CDLL:
    signatures = {
        "vsa_tension": (D, [D] * 3),
        "vsa_spring_tensions": (None, [D] * 5 + [P]),
        "vsa_output_reaction": (D, [D] * 5),
        "vsa_output_force": (D, [D] * 5),
        "vsa_output_stiffness": (D, [D] * 5),
        "vsa_motor_load": (None, [D] * 5 + [P]),
        "vsa_half_span": (INT, [D] * 3 + [P]),
        "vsa_S": (INT, [D] * 4 + [P]),
        "vsa_S_inverse": (INT, [D] * 4 + [P]),
        "vsa_S_jacobian": (None, [D] * 4 + [P]),
        "vsa_solve2": (None, [P, D, D, P]),
        "vsa_servo_gains": (None, [P, D, D, P, P]),
        "vsa_servo_torques": (None, [P] * 8),
        "vsa_plant_derivatives": (None, [D, P, D, P, D, P, P, D, D, P]),
        "vsa_motor_power": (D, [P, P]),
        "vsa_motor_work_rates": (None, [P, P, P]),
        "vsa_power_law_parameters": (None, [D] * 7 + [INT, INT, PP]),
        "vsa_power_law_demand": (INT, [PP, D, D, D, D, P, P]),
        "vsa_power_law_torques": (INT, [PP, P, D, D, P]),
        "vsa_power_law_rhs": (INT, [PP, P, D, D, P, P]),
        "vsa_power_law_initial_state": (INT, [PP] + [D] * 6 + [P]),
        "vsa_power_law_outputs": (INT, [PP, P, D, D, P]),
        "vsa_check_state": (INT, [P, INT]),
        "vsa_power_law_step": (INT, [PP, P, P, D, D, D, D, P]),
    }
    return load_c_twin("vsa_physical.c", tmp_path_factory.mktemp("twin"), signatures)


def same(c_value, py_value) -> bool:
    return agree(c_value, py_value, RTOL)


def c_params(lib, py_params: tuple) -> Params:
    mass, a, p, inertia, kp, kd, ff, law = py_params
    params = Params()
    lib.vsa_power_law_parameters(mass, a, p, inertia[0], inertia[1], 1.0, 1.0, int(ff), law,
                                 ctypes.byref(params))
    params.kp[0], params.kp[1] = kp  # the gains of py_params, whatever made them
    params.kd[0], params.kd[1] = kd
    return params


def samples(n: int = 200):
    """Random power-law plants, states (with servo errors) and inputs."""
    rng = np.random.default_rng(20240605)
    for _ in range(n):
        p = float(rng.choice([2.0, 3.0, 2.5, 1.6]))
        a = float(rng.uniform(0.01, 1.0))
        inertia = tuple(float(v) for v in rng.uniform(0.1, 2.0, 2))
        params = pe.power_law_parameters(float(rng.uniform(0.3, 3.0)), a, p, inertia,
                                         float(rng.uniform(5.0, 500.0)),
                                         float(rng.uniform(0.2, 2.0)), bool(rng.random() < 0.8))
        rb, k = float(rng.normal(0.0, 2.0)), float(rng.uniform(0.2, 8.0))
        u = tuple(float(v) for v in rng.normal(0.0, 1.0, 2))
        y = list(pe.power_law_initial_state(params, float(rng.normal(rb, 3.0)),
                                            float(rng.normal()), rb, k, *u))
        span = y[3] - y[2]
        y[2:6] = [v + e for v, e in zip(y[2:6], rng.normal(0.0, 0.02 * span, 4))]
        yield params, tuple(y), u


def test_every_plant_equation_has_its_c_twin(lib) -> None:
    """Every public function of plant_equations.py has its vsa_ twin in the compiled C
    library (the status codes agree by value: test_rk4_steps_agree_including_failures)."""
    names = [n for n, v in vars(pe).items() if callable(v) and not n.startswith("_")
             and getattr(v, "__module__", None) == pe.__name__ and not isinstance(v, type)]
    missing = [n for n in names if not hasattr(lib, f"vsa_{n}")]
    assert len(names) > 20 and not missing, f"C twins missing for {missing}"


#: vsa_power_law_step's status for a step vsa_substep_count refuses (VSA_PLANT_BAD_STEP).
BAD_STEP = 4


@pytest.mark.parametrize(("h", "max_step"), [(1e-3, math.nan), (1e-3, -1e-3), (1e-3, 0.0),
                                             (1.0, 1e-300), (math.nan, 1e-3), (-1e-3, 1e-3)])
def test_a_refused_sub_step_count_leaves_the_plant_untouched(lib, h, max_step) -> None:
    """A hostile (h, max_step): BAD_STEP, none of the equations' statuses, with the state
    and the motor work untouched and nothing elapsed."""
    params = pe.power_law_parameters(1.0, 0.125, 2.0, (0.5, 0.5), 100.0, 1.0)
    y = (0.0, 0.0, -0.01, 0.01, 20.0, -20.0, 0.0, 0.04)
    cy, cw, elapsed = arr(y), arr((1.0, 2.0)), D(7.0)
    status = lib.vsa_power_law_step(ctypes.byref(c_params(lib, params)), cy, cw, 0.1, 0.1, h,
                                    max_step, ctypes.byref(elapsed))
    assert status == BAD_STEP
    assert BAD_STEP not in (pe.OK, pe.DEMAND_STIFFNESS, pe.CONFIGURATION, pe.NOT_FINITE)
    assert list(cy) == list(y) and list(cw) == [1.0, 2.0] and elapsed.value == 0.0


def test_springs_and_coordinates_agree(lib) -> None:
    for params, y, _u in samples():
        _, a, p = params[:3]
        r, q1, q2 = y[0], y[2], y[3]
        for s in (r - q1, q2 - r, -0.3, 0.0):
            assert same(lib.vsa_tension(a, p, s), pe.tension(a, p, s))
        args = (a, p, q1, q2, r)
        f = out(2)
        lib.vsa_spring_tensions(*args, f)
        assert same(list(f), pe.spring_tensions(*args))
        for name in ("output_reaction", "output_force", "output_stiffness"):
            assert same(getattr(lib, f"vsa_{name}")(*args), getattr(pe, name)(*args)), name
        lib.vsa_motor_load(*args, f)
        assert same(list(f), pe.motor_load(*args))
        s = out(2)
        assert lib.vsa_S(a, p, q1, q2, s) == pe.OK
        assert same(list(s), pe.S(a, p, q1, q2))
        assert lib.vsa_S_inverse(a, p, s[0], s[1], f) == pe.OK
        assert same(list(f), pe.S_inverse(a, p, s[0], s[1]))
        J = out(4)
        lib.vsa_S_jacobian(a, p, q1, q2, J)
        Jp = pe.S_jacobian(a, p, q1, q2)
        assert same(list(J), [*Jp[0], *Jp[1]])
        lib.vsa_solve2(J, 0.3, -1.7, f)
        assert same(list(f), pe.solve2(Jp, 0.3, -1.7))
    # outside the domains: the same statuses as the Python DomainErrors
    d = D()
    assert lib.vsa_half_span(0.1, 2.0, 0.0, ctypes.byref(d)) == pe.DEMAND_STIFFNESS
    assert lib.vsa_S(0.1, 2.0, 1.0, 1.0, out(2)) == pe.CONFIGURATION
    assert lib.vsa_S_inverse(0.1, 3.0, 0.0, -2.0, out(2)) == pe.DEMAND_STIFFNESS
    with pytest.raises(pe.DomainError):
        pe.S(0.1, 2.0, 1.0, 1.0)
    with pytest.raises(pe.DomainError):
        pe.S_inverse(0.1, 3.0, 0.0, -2.0)


def test_servo_and_plant_agree(lib) -> None:
    for params, y, u in samples():
        cp = c_params(lib, params)
        inertia = arr(params[3])
        kp, kd = out(2), out(2)
        lib.vsa_servo_gains(inertia, 70.0, 0.6, kp, kd)
        assert same([*kp, *kd], [*sum(pe.servo_gains(params[3], 70.0, 0.6), ())])
        q_d, qdot_d = out(2), out(2)
        assert lib.vsa_power_law_demand(ctypes.byref(cp), y[6], y[7], *u, q_d, qdot_d) == 0
        assert same([*q_d, *qdot_d], [*sum(pe.power_law_demand(params, y[6], y[7], *u), ())])
        tau, dy = out(2), out(8)
        assert lib.vsa_power_law_rhs(ctypes.byref(cp), arr(y), *u, dy, tau) == pe.OK
        d, t = pe.power_law_rhs(params, y, *u)
        assert same(list(dy), d) and same(list(tau), t)
        assert lib.vsa_power_law_torques(ctypes.byref(cp), arr(y), *u, tau) == pe.OK
        assert same(list(tau), pe.power_law_torques(params, y, *u))
        o = out(6)
        assert lib.vsa_power_law_outputs(ctypes.byref(cp), arr(y), *u, o) == pe.OK
        assert same(list(o), pe.power_law_outputs(params, y, *u))
        qdot = arr(y[4:6])
        assert same(lib.vsa_motor_power(tau, qdot), pe.motor_power(t, y[4:6]))
        rates = out(2)
        lib.vsa_motor_work_rates(tau, qdot, rates)
        assert same(list(rates), pe.motor_work_rates(t, y[4:6]))
        y0 = out(8)
        assert lib.vsa_power_law_initial_state(ctypes.byref(cp), 0.1, 0.2, y[6], y[7], *u,
                                               y0) == pe.OK
        assert same(list(y0), pe.power_law_initial_state(params, 0.1, 0.2, y[6], y[7], *u))


@pytest.mark.parametrize(("h", "max_step"), [(1e-3, math.nan), (1e-3, 0.0), (1e-3, -1e-3),
                                             (1.0, 1e-300), (math.nan, 1e-3), (-1e-3, 1e-3)])
def test_refused_sub_steps_agree(lib, h, max_step) -> None:
    """A step the sub-step rule refuses: BAD_STEP, nothing integrated, elapsed 0, in both."""
    params = pe.power_law_parameters(1.0, 0.125, 2.0, (0.5, 0.5), 100.0, 1.0)
    y, work = (0.0, 0.0, -0.3, 0.3, 0.0, 0.0, 0.0, 1.0), (1.0, 2.0)
    cy, cw, elapsed = arr(y), arr(work), D()
    status = lib.vsa_power_law_step(ctypes.byref(c_params(lib, params)), cy, cw, 0.1, 0.1, h,
                                    max_step, ctypes.byref(elapsed))
    assert pe.power_law_step(params, y, work, 0.1, 0.1, h, max_step) == (y, work, 0.0,
                                                                         pe.BAD_STEP)
    assert status == pe.BAD_STEP and elapsed.value == 0.0
    assert (tuple(cy), tuple(cw)) == (y, work)


def test_rk4_steps_agree_including_failures(lib) -> None:
    statuses = set()
    rng = np.random.default_rng(5)
    for i, (params, y, u) in enumerate(samples(120)):
        y = list(y)
        if i % 3 == 1:  # demand stiffness running out within the step
            y[7] = float(rng.uniform(1e-3, 0.05))
            u = (u[0], -abs(u[1]) - 1.0)
        h, max_step = float(rng.uniform(1e-3, 0.05)), float(rng.choice([1e-3, 4e-3]))
        work = (float(rng.uniform(0.0, 5.0)), float(rng.uniform(5.0, 10.0)))
        cp = c_params(lib, params)
        cy, cw, elapsed = arr(y), arr(work), D()
        status = lib.vsa_power_law_step(ctypes.byref(cp), cy, cw, *u, h, max_step,
                                        ctypes.byref(elapsed))
        py, pw, p_elapsed, p_status = pe.power_law_step(params, y, work, *u, h, max_step)
        assert status == p_status and elapsed.value == p_elapsed
        assert same(list(cy), py) and same(list(cw), pw)
        statuses.add(status)
    # a crossing of the motors (q2 <= q1) and a non-finite state
    params = pe.power_law_parameters(1.0, 0.125, 2.0, (0.5, 0.5), 100.0, 1.0)
    y = (0.0, 0.0, -0.01, 0.01, 20.0, -20.0, 0.0, 0.04)
    for state, expected in [(y, pe.CONFIGURATION), ((*y[:7], math.inf), pe.NOT_FINITE)]:
        cy, cw, elapsed = arr(state), arr((0.0, 0.0)), D()
        status = lib.vsa_power_law_step(ctypes.byref(c_params(lib, params)), cy, cw, 0.0, 0.0,
                                        0.01, 1e-3, ctypes.byref(elapsed))
        py, _pw, p_elapsed, p_status = pe.power_law_step(params, state, (0.0, 0.0), 0.0, 0.0,
                                                         0.01, 1e-3)
        assert status == p_status == expected and elapsed.value == p_elapsed
        assert list(cy) == pytest.approx(list(py), rel=RTOL) or expected == pe.NOT_FINITE
        statuses.add(status)
    assert statuses == {pe.OK, pe.DEMAND_STIFFNESS, pe.CONFIGURATION, pe.NOT_FINITE}
    for z, expected in [([1.0] * 3 + [2.0] + [1.0] * 6, pe.OK),
                        ([1.0] * 10, pe.CONFIGURATION),
                        ([1.0] * 3 + [2.0] + [1.0] * 3 + [0.0] * 3, pe.DEMAND_STIFFNESS),
                        ([1.0] * 3 + [2.0] + [1.0] * 5 + [math.nan], pe.NOT_FINITE)]:
        assert lib.vsa_check_state(arr(z), 10) == pe.check_state(z) == expected


# --- the FMUs ------------------------------------------------------------------------------

@pytest.mark.subprocess  # the plant is not the default models' copy: it runs in a child
def test_native_and_python_physical_fmus_agree(native_fmus: dict[str, Path], models: Path,
                                               capsys) -> None:
    """Same co-simulation (the cubic design, 10 s at 1e-3 s, the native controller), the two
    plant FMUs: every recorded column within 1e-9 relative."""
    d = AntagonisticCubic()
    problem = problem_for_design(Problem(Motion.duffing(), horizon=10.0), d)
    outputs = ("motor1_position", "motor2_position", "motor1_torque", "motor2_torque",
               "motor_power", "motor_work", "motor_work_per_motor")
    runs = [cosimulate_physical(problem, d, -0.1167, plant=plant, step=1e-3,
                                controller=native_fmus["EmbodimentController"],
                                plant_outputs=outputs)
            for plant in (native_fmus["PhysicalActuator"],
                          models / "python" / "PhysicalActuator.fmu")]
    native, python = (r.result for r in runs)
    worst = 0.0
    for name in COLUMNS + outputs:
        a, b = native[name], python[name]
        scale = max(float(np.max(np.abs(b))), 1e-300)
        worst = max(worst, float(np.max(np.abs(a - b))) / scale)
        assert a == pytest.approx(b, rel=1e-9, abs=1e-12 * scale), name
    assert runs[0].plant_final == pytest.approx(runs[1].plant_final, rel=1e-9)
    with capsys.disabled():
        print(f"\n[native vs pythonfmu PhysicalActuator] cubic design, 10 s: largest "
              f"difference {worst:.2e} of a column's scale")


def test_restored_state_with_undefined_derived_outputs_is_refused(native_fmus: dict[str, Path],
                                                                  tmp_path: Path) -> None:
    """The probe after a step skips the derived outputs (model_do_step checks them itself),
    a restored state is still probed for them: motors at q2 = q1 leave r-bar(q) undefined."""
    fmu = native_fmus["PhysicalActuator"]
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu), str(tmp_path / "x")),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="probe")
    s.instantiate(loggingOn=False)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(0.0, 1e-3)
    q1, q2 = s.getReal([vr["motor1_position"], vr["motor2_position"]])
    own = s.getReal([vr["equilibrium"]])
    data = bytearray(s.serializeFMUstate(s.getFMUstate()))
    at = data.find(struct.pack("<d", q2))
    assert at >= 0 and data.count(struct.pack("<d", q2)) == 1
    data[at:at + 8] = struct.pack("<d", q1)
    with pytest.raises(Exception, match="status 3"):
        s.setFMUstate(s.deSerializeFMUstate(bytes(data)))
    assert s.getReal([vr["equilibrium"]]) == own   # the instance kept its own state
    s.freeInstance()
