"""The compiled closed loop (``engine="compiled"``): single and batched runs through ctypes.

The C engine (``fmu_src/native/closed_loop.c``, built by ``vsa-embody build-fmus``
into ``<models>/engine/``) integrates the same 7-state system as the reference
(:func:`vsa_embody.simulate.reference.closed_loop_rhs`): eq. 10 under the
embodiment law and the three cost integrals of eq. 13, by DOP853 with
solve_ivp's step-size control, so ``rtol``/``atol`` mean the same.  It returns
only what an optimiser needs: J, the three cost terms, the final state, how the
run ended (status, and the time the stiffness reached zero) and the number of
right-hand-side evaluations.  For trajectories use the reference.

The library is found in the models folder (:func:`vsa_embody.fmus.models_dir`:
``$VSA_EMBODY_MODELS`` or the project's ``models/``).  When it is not built,
:func:`availability` says why and :func:`load` raises :class:`CompiledEngineUnavailable`.
"""

from __future__ import annotations

import ctypes
import math
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InfeasibleError, ProblemError
from ..model.problem import Problem, check_finite
from ..settings import get

#: Subfolder of the models folder that holds the engine.
ENGINE_FOLDER = "engine"
#: File stem of the engine library.
LIBRARY_STEM = "libvsa_closed_loop"
#: Default tolerances: those of the reference, so results agree with it.
RTOL = get("compiled.rtol")
ATOL = get("compiled.atol")
#: Default cap on accepted integrator steps per run.
MAX_STEPS = get("compiled.max_steps")
#: Largest number of threads a batch may use.
MAX_THREADS = 64
#: Must equal VSA_LOOP_ABI_VERSION and VSA_LOOP_MAX_COEFFICIENTS of closed_loop.h.
ABI_VERSION = 3
MAX_COEFFICIENTS = 64

#: How a run ended (enum vsa_loop_status of closed_loop.h).
STATUS = {0: "ok", 1: "stiffness reached zero", 2: "step cap reached",
          3: "non-finite control or state", 4: "step size too small", 5: "bad input",
          -1: "infeasible start"}
OK, STIFFNESS_ZERO, STEP_CAP, NONFINITE, STEP_TOO_SMALL, BAD_INPUT = range(6)
INFEASIBLE_START = -1


class CompiledEngineUnavailable(ProblemError):
    """The compiled engine was asked for but its library is not built or not loadable."""


class _LoopProblem(ctypes.Structure):
    _fields_ = [("mass", ctypes.c_double),
                ("coefficients", ctypes.c_double * MAX_COEFFICIENTS),
                ("n_coefficients", ctypes.c_int), ("n_velocity_powers", ctypes.c_int),
                ("fixed_stiffness", ctypes.c_int),
                ("w11", ctypes.c_double), ("w12", ctypes.c_double), ("w22", ctypes.c_double),
                ("lam", ctypes.c_double), ("weights", ctypes.c_double * 3),
                ("x1_0", ctypes.c_double), ("x2_0", ctypes.c_double),
                ("horizon", ctypes.c_double), ("rtol", ctypes.c_double),
                ("atol", ctypes.c_double), ("max_steps", ctypes.c_long)]


#: numpy mirror of ``vsa_loop_result`` (aligned like the C struct; size checked at load).
RESULT_DTYPE = np.dtype([("J", "f8"), ("cost_terms", "f8", (3,)), ("x", "f8", (4,)),
                         ("t_end", "f8"), ("nfev", np.dtype(ctypes.c_long)),
                         ("nsteps", np.dtype(ctypes.c_long)),
                         ("nrejected", np.dtype(ctypes.c_long)), ("status", "i4"),
                         ("pad_", "i4")], align=True)
#: ctypes mirror of ``vsa_motion_result`` (size checked at load).
_C_LONG = np.dtype(ctypes.c_long)
MOTION_RESULT_DTYPE = np.dtype([("y_end", "f8", (3,)), ("t_end", "f8"), ("nfev", _C_LONG),
                                ("nsteps", _C_LONG), ("nrejected", _C_LONG),
                                ("n_samples", _C_LONG), ("status", "i4"), ("pad_", "i4")],
                               align=True)


