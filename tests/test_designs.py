"""Concrete designs (paper Section 2): derivatives, change of coordinates S, M~,
Assumption 1, the physical plant and its closed loop against the ideal model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vsa_embody import Motion, Problem
from vsa_embody.app.workflow import (
    format_gain_table,
    format_work_table,
    gain_sweep,
    motor_work_comparison,
)
from vsa_embody.designs import (
    DEFAULT_POINT,
    AntagonisticCubic,
    AntagonisticPowerLaw,
    AntagonisticQuadratic,
    Design,
    NumericCoordinates,
    PhysicalPlant,
    Servo,
    assumption1_measure,
    coordinates_for,
    describe_design,
    force_nonlinearity,
    format_design,
    get_design,
    metric_from_design,
    pseudo_mass_matrix,
)
from vsa_embody.designs.physical import ACTUATOR_OUTPUTS
from vsa_embody.errors import InfeasibleError, ProblemError
from vsa_embody.simulate import simulate
from vsa_embody.simulate.physical import problem_for_design, simulate_physical

DESIGNS = [AntagonisticQuadratic(), AntagonisticCubic(),
           AntagonisticQuadratic(0.3, (0.7, 0.2)), AntagonisticCubic(0.01, (0.4, 0.9))]
IDS = ["quadratic", "cubic", "quadratic-asym", "cubic-asym"]
BOX = ((-2.4, 2.4), (3.1, 4.5))  # covers the Duffing runs' (r̄, k)


def fd(f, x, h=1e-6):
    """Central difference of a scalar function of a scalar."""
    return (f(x + h) - f(x - h)) / (2 * h)


def state_point(design: Design):
    """A configuration with both springs elongated and an output off-centre."""
    q = NumericCoordinates(design).inverse(0.3, 3.9)
    return q, 0.3 + 1.1


# --- 1. derivatives against finite differences --------------------------------

@pytest.mark.parametrize("design", DESIGNS, ids=IDS)
def test_kinematics_and_energy_derivatives_match_finite_differences(design):
    q, r = state_point(design)
    s = design.kinematics(q, r)
    A, B = np.array(design.jacobian_q(q, r)), np.array(design.jacobian_r(q, r))
    for j in range(2):
        col = [fd(lambda x, i=i, j=j: design.kinematics(
            tuple(x if jj == j else q[jj] for jj in range(2)), r)[i], q[j]) for i in range(2)]
        assert np.allclose(A[:, j], col, atol=1e-8)
    assert np.allclose(B, [fd(lambda x, i=i: design.kinematics(q, x)[i], r) for i in range(2)],
                       atol=1e-8)
    assert np.allclose(design.kinematics_rr(q, r),
                       [fd(lambda x, i=i: design.jacobian_r(q, x)[i], r) for i in range(2)],
                       atol=1e-8)
    g = np.array(design.energy_gradient(s))
    H = np.array(design.energy_hessian(s))
    def moved(i, x):
        return tuple(x if ii == i else s[ii] for ii in range(2))

    for i in range(2):
        assert g[i] == pytest.approx(fd(lambda x, i=i: design.energy(moved(i, x)), s[i]),
                                     rel=1e-7)
        assert np.allclose(H[:, i], [fd(lambda x, i=i, k=k: design.energy_gradient(
            moved(i, x))[k], s[i]) for k in range(2)], rtol=1e-7, atol=1e-10)


@pytest.mark.parametrize("design", DESIGNS, ids=IDS)
def test_output_and_motor_forces_are_derivatives_of_the_potential(design):
    q, r = state_point(design)
    V = design.potential
    assert design.output_reaction(q, r) == pytest.approx(fd(lambda x: V(q, x), r), rel=1e-7)
    assert design.output_force(q, r) == -design.output_reaction(q, r)
    assert design.output_stiffness(q, r) == pytest.approx(
        fd(lambda x: design.output_reaction(q, x), r), rel=1e-7)
    load = design.motor_load(q, r)
    assert load[0] == pytest.approx(fd(lambda x: V((x, q[1]), r), q[0]), rel=1e-7)
    assert load[1] == pytest.approx(fd(lambda x: V((q[0], x), r), q[1]), rel=1e-7)
    # the closed-form overrides equal the generic chain rule of the base class
    for rr in (r, q[0] - 1.0, q[1] + 1.0):  # also with one spring slack
        assert design.output_reaction(q, rr) == pytest.approx(Design.output_reaction(design, q, rr))
        assert design.output_stiffness(q, rr) == pytest.approx(
            Design.output_stiffness(design, q, rr))
        assert design.motor_load(q, rr) == pytest.approx(Design.motor_load(design, q, rr))


# --- 2. the change of coordinates S ---------------------------------------------

@pytest.mark.parametrize("design", DESIGNS, ids=IDS)
def test_numeric_S_matches_the_closed_form_of_the_power_laws(design):
    """r̄ = (q1+q2)/2, k = 2 p a ((q2-q1)/2)^(p-1), dS/dq = [[1/2,1/2],[-c,c]]."""
    nc = NumericCoordinates(design)
    a, p = design.spring_constant, design.exponent
    for q in [(-3.0, 11.0), (-20.0, 1.0), (0.5, 9.5)]:
        rb, k = nc.S(q, guess=q[0] + 0.3 * (q[1] - q[0]))  # not the midpoint
        D = q[1] - q[0]
        assert rb == pytest.approx(0.5 * (q[0] + q[1]), abs=1e-12 * max(1, abs(rb)))
        assert k == pytest.approx(2 * p * a * (D / 2) ** (p - 1), rel=1e-12)
        c = p * (p - 1) * a * (D / 2) ** (p - 2)  # dk/dD
        J = np.array(nc.jacobian(q))
        assert np.allclose(J, [[0.5, 0.5], [-c, c]], rtol=1e-7, atol=1e-9 * c)
    # eq. 7 sign: k is +d2V/dr2 > 0 at the minimum
    assert nc.S((-3.0, 11.0))[1] > 0


@pytest.mark.parametrize("design", DESIGNS, ids=IDS)
def test_S_and_its_inverse_round_trip(design):
    for kind in ("auto", "numeric"):
        co = coordinates_for(design, kind)
        for rb, k in [(-2.0, 3.2), (0.0, 3.7), (2.3, 4.4), (5.0, 0.5)]:
            q = co.inverse(rb, k)
            assert co.S(q) == pytest.approx((rb, k), rel=1e-10, abs=1e-10)
        q = (-6.0, 9.0)
        assert co.inverse(*co.S(q)) == pytest.approx(q, rel=1e-9)
    # far guess: chord-Newton gives up or wanders; the scipy fallback still lands
    nc = NumericCoordinates(design)
    q = nc.inverse(1.0, 4.0, guess=(-500.0, -499.0))
    assert nc.S(q) == pytest.approx((1.0, 4.0), rel=1e-9)


def test_warm_started_inverse_reuses_the_remembered_S_and_jacobian(monkeypatch):
    """A simulation's S^-1 from the previous solution takes dS/dq there from the memo."""
    d = AntagonisticCubic()
    nc = NumericCoordinates(d)
    q = nc.inverse(0.3, 3.9)
    J = nc.jacobian(q)
    fresh = NumericCoordinates(d)
    assert fresh.S(q) == nc.S(q) and fresh.jacobian(q) == J  # the memo changes no answer
    solves = []
    stable = nc._stable
    monkeypatch.setattr(nc, "_stable", lambda qq, guess: solves.append(guess) or stable(qq, guess))
    q2 = nc.inverse(0.3 + 1e-4, 3.9 - 1e-4, guess=q)
    assert solves and all(g is None for g in solves)  # residuals only: no new differences
    assert nc.S(q2) == pytest.approx((0.3 + 1e-4, 3.9 - 1e-4), rel=1e-12, abs=1e-12)
    assert q2 == pytest.approx(fresh.inverse(0.3 + 1e-4, 3.9 - 1e-4), rel=1e-11)


