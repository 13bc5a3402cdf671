"""Desired dynamics that depend on the velocity, x1'' = phi(x1, x2): the law, the presets,
every engine against the scipy reference, and the FMUs' velocity terms (docs/math.md)."""

from __future__ import annotations

import numpy as np
import pytest

from vsa_embody.app.scenario import check_settings, motion_from_settings, problem_from_settings
from vsa_embody.cosim.instance import FmuInstance
from vsa_embody.cosim.wiring import controller_start_values, phi_parameters
from vsa_embody.errors import ProblemError
from vsa_embody.model import equations as eq
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.search.methods import minimize
from vsa_embody.simulate import compiled, reference
from vsa_embody.simulate.batch import batch_costs
from vsa_embody.simulate.disturbance import Disturbance, simulate_disturbed

#: A general table c[i][j] of x1^i x2^j (rows of different lengths are padded with zeros).
TABLE = ((0.1, 0.5, 0.0, -0.2), (-1.5, 0.0, 0.1), (0.0, -0.4), (-0.1,))
METRIC = (1.0, 0.3, 4.0)  # non-diagonal W
MASS = 1.7


def problem(motion: Motion, **kw) -> Problem:
    """The issue's case x1° = 2 with m != 1 and a non-diagonal W."""
    kw = {"x1_0": 2.0, "x2_0": 0.3, "mass": MASS, "metric": METRIC, "horizon": 4.0, **kw}
    return Problem(motion, **kw)


MOTIONS = {"vanderpol": Motion.vanderpol(0.8, 1.3), "rayleigh": Motion.rayleigh(0.8, 1.3),
           "table": Motion.polynomial(TABLE)}


# --- the equations ----------------------------------------------------------------------

def test_presets_are_the_oscillators():
    x1, x2 = np.linspace(-2, 2, 9), np.linspace(-1.5, 2.5, 9)
    vdp, ray = MOTIONS["vanderpol"], MOTIONS["rayleigh"]
    assert np.allclose(vdp.phi(x1, x2), 0.8 * (1 - x1**2) * x2 - 1.69 * x1, rtol=1e-14)
    assert np.allclose(ray.phi(x1, x2), 0.8 * (x2 - x2**3 / 3) - 1.69 * x1, rtol=1e-14)
    assert vdp.velocity_dependent and not Motion.duffing().velocity_dependent
    assert Motion.polynomial(TABLE).table[3] == (-0.1, 0.0, 0.0, 0.0)


def test_drift_derivative_is_the_lie_derivative_with_velocity_terms():
    """L_f h = dh/dx1 x2 + dh/dx2 x4 (x3 - x1)/m by central differences, phi(x1, x2)."""
    rng = np.random.default_rng(7)
    x1, x2, x3 = rng.uniform(-2, 2, (3, 100))
    x4 = rng.uniform(0.5, 8, 100)
    d = 1e-6

    def h(a, b):
        return eq.manifold_residual(MASS, TABLE, a, b, x3, x4)

    f1, f2 = x2, eq.spring_force(x1, x3, x4) / MASS
    fd = (h(x1 + d * f1, x2 + d * f2) - h(x1 - d * f1, x2 - d * f2)) / (2 * d)
    assert np.allclose(eq.drift_derivative(MASS, TABLE, x1, x2, x3, x4), fd, rtol=1e-6,
                       atol=1e-6)
    # the velocity term is really there: without it the derivative would differ
    assert np.max(np.abs(eq.dphi_dx2(TABLE, x1, x2) * f2)) > 0.1


def test_manifold_rates_keep_the_manifold_with_velocity_terms():
    rng = np.random.default_rng(8)
    x1, x2, rate = rng.normal(size=(3, 50))
    x4 = rng.uniform(0.5, 5, 50)
    x3 = eq.manifold_equilibrium(MASS, TABLE, x1, x2, x4)
    u1, u2 = eq.manifold_rates(MASS, TABLE, x1, x2, x4, rate)
    assert np.max(np.abs(eq.manifold_residual(MASS, TABLE, x1, x2, x3, x4))) < 1e-12
    a1, a2 = eq.input_map(MASS, x1, x3, x4)
    assert np.max(np.abs(a1 * u1 + a2 * u2 + eq.drift_derivative(MASS, TABLE, x1, x2, x3,
                                                                   x4))) < 1e-11


# --- the engines against the scipy reference --------------------------------------------

@pytest.mark.parametrize("name", list(MOTIONS))
def test_reference_follows_the_desired_motion(name):
    p = problem(MOTIONS[name], stabilisation=0.5)
    x3 = -1.0 if p.phi_start < 0 else 3.0
    r = reference.simulate(p, x3)
    assert r.x4_0 == pytest.approx(MASS * MOTIONS[name].phi(2.0, 0.3) / (x3 - 2.0))
    t, x1, x2 = reference.desired_motion(p)
    assert np.max(np.abs(r.h)) < 1e-7
    assert np.max(np.abs(r.x[0] - np.interp(r.t, t, x1))) < 1e-6
    assert np.max(np.abs(r.x[1] - np.interp(r.t, t, x2))) < 1e-6
    fixed = reference.simulate(p.with_(fixed_stiffness=True), x3)
    assert np.max(np.abs(fixed.h)) < 1e-7 and np.all(fixed.x[3] == fixed.x4_0)


