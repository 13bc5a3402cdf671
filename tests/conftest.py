"""Shared fixtures: the paper's problems."""

from __future__ import annotations

import pytest

from vsa_embody.problem import Motion, Problem


@pytest.fixture
def duffing() -> Problem:
    """The paper's Duffing case (Table 1), reported cost."""
    return Problem(Motion.duffing(1.0, -2.0, 3.0), mass=1.0, x1_0=-2.0, x2_0=0.0,
                   metric=(1.0, 0.0, 4.0), horizon=100.0, cost="reported")
