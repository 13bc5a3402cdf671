"""The strategies' motor work on the physical plant: the compiled pieces (vsa_physical_piece)
against the scipy run of the Python plant, on a short horizon with a pulse in it.

Both engines integrate the same system at rtol 1e-8; E_abs = ∫|τ·q'| dt has kinks that
blind either error control now and then (tests/test_compiled_physical.py), so they are held
to 1e-5 relative.  reembody exercises the law, the force and the tracking of x4* (the
14th state) that the other strategies leave out.
"""

from __future__ import annotations

import pytest

from vsa_embody import Motion, Problem
from vsa_embody.designs.registry import get_design
from vsa_embody.errors import ProblemError
from vsa_embody.simulate.disturbance import Disturbance
from vsa_embody.simulate.strategies import make_strategy, physical_strategy

X3_0 = -0.11667
TOL = {"rtol": 1e-8, "atol": 1e-9}


def test_compiled_pieces_agree_with_the_reference(built_default) -> None:
    p = Problem(Motion.duffing(), horizon=0.7)
    d = Disturbance("pulse", 2.0, 0.2, 0.1)
    s = make_strategy("reembody", p, X3_0)
    s.t_on, s.new_start = d.end, (float("nan"), 1.1 * s.x4_0)  # its decision: a stiffer k
    design = get_design("antagonistic-quadratic")
    ref = physical_strategy(s, d, design, engine="reference", **TOL)
    fast = physical_strategy(s, d, design, engine="compiled", **TOL)
    assert fast == pytest.approx(ref, rel=1e-5)
    paper = physical_strategy(make_strategy("paper", p, X3_0), d, design, engine="compiled",
                              **TOL)
    assert ref > 0 and abs(fast - paper) > 1e-3 * ref   # the tracking moved the motors
    with pytest.raises(ProblemError, match="unknown engine 'fmu'"):
        physical_strategy(s, d, design, engine="fmu")
