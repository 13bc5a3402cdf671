"""Several optimisations side by side, their compiled simulations in one C call per round.

A sweep task holds a chunk of grid points, and each point is two optimisations (variable
and fixed stiffness).  Each optimiser is sequential (a bracketing grid, then Brent one
candidate at a time), but the points are independent.  :func:`optimize_many` runs every
optimisation of the chunk in a thread of its own, with the same code as
:func:`vsa_embody.search.methods.optimize`; when every optimisation still running waits for
the cost of its candidates, the candidates of all of them go to the compiled engine in one
call (:func:`vsa_embody.simulate.compiled.compiled_multi`), and each gets its own answer.

The results are those of :func:`~vsa_embody.search.methods.optimize` run one by one: a
compiled run depends on its problem and candidate only, so which candidates share a call
changes nothing but the number of calls.  The threads never compute at the same time (a
round starts when all of them wait), so the GIL costs nothing; the C call itself runs
without it.  Jobs on another engine than ``compiled`` run one after the other, as they
would alone.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..model.problem import Problem
from .engines import ROUTE, resolve_engine
from .methods import EmbodimentResult, optimize

#: Most optimisations that share rounds at once (a thread each); more run in waves.
MAX_PARALLEL = 256


@dataclass
class Job:
    """One optimisation: ``optimize(problem, method, **options)``."""

    problem: Problem
    method: str = "minimize"
    options: dict = field(default_factory=dict)


@dataclass
class LockstepStats:
    """What :func:`optimize_many` did: ``calls`` to the C engine and the ``candidates``
    they ran (with ``rounds`` = calls, and the candidates per call on average)."""

    calls: int = 0
    candidates: int = 0


class _Rounds:
    """Collects the candidate requests of the running jobs; when every live job waits, runs
    them all in one :func:`compiled_multi` call (on the thread that completed the round)."""

    def __init__(self, live: int, stats: LockstepStats) -> None:
        self._cv = threading.Condition()
        self._live = live
        self._waiting: list[dict] = []
        self.stats = stats

    def request(self, problem: Problem, xs: list[float], options: dict) -> np.ndarray:
        slot: dict = {"problem": problem, "xs": xs, "options": options, "done": False}
        with self._cv:
            self._waiting.append(slot)
            self._run_if_complete()
            while not slot["done"]:
                self._cv.wait()
        if "error" in slot:
            raise slot["error"]
        return slot["J"]

    def leave(self) -> None:
        with self._cv:
            self._live -= 1
            self._run_if_complete()

    def _run_if_complete(self) -> None:
        if not self._waiting or len(self._waiting) < self._live:
            return
        slots, self._waiting = self._waiting, []
        try:
            J = _run_round(slots)
        except BaseException as exc:  # e.g. a bad option: each waiting job raises it
            for s in slots:
                s["error"], s["done"] = exc, True
        else:
            start = 0
            for s in slots:
                s["J"], s["done"] = J[start:start + len(s["xs"])], True
                start += len(s["xs"])
            self.stats.calls += 1
            self.stats.candidates += start
        self._cv.notify_all()


def _run_round(slots: list[dict]) -> np.ndarray:
    from ..simulate.compiled import compiled_multi
    problems = [s["problem"] for s in slots]
    which = np.concatenate([np.full(len(s["xs"]), k) for k, s in enumerate(slots)])
    xs = np.concatenate([np.asarray(s["xs"], dtype=float) for s in slots])
    opts = [s["options"] for s in slots]
    models = {str(o.get("models")) for o in opts}
    if len(models) > 1:
        raise ValueError(f"jobs of one round use different models folders: {sorted(models)}")
    return compiled_multi(problems, which, xs, rtol=[o.get("rtol") for o in opts],
                          atol=[o.get("atol") for o in opts],
                          max_steps=[o.get("max_steps") for o in opts],
                          models=opts[0].get("models")).J


def _is_compiled(job: Job) -> bool:
    options = dict(job.options)
    return resolve_engine(options.pop("engine", None), "reference", options) == "compiled"


def optimize_many(jobs: Sequence[Job], stats: LockstepStats | None = None
                  ) -> list[EmbodimentResult | Exception]:
    """Run every job (:func:`~vsa_embody.search.methods.optimize`), in lockstep rounds on
    the compiled engine; returns, in job order, each result or the exception it raised
    (an :class:`~vsa_embody.errors.InfeasibleError` for an infeasible problem, ...)."""
    stats = LockstepStats() if stats is None else stats
    results: list[EmbodimentResult | Exception | None] = [None] * len(jobs)
    together = [i for i, job in enumerate(jobs) if _is_compiled(job)]
    alone = set(range(len(jobs))) - set(together)
    for i in sorted(alone):
        results[i] = _run_one(jobs[i])
    for start in range(0, len(together), MAX_PARALLEL):
        wave = together[start:start + MAX_PARALLEL]
        if len(wave) == 1:
            results[wave[0]] = _run_one(jobs[wave[0]])
            continue
        rounds = _Rounds(len(wave), stats)
        threads = [threading.Thread(target=_run_in_rounds, args=(jobs[i], i, rounds, results),
                                    daemon=True) for i in wave]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    return results  # type: ignore[return-value]


def _run_one(job: Job) -> EmbodimentResult | Exception:
    try:
        return optimize(job.problem, job.method, **job.options)
    except Exception as exc:
        return exc


def _run_in_rounds(job: Job, i: int, rounds: _Rounds, results: list) -> None:
    ROUTE.compiled = rounds.request
    try:
        results[i] = _run_one(job)
    finally:
        ROUTE.compiled = None
        rounds.leave()


__all__ = ["MAX_PARALLEL", "Job", "LockstepStats", "optimize_many"]
