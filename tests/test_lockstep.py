"""Optimisations side by side (vsa_embody.search.lockstep): one compiled C call per round
for all of them, and exactly the results of optimize() run one by one."""

from __future__ import annotations

import numpy as np
import pytest

from vsa_embody import Motion, Problem
from vsa_embody.errors import InfeasibleError
from vsa_embody.search.lockstep import Job, LockstepStats, optimize_many
from vsa_embody.search.methods import optimize
from vsa_embody.simulate.compiled import compiled_batch, compiled_multi

OPTS = {"rtol": 1e-6, "atol": 1e-9, "grid_points": 5, "xatol": 1e-4}


def _problem(gamma: float, x1_0: float, mass: float = 1.0, fixed: bool = False) -> Problem:
    return Problem(Motion.duffing(1.0, -2.0, gamma), mass=mass, x1_0=x1_0, x2_0=0.0,
                   metric=(1.0, 0.0, 4.0), horizon=2.0, cost="reported",
                   fixed_stiffness=fixed)


def test_compiled_multi_gives_each_candidate_its_own_problems_result(built_default):
    a, b = _problem(3.0, -2.0), _problem(2.0, -1.5, mass=0.7, fixed=True)
    xa, xb = np.array([-2.2, -1.8]), np.array([-1.7, -1.4, -1.0])
    multi = compiled_multi([a, b], [1, 0, 1, 0, 1], [xb[0], xa[0], xb[1], xa[1], xb[2]],
                           rtol=1e-8, atol=1e-10)
    alone_a = compiled_batch(a, xa, rtol=1e-8, atol=1e-10)
    alone_b = compiled_batch(b, xb, rtol=1e-8, atol=1e-10)
    assert list(multi.J[[1, 3]]) == list(alone_a.J)  # bit for bit: independent runs
    assert list(multi.J[[0, 2, 4]]) == list(alone_b.J)
    assert list(multi.status[[0, 2, 4]]) == list(alone_b.status)


def test_optimize_many_equals_optimize_one_by_one(built_default):
    problems = [_problem(3.0, -2.0), _problem(2.0, -1.5), _problem(3.0, -1.0, mass=0.5)]
    jobs = [Job(p.with_(fixed_stiffness=f), "minimize", OPTS) for p in problems
            for f in (False, True)]
    jobs.append(Job(_problem(0.0, 0.0), "minimize", OPTS))  # phi(x1°) = 0: infeasible
    stats = LockstepStats()
    together = optimize_many(jobs, stats)
    alone = [optimize(j.problem, j.method, **j.options) for j in jobs[:-1]]
    for a, b in zip(alone, together[:-1], strict=True):
        assert (b.x3_0, b.J, b.evaluations, b.path) == (a.x3_0, a.J, a.evaluations, a.path)
    assert isinstance(together[-1], InfeasibleError)
    with pytest.raises(InfeasibleError):
        optimize(jobs[-1].problem, "minimize", **OPTS)
    # every candidate ran once; an optimisation asks once for its grid, then once per new
    # Brent candidate, and a round serves one request of each: as many C calls as the
    # longest optimisation asks, not their sum
    assert stats.candidates == sum(a.evaluations for a in alone)
    requests = [1 + a.evaluations - OPTS["grid_points"] for a in alone]
    assert stats.calls == max(requests) < sum(requests) / 2
