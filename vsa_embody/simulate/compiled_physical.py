"""The physical closed loop in the compiled engine: single and batched runs through ctypes.

``fmu_src/native/physical_loop.c`` integrates the system of
:func:`vsa_embody.simulate.physical.simulate_physical` (the physical plant of a design, its
servo and the embodiment law, the motor work E_abs, E_sum and the three cost integrals of
eq. 13 as states) by the engine's DOP853 with solve_ivp's step-size control, so
``rtol``/``atol`` mean what they mean for the reference (default: the registry's
``physical.rtol``/``physical.atol``).  A run stops where the stiffness is lost (the demand
k_d or the actual k(q) would reach zero), at the last time inside.

The C plant knows the designs whose spring law it has (:func:`plant_law`): the antagonistic
power laws and the qbmove's exponential springs, with their closed-form change of
coordinates, which is exact (the equilibrium of two equal symmetric springs is the
midpoint).  :func:`compiled_physical_batch` runs many
(problem, design, servo, x3°) cases in one C call; :func:`compiled_physical_run` one case,
with samples of its 13 states for the trajectories of ``simulate_physical(engine="compiled")``.
"""

from __future__ import annotations

import ctypes
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..designs.antagonistic import AntagonisticPowerLaw
from ..designs.base import Design
from ..designs.physical import Servo
from ..designs.plant_equations import LAW_POWER, LAW_SINH
from ..designs.qbmove import QbMove
from ..errors import ProblemError
from ..model.problem import Problem, check_finite
from ..settings import get
from . import compiled as C

#: Must equal VSA_PHYSICAL_ABI_VERSION of physical_loop.h.
ABI_VERSION = 2
#: The loop's states: the plant's 8, E_abs, E_sum, the three cost integrals.
N_STATES = 13


class _PlantParams(ctypes.Structure):
    _fields_ = [("mass", ctypes.c_double), ("a", ctypes.c_double), ("p", ctypes.c_double),
                ("inertia", ctypes.c_double * 2), ("kp", ctypes.c_double * 2),
                ("kd", ctypes.c_double * 2), ("feedforward", ctypes.c_int),
                ("law", ctypes.c_int)]


class _PhysicalProblem(ctypes.Structure):
    _fields_ = [("loop", C._LoopProblem), ("plant", _PlantParams)]


_C_LONG = np.dtype(ctypes.c_long)
#: numpy mirror of ``vsa_physical_result`` (size checked at load).
RESULT_DTYPE = np.dtype([("J", "f8"), ("cost_terms", "f8", (3,)), ("motor_work", "f8", (2,)),
                         ("y", "f8", (8,)), ("t_end", "f8"), ("nfev", _C_LONG),
                         ("nsteps", _C_LONG), ("nrejected", _C_LONG), ("n_samples", _C_LONG),
                         ("status", "i4"), ("pad_", "i4")], align=True)

_READY: set[int] = set()


def load(models: str | os.PathLike | None = None) -> ctypes.CDLL:
    """The engine library with its physical loop declared; raises
    :class:`~vsa_embody.simulate.compiled.CompiledEngineUnavailable` when it is not built or
    was built without the physical loop."""
    lib = C.load(models)
    if id(lib) in _READY:
        return lib
    try:
        abi = lib.vsa_physical_abi
    except AttributeError:
        raise C.CompiledEngineUnavailable(
            f"compiled engine {C.library_path(models)} has no physical loop: rebuild it with "
            f"`vsa-embody build-fmus`") from None
    psize, rsize = ctypes.c_long(), ctypes.c_long()
    abi.argtypes = [ctypes.POINTER(ctypes.c_long)] * 2
    abi.restype = ctypes.c_int
    version = abi(ctypes.byref(psize), ctypes.byref(rsize))
    expected = (ABI_VERSION, ctypes.sizeof(_PhysicalProblem), RESULT_DTYPE.itemsize)
    if (version, psize.value, rsize.value) != expected:
        raise C.CompiledEngineUnavailable(
            f"compiled engine {C.library_path(models)}: its physical loop does not match this "
            f"vsa_embody (ABI {version}, sizes {psize.value}/{rsize.value}; expected "
            f"{expected[0]}, {expected[1]}/{expected[2]}): rebuild it with "
            f"`vsa-embody build-fmus`")
    lib.vsa_physical_loop.argtypes = [ctypes.POINTER(_PhysicalProblem), ctypes.c_double,
                                      ctypes.c_double, ctypes.c_long, ctypes.c_void_p,
                                      ctypes.c_void_p, ctypes.c_void_p]
    lib.vsa_physical_loop.restype = ctypes.c_int
    lib.vsa_physical_loop_batch.argtypes = [ctypes.c_long, ctypes.c_void_p, ctypes.c_void_p,
                                            ctypes.c_void_p, ctypes.c_void_p]
    lib.vsa_physical_loop_batch.restype = ctypes.c_long
    lib.vsa_physical_piece.argtypes = [ctypes.POINTER(_PhysicalProblem)] + [ctypes.c_double] * 5 \
        + [ctypes.c_void_p, ctypes.c_void_p]
    lib.vsa_physical_piece.restype = ctypes.c_int
    _READY.add(id(lib))
    return lib


