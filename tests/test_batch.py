"""Batched engine agrees with the per-point reference."""

from __future__ import annotations

import numpy as np
import pytest

from vsa_embody.model.problem import COST_PRESETS, Motion, Problem
from vsa_embody.simulate.batch import batch_costs
from vsa_embody.simulate.compiled import compiled_run
from vsa_embody.simulate.reference import simulate


@pytest.mark.slow
@pytest.mark.parametrize("fixed", [False, True])
def test_batched_and_per_point_costs_agree(duffing, fixed, engine_models):
    """The per-point yardstick is the compiled engine's run at the reference's default
    tolerances (rtol 1e-10, the same DOP853 in C): at these points it gives the scipy
    reference's J to 2e-12 (measured; 1e-9 on this case in tests/test_compiled_engine.py),
    far below the 1e-4 asserted, in milliseconds where a scipy run of the 100 s takes
    about a second."""
    p = duffing.with_(fixed_stiffness=fixed)
    xs = np.linspace(-1.9, 3.0, 41)
    b = batch_costs(p, xs)
    assert b.feasible.all()
    for i in range(0, 41, 8):
        r = compiled_run(p, xs[i], models=engine_models).raise_for_status()
        assert b.J[i] == pytest.approx(r.J, rel=1e-4)
        assert b.cost(COST_PRESETS["eq13"])[i] == pytest.approx(
            r.cost(COST_PRESETS["eq13"]), rel=1e-4)


def test_batch_marks_infeasible_candidates_with_time():
    p = Problem(Motion.polynomial([1.0, 0.0, -4.0]), x1_0=0.0, x2_0=0.0, horizon=5.0,
                metric=(1.0, 0.0, 1.0))
    xs = np.array([-1.0, 0.0, 0.5, 2.0, 5.0])
    b = batch_costs(p, xs)
    # x3 <= x1 gives x4 <= 0 or undefined: infeasible at t = 0
    assert list(b.feasible) == [False, False, True, False, False]
    assert b.failure_time[0] == 0 and b.failure_time[1] == 0
    assert b.failure_time[3] == pytest.approx(1.03912, abs=1e-3)
    assert np.isinf(b.J[[0, 1, 3, 4]]).all()
    ref = simulate(p, 0.5, n_out=2)
    assert b.J[2] == pytest.approx(ref.J, rel=1e-6)
