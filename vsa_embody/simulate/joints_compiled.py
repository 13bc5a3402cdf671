"""The compiled n-joint closed loop (``fmu_src/native/joints_loop.c``) through ctypes.

The library ``libvsa_joints_loop`` is built by ``vsa-embody build-fmus`` next to the
one-joint engine (``<models>/engine/``).  It integrates the system of
:func:`vsa_embody.simulate.joints.closed_loop_rhs` (its right-hand side is the C twin
``joint_equations.c``) by the engine's DOP853 with solve_ivp's step control, and returns
per candidate x3° in R^n what an optimiser needs: J, the three cost terms, the final state
and how the run ended.
"""

from __future__ import annotations

import ctypes
import math
import os
import sys
from dataclasses import dataclass

import numpy as np

from ..errors import ProblemError
from ..model.joints import MAX_JOINTS, JointsProblem, stiffness_floors
from .compiled import (
    ENGINE_FOLDER,
    INFEASIBLE_START,
    OK,
    STATUS,
    STIFFNESS_ZERO,
    CompiledEngineUnavailable,
    _tolerances,
    run_in_chunks,
)

#: File stem of the n-joint library; with MAX_JOINTS these must match
#: VSA_JOINTS_ABI_VERSION, VSA_JOINTS_MAX and VSA_JOINTS_MAX_COEFFICIENTS of
#: joint_equations.h / joints_loop.h.
JOINTS_LIBRARY_STEM = "libvsa_joints_loop"
JOINTS_ABI_VERSION = 2
JOINTS_MAX_COEFFICIENTS = 16

_J, _C = MAX_JOINTS, JOINTS_MAX_COEFFICIENTS


class _Model(ctypes.Structure):
    _fields_ = [("n", ctypes.c_int), ("nc", ctypes.c_int * _J),
                ("c", (ctypes.c_double * _C) * _J), ("K", (ctypes.c_double * _J) * _J),
                ("M", (ctypes.c_double * _J) * _J), ("W", (ctypes.c_double * (2 * _J)) * (2 * _J)),
                ("Q", (ctypes.c_double * (2 * _J)) * (2 * _J)), ("lam", ctypes.c_double)]


class _Problem(ctypes.Structure):
    _fields_ = [("model", _Model), ("weights", ctypes.c_double * 3),
                ("x1_0", ctypes.c_double * _J), ("x2_0", ctypes.c_double * _J),
                ("horizon", ctypes.c_double), ("rtol", ctypes.c_double),
                ("atol", ctypes.c_double), ("max_steps", ctypes.c_long),
                ("stiffness_floor", ctypes.c_double * _J)]


class _Result(ctypes.Structure):
    _fields_ = [("J", ctypes.c_double), ("cost_terms", ctypes.c_double * 3),
                ("x", ctypes.c_double * (4 * _J)), ("t_end", ctypes.c_double),
                ("nfev", ctypes.c_long), ("nsteps", ctypes.c_long), ("nrejected", ctypes.c_long),
                ("status", ctypes.c_int), ("joint", ctypes.c_int)]


def joints_library_name() -> str:
    suffix = {"darwin": ".dylib", "win32": ".dll"}.get(sys.platform, ".so")
    return JOINTS_LIBRARY_STEM + suffix


_LOADED: dict = {}


def load_joints(models: str | os.PathLike | None = None) -> ctypes.CDLL:
    """The n-joint library (loaded once per path); raises :class:`CompiledEngineUnavailable`."""
    from ..fmus import models_dir
    path = (models_dir(models) / ENGINE_FOLDER / joints_library_name()).resolve()
    if path in _LOADED:
        return _LOADED[path]
    if not path.is_file():
        raise CompiledEngineUnavailable(f"n-joint engine not built: {path} not found; run "
                                        f"`vsa-embody build-fmus` (needs a C compiler)")
    try:
        lib = ctypes.CDLL(str(path))
    except OSError as exc:
        raise CompiledEngineUnavailable(f"n-joint engine {path} cannot be loaded: {exc}") \
            from None
    psize, rsize = ctypes.c_long(), ctypes.c_long()
    lib.vsa_joints_abi.argtypes = [ctypes.POINTER(ctypes.c_long)] * 2
    lib.vsa_joints_abi.restype = ctypes.c_int
    version = lib.vsa_joints_abi(ctypes.byref(psize), ctypes.byref(rsize))
    if (version, psize.value, rsize.value) != (JOINTS_ABI_VERSION, ctypes.sizeof(_Problem),
                                               ctypes.sizeof(_Result)):
        raise CompiledEngineUnavailable(f"n-joint engine {path} does not match this vsa_embody "
                                        f"(ABI {version}, sizes {psize.value}/{rsize.value}): "
                                        f"rebuild it with `vsa-embody build-fmus`")
    lib.vsa_joints_closed_loop_batch.argtypes = [ctypes.POINTER(_Problem), ctypes.c_long,
                                                 ctypes.c_void_p, ctypes.c_void_p,
                                                 ctypes.c_void_p]
    lib.vsa_joints_closed_loop_batch.restype = ctypes.c_long
    _LOADED[path] = lib
    return lib