def availability(models: str | os.PathLike | None = None) -> tuple[bool, str]:
    """(True, path) if the engine with its physical loop loads, else (False, the reason)."""
    try:
        load(models)
    except C.CompiledEngineUnavailable as exc:
        return False, str(exc)
    return True, str(C.library_path(models))


def plant_law(design: Design) -> tuple[int, float, float] | None:
    """(law, a, p) of the C plant's spring law for ``design``, or None if it has none.

    The antagonistic power laws f = a s^p (:class:`AntagonisticPowerLaw`: the quadratic and
    the cubic design) are ``(LAW_POWER, a, p)``, the :class:`QbMove`'s exponential springs
    f = k sinh(a s) ``(LAW_SINH, k, a)``.
    """
    if isinstance(design, AntagonisticPowerLaw):
        return LAW_POWER, design.spring_constant, design.exponent
    if isinstance(design, QbMove):
        return LAW_SINH, design.spring_constant, design.spring_rate
    return None


def unsupported_reason(problem: Problem, design: Design, *, coordinates="auto",
                       method: str = "DOP853", max_step: float = math.inf) -> str | None:
    """Why the compiled engine cannot run this physical case, or None if it can."""
    if plant_law(design) is None:
        return f"the compiled plant has no spring law for design {design.name!r}"
    if not (isinstance(coordinates, str) and coordinates in ("auto", "analytic")):
        return (f"the compiled plant uses the closed-form coordinates, not "
                f"coordinates={coordinates!r}")
    if method != "DOP853":
        return f"the compiled engine integrates by DOP853, not method={method!r}"
    if max_step != math.inf:
        return f"the compiled engine takes no max_step (got {max_step!r})"
    n_table = sum(len(row) for row in problem.motion.table)
    if n_table > C.MAX_COEFFICIENTS:
        return (f"the compiled engine takes at most {C.MAX_COEFFICIENTS} polynomial "
                f"coefficients (rows x powers of x2), got {n_table}")
    return None


def _servo(design: Design, servo: Servo | None, bandwidth, damping) -> Servo:
    if servo is None:
        return Servo.from_bandwidth(design, get("bandwidth", bandwidth), get("damping", damping))
    return servo


def _physical_problem(problem: Problem, design: Design, servo: Servo, rtol: float,
                      atol: float, max_steps: int) -> _PhysicalProblem:
    law = plant_law(design)
    if law is None:
        raise ProblemError(f"the compiled plant has no spring law for design {design.name!r}; "
                           f"use engine='reference'")
    if len(servo.kp) != 2:
        raise ProblemError(f"servo has {len(servo.kp)} gains for 2 motors")
    pp = _PhysicalProblem()
    pp.loop = C._loop_problem(problem, rtol, atol, max_steps)
    pl = pp.plant
    pl.mass = problem.mass
    pl.law, pl.a, pl.p = law
    pl.inertia[:] = design.inertia
    pl.kp[:] = servo.kp
    pl.kd[:] = servo.kd
    pl.feedforward = int(bool(servo.spring_feedforward))
    return pp


def _tolerances(rtol, atol, max_steps, threads):
    rtol = check_finite("rtol", get("physical.rtol", rtol), positive=True)
    atol = check_finite("atol", get("physical.atol", atol), positive=True)
    return C._tolerances(rtol, atol, max_steps, threads)


@dataclass
class CompiledPhysicalRun:
    """One compiled physical run: the engine's result record and the 13 sampled states.

    Attributes:
        record: one ``RESULT_DTYPE`` record (J, cost_terms, motor_work, y, t_end, nfev,
            nsteps, nrejected, n_samples, status).
        t: the sample times; samples: shape (13, len(t)).
        servo: the servo simulated.
        message: how the run ended.
    """

    record: np.void
    t: np.ndarray
    samples: np.ndarray
    servo: Servo
    message: str

    @property
    def status(self) -> int:
        return int(self.record["status"])