def library_name() -> str:
    """File name of the engine library on this platform."""
    suffix = {"darwin": ".dylib", "win32": ".dll"}.get(sys.platform, ".so")
    return LIBRARY_STEM + suffix


def library_path(models: str | os.PathLike | None = None) -> Path:
    """``<models>/engine/<library>``, where ``vsa-embody build-fmus`` puts the engine."""
    from ..fmus import models_dir
    return models_dir(models) / ENGINE_FOLDER / library_name()


_LOADED: dict[Path, ctypes.CDLL] = {}


def load(models: str | os.PathLike | None = None) -> ctypes.CDLL:
    """The engine library (loaded once per path); raises :class:`CompiledEngineUnavailable`."""
    path = library_path(models).resolve()
    if path in _LOADED:
        return _LOADED[path]
    if not path.is_file():
        raise CompiledEngineUnavailable(
            f"compiled engine not built: {path} not found; run `vsa-embody build-fmus` "
            f"(needs a C compiler) or point $VSA_EMBODY_MODELS / models_dir at its models folder")
    try:
        lib = ctypes.CDLL(str(path))
    except OSError as exc:
        raise CompiledEngineUnavailable(f"compiled engine {path} cannot be loaded: {exc}") from None
    psize, rsize = ctypes.c_long(), ctypes.c_long()
    lib.vsa_loop_abi.argtypes = [ctypes.POINTER(ctypes.c_long)] * 2
    lib.vsa_loop_abi.restype = ctypes.c_int
    version = lib.vsa_loop_abi(ctypes.byref(psize), ctypes.byref(rsize))
    if (version, psize.value, rsize.value) != (ABI_VERSION, ctypes.sizeof(_LoopProblem),
                                               RESULT_DTYPE.itemsize):
        raise CompiledEngineUnavailable(
            f"compiled engine {path} does not match this vsa_embody (ABI {version}, struct "
            f"sizes {psize.value}/{rsize.value}; expected {ABI_VERSION}, "
            f"{ctypes.sizeof(_LoopProblem)}/{RESULT_DTYPE.itemsize}): rebuild it with "
            f"`vsa-embody build-fmus`")
    lib.vsa_motion_result_size.argtypes = []
    lib.vsa_motion_result_size.restype = ctypes.c_long
    if lib.vsa_motion_result_size() != MOTION_RESULT_DTYPE.itemsize:
        raise CompiledEngineUnavailable(
            f"compiled engine {path} does not match this vsa_embody (motion result size "
            f"{lib.vsa_motion_result_size()}, expected {MOTION_RESULT_DTYPE.itemsize}): "
            f"rebuild it with `vsa-embody build-fmus`")
    lib.vsa_desired_motion.argtypes = [ctypes.POINTER(_LoopProblem), ctypes.c_int,
                                       ctypes.c_long, ctypes.c_void_p, ctypes.c_void_p,
                                       ctypes.c_void_p]
    lib.vsa_desired_motion.restype = ctypes.c_int
    lib.vsa_closed_loop_batch.argtypes = [ctypes.POINTER(_LoopProblem), ctypes.c_long,
                                          ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    lib.vsa_closed_loop_batch.restype = ctypes.c_long
    if not hasattr(lib, "vsa_closed_loop_multi"):
        raise CompiledEngineUnavailable(
            f"compiled engine {path} has no vsa_closed_loop_multi (built from older sources): "
            f"rebuild it with `vsa-embody build-fmus`")
    lib.vsa_closed_loop_multi.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long,
                                          ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    lib.vsa_closed_loop_multi.restype = ctypes.c_long
    _LOADED[path] = lib
    return lib


def availability(models: str | os.PathLike | None = None) -> tuple[bool, str]:
    """(True, path) if the engine loads, else (False, the reason)."""
    try:
        load(models)
    except CompiledEngineUnavailable as exc:
        return False, str(exc)
    return True, str(library_path(models))


def is_available(models: str | os.PathLike | None = None) -> bool:
    """Whether the compiled engine is built and loadable."""
    return availability(models)[0]


def _loop_problem(problem: Problem, rtol: float, atol: float, max_steps: int) -> _LoopProblem:
    table = problem.motion.table
    c = [cij for row in table for cij in row]
    if len(c) > MAX_COEFFICIENTS:
        raise ProblemError(f"the compiled engine takes at most {MAX_COEFFICIENTS} polynomial "
                           f"coefficients (rows x powers of x2), got {len(c)}; use "
                           f"engine='reference'")
    p = _LoopProblem()
    p.mass = problem.mass
    p.coefficients[:len(c)] = c
    p.n_coefficients = len(table)
    p.n_velocity_powers = len(table[0])
    p.fixed_stiffness = int(problem.fixed_stiffness)
    p.w11, p.w12, p.w22 = problem.metric
    p.lam = problem.stabilisation
    p.weights[:] = problem.weights
    p.x1_0, p.x2_0 = problem.x1_0, problem.x2_0
    p.horizon = problem.horizon
    p.rtol, p.atol = rtol, atol
    p.max_steps = max_steps
    return p


@dataclass
class CompiledBatch:
    """Outcome of a batch of candidates x3° (arrays over candidates), like
    :class:`vsa_embody.simulate.batch.BatchResult` plus the engine's counters.

    Attributes:
        x3_0, x4_0: candidates and their initial stiffness (NaN where undefined).
        J: cost at the horizon for the problem's weights, +inf unless status is ok.
        cost_terms: shape (3, n), the unweighted integrals of eq. 13 up to ``t_end``.
        final_state: shape (4, n), (x1, x2, x3, x4) at ``t_end``.
        status: codes of :data:`STATUS` (0 ok).
        t_end: horizon, or when the run stopped (the stiffness zero time) [s].
        nfev, nsteps: right-hand-side evaluations and accepted steps per candidate.
        feasible: status == ok; failure_time: t_end where not ok, else NaN.
    """

    x3_0: np.ndarray
    x4_0: np.ndarray
    J: np.ndarray
    cost_terms: np.ndarray
    final_state: np.ndarray
    status: np.ndarray
    t_end: np.ndarray
    nfev: np.ndarray
    nsteps: np.ndarray

    @property
    def feasible(self) -> np.ndarray:
        return self.status == OK

    @property
    def failure_time(self) -> np.ndarray:
        return np.where(self.feasible, np.nan, self.t_end)

    def cost(self, weights) -> np.ndarray:
        """J for other weights, +inf where not ok."""
        return np.where(self.feasible, np.asarray(weights, dtype=float) @ self.cost_terms,
                        np.inf)

    def messages(self) -> list[str]:
        """One line per candidate saying how its run ended."""
        return [_message(s, t, x3, x4) for s, t, x3, x4
                in zip(self.status, self.t_end, self.x3_0, self.x4_0)]


@dataclass
class CompiledRun:
    """Outcome of one compiled run (see :class:`CompiledBatch` for the fields)."""

    x3_0: float
    x4_0: float
    J: float
    cost_terms: np.ndarray
    final_state: np.ndarray
    status: int
    t_end: float
    nfev: int
    nsteps: int
    message: str

    @property
    def ok(self) -> bool:
        return self.status == OK

    def cost(self, weights) -> float:
        """J at t_end for other weights."""
        return float(np.dot(weights, self.cost_terms))

    def raise_for_status(self) -> CompiledRun:
        """Return self if the run reached the horizon, else raise :class:`InfeasibleError`."""
        if not self.ok:
            raise InfeasibleError(self.message, self.t_end, float(self.final_state[3]))
        return self


def _message(status: int, t_end: float, x3_0: float, x4_0: float) -> str:
    start = f"from x3_0 = {x3_0}, x4_0 = {x4_0:.6g}"
    if status == OK:
        return f"reached the horizon T = {t_end:g} s"
    if status == STIFFNESS_ZERO:
        return f"stiffness x4 reached zero at t = {t_end:.6g} s {start}"
    if status == INFEASIBLE_START:
        return f"x3_0 = {x3_0} gives stiffness x4_0 = {x4_0:.6g}, not > 0, on the manifold"
    return f"{STATUS.get(int(status), f'status {status}')} at t = {t_end:.6g} s {start}"


def _tolerances(rtol, atol, max_steps, threads) -> tuple[float, float, int, int]:
    rtol = check_finite("rtol", get("compiled.rtol", rtol), positive=True)
    atol = check_finite("atol", get("compiled.atol", atol), positive=True)
    max_steps = get("compiled.max_steps", max_steps)
    for name, v, top in (("max_steps", max_steps, None), ("threads", threads, MAX_THREADS)):
        if (isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1
                or (top is not None and v > top)):
            raise ProblemError(f"{name} must be an integer in 1..{top or 'inf'}, got {v!r}")
    return rtol, atol, int(max_steps), int(threads)


def run_in_chunks(count: int, threads: int, chunk: Callable[[int, int], None]) -> None:
    """Call ``chunk(a, b)`` over the candidates [0, ``count``) (``count`` >= 1), split into
    at most ``threads`` contiguous chunks run in parallel threads: ctypes releases the GIL
    during a C call, and the compiled engines keep no shared state, so every batched engine
    (the ideal loop, the physical loop, n joints) parallelises the same way."""
    bounds = np.linspace(0, count, min(threads, count) + 1).astype(int)
    if len(bounds) == 2:
        chunk(0, count)
        return
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(max_workers=len(bounds) - 1) as pool:
        for f in [pool.submit(chunk, int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]:
            f.result()


def _run_c(lib, p: _LoopProblem, x3: np.ndarray, x4: np.ndarray, threads: int) -> np.ndarray:
    """vsa_closed_loop_batch over (x3, x4) in :func:`run_in_chunks`."""
    out = np.zeros(x3.size, dtype=RESULT_DTYPE)

    def chunk(a: int, b: int) -> None:
        lib.vsa_closed_loop_batch(ctypes.byref(p), b - a, x3[a:].ctypes.data,
                                  x4[a:].ctypes.data, out[a:].ctypes.data)

    run_in_chunks(x3.size, threads, chunk)
    return out


def compiled_batch(problem: Problem, x3_0, x4_0=None, *, rtol: float | None = None,
                 atol: float | None = None, max_steps: int | None = None, threads: int = 1,
                 models: str | os.PathLike | None = None) -> CompiledBatch:
    """Run every candidate of ``x3_0`` (x4° from the manifold, or ``x4_0``) in one C call
    (``threads`` > 1: that many calls on contiguous chunks, in parallel threads).

    Candidates with x4° <= 0 or undefined get status -1 (infeasible start) and are
    not integrated.  Results do not depend on ``threads``.  Raises
    :class:`CompiledEngineUnavailable` when the engine is not built.
    """
    rtol, atol, max_steps, threads = _tolerances(rtol, atol, max_steps, threads)
    lib = load(models)
    x3 = np.ascontiguousarray(np.atleast_1d(np.asarray(x3_0, dtype=float)))
    if x3.ndim != 1 or x3.size == 0 or not np.all(np.isfinite(x3)):
        raise ProblemError(f"candidates x3_0 must be finite and non-empty, got {x3_0!r}")
    if x4_0 is None:
        x4 = problem.manifold_stiffnesses(x3)
    else:
        x4 = np.broadcast_to(np.asarray(x4_0, dtype=float), x3.shape).copy()
    x4 = np.ascontiguousarray(x4, dtype=float)
    start_ok = np.isfinite(x4) & (x4 > 0)
    out = np.zeros(x3.size, dtype=RESULT_DTYPE)
    idx = np.flatnonzero(start_ok)
    if idx.size:
        out[idx] = _run_c(lib, _loop_problem(problem, rtol, atol, max_steps),
                          np.ascontiguousarray(x3[idx]), np.ascontiguousarray(x4[idx]), threads)
    out["status"][~start_ok] = INFEASIBLE_START
    status = out["status"].astype(int)
    J = np.where(status == OK, out["J"], math.inf)
    return CompiledBatch(x3_0=x3, x4_0=x4, J=J, cost_terms=out["cost_terms"].T.copy(),
                       final_state=out["x"].T.copy(), status=status, t_end=out["t_end"].copy(),
                       nfev=out["nfev"].astype(int), nsteps=out["nsteps"].astype(int))


def compiled_multi(problems, problem_of, x3_0, *, rtol: float | None = None,
                   atol: float | None = None, max_steps: int | None = None,
                   models: str | os.PathLike | None = None) -> CompiledBatch:
    """Candidates of several problems in one C call: candidate i is ``x3_0[i]`` (x4° from
    the manifold) of ``problems[problem_of[i]]``.

    This is how the points of a sweep task run side by side
    (:func:`vsa_embody.search.lockstep.optimize_many`).  Each candidate's result is the
    one :func:`compiled_batch` gives it on its own problem: the runs are independent.
    ``rtol``, ``atol``, ``max_steps``: one value for all, or a sequence, one per problem.
    """
    problems = list(problems)
    n_problems = len(problems)
    which = np.ascontiguousarray(np.atleast_1d(np.asarray(problem_of)), dtype=_C_LONG)
    x3 = np.ascontiguousarray(np.atleast_1d(np.asarray(x3_0, dtype=float)))
    if (x3.ndim != 1 or x3.size == 0 or which.shape != x3.shape
            or not np.all(np.isfinite(x3))):
        raise ProblemError(f"candidates x3_0 must be finite, non-empty and one per problem "
                           f"index, got {x3.size} candidates for {which.size} indices")
    if n_problems == 0 or which.min() < 0 or which.max() >= n_problems:
        raise ProblemError(f"problem indices must lie in 0..{n_problems - 1}, got "
                           f"{which.min()}..{which.max()}")

    def per_problem(v) -> list:
        return list(v) if isinstance(v, (list, tuple)) else [v] * n_problems

    structs = (_LoopProblem * n_problems)()
    for k, (prob, r, a, m) in enumerate(zip(problems, per_problem(rtol), per_problem(atol),
                                            per_problem(max_steps), strict=True)):
        r, a, m, _ = _tolerances(r, a, m, 1)
        structs[k] = _loop_problem(prob, r, a, m)
    lib = load(models)
    x4 = np.full(x3.size, np.nan)
    for k in np.unique(which):
        sel = which == k
        x4[sel] = problems[int(k)].manifold_stiffnesses(x3[sel])
    start_ok = np.isfinite(x4) & (x4 > 0)
    out = np.zeros(x3.size, dtype=RESULT_DTYPE)
    idx = np.flatnonzero(start_ok)
    if idx.size:
        part = np.zeros(idx.size, dtype=RESULT_DTYPE)
        w, a3, a4 = (np.ascontiguousarray(v[idx]) for v in (which, x3, x4))
        lib.vsa_closed_loop_multi(ctypes.addressof(structs), w.ctypes.data, idx.size,
                                  a3.ctypes.data, a4.ctypes.data, part.ctypes.data)
        out[idx] = part
    out["status"][~start_ok] = INFEASIBLE_START
    status = out["status"].astype(int)
    J = np.where(status == OK, out["J"], math.inf)
    return CompiledBatch(x3_0=x3, x4_0=x4, J=J, cost_terms=out["cost_terms"].T.copy(),
                         final_state=out["x"].T.copy(), status=status,
                         t_end=out["t_end"].copy(), nfev=out["nfev"].astype(int),
                         nsteps=out["nsteps"].astype(int))


def compiled_run(problem: Problem, x3_0: float, x4_0: float | None = None, *,
               rtol: float | None = None, atol: float | None = None,
               max_steps: int | None = None,
               models: str | os.PathLike | None = None) -> CompiledRun:
    """One compiled run from (x1°, x2°, x3°, x4°); x4° defaults to the manifold value.

    The start is checked like the reference's (:meth:`Problem.initial_state`:
    an infeasible or off-manifold start raises); how the run ended is in
    ``status``/``message`` (:meth:`CompiledRun.raise_for_status` turns it into an error).
    """
    y0 = problem.initial_state(x3_0, x4_0)
    b = compiled_batch(problem, [y0[2]], [y0[3]], rtol=rtol, atol=atol, max_steps=max_steps,
                     models=models)
    return CompiledRun(x3_0=float(b.x3_0[0]), x4_0=float(b.x4_0[0]), J=float(b.J[0]),
                     cost_terms=b.cost_terms[:, 0], final_state=b.final_state[:, 0],
                     status=int(b.status[0]), t_end=float(b.t_end[0]), nfev=int(b.nfev[0]),
                     nsteps=int(b.nsteps[0]), message=b.messages()[0])


@dataclass
class CompiledMotion:
    """The desired motion alone, x1'' = phi(x1, x2) from (x1°, x2°), by the compiled DOP853.

    Attributes:
        t: the sample times; x1, x2: the motion there (solve_ivp's ``t_eval`` reading:
            each from the dense output of the step that holds it).
        mean: time average of x1 over the horizon (its integral as a third state, as
            :func:`vsa_embody.simulate.reference.desired_mean` integrates it), or None when
            not asked for.
        nfev, nsteps: right-hand-side evaluations and accepted steps.
    """

    t: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    mean: float | None
    nfev: int
    nsteps: int


def compiled_desired_motion(problem: Problem, t_eval=None, *, with_mean: bool = False,
                            rtol: float | None = None, atol: float | None = None,
                            max_steps: int | None = None,
                            models: str | os.PathLike | None = None) -> CompiledMotion:
    """Integrate the desired motion of ``problem`` over its horizon in C, sampled at
    ``t_eval`` (ascending times in [0, T]; None: no samples), and with ``with_mean`` its
    time average too.  Same integrator and step control as the reference's solve_ivp
    (:func:`vsa_embody.simulate.reference.desired_motion`), so the same tolerances give
    the same motion to round-off.  Raises :class:`InfeasibleError` when the motion cannot
    be integrated (it escapes to infinity, or takes more than ``max_steps`` steps) and
    :class:`CompiledEngineUnavailable` when the engine is not built.
    """
    rtol, atol, max_steps, _ = _tolerances(rtol, atol, max_steps, 1)
    lib = load(models)
    t = np.ascontiguousarray(np.zeros(0) if t_eval is None else np.asarray(t_eval, dtype=float))
    if t.ndim != 1 or not np.all(np.isfinite(t)) or (t.size and (
            t[0] < 0.0 or t[-1] > problem.horizon or np.any(np.diff(t) < 0.0))):
        raise ProblemError(f"t_eval must be ascending times in [0, {problem.horizon:g}], "
                           f"got {t_eval!r}")
    width = 3 if with_mean else 2
    samples = np.zeros((t.size, width))
    out = np.zeros(1, dtype=MOTION_RESULT_DTYPE)
    status = lib.vsa_desired_motion(ctypes.byref(_loop_problem(problem, rtol, atol, max_steps)),
                                    int(with_mean), t.size, t.ctypes.data, samples.ctypes.data,
                                    out.ctypes.data)
    if status != OK:
        raise InfeasibleError(f"desired motion could not be integrated: "
                              f"{STATUS.get(int(status), f'status {status}')} at "
                              f"t = {float(out['t_end'][0]):.6g} s")
    if int(out["n_samples"][0]) != t.size:  # every t_eval lies in [0, T]: never short
        raise InfeasibleError(f"the compiled desired motion sampled {int(out['n_samples'][0])} "
                              f"of {t.size} times")
    mean = float(out["y_end"][0][2] / problem.horizon) if with_mean else None
    return CompiledMotion(t=t, x1=samples[:, 0].copy(), x2=samples[:, 1].copy(), mean=mean,
                          nfev=int(out["nfev"][0]), nsteps=int(out["nsteps"][0]))