def _problem(problem: JointsProblem, rtol: float, atol: float, max_steps: int,
             floors: tuple[float, ...] | None = None) -> _Problem:
    p = _Problem()
    m = p.model
    n = problem.n
    m.n = n
    for i, c in enumerate(problem.motion.coefficients):
        if len(c) > _C:
            raise ProblemError(f"the compiled engine takes at most {_C} coefficients per "
                               f"joint, got {len(c)} for joint {i}")
        m.nc[i] = len(c)
        m.c[i][:len(c)] = c
        m.K[i][:n] = problem.motion.coupling[i]
        m.M[i][:n] = problem.mass_matrix[i]
    for a in range(2 * n):
        m.W[a][:2 * n] = problem.metric[a]
    m.lam = problem.stabilisation
    p.weights[:] = problem.weights
    p.x1_0[:n], p.x2_0[:n] = problem.x1_0, problem.x2_0
    p.horizon, p.rtol, p.atol, p.max_steps = problem.horizon, rtol, atol, max_steps
    p.stiffness_floor[:n] = floors if floors is not None else (0.0,) * n
    return p


@dataclass
class JointsBatch:
    """Outcome of candidates x3° (rows of ``x3_0``, shape (count, n)).

    ``J`` is +inf where a run did not reach the horizon; ``status`` the codes of
    :data:`vsa_embody.simulate.compiled.STATUS` (-1: x4° not > 0 on the manifold);
    ``joint`` the joint whose stiffness reached zero (-1 if none); ``final_state`` has
    shape (count, 4n), ``cost_terms`` (count, 3).
    """

    x3_0: np.ndarray
    x4_0: np.ndarray
    J: np.ndarray
    cost_terms: np.ndarray
    final_state: np.ndarray
    status: np.ndarray
    joint: np.ndarray
    t_end: np.ndarray
    nfev: np.ndarray
    stiffness_floor: tuple = ()

    @property
    def feasible(self) -> np.ndarray:
        return self.status == OK

    def message(self, r: int) -> str:
        s = int(self.status[r])
        if s == OK:
            return "reached the horizon"
        if s == INFEASIBLE_START:
            return f"x3_0 = {self.x3_0[r].tolist()} gives a stiffness x4_0 not > 0"
        j = int(self.joint[r])
        if s == STIFFNESS_ZERO and self.stiffness_floor and self.stiffness_floor[j] > 0.0:
            return (f"stiffness reached its floor {self.stiffness_floor[j]:.6g} at t = "
                    f"{self.t_end[r]:.6g} s (joint {j}) from x3_0 = {self.x3_0[r].tolist()}")
        return (f"{STATUS.get(s, f'status {s}')} at t = {self.t_end[r]:.6g} s "
                f"(joint {int(self.joint[r])}) from x3_0 = {self.x3_0[r].tolist()}")


def joints_batch(problem: JointsProblem, x3_0, *, rtol: float | None = None,
                 atol: float | None = None, max_steps: int | None = None, threads: int = 1,
                 models: str | os.PathLike | None = None,
                 stiffness_floor=None) -> JointsBatch:
    """Run each row of ``x3_0`` (count x n; x4° on the manifold) in the compiled engine.

    Rows whose manifold stiffness is not > 0 get status -1 and are not integrated.  A run
    stops (status "stiffness reached zero", J = +inf) when a stiffness x4_i reaches
    ``stiffness_floor`` (:func:`stiffness_floors`: default 0; a design's least stiffness,
    e.g. the qbmove's 2 k a, restricts the runs to those the design can realise).
    Results do not depend on ``threads``.
    """
    rtol, atol, max_steps, threads = _tolerances(rtol, atol, max_steps, threads)
    floors = stiffness_floors(problem, stiffness_floor)
    lib = load_joints(models)
    n = problem.n
    x3 = np.ascontiguousarray(np.atleast_2d(np.asarray(x3_0, dtype=float)))
    if x3.ndim != 2 or x3.shape[1] != n or x3.shape[0] == 0 or not np.all(np.isfinite(x3)):
        raise ProblemError(f"candidates x3_0 must be finite rows of {n} numbers, got {x3_0!r}")
    # x4° by the same operations as JointsProblem.stiffness_on_manifold
    from ..model import joint_equations as jeq
    x4 = np.array([jeq.manifold_stiffness(problem.mass_matrix, problem.motion.coefficients,
                                          problem.motion.coupling, list(problem.x1_0),
                                          list(row)) if np.all(row != problem.x1_0)
                   else [math.nan] * n for row in x3], dtype=float)
    ok = np.all(np.isfinite(x4) & (x4 > 0), axis=1)
    idx = np.flatnonzero(ok)
    out = (_Result * x3.shape[0])()
    p = _problem(problem, rtol, atol, max_steps, floors)
    if idx.size:
        a3 = np.ascontiguousarray(x3[idx])
        a4 = np.ascontiguousarray(x4[idx])
        res = (_Result * idx.size)()
        size = ctypes.sizeof(_Result)

        def chunk(a: int, b: int) -> None:
            lib.vsa_joints_closed_loop_batch(ctypes.byref(p), b - a, a3[a:].ctypes.data,
                                             a4[a:].ctypes.data,
                                             ctypes.addressof(res) + a * size)

        run_in_chunks(idx.size, threads, chunk)
        for k, r in enumerate(idx):
            out[r] = res[k]
    status = np.array([o.status for o in out], dtype=int)
    status[~ok] = INFEASIBLE_START
    J = np.array([o.J for o in out])
    return JointsBatch(x3_0=x3, x4_0=x4, J=np.where(status == OK, J, math.inf),
                       cost_terms=np.array([list(o.cost_terms) for o in out]),
                       final_state=np.array([list(o.x)[:4 * n] for o in out]), status=status,
                       joint=np.array([o.joint if s != INFEASIBLE_START else -1
                                       for o, s in zip(out, status)]),
                       t_end=np.array([o.t_end for o in out]),
                       nfev=np.array([o.nfev for o in out]), stiffness_floor=floors)


def joints_available(models: str | os.PathLike | None = None) -> bool:
    try:
        load_joints(models)
    except CompiledEngineUnavailable:
        return False
    return True