def test_numeric_S_agrees_with_the_quadratic_closed_form():
    d = AntagonisticQuadratic()
    ana, num = d.analytic_coordinates(), NumericCoordinates(d)
    assert ana.exact and not num.exact
    for q in [(-7.5, 7.3), (-1.0, 20.0)]:
        assert num.S(q) == pytest.approx(ana.S(q), rel=1e-12)
        assert np.allclose(num.jacobian(q), ana.jacobian(q), rtol=1e-8, atol=1e-10)


class LinearAntagonistic(AntagonisticQuadratic):
    """Linear springs (energy ∝ s^2): constant stiffness, S not a diffeomorphism."""

    name = "linear-test"

    def energy(self, s):
        return sum(0.5 * self.spring_constant * si * si for si in s)

    def energy_gradient(self, s):
        return tuple(self.spring_constant * si for si in s)

    def energy_hessian(self, s):
        a = self.spring_constant
        return ((a, 0.0), (0.0, a))

    output_reaction = Design.output_reaction
    output_stiffness = Design.output_stiffness
    motor_load = Design.motor_load


def test_unreachable_targets_and_invalid_configurations_raise_clearly():
    d = AntagonisticCubic()
    nc = NumericCoordinates(d)
    with pytest.raises(InfeasibleError, match="stiffness k = -1"):
        nc.inverse(0.0, -1.0)
    with pytest.raises(InfeasibleError, match="no stable equilibrium"):
        nc.S((3.0, 1.0))  # q2 < q1: both springs slack at the output
    with pytest.raises(InfeasibleError, match="q2 <= q1"):
        AntagonisticQuadratic().analytic_coordinates().S((3.0, 1.0))
    lin = LinearAntagonistic(1.0)
    nl = NumericCoordinates(lin)
    assert nl.S((-1.0, 3.0)) == pytest.approx((1.0, 2.0))  # k = 2a whatever q
    with pytest.raises(InfeasibleError, match=r"\(r̄, k\) = \(0, 5\) is not reachable"):
        nl.inverse(0.0, 5.0, guess=(-1.0, 1.0))
    with pytest.raises(InfeasibleError, match="singular"):
        pseudo_mass_matrix(lin, (-1.0, 3.0), nl)