@pytest.mark.parametrize("name", list(MOTIONS))
def test_batch_and_compiled_agree_with_the_reference(name, engine_models):
    p = problem(MOTIONS[name], cost="eq13", stabilisation=0.5, horizon=3.0)
    x3 = np.array([-0.5, 0.0, 0.5]) if p.phi_start < 0 else np.array([2.5, 3.0, 4.0])
    ref = np.array([reference.simulate(p, v).J for v in x3])
    assert np.allclose(batch_costs(p, x3).J, ref, rtol=1e-6)
    assert np.allclose(compiled.compiled_batch(p, x3, models=engine_models).J, ref,
                       rtol=1e-9)


def test_optimum_agrees_with_the_reference(engine_models):
    """The issue's case --motion vanderpol --mu 0.8 --omega 1.3 --x1-0 2 (short horizon)."""
    p = problem(MOTIONS["vanderpol"], x2_0=0.0, horizon=2.5)
    ref = minimize(p, engine="reference", grid_points=5, xatol=1e-5)
    fast = minimize(p, engine="compiled", grid_points=5, xatol=1e-5, models=engine_models)
    assert fast.x3_0 == pytest.approx(ref.x3_0, abs=1e-5)
    assert fast.J == pytest.approx(ref.J, rel=1e-9)


def test_desired_motion_of_the_compiled_engine(engine_models):
    p = problem(MOTIONS["rayleigh"])
    t = np.linspace(0.0, p.horizon, 31)
    c = compiled.compiled_desired_motion(p, t, models=engine_models)
    _, x1, _ = reference.desired_motion(p, n_out=31)
    assert np.max(np.abs(c.x1 - x1)) < 1e-9


# --- scenario files ---------------------------------------------------------------------

def test_scenario_table_and_presets():
    s = check_settings({"coefficients": [[0, 0.8], -1.69, [0, -0.8]], "x1_0": 2.0})
    assert motion_from_settings(s).table == ((0.0, 0.8), (-1.69, 0.0), (0.0, -0.8))
    p = problem_from_settings({**problem_from_defaults(), "motion": "rayleigh", "mu": 0.8,
                               "omega": 1.3})
    assert p.motion == MOTIONS["rayleigh"]
    with pytest.raises(ProblemError, match=r"coefficients\[1\]"):
        check_settings({"coefficients": [[0, 0.8], [], [0, -0.8]]})
    with pytest.raises(ProblemError, match="mu must be > 0"):
        Motion.vanderpol(-0.5, 1.0)


def problem_from_defaults() -> dict:
    from vsa_embody.app.scenario import merge_settings
    return merge_settings()


# --- the FMUs' velocity terms ------------------------------------------------------------

def test_phi_parameters_name_every_term_or_refuse():
    values = phi_parameters(MOTIONS["rayleigh"])
    assert values["c0_1"] == 0.8 and values["c0_3"] == pytest.approx(-0.8 / 3)
    assert values["c1"] == pytest.approx(-1.69) and values["c2_1"] == 0.0
    with pytest.raises(ProblemError, match="x1\\^4 x2\\^1"):
        phi_parameters(Motion.polynomial([0.0, -1.0, 0.0, 0.0, [0.0, 1.0]]))


@pytest.mark.parametrize("kind", ["native", "python"])
def test_controller_fmus_take_the_velocity_terms(models, kind):
    p = problem(Motion.polynomial(TABLE), stabilisation=0.7)
    x0 = p.initial_state(1.0)
    inst = FmuInstance(models / kind / "EmbodimentController.fmu", "controller")
    try:
        inst.start(1.0)
        inst.set_values({**controller_start_values(p, x0), "hold_compensation": False})
        inst.fmu.exitInitializationMode()
        x = (-0.3, 0.8, 0.45, 2.2)
        inst.set_values(dict(zip(("position", "velocity", "equilibrium", "stiffness"), x)))
        names = ("equilibrium_rate", "stiffness_rate", "residual")
        got = inst.fmu.getReal([inst.variables[n].valueReference for n in names])
    finally:
        inst.close()
    u = eq.nominal_control(MASS, TABLE, *METRIC, 0.7, *x)
    assert got[:2] == pytest.approx(list(u), rel=1e-13)
    assert got[2] == pytest.approx(eq.manifold_residual(MASS, TABLE, *x), rel=1e-13)


@pytest.mark.parametrize("lam", [0.0, 1.0])
def test_embodied_actuator_runs_a_limit_cycle(models, lam):
    """The FMU agrees with the reference under a force; with phi(x1, x2) the force moves h
    (through d phi/d x2, docs/math.md), which stays put after it for lambda = 0 and decays
    as exp(-lambda t) otherwise."""
    from vsa_embody.cosim.disturbance import fmu_disturbed

    p = problem(MOTIONS["vanderpol"], horizon=4.0, stabilisation=lam)
    d = Disturbance("pulse", 1.0, 1.0, 0.5)
    ref = simulate_disturbed(p, 0.2, d, n_out=41)
    run = fmu_disturbed(p, 0.2, d, models / "native" / "EmbodiedActuator.fmu", step=0.01,
                        n_out=41)
    assert np.max(np.abs(run.x - ref.x)) < 1e-6
    assert abs(run.J - ref.J) < 1e-6
    before, after = ref.t <= 1.0, ref.t >= 1.5
    assert np.max(np.abs(ref.h[before])) < 1e-8
    h = ref.h[after]
    assert abs(h[0]) > 1e-2
    expected = h[0] * np.exp(-lam * (ref.t[after] - 1.5))
    assert np.max(np.abs(h - expected)) < 1e-6 * abs(h[0])
