"""The restore strategy inside the FMUs: ``restore_gain`` κ and ``restore_energy`` E_d.

EmbodiedActuator and EmbodimentController build the energy-shaped phĩ = phi − κ x2 (E − E_d)
from their own c<i>, c<i>_<j> (``equations.restore_coefficients``), so restore runs on the
paper's Duffing case, whose phĩ has an x1^4 x2 term beyond the c<i>_<j>.  An fmpy run of
EmbodiedActuator under a pulse agrees with the library's run of the strategy (J, the
settling time); the two-FMU loop, native and pythonfmu, runs the same law within its step's
error; κ = 0 is the law of phi whatever E_d.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from fmpy import simulate_fmu

from vsa_embody import Motion, Problem
from vsa_embody.cosim.disturbance import fmu_disturbed
from vsa_embody.cosim.master import cosimulate
from vsa_embody.simulate.disturbance import Disturbance, desired_energy
from vsa_embody.simulate.strategies import (
    Strategy,
    fmu_law,
    make_strategy,
    restore_coefficients,
    run_strategy,
    settle_time,
)

pytestmark = [pytest.mark.fmu, pytest.mark.native]

X3_0 = -0.11667            # the paper's embodiment of the Duffing case
OUT = ["position", "velocity", "equilibrium", "stiffness", "cost"]


def test_restore_runs_in_the_embodied_actuator_on_the_duffing_case(models) -> None:
    p = Problem(Motion.duffing(), horizon=6.0)
    s = make_strategy("restore", p, X3_0, restore_rate=4.0)
    d = Disturbance("pulse", 1.5, 1.005, 0.1)     # off the 0.01 s step grid
    ref = run_strategy(s, d, n_out=121, rtol=1e-9, atol=1e-11)
    problem, restore = fmu_law(s)
    assert restore == (s.kappa, s.E_d) and restore[0] > 0 and problem.motion == p.motion
    run = fmu_disturbed(problem, X3_0, d, models / "native" / "EmbodiedActuator.fmu",
                        step=0.01, n_out=121, restore=restore)
    assert np.max(np.abs(run.x - ref.x)) < 1e-6
    assert abs(run.J / ref.J - 1) < 1e-6
    settle_ref = settle_time(ref, d.end)
    settle_fmu = settle_time(SimpleNamespace(t=run.t, energy=run.energy, E_d=s.E_d), d.end)
    assert settle_ref < 4.0 and settle_fmu == settle_ref
    assert abs(ref.energy[23] / s.E_d - 1) > 0.05        # the pulse moved E by > 5 %


def _off_energy_case():
    """The Duffing case started on its orbit with E_d 10 % above the start's energy: the
    restore law drives E up to E_d without a pulse (the library's Strategy for it)."""
    p = Problem(Motion.duffing(), horizon=3.0)
    x4_0 = p.stiffness_on_manifold(X3_0)
    E_d = 1.1 * float(desired_energy(p, p.x1_0, p.x2_0))
    kappa = 0.1
    s = Strategy("restore", p, X3_0, x4_0, E_d, kappa=kappa,
                 law_coefficients=restore_coefficients(p.motion.coefficients, kappa, E_d))
    return p, s, {"restore_gain": kappa, "restore_energy": E_d}


def test_two_fmu_loop_runs_restore_within_its_step_error(models) -> None:
    p, s, restore = _off_energy_case()
    ref = run_strategy(s, Disturbance("pulse", 0.0, 1.0, 0.1), n_out=2)
    lp = p.with_(stabilisation=s.restore_lambda)
    J, E = {}, {}
    for kind in ("native", "python"):
        r = cosimulate(lp, X3_0, s.x4_0, step=0.01, fmus=kind, models_dir=models,
                       controller_parameters=restore)
        J[kind] = r.J
        E[kind] = float(desired_energy(p, r.result["position"][-1],
                                       r.result["velocity"][-1]))
    assert abs(J["native"] / ref.J - 1) < 1e-3
    assert abs(E["native"] - ref.energy[-1]) < 1e-3 * s.E_d
    assert abs(ref.energy[-1] / s.E_d - 1) < 0.5 * abs(ref.energy[0] / s.E_d - 1)  # restoring
    assert abs(J["python"] - J["native"]) < 1e-9 * J["native"]


def test_fmi3_runs_restore_as_fmi2(models) -> None:
    _p, s, restore = _off_energy_case()
    runs = [simulate_fmu(str(models / kind / "EmbodiedActuator.fmu"), stop_time=1.0,
                         step_size=0.05, start_values={**restore,
                                                       "equilibrium_start": X3_0,
                                                       "stabilisation": s.restore_lambda},
                         output=OUT) for kind in ("native", "native3")]
    for name in OUT:
        np.testing.assert_array_equal(runs[0][name], runs[1][name])


@pytest.mark.parametrize("kind", ["native", "python"])
def test_zero_gain_is_the_law_of_phi_bit_for_bit(models, kind) -> None:
    """restore_gain = 0 runs phi's own table: E_d changes nothing, bit for bit."""
    name = "EmbodiedActuator" if kind == "native" else "EmbodimentController"
    out = OUT if kind == "native" else ["equilibrium_rate", "stiffness_rate", "cost"]
    fmu = str(models / kind / f"{name}.fmu")
    plain = simulate_fmu(fmu, stop_time=0.5, step_size=0.05, output=out)
    ignored = simulate_fmu(fmu, stop_time=0.5, step_size=0.05, output=out,
                           start_values={"restore_gain": 0.0, "restore_energy": 7.5})
    for n in out:
        np.testing.assert_array_equal(plain[n], ignored[n])


def test_restore_of_a_velocity_dependent_phi_is_its_shaped_table(models) -> None:
    """A Van der Pol phi with restore_gain, restore_energy runs as the FMU given phĩ's
    table itself as c<i>, c<i>_<j> (it fits them: 4 rows), Φ from phi(x1, 0)."""
    from vsa_embody.cosim.wiring import phi_parameters
    from vsa_embody.model import equations as eq
    vdp = eq.vanderpol_coefficients(0.8, 1.3)
    kappa, E_d = 0.3, 2.5
    shaped = phi_parameters(Motion.polynomial(eq.restore_coefficients(vdp, kappa, E_d)))
    base = {"position_start": 2.0, "velocity_start": 0.5, "equilibrium_start": 0.5,
            "stabilisation": 2.0}
    fmu = str(models / "native" / "EmbodiedActuator.fmu")
    runs = [simulate_fmu(fmu, stop_time=1.0, step_size=0.05, output=OUT, start_values={
        **base, **values}) for values in (
        {**phi_parameters(Motion.polynomial(vdp)), "restore_gain": kappa,
         "restore_energy": E_d}, shaped)]
    assert shaped["c2_1"] != vdp[2][1] and shaped["c0_3"] == -kappa / 2
    for name in OUT:
        np.testing.assert_allclose(runs[0][name], runs[1][name], rtol=1e-13, atol=1e-13)
