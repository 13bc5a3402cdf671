"""The Van der Pol cycle matched to the Duffing orbit (vsa_embody.simulate.matched_cycle),
checked independently of the fit: from a start off the cycle the motion settles on a cycle
with the orbit's period and range, and a perturbation falls by about e per period."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vsa_embody import Motion, Problem
from vsa_embody.errors import ProblemError
from vsa_embody.model import equations as eq
from vsa_embody.simulate.matched_cycle import matched_vanderpol, orbit_extent


def test_the_cycle_has_the_orbits_period_amplitude_and_rate() -> None:
    p = Problem(Motion.duffing())
    x_min, x_max, P = orbit_extent(p)
    assert x_min == pytest.approx(-2.0, abs=1e-9) and P == pytest.approx(3.5225, abs=1e-4)
    cyc = matched_vanderpol(p, rate=1.0)
    c = cyc.motion.coefficients
    start = cyc.x0 - 1.3 * cyc.amplitude                  # 30 % outside the cycle

    def f(_t, y):
        return [y[1], eq.phi(c, y[0], y[1])]

    def up(_t, y):
        return y[1]
    up.direction = 1.0
    sol = solve_ivp(f, (0.0, 10 * P), [start, 0.0], events=up, dense_output=True,
                    rtol=1e-10, atol=1e-10)
    lows = sol.y_events[0][:, 0]                          # x1 at each minimum
    assert np.diff(sol.t_events[0])[-1] == pytest.approx(P, rel=1e-5)
    t = np.linspace(9 * P, 10 * P, 4001)
    x1 = sol.sol(t)[0]
    assert x1.min() == pytest.approx(x_min, abs=1e-3)
    assert x1.max() == pytest.approx(x_max, abs=1e-3)
    gaps = np.abs(lows - x_min)
    ratio = gaps[3] / gaps[2]                             # near the cycle: linear decay
    assert ratio == pytest.approx(math.exp(-1.0), rel=0.1)
    with pytest.raises(ProblemError, match="conservative"):
        matched_vanderpol(p.with_(motion=cyc.motion))
