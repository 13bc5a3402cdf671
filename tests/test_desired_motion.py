"""The desired motion for the optimisers (vsa_embody.search.motion): the compiled engine's
integration against the reference's solve_ivp, the memo, and the optimisers' results.

The search interval of ``scan``/``minimize`` is the range of x1 over the motion and the line
search starts at its mean.  The bracket only needs them to far less than ``xatol`` (1e-6 m),
but the two integrators take the same DOP853 steps, so they are held to round-off: the range
and the mean to 1e-12 m, every sample to 1e-9 m (the difference of two accurate solutions
of a 100 s oscillation, at rtol 1e-10).
"""

from __future__ import annotations

import numpy as np
import pytest

from vsa_embody.errors import InfeasibleError, ProblemError
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.search import methods, motion
from vsa_embody.simulate import compiled
from vsa_embody.simulate.reference import desired_mean, desired_motion

PAPER = Problem(Motion.duffing(1.0, -2.0, 3.0))
CASES = {
    "paper": PAPER,
    "harmonic": Problem(Motion.harmonic(2.0), x1_0=0.5, x2_0=-0.3, horizon=7.0),
    "polynomial": Problem(Motion.polynomial([0.4, -1.0, 0.2, -0.5]), x1_0=1.0, horizon=12.0),
}


@pytest.fixture(autouse=True)
def fresh_memo():
    motion.clear_cache()
    yield
    motion.clear_cache()


@pytest.mark.parametrize("name", CASES)
def test_compiled_motion_matches_solve_ivp(built_default, name):
    p = CASES[name]
    t_ref, x1_ref, x2_ref = desired_motion(p, n_out=motion.RANGE_SAMPLES)
    m = compiled.compiled_desired_motion(p, t_ref, rtol=1e-10, atol=1e-12, models=built_default)
    assert np.max(np.abs(m.x1 - x1_ref)) < 1e-9
    assert np.max(np.abs(m.x2 - x2_ref)) < 1e-9
    lo, hi = motion.motion_range(p, "compiled")
    ref_lo, ref_hi = motion.motion_range(p, "reference")
    assert (lo, hi) == pytest.approx((ref_lo, ref_hi), abs=1e-12)
    assert (ref_lo, ref_hi) == (float(x1_ref.min()), float(x1_ref.max()))
    assert motion.motion_mean(p, "compiled") == pytest.approx(desired_mean(p), abs=1e-12)
    assert motion.motion_mean(p, "reference") == desired_mean(p)


def test_compiled_is_the_source_where_built(built_default):
    assert motion.motion_source() == "compiled"


def test_the_memo_never_returns_another_problems_motion(built_default):
    short = PAPER.with_(horizon=1.0)  # x1 still rising: the range depends on every number
    base = motion.motion_range(short)
    changed = [short.with_(x1_0=-1.5), short.with_(x2_0=0.25), short.with_(horizon=0.8),
               short.with_(motion=Motion.duffing(1.0, -2.0, 2.5))]
    for p in changed:
        got = motion.motion_range(p)
        assert got != base
        _, x1, _ = desired_motion(p, n_out=motion.RANGE_SAMPLES)
        assert got == pytest.approx((x1.min(), x1.max()), abs=1e-12)
        assert motion.motion_mean(p) == pytest.approx(desired_mean(p), abs=1e-12)
    # the same motion under another mass, metric or cost shares the entry
    assert motion.motion_range(short.with_(mass=2.0, cost="eq13")) == base
    assert motion._range.cache_info().currsize == 1 + len(changed)


@pytest.mark.parametrize("fixed", [False, True])
def test_optimisers_do_not_depend_on_the_motions_source(built_default, monkeypatch, fixed):
    """minimize and the line search end at the same optimum, to the reproduction table's
    digits, whichever integrator gave their interval and first guess."""
    p = PAPER.with_(fixed_stiffness=fixed)
    results = {}
    for source in ("compiled", "reference"):
        monkeypatch.setattr(motion, "motion_source", lambda source=source: source)
        results[source] = (methods.minimize(p, engine="compiled"),
                           methods.linesearch(p, engine="compiled"))
    for new, old in zip(results["compiled"], results["reference"], strict=True):
        assert new.evaluations == old.evaluations
        assert round(new.x3_0, 5) == round(old.x3_0, 5)
        assert new.J == pytest.approx(old.J, rel=1e-9)
        assert new.extra.get("bounds") == pytest.approx(old.extra.get("bounds"), abs=1e-12)


def test_bad_sample_times_and_a_diverging_motion(built_default):
    with pytest.raises(ProblemError, match="t_eval must be ascending times in"):
        compiled.compiled_desired_motion(PAPER, [0.0, 200.0], models=built_default)
    with pytest.raises(ProblemError, match="t_eval must be ascending"):
        compiled.compiled_desired_motion(PAPER, [2.0, 1.0], models=built_default)
    blow_up = Problem(Motion.polynomial([0.0, 0.0, 1.0]), x1_0=1.0, horizon=5.0)  # x1'' = x1²
    with pytest.raises(InfeasibleError, match="desired motion could not be integrated"):
        compiled.compiled_desired_motion(blow_up, with_mean=True, models=built_default)


@pytest.mark.parametrize("horizon", [0.3, 1.7, 9.99])
def test_samples_at_both_ends_of_the_horizon(built_default, horizon):
    """t = 0 and t = T are sampled too (T ends the last step, however that step is cut)."""
    p = PAPER.with_(horizon=horizon)
    m = compiled.compiled_desired_motion(p, [0.0, horizon], rtol=1e-10, atol=1e-12,
                                         models=built_default)
    _, x1, x2 = desired_motion(p, n_out=2)
    assert m.x1[0] == p.x1_0 and m.x2[0] == p.x2_0
    assert (m.x1[1], m.x2[1]) == pytest.approx((x1[1], x2[1]), abs=1e-9)
