"""Cost evaluation engines: J(x3°) for the optimizers.

An optimizer only asks "what does the candidate x3° cost?".  A
:class:`CostEvaluator` answers with one of the simulation engines, counts the
simulations, caches repeated candidates and records the path, and turns an
infeasible candidate into an infinite cost.

Engines:
    ``reference``: one :func:`vsa_embody.simulate.reference.simulate` per candidate.
    ``batch``: :func:`vsa_embody.simulate.batch.batch_costs`, all candidates at once.
    ``compiled``: the compiled closed loop (:mod:`vsa_embody.simulate.compiled`), all
        candidates in one C call; same integrator and tolerances as ``reference``.
        ``native`` is a deprecated name of it (a :class:`DeprecationWarning`).
    ``fmu``: a co-simulation of the FMUs per candidate (:class:`vsa_embody.cosim.CosimRunner`).

The first three are the core's own.  ``fmu`` is an adapter's: the core never imports the
co-simulation (the layers contract in pyproject.toml forbids it).  The package root, which
sits above every layer, names the adapters' engines in
:data:`vsa_embody.ENGINE_PLUGINS` (``{name: "module:factory"}``, the form of an entry
point), and :func:`plugin_factory` imports one the first time a candidate is costed with
it.  A factory takes ``(problem, **engine_options)`` and returns a
:class:`CandidateEngine`.

:func:`default_engine` picks ``compiled`` where it is built, else the pure-Python
engine of each optimiser (``reference``, or ``batch`` for scans), and says once
why it fell back.
"""

from __future__ import annotations

import functools
import importlib
import logging
import math
import threading
from collections.abc import Callable
from typing import Protocol

import numpy as np

from .. import ENGINE_PLUGINS
from ..errors import InfeasibleError, ProblemError
from ..model.problem import Problem
from ..settings import canonical, setting

#: Every engine by name (the registry's choices): the core's, then the adapters'
#: (:data:`vsa_embody.ENGINE_PLUGINS`).
ENGINES = setting("engine").choices
#: The engines the core computes itself.
CORE_ENGINES = tuple(e for e in ENGINES if e not in ENGINE_PLUGINS)
#: Options of the compiled engine (:func:`vsa_embody.simulate.compiled.compiled_batch`).
COMPILED_OPTIONS = ("rtol", "atol", "max_steps", "threads", "models")

_log = logging.getLogger("vsa_embody")
_fallback_reported: set[str] = set()
#: Where this thread's compiled candidates go when set (``ROUTE.compiled``): a callable
#: ``(problem, xs, options) -> J array``.  :mod:`.lockstep` sets it so that optimisations
#: running side by side share one C call per round.
ROUTE = threading.local()


def default_engine(fallback: str = "reference", models=None) -> str:
    """The engine an optimiser uses when none is named: ``compiled`` where it is built
    (:func:`vsa_embody.simulate.compiled.availability`), else ``fallback``.

    The first fallback of a process logs a warning saying why (the engine is not
    built, e.g. no C compiler), so a slow run is never a silent surprise.
    """
    from ..simulate.compiled import availability
    ok, reason = availability(models)
    if ok:
        return "compiled"
    if reason not in _fallback_reported:
        _fallback_reported.add(reason)
        _log.warning("%s; using the %s engine", reason, fallback)
    return fallback


def resolve_engine(engine: str | None, fallback: str, options: dict) -> str:
    """``engine`` if named (a deprecated name replaced, with a warning), else
    :func:`default_engine` for the models folder in ``options``."""
    if engine is None:
        return default_engine(fallback, options.get("models"))
    return canonical("engine", engine)


class CandidateEngine(Protocol):
    """What an adapter's engine factory returns: one candidate's cost at a time."""

    def cost(self, x3_0: float) -> float:
        """J at x3° (x4° from the manifold); raises InfeasibleError where infeasible."""

    def close(self) -> None:
        """Release what the engine holds (e.g. extracted FMUs)."""