def compiled_physical_run(problem: Problem, design: Design, x3_0: float, x4_0: float,
                          t_eval=None, *, servo: Servo | None = None,
                          bandwidth: float | None = None, damping: float | None = None,
                          rtol: float | None = None, atol: float | None = None,
                          max_steps: int | None = None,
                          models: str | os.PathLike | None = None) -> CompiledPhysicalRun:
    """One run of the physical loop from (x1°, x2°, x3°, x4°), sampled at ``t_eval``."""
    rtol, atol, max_steps, _ = _tolerances(rtol, atol, max_steps, 1)
    lib = load(models)
    servo = _servo(design, servo, bandwidth, damping)
    pp = _physical_problem(problem, design, servo, rtol, atol, max_steps)
    t = np.ascontiguousarray(np.zeros(0) if t_eval is None else np.asarray(t_eval, dtype=float))
    samples = np.zeros((t.size, N_STATES))
    out = np.zeros(1, dtype=RESULT_DTYPE)
    lib.vsa_physical_loop(ctypes.byref(pp), float(x3_0), float(x4_0), t.size, t.ctypes.data,
                          samples.ctypes.data, out.ctypes.data)
    rec = out[0]
    msg = C._message(int(rec["status"]), float(rec["t_end"]), float(x3_0), float(x4_0))
    n = int(rec["n_samples"])
    return CompiledPhysicalRun(record=rec, t=t[:n], samples=samples[:n].T.copy(), servo=servo,
                               message=msg.replace("stiffness x4", "the plant's stiffness"))


class PhysicalPieces:
    """A physical run in pieces of constant force on the load (``vsa_physical_piece``): the
    law of ``problem`` (its coefficients, lambda) on ``design``'s plant, the cost about
    (x3_ref, x4_ref); :meth:`advance` integrates the 14 numbers ``state`` (the 13 of the
    loop, then the target stiffness x4* that a tracking rate > 0 follows) in place.  The
    strategies after a disturbance (:func:`vsa_embody.simulate.strategies.physical_strategy`).
    """

    def __init__(self, problem: Problem, design: Design, servo: Servo, state, *,
                 rtol: float | None = None, atol: float | None = None,
                 max_steps: int | None = None, models: str | os.PathLike | None = None):
        rtol, atol, max_steps, _ = _tolerances(rtol, atol, max_steps, 1)
        self._lib = load(models)
        self._pp = _physical_problem(problem, design, servo, rtol, atol, max_steps)
        self.state = np.ascontiguousarray(np.asarray(state, dtype=float).copy())
        if self.state.shape != (N_STATES + 1,):
            raise ProblemError(f"a piece's state has {N_STATES + 1} numbers, got "
                               f"{self.state.shape}")

    def advance(self, duration: float, force: float, x3_ref: float, x4_ref: float,
                track_rate: float = 0.0) -> np.void:
        """Integrate ``duration`` seconds under ``force`` [N]; the engine's result record
        (status 0 ok; :data:`~vsa_embody.simulate.compiled.STATUS`)."""
        out = np.zeros(1, dtype=RESULT_DTYPE)
        self._lib.vsa_physical_piece(ctypes.byref(self._pp), float(x3_ref), float(x4_ref),
                                     float(force), float(duration), float(track_rate),
                                     self.state.ctypes.data, out.ctypes.data)
        return out[0]


def _broadcast(name: str, value, n: int) -> list:
    if isinstance(value, (list, tuple)):
        if len(value) != n:
            raise ProblemError(f"{name} has {len(value)} entries for {n} cases")
        return list(value)
    return [value] * n


