"""The Python twin of the two-FMU loop with the periodic null-space input v.

``sampled_loop_with_v`` computes our master's scheme with VsaActuator and
EmbodimentController: the same J to rounding under either ordering, with v at the motion's
phase (the controller's ``v_motion_phase``, default) or at the clock, so the loop's error
against the reference replay is the scheme's, second order in the step (the paper case over
100 s: benchmarks/bench_periodic_loop.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from vsa_embody import Motion, Problem
from vsa_embody.app.bound import fmu_parameter_set
from vsa_embody.cosim.master import cosimulate
from vsa_embody.errors import ProblemError
from vsa_embody.problem1.periodic import PeriodicInput, sampled_loop_with_v
from vsa_embody.simulate.reference import simulate

HORIZON = 4.0
X3_0 = -0.05


@pytest.fixture(scope="module")
def case():
    """A smooth 20-harmonic v on the paper's Duffing case and the FMUs' v parameters."""
    p = Problem(Motion.duffing(), horizon=HORIZON)
    rng = np.random.default_rng(5)
    k = np.arange(1, 21)
    periodic = PeriodicInput(period=3.5225, a0=0.02, a=0.1 * rng.normal(size=20) / k ** 2,
                             b=0.1 * rng.normal(size=20) / k ** 2, fit_rms=0.0, v_rms=0.0)
    x4_0 = p.stiffness_on_manifold(X3_0)
    study = type("S", (), {"optimum": type("O", (), {"problem": p, "x3_0": X3_0,
                                                      "x4_0": x4_0}), "cost": "reported"})
    values = fmu_parameter_set(study, periodic)
    return p, periodic, x4_0, {n: v for n, v in values.items() if n.startswith("v_")}


@pytest.mark.fmu
@pytest.mark.native
def test_twin_is_the_two_fmu_loop_and_second_order(models, case) -> None:
    p, periodic, x4_0, v_only = case
    twin = {phase: sampled_loop_with_v(p, X3_0, x4_0, periodic, step=1e-2, phase=phase)[0]
            for phase in ("motion", "clock")}
    runs = (("gauss-seidel", True), ("jacobi", True), ("gauss-seidel", False))
    for ordering, motion_phase in runs:
        J = cosimulate(p, X3_0, x4_0, step=1e-2, fmus="native", models_dir=models,
                       controller_parameters={**v_only, "v_motion_phase": motion_phase},
                       ordering=ordering).J
        assert abs(J / twin["motion" if motion_phase else "clock"] - 1) <= 1e-9, ordering
    assert twin["motion"] != twin["clock"]
    # so the loop's error is the twin's: second order in the step
    J_ref = simulate(p, X3_0, x4_0, null_input=periodic).J
    J_half = sampled_loop_with_v(p, X3_0, x4_0, periodic, step=5e-3, phase="motion")[0]
    assert 3.5 < (twin["motion"] / J_ref - 1) / (J_half / J_ref - 1) < 4.5


def test_v_at_the_motion_phase_matches_the_clock_on_a_short_horizon(case) -> None:
    p, periodic, x4_0, _ = case
    J_clock = sampled_loop_with_v(p, X3_0, x4_0, periodic, step=4e-2)[0]
    J_motion = sampled_loop_with_v(p, X3_0, x4_0, periodic, step=4e-2, phase="motion")[0]
    # the motion lags the clock by O(step^2 t): J moves by less than 1e-4 here
    assert J_motion != J_clock and abs(J_motion / J_clock - 1) <= 1e-4
    with pytest.raises(ProblemError, match="unknown phase 'state'; choose clock or motion"):
        sampled_loop_with_v(p, X3_0, x4_0, periodic, step=4e-2, phase="state")
