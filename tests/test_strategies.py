"""The strategies after a disturbance (vsa_embody.simulate.strategies), on short horizons."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vsa_embody import Motion, Problem
from vsa_embody.errors import ProblemError
from vsa_embody.simulate.disturbance import Disturbance
from vsa_embody.simulate.strategies import make_strategy, pulse_for, run_strategy, settle_time

X3_0 = -0.11667


@pytest.fixture(scope="module")
def case():
    p = Problem(Motion.duffing(), horizon=14.0)
    return p, pulse_for(p, X3_0, 0.2, 2.0, 0.1)


def test_the_pulse_adds_the_energy_asked_for_and_the_paper_law_keeps_it(case) -> None:
    p, d = case
    run = run_strategy(make_strategy("paper", p, X3_0), d, n_out=1401)
    after = run.t >= d.end
    assert abs(run.energy[after][0] / run.E_d - 1.2) < 1e-6
    assert np.ptp(run.energy[after]) < 1e-6          # the new level set, for good
    assert math.isinf(settle_time(run, d.end))


def test_restore_is_the_paper_law_undisturbed_and_brings_E_back(case) -> None:
    p, d = case
    quiet = Disturbance("pulse", 0.0, d.start, d.duration)
    J_paper = run_strategy(make_strategy("paper", p, X3_0), quiet, n_out=2).J
    J_restore = run_strategy(make_strategy("restore", p, X3_0), quiet, n_out=2).J
    assert abs(J_restore / J_paper - 1) < 1e-8
    run = run_strategy(make_strategy("restore", p, X3_0, restore_rate=3.0), d, n_out=1401)
    settle = settle_time(run, d.end)
    assert 0 < settle < p.horizon - d.end
    assert abs(run.energy[-1] / run.E_d - 1) < 0.01
    with pytest.raises(ProblemError, match="unknown strategy 'wait'"):
        make_strategy("wait", p, X3_0)