# --- 3. the design library: Assumption 1 and M~ ----------------------------------

def test_quadratic_design_satisfies_assumption_1_exactly():
    d = AntagonisticQuadratic()
    for kind in ("auto", "numeric"):
        rep = assumption1_measure(d, BOX, coordinates=kind)
        assert rep.measure < 1e-8 and rep.metric_variation < 1e-8, kind
    assert assumption1_measure(d, BOX).measure == 0.0  # closed form: exactly constant


def test_documented_quadratic_parameters_give_the_papers_metric():
    """a = 1/8 N/m^2, m1 = m2 = 1/2 kg -> M~ = diag(1, 4) (computed numerically)."""
    d = AntagonisticQuadratic(0.125, (0.5, 0.5))
    assert AntagonisticQuadratic.from_metric(1.0, 4.0).parameters() == d.parameters()
    for q in [(-7.47, 7.27), (-1.0, 30.0)]:
        Mt = pseudo_mass_matrix(d, q, NumericCoordinates(d))
        assert np.allclose(Mt, [[1.0, 0.0], [0.0, 4.0]], atol=1e-8)
    # the derivation for general equal inertias: M~ = diag(2 m, m / (2 c^2)), c = 2a
    d2 = AntagonisticQuadratic(0.7, (1.3, 1.3))
    c = 1.4
    assert np.allclose(pseudo_mass_matrix(d2, (0.0, 5.0), "numeric"),
                       np.diag([2 * 1.3, 1.3 / (2 * c * c)]), rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("W", [(1.0, 0.0, 4.0), (2.0, 0.5, 0.3), (0.5, -0.4, 1.0)])
def test_from_metric_realises_any_positive_definite_W(W):
    w11, w12, w22 = W
    d = AntagonisticQuadratic.from_metric(w11, w22, w12)
    assert np.allclose(pseudo_mass_matrix(d, (-3.0, 4.0), "numeric"),
                       [[w11, w12], [w12, w22]], rtol=1e-7, atol=1e-9)
    k0 = 2.5
    dc = AntagonisticCubic.from_metric(w11, w22, w12, stiffness=k0)
    q0 = NumericCoordinates(dc).inverse(0.7, k0)
    assert np.allclose(pseudo_mass_matrix(dc, q0, "numeric"), [[w11, w12], [w12, w22]],
                       rtol=1e-7, atol=1e-9)
    with pytest.raises(ProblemError, match="positive definite"):
        AntagonisticQuadratic.from_metric(1.0, 1.0, 2.0)


def test_cubic_design_violates_assumption_1(capsys):
    d = AntagonisticCubic()
    rep = assumption1_measure(d, BOX)
    # dS/dq's k-row scales as sqrt(k): at least the variation between the box's
    # stiffness extremes and its centre
    k_c = 0.5 * (BOX[1][0] + BOX[1][1])
    lower = (math.sqrt(BOX[1][1] / k_c) - 1) * 0.25 / np.linalg.norm(rep.jacobian_center, 2)
    assert rep.measure > 0.5 * lower > 0.01
    assert rep.metric_variation > rep.measure  # M~_22 ∝ 1/k varies faster than dS/dq
    # M~ = W only at the design stiffness
    Mt = pseudo_mass_matrix(d, NumericCoordinates(d).inverse(0.0, DEFAULT_POINT[1]))
    assert np.allclose(Mt, np.diag([1.0, 4.0]), atol=1e-7)
    with capsys.disabled():
        print(f"\n[assumption 1] cubic design over r̄ in {BOX[0]}, k in {BOX[1]}: "
              f"dS/dq varies by {rep.measure:.4f}, M~ by {rep.metric_variation:.4f} "
              f"(worst at {rep.worst_point})")


def test_force_is_linear_only_for_the_quadratic_law():
    for d, exact in [(AntagonisticQuadratic(), True), (AntagonisticCubic(), False)]:
        q = coordinates_for(d).inverse(0.2, 3.7)
        nl = force_nonlinearity(d, q, 2.5)
        assert (nl < 1e-12) if exact else (nl > 1e-3), (d.name, nl)


# --- 4. the physical plant ---------------------------------------------------------

@pytest.mark.parametrize("design", DESIGNS[:2], ids=IDS[:2])
def test_plant_at_rest_on_its_equilibrium_stays_there(design):
    plant = PhysicalPlant(design, Servo.from_bandwidth(design, 50.0), mass=1.0)
    y = plant.initial_state(0.4, 0.0, 0.4, 3.7)  # r = r̄, q = S^-1, at rest
    assert np.allclose(plant.derivatives(y, 0.0, 0.0), 0.0, atol=1e-9)
    out = plant.outputs(y, 0.0, 0.0)
    assert set(ACTUATOR_OUTPUTS) <= set(out)
    assert out["equilibrium"] == pytest.approx(0.4) and out["stiffness"] == pytest.approx(3.7)
    assert out["force"] == pytest.approx(0.0, abs=1e-9) and out["motor_power"] == 0.0


@pytest.mark.parametrize("design", DESIGNS[:2], ids=IDS[:2])
def test_plant_power_balance(design):
    """d/dt (kinetic + elastic energy) equals the motor power tau . q'."""
    plant = PhysicalPlant(design, Servo.from_bandwidth(design, 30.0), mass=1.3)
    y = list(plant.initial_state(0.1, 0.7, 0.4, 3.7, 0.5, -0.2))
    y[2] += 0.01
    y[5] -= 0.3  # servo errors
    tau = plant.torques(y, 0.5, -0.2)
    d = plant.derivatives(y, 0.5, -0.2, tau)
    r, v, q, qd = y[0], y[1], (y[2], y[3]), (y[4], y[5])
    m = design.inertia
    dE = 1.3 * v * d[1] + m[0] * qd[0] * d[4] + m[1] * qd[1] * d[5] \
        + design.output_reaction(q, r) * v + sum(a * b for a, b in zip(design.motor_load(q, r), qd))
    assert dE == pytest.approx(tau[0] * qd[0] + tau[1] * qd[1], rel=1e-12)


def test_servo_and_plant_reject_bad_input():
    d = AntagonisticQuadratic()
    with pytest.raises(ProblemError, match="kp"):
        Servo((1.0, -2.0), (1.0, 1.0))
    with pytest.raises(ProblemError, match="bandwidth"):
        Servo.from_bandwidth(d, 0.0)
    with pytest.raises(ProblemError, match="mass m"):
        PhysicalPlant(d, Servo.from_bandwidth(d, 10.0), mass=-1.0)
    with pytest.raises(ProblemError, match="coordinates kind 'exact'"):
        PhysicalPlant(d, Servo.from_bandwidth(d, 10.0), coordinates="exact")
    with pytest.raises(ProblemError, match="no closed-form"):
        coordinates_for(AntagonisticPowerLaw(2.5, 0.1), "analytic")


# --- 5. closing the loop -------------------------------------------------------------

@pytest.fixture(scope="module")
def duffing10() -> Problem:
    """The paper's Duffing case over 10 s with the quadratic design's W."""
    return problem_for_design(Problem(Motion.duffing(), horizon=10.0), AntagonisticQuadratic())


X3_NEAR_OPT = -0.1167  # near the paper's optimum; the sweep needs no exact optimum


def test_quadratic_run_force_is_linear_in_r_at_every_instant(duffing10, built_default):
    """The run is the compiled engine's (its states; the outputs are computed from them by
    the same PhysicalPlant as the scipy run's, which agrees to 1e-8:
    tests/test_compiled_physical.py)."""
    d = AntagonisticQuadratic()
    res = simulate_physical(duffing10, d, X3_NEAR_OPT, bandwidth=100.0, n_out=401,
                            engine="compiled")
    o = res.outputs
    lin = o["stiffness"] * (o["equilibrium"] - o["position"])
    assert np.allclose(o["force"], lin, rtol=1e-12, atol=1e-12 * np.abs(lin).max())
    for j in range(0, 401, 40):  # and linear over a range of r at that instant's q
        q = (o["motor_position_1"][j], o["motor_position_2"][j])
        assert force_nonlinearity(d, q, 2.5) < 1e-12
    assert res.spring_state.min() > 0  # the springs never went slack
    assert res.motor_work_per_motor >= res.motor_work > 0


def test_numeric_plant_path_agrees_with_the_closed_form(duffing10):
    d = AntagonisticQuadratic()
    short = duffing10.with_(horizon=2.0)
    a = simulate_physical(short, d, X3_NEAR_OPT, bandwidth=100.0, n_out=101)
    n = simulate_physical(short, d, X3_NEAR_OPT, bandwidth=100.0, n_out=101,
                          coordinates="numeric")
    assert np.allclose(a.outputs["position"], n.outputs["position"], atol=1e-6)
    assert n.motor_work == pytest.approx(a.motor_work, rel=1e-5)


@pytest.mark.slow
def test_stiffer_servo_approaches_the_ideal_model(duffing10, capsys, built_default):
    """The physical runs are the compiled engine's: it integrates the same plant by the same
    DOP853 step control and agrees with the scipy run to 1e-9 at these bandwidths
    (tests/test_compiled_physical.py); the scipy run at 300 rad/s takes about ten times as
    long."""
    d = AntagonisticQuadratic()
    rows = gain_sweep(duffing10, d, X3_NEAR_OPT, (30.0, 100.0, 300.0), engine="compiled")
    dev = [r["deviation_ideal"] for r in rows]
    assert all(b < 0.5 * a for a, b in zip(dev, dev[1:])), dev
    for key in ("equilibrium_error", "stiffness_error", "max_residual"):
        errs = [r[key] for r in rows]
        assert all(b < a for a, b in zip(errs, errs[1:])), (key, errs)
    # the ideal model itself follows the desired motion: deviations are the servo's
    ideal = simulate(duffing10, X3_NEAR_OPT)
    assert np.abs(ideal.h).max() < 1e-6
    with capsys.disabled():
        print("\n[gain sweep] quadratic design, Duffing, 10 s\n" + format_gain_table(rows))


@pytest.mark.slow
def test_inexact_design_departs_from_the_desired_motion(capsys):
    d = AntagonisticCubic()
    prob = problem_for_design(Problem(Motion.duffing(), horizon=5.0), d)
    quad = problem_for_design(Problem(Motion.duffing(), horizon=5.0), AntagonisticQuadratic())
    rc = gain_sweep(prob, d, X3_NEAR_OPT, (100.0,), coordinates="numeric")[0]
    rq = gain_sweep(quad, AntagonisticQuadratic(), X3_NEAR_OPT, (100.0,))[0]
    # same servo: the cubic's servo errors are alike, its force law adds a departure
    assert rc["equilibrium_error"] == pytest.approx(rq["equilibrium_error"], rel=0.2)
    assert rc["deviation_desired"] > rq["deviation_desired"]
    with capsys.disabled():
        print(f"\n[inexact] cubic design, 5 s, servo 100 rad/s: max |r - x1_desired| = "
              f"{rc['deviation_desired']:.4g} (quadratic: {rq['deviation_desired']:.4g})")


def test_motor_work_comparison(capsys, built_default):
    d = AntagonisticQuadratic()
    rows = motor_work_comparison(Problem(Motion.duffing(), horizon=10.0), d, bandwidth=100.0,
                                 n_out=401)
    by = {r["case"]: r for r in rows}
    assert set(by) == {"optimal", "first guess", "fixed stiffness"}
    assert by["optimal"]["J_ideal"] <= by["first guess"]["J_ideal"]
    for r in rows:
        assert math.isfinite(r["motor_work"]) and r["motor_work_per_motor"] >= r["motor_work"] > 0
    assert by["fixed stiffness"]["x3_0"] != by["optimal"]["x3_0"]
    with capsys.disabled():
        print("\n[motor work] quadratic design, Duffing, 10 s, servo 100 rad/s\n"
              + format_work_table(rows))


# --- 6. the CLI-facing functions --------------------------------------------------------

def test_get_design_builds_and_rejects_by_name():
    assert get_design("antagonistic-quadratic").parameters() == \
        AntagonisticQuadratic().parameters()
    d = get_design("antagonistic-quadratic", spring_constant="0.2", motor_inertia="0.3")
    assert d.spring_constant == 0.2 and d.inertia == (0.3, 0.3)
    d = get_design("antagonistic-cubic", w11=2, w22=1, stiffness=3)
    assert np.allclose(metric_from_design(d, stiffness=3.0), (2.0, 0.0, 1.0), atol=1e-8)
    bad = [({"name": "vsa-ii"}, "unknown design 'vsa-ii'"),
           ({"name": "antagonistic-cubic", "spring": 1}, "unknown parameter.*'spring'"),
           ({"name": "antagonistic-cubic", "spring_constant": "x"}, "spring_constant"),
           ({"name": "antagonistic-cubic", "spring_constant": -1}, "spring_constant a"),
           ({"name": "antagonistic-cubic", "inertia_2": 0}, "inertia_2"),
           ({"name": "antagonistic-quadratic", "w11": 1, "spring_constant": 1}, "not both"),
           ({"name": "antagonistic-quadratic", "w11": 1, "w22": 1, "w12": 2},
            "positive definite"),
           ({"name": "antagonistic-quadratic", "motor_inertia": 1, "inertia_1": 1}, "not both")]
    for kwargs, msg in bad:
        with pytest.raises(ProblemError, match=msg):
            get_design(**kwargs)


def test_metric_from_design_defaults_to_the_papers_W():
    assert np.allclose(metric_from_design(), (1.0, 0.0, 4.0), atol=1e-12)
    assert np.allclose(metric_from_design("antagonistic-cubic"), (1.0, 0.0, 4.0), atol=1e-8)
    w = metric_from_design("antagonistic-cubic", stiffness=2 * DEFAULT_POINT[1])
    assert w[2] == pytest.approx(2.0, rel=1e-7)  # M~_22 ∝ 1/k
    with pytest.raises(ProblemError, match="stiffness"):
        metric_from_design(stiffness=-1.0)


@pytest.mark.parametrize("name", ["antagonistic-quadratic", "antagonistic-cubic"])
def test_describe_design(name):
    info = describe_design(name, equilibrium=0.5, stiffness=4.0)
    assert info["design"] == name
    assert info["S"] == pytest.approx([0.5, 4.0], rel=1e-10)
    assert np.allclose(info["pseudo_mass_matrix"],
                       pseudo_mass_matrix(get_design(name), info["configuration"]))
    measure = info["assumption1"]["measure"]
    assert (measure < 1e-8) if name.endswith("quadratic") else (measure > 0.01)
    Problem(Motion.duffing(), metric=tuple(info["metric"]))  # usable as the metric
    text = format_design(info)
    assert "Assumption 1" in text and "M~" in text and name in text
    with pytest.raises(ProblemError, match="rbar_lo"):
        describe_design(name, box=(("a", 1), (1, 2)))


# --- 7. one source: the stdlib plant equations the FMUs pack --------------------------------

@pytest.mark.parametrize("design", [AntagonisticQuadratic(), AntagonisticCubic(),
                                    AntagonisticQuadratic(0.3, (0.7, 0.2))],
                         ids=["quadratic", "cubic", "quadratic-asym"])
@pytest.mark.parametrize("feedforward", [True, False])
def test_plant_equations_are_the_plant_bit_for_bit(design, feedforward):
    """plant_equations.power_law_rhs (what the PhysicalActuator FMUs integrate) is
    PhysicalPlant with the closed-form S, to the last bit."""
    from vsa_embody.designs import plant_equations as pe

    servo = Servo.from_bandwidth(design, 70.0, 0.8, spring_feedforward=feedforward)
    plant = PhysicalPlant(design, servo, mass=1.3, coordinates=design.closed_form_coordinates())
    params = pe.power_law_parameters(1.3, design.spring_constant, design.exponent,
                                     design.inertia, 70.0, 0.8, feedforward)
    assert params[4] == servo.kp and params[5] == servo.kd
    rng = np.random.default_rng(7)
    for _ in range(50):
        rb, k = rng.normal(0.0, 1.0), rng.uniform(0.5, 6.0)
        u = tuple(rng.normal(0.0, 0.5, 2))
        y = list(plant.initial_state(rng.normal(0.0, 1.0), rng.normal(), rb, k, *u))
        y[2:6] = [v + e for v, e in zip(y[2:6], rng.normal(0.0, 0.05, 4))]  # servo errors
        assert pe.power_law_initial_state(params, y[0], y[1], rb, k, *u)[4:] == \
            plant.initial_state(y[0], y[1], rb, k, *u)[4:]
        d, tau = pe.power_law_rhs(params, y, *u)
        assert d == plant.derivatives(y, *u) and tau == plant.torques(y, *u)
        out = plant.outputs(y, *u)
        assert pe.power_law_outputs(params, y, *u) == (
            out["equilibrium"], out["stiffness"], out["force"], out["motor_torque_1"],
            out["motor_torque_2"], out["motor_power"])


def test_closed_form_S_of_the_cubic_matches_its_numeric_S():
    d = AntagonisticCubic()
    cf, num = d.closed_form_coordinates(), NumericCoordinates(d)
    for rb, k in [(-2.0, 3.2), (0.3, 3.9), (2.3, 4.4)]:
        q = cf.inverse(rb, k)
        assert num.inverse(rb, k) == pytest.approx(q, rel=1e-11, abs=1e-11)
        assert np.allclose(num.jacobian(q), cf.jacobian(q), rtol=1e-7, atol=1e-9)
    with pytest.raises(InfeasibleError, match="stiffness k = 0.0 must be > 0"):
        cf.inverse(0.0, 0.0)
    with pytest.raises(InfeasibleError, match="q2 <= q1"):
        cf.S((1.0, 1.0))


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the overflow itself; the CLI hides these
def test_an_overflowing_design_says_so_instead_of_converged():
    """A spring constant so large that S overflows: S^-1 names the overflow and the design's
    parameters, not MINPACK's "The solution converged"."""
    from vsa_embody.designs.coordinates import NumericCoordinates
    with pytest.raises(InfeasibleError, match="S overflows") as info:
        NumericCoordinates(AntagonisticCubic(spring_constant=1e308)).inverse(-0.1, 3.68421)
    assert "converged" not in str(info.value).replace("did not converge", "")