@functools.cache
def plugin_factory(engine: str) -> Callable[..., CandidateEngine]:
    """The factory of the adapter engine ``engine``, imported from its
    :data:`vsa_embody.ENGINE_PLUGINS` entry (``"module:attribute"``) on first use."""
    module, _, attribute = ENGINE_PLUGINS[engine].partition(":")
    return getattr(importlib.import_module(module), attribute)


class CostEvaluator:
    """J as a function of the initial equilibrium x3° (x4° from the manifold)."""

    def __init__(self, problem: Problem, engine: str = "reference", *,
                 rtol: float | None = None, atol: float | None = None,
                 progress: Callable[[float, float], None] | None = None,
                 **engine_options) -> None:
        engine = canonical("engine", engine)
        if engine not in ENGINES:
            raise ProblemError(f"unknown engine {engine!r}; choose one of {', '.join(ENGINES)}")
        self.problem = problem
        self.engine = engine
        self.options = dict(engine_options)
        if rtol is not None:
            self.options["rtol"] = rtol
        if atol is not None:
            self.options["atol"] = atol
        self.progress = progress
        if engine == "compiled":
            from ..simulate.compiled import load
            unknown = sorted(set(self.options) - set(COMPILED_OPTIONS))
            if unknown:
                raise ProblemError(f"the compiled engine takes {', '.join(COMPILED_OPTIONS)}, not "
                                   f"{', '.join(unknown)}")
            load(self.options.get("models"))  # explicitly asked for: unavailable is an error
        self.cache: dict[float, float] = {}
        self.path: list[tuple[float, float]] = []
        self._plugin: CandidateEngine | None = None
        #: the message of the last infeasible candidate (reference and adapter engines)
        self.last_error: str | None = None

    @property
    def evaluations(self) -> int:
        """Number of distinct simulations run so far."""
        return len(self.cache)

    def __call__(self, x3_0: float) -> float:
        """J at one candidate; +inf where infeasible."""
        return float(self.many([x3_0])[0])

    def many(self, x3_0) -> np.ndarray:
        """J at several candidates (vectorised for the batch engine)."""
        xs = [float(x) for x in np.atleast_1d(x3_0)]
        todo = sorted({x for x in xs if x not in self.cache})
        if todo:
            for x, J in zip(todo, self._compute(todo), strict=True):
                self.cache[x] = float(J)
                self.path.append((x, float(J)))
                if self.progress is not None:
                    self.progress(x, float(J))
        return np.array([self.cache[x] for x in xs])

    def _compute(self, xs: list[float]) -> list[float]:
        if self.engine == "batch":
            from ..simulate.batch import batch_costs
            return list(batch_costs(self.problem, xs, **self.options).J)
        if self.engine == "compiled":
            route = getattr(ROUTE, "compiled", None)
            if route is not None:
                return list(route(self.problem, xs, self.options))
            from ..simulate.compiled import compiled_batch
            return list(compiled_batch(self.problem, xs, **self.options).J)
        return [self._single(x) for x in xs]

    def _single(self, x3_0: float) -> float:
        try:
            if self.engine == "reference":
                from ..simulate.reference import simulate
                return simulate(self.problem, x3_0, n_out=2, **self.options).J
            return self._plugin_cost(x3_0)
        except InfeasibleError as exc:
            self.last_error = str(exc)
            return math.inf

    def _plugin_cost(self, x3_0: float) -> float:
        """J by the adapter engine, made on the first candidate (FMUs load only then)."""
        if self._plugin is None:
            self._plugin = plugin_factory(self.engine)(self.problem, **self.options)
        return self._plugin.cost(x3_0)

    def close(self) -> None:
        """Release engine resources (extracted FMUs)."""
        if self._plugin is not None:
            self._plugin.close()
            self._plugin = None

    def __enter__(self) -> CostEvaluator:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