@dataclass
class CompiledPhysicalBatch:
    """Outcome of a batch of physical cases (arrays over cases).

    Attributes:
        x3_0, x4_0: starts (x4° NaN where the manifold gives none).
        J: cost at the horizon, +inf unless status is ok.
        cost_terms: shape (3, n), eq. 13's integrals up to ``t_end``.
        motor_work, motor_work_per_motor: E_abs and E_sum up to ``t_end`` [J].
        final_state: shape (8, n), the plant's state at ``t_end``.
        status: codes of :data:`vsa_embody.simulate.compiled.STATUS` (0 ok; 1: the
            stiffness was lost at ``t_end``; -1 infeasible start).
        t_end, nfev, nsteps: when each run ended, its evaluations and accepted steps.
    """

    x3_0: np.ndarray
    x4_0: np.ndarray
    J: np.ndarray
    cost_terms: np.ndarray
    motor_work: np.ndarray
    motor_work_per_motor: np.ndarray
    final_state: np.ndarray
    status: np.ndarray
    t_end: np.ndarray
    nfev: np.ndarray
    nsteps: np.ndarray

    @property
    def feasible(self) -> np.ndarray:
        return self.status == C.OK

    def messages(self) -> list[str]:
        """One line per case saying how its run ended."""
        return [C._message(s, t, x3, x4).replace("stiffness x4", "the plant's stiffness")
                for s, t, x3, x4 in zip(self.status, self.t_end, self.x3_0, self.x4_0)]


def compiled_physical_batch(problems: Problem | Sequence[Problem],
                            designs: Design | Sequence[Design], x3_0, x4_0=None, *,
                            servos: Servo | Sequence[Servo] | None = None,
                            bandwidth: float | None = None, damping: float | None = None,
                            rtol: float | None = None, atol: float | None = None,
                            max_steps: int | None = None, threads: int = 1,
                            models: str | os.PathLike | None = None) -> CompiledPhysicalBatch:
    """Run n physical cases in one C call (``threads`` > 1: that many calls on contiguous
    chunks, in parallel threads; results do not depend on it).

    Case i is ``problems[i]`` on ``designs[i]`` with ``servos[i]`` from ``x3_0[i]`` (x4° from
    the manifold, or ``x4_0[i]``); a single problem, design or servo is used for every case.
    Without servos, each design gets ``Servo.from_bandwidth(design, bandwidth, damping)``.
    """
    rtol, atol, max_steps, threads = _tolerances(rtol, atol, max_steps, threads)
    lib = load(models)
    x3 = np.atleast_1d(np.asarray(x3_0, dtype=float))
    if x3.ndim != 1 or x3.size == 0 or not np.all(np.isfinite(x3)):
        raise ProblemError(f"starts x3_0 must be finite and non-empty, got {x3_0!r}")
    n = x3.size
    probs = _broadcast("problems", problems, n)
    dsgs = _broadcast("designs", designs, n)
    srvs = _broadcast("servos", servos, n)
    if x4_0 is None:
        x4 = np.array([p.manifold_stiffnesses(np.array([v]))[0] for p, v in zip(probs, x3)])
    else:
        x4 = np.broadcast_to(np.asarray(x4_0, dtype=float), x3.shape).astype(float)
    start_ok = np.isfinite(x4) & (x4 > 0)
    cases = (_PhysicalProblem * n)()
    for i in range(n):
        cases[i] = _physical_problem(probs[i], dsgs[i], _servo(dsgs[i], srvs[i], bandwidth,
                                                                damping), rtol, atol, max_steps)
    out = np.zeros(n, dtype=RESULT_DTYPE)
    idx = np.flatnonzero(start_ok)
    if idx.size:
        sub = (_PhysicalProblem * idx.size)(*[cases[i] for i in idx])
        xs3, xs4 = np.ascontiguousarray(x3[idx]), np.ascontiguousarray(x4[idx])
        res = np.zeros(idx.size, dtype=RESULT_DTYPE)
        size = ctypes.sizeof(_PhysicalProblem)
        base = ctypes.addressof(sub)

        def chunk(a: int, b: int) -> None:
            lib.vsa_physical_loop_batch(b - a, base + a * size, xs3[a:].ctypes.data,
                                        xs4[a:].ctypes.data, res[a:].ctypes.data)

        C.run_in_chunks(idx.size, threads, chunk)
        out[idx] = res
    out["status"][~start_ok] = C.INFEASIBLE_START
    status = out["status"].astype(int)
    return CompiledPhysicalBatch(
        x3_0=x3, x4_0=x4, J=np.where(status == C.OK, out["J"], math.inf),
        cost_terms=out["cost_terms"].T.copy(), motor_work=out["motor_work"][:, 0].copy(),
        motor_work_per_motor=out["motor_work"][:, 1].copy(), final_state=out["y"].T.copy(),
        status=status, t_end=out["t_end"].copy(), nfev=out["nfev"].astype(int),
        nsteps=out["nsteps"].astype(int))


__all__ = ["CompiledPhysicalBatch", "CompiledPhysicalRun", "PhysicalPieces", "availability",
           "compiled_physical_batch", "compiled_physical_run", "load", "plant_law",
           "unsupported_reason"]
