"""Coordinated embodiment in n joints: x3° ∈ R^n optimised jointly, against each joint alone.

:func:`optimize_joints` scans a grid over the box where the desired motion lies (clipped to
the feasible side of each x1_i°) in batched runs of the compiled n-joint engine, then runs
Nelder-Mead (derivative-free) from the best grid local minima.  The optimum is "global
enough" when the scan covers the box at the grid's resolution, the best local end is below
every grid value, and the starts from distinct grid basins end at the same point; the result
says how many did (``agree``) and how far apart the ends are.

:func:`separate_joints` embodies each joint as if it were alone (its mass M_ii, its 2 x 2
block of W, its own motion without neighbours, the one-joint optimiser of
:mod:`vsa_embody.search.methods`) and evaluates the joined x3° on the coupled problem;
:func:`coordination` compares the two.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..errors import InfeasibleError, ProblemError
from ..model.joints import JointsProblem, stiffness_floors
from ..simulate.joints import desired_joint_motion, simulate_joints


class JointsCost:
    """J(x3°) for rows of candidates, by the compiled engine (or the reference), counted;
    +inf where a run does not reach the horizon or a stiffness reaches ``stiffness_floor``."""

    def __init__(self, problem: JointsProblem, engine: str | None = None, threads: int = 2,
                 models=None, stiffness_floor=None) -> None:
        from ..simulate.joints_compiled import joints_available
        if engine is None:
            engine = "compiled" if joints_available(models) else "reference"
        if engine not in ("compiled", "reference"):
            raise ProblemError(f"unknown engine {engine!r} for n joints; choose compiled or "
                               f"reference")
        self.problem, self.engine, self.threads, self.models = problem, engine, threads, models
        self.floors = stiffness_floors(problem, stiffness_floor)
        self.evaluations = 0

    def many(self, x3) -> np.ndarray:
        x3 = np.atleast_2d(np.asarray(x3, dtype=float))
        self.evaluations += x3.shape[0]
        if self.engine == "compiled":
            from ..simulate.joints_compiled import joints_batch
            return joints_batch(self.problem, x3, threads=self.threads, models=self.models,
                                stiffness_floor=self.floors).J
        out = []
        for row in x3:
            try:
                out.append(simulate_joints(self.problem, row, n_out=2,
                                           stiffness_floor=self.floors).J)
            except InfeasibleError:
                out.append(math.inf)
        return np.array(out)

    def __call__(self, x3) -> float:
        return float(self.many([x3])[0])


def default_box(problem: JointsProblem, margin: float = 1e-3) -> list[tuple[float, float]]:
    """Per joint the range the desired x1_i(t) sweeps, clipped to the feasible side."""
    t = np.linspace(0.0, problem.horizon, 4001)
    x1, _ = desired_joint_motion(problem, t)
    box = []
    for i, (flo, fhi) in enumerate(problem.feasible_box()):
        lo, hi = float(x1[i].min()), float(x1[i].max())
        width = max(hi - lo, 1e-6)
        lo = max(lo, flo + margin * width) if math.isfinite(flo) else lo
        hi = min(hi, fhi - margin * width) if math.isfinite(fhi) else hi
        if not lo < hi:
            raise InfeasibleError(f"no feasible x3_0[{i}] in the range of the desired motion")
        box.append((lo, hi))
    return box


@dataclass
class JointsOptimum:
    """The joint optimum of x3° ∈ R^n.

    Attributes:
        x3_0, x4_0: the optimum (lists of n); J: its cost.
        box: the scanned box; grid_points: per axis; grid_best: J and x3° of the best grid point.
        starts: per local start, {"start", "x3_0", "J", "nfev"}.
        agree: how many starts ended within ``tolerance`` of the best x3°.
        spread: largest distance of an end from the best x3°, over the agreeing starts.
        evaluations: engine runs; engine: which engine.
    """

    x3_0: list
    x4_0: list
    J: float
    box: list
    grid_points: int
    grid_best: dict
    starts: list
    agree: int
    spread: float
    tolerance: float
    evaluations: int
    engine: str
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return asdict(self)

    def basins(self) -> list[dict]:
        """The distinct local minima the starts ended at, best first: per basin its
        ``x3_0``, ``J`` and how many starts ended there (``starts``); two ends are one basin
        when they are within ``tolerance`` or their J agree to 1e-9 relative."""
        out: list[dict] = []
        for r in sorted(self.starts, key=lambda r: r["J"]):
            for b in out:
                if (float(np.linalg.norm(np.subtract(r["x3_0"], b["x3_0"]))) <= self.tolerance
                        or abs(r["J"] - b["J"]) <= 1e-9 * max(1.0, abs(b["J"]))):
                    b["starts"] += 1
                    break
            else:
                out.append({"x3_0": list(r["x3_0"]), "J": r["J"], "starts": 1})
        return out


def _grid_minima(J: np.ndarray) -> list[tuple[int, ...]]:
    """Indices of the grid's local minima (no neighbour, diagonals included, is lower)."""
    out = []
    shape = J.shape
    for idx in np.ndindex(shape):
        v = J[idx]
        if not math.isfinite(v):
            continue
        lowest = True
        for off in np.ndindex(*(3,) * J.ndim):
            nb = tuple(i + o - 1 for i, o in zip(idx, off, strict=True))
            if nb == idx or any(not 0 <= k < s for k, s in zip(nb, shape, strict=True)):
                continue
            if J[nb] < v:
                lowest = False
                break
        if lowest:
            out.append(idx)
    return sorted(out, key=lambda k: J[k])


def _starts(J: np.ndarray, count: int) -> list[tuple[int, ...]]:
    """Up to ``count`` grid starts: the grid's local minima, best first, then the best point
    of each of the 2^n half-boxes (split at the middle of each axis) not yet taken, so that
    even a single basin is entered from several sides."""
    picks = _grid_minima(J)[:max(1, count)]
    g = J.shape[0]
    for corner in np.ndindex(*(2,) * J.ndim):
        if len(picks) >= count:
            break
        sl = tuple(slice(0, (g + 1) // 2) if c == 0 else slice(g // 2, g) for c in corner)
        sub = np.where(np.isfinite(J[sl]), J[sl], np.inf)
        if not np.isfinite(sub).any():
            continue
        local = np.unravel_index(int(np.argmin(sub)), sub.shape)
        idx = tuple(int(s_.start + k) for s_, k in zip(sl, local, strict=True))
        if idx not in picks:
            picks.append(idx)
    return picks


def optimize_joints(problem: JointsProblem, *, box=None, grid_points: int | None = None,
                    starts: int = 4, xatol: float = 1e-6, fatol: float = 1e-10,
                    engine: str | None = None, threads: int = 2, models=None,
                    stiffness_floor=None) -> JointsOptimum:
    """The joint optimum of J over x3° ∈ R^n: a batched grid scan, then Nelder-Mead from
    ``starts`` grid points (:func:`_starts`; default grid: 41 points per axis for n = 2,
    fewer for more joints, at most ~2000 candidates).  With ``stiffness_floor`` (one value
    or one per joint) only runs whose stiffnesses stay above it count: the optimum a design
    with a least stiffness (the qbmove's 2 k a) can realise."""
    from scipy.optimize import minimize

    n = problem.n
    box = default_box(problem) if box is None else [tuple(map(float, b)) for b in box]
    if len(box) != n or any(not lo < hi for lo, hi in box):
        raise ProblemError(f"box must be {n} intervals (lower < upper), got {box!r}")
    if grid_points is None:
        grid_points = max(5, min(41, int(round(2000 ** (1.0 / n)))))
    if int(grid_points) < 3:
        raise ProblemError(f"grid_points must be >= 3, got {grid_points}")
    g = int(grid_points)
    ev = JointsCost(problem, engine, threads, models, stiffness_floor)
    axes = [np.linspace(lo, hi, g) for lo, hi in box]
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, n)
    J = ev.many(mesh).reshape((g,) * n)
    finite = np.isfinite(J)
    if not finite.any():
        raise InfeasibleError(f"every candidate in the box {box} is infeasible")
    cap = 10.0 * float(np.abs(J[finite]).max()) + 1.0
    minima = _starts(J, int(starts))
    step = np.array([(hi - lo) / (g - 1) for lo, hi in box])
    results = []
    for idx in minima:
        x0 = np.array([axes[k][i] for k, i in enumerate(idx)])
        simplex = np.vstack([x0] + [x0 + np.eye(n)[k] * step[k] for k in range(n)])
        before = ev.evaluations
        res = minimize(lambda x: min(ev(x), cap), x0, method="Nelder-Mead",
                       options={"xatol": xatol, "fatol": fatol, "initial_simplex": simplex,
                                "maxfev": 2000})
        results.append({"start": x0.tolist(), "x3_0": res.x.tolist(), "J": float(res.fun),
                        "nfev": ev.evaluations - before})
    best = min(results, key=lambda r: r["J"])
    ib = np.unravel_index(int(np.nanargmin(np.where(finite, J, np.inf))), J.shape)
    grid_best = {"J": float(J[ib]), "x3_0": [float(axes[k][i]) for k, i in enumerate(ib)]}
    if best["J"] > grid_best["J"]:
        raise InfeasibleError(f"the local searches ended above the best grid point "
                              f"({best['J']} > {grid_best['J']})")
    tol = 10.0 * max(xatol, 1e-3 * float(step.min()))
    dist = [float(np.linalg.norm(np.subtract(r["x3_0"], best["x3_0"]))) for r in results]
    agree = [d for d, r in zip(dist, results, strict=True)
             if d <= tol or abs(r["J"] - best["J"]) <= 1e-9 * max(1.0, abs(best["J"]))]
    x4 = problem.stiffness_on_manifold(best["x3_0"])
    return JointsOptimum(x3_0=[float(v) for v in best["x3_0"]], x4_0=[float(v) for v in x4],
                         J=float(best["J"]), box=[list(b) for b in box], grid_points=g,
                         grid_best=grid_best, starts=results, agree=len(agree),
                         spread=max(agree) if agree else math.nan, tolerance=tol,
                         evaluations=ev.evaluations, engine=ev.engine)


@dataclass
class SeparateEmbodiment:
    """Each joint embodied as if alone: its 1-D optimum, and the joined x3° on the coupled
    problem (``J`` is +inf and ``message`` says why when that start is infeasible there)."""

    x3_0: list
    J_alone: list
    J: float
    message: str


def separate_joints(problem: JointsProblem, *, engine: str | None = None,
                    models=None, stiffness_floor=None) -> SeparateEmbodiment:
    """Each joint's own 1-D optimum (:func:`vsa_embody.search.methods.minimize` on
    :meth:`JointsProblem.joint_alone`), then J of the joined x3° on the coupled problem.

    With ``stiffness_floor`` each joint's optimum is the one whose run alone keeps its
    stiffness above the joint's floor (:func:`optimize_joints` on the one-joint problem:
    scan and Nelder-Mead), and the joined start counts only if the coupled run does too."""
    from ..search.engines import default_engine
    from ..search.methods import minimize

    x3, J_alone = [], []
    if stiffness_floor is not None:
        floors = stiffness_floors(problem, stiffness_floor)
        for i in range(problem.n):
            alone = JointsProblem.from_problem(problem.joint_alone(i))
            res = optimize_joints(alone, engine=engine, models=models,
                                  stiffness_floor=[floors[i]])
            x3.append(float(res.x3_0[0]))
            J_alone.append(float(res.J))
        why = ("the run from the joined start reaches a stiffness floor or does not reach "
               "the horizon")
    else:
        floors = None
        one_engine = default_engine("reference", models) if engine is None else (
            "compiled" if engine == "compiled" else "reference")
        opts = {"models": models} if one_engine == "compiled" and models is not None else {}
        for i in range(problem.n):
            res = minimize(problem.joint_alone(i), engine=one_engine, **opts)
            x3.append(float(res.x3_0))
            J_alone.append(float(res.J))
        why = "the run from the joined start did not reach the horizon"
    try:
        problem.stiffness_on_manifold(x3)
    except InfeasibleError as exc:
        return SeparateEmbodiment(x3, J_alone, math.inf, str(exc))
    J = JointsCost(problem, engine, models=models, stiffness_floor=floors)(x3)
    return SeparateEmbodiment(x3, J_alone, J, "ok" if math.isfinite(J) else why)


@dataclass
class Coordination:
    """Coordinated (joint optimum) against separate (each joint alone) on one problem.

    J and the motor work E_abs [J] of both starts; ``saving_J`` = J_separate - J_coordinated,
    ``saving_work`` likewise; ``decoupled``: whether M, W and phi couple nothing.
    """

    coordinated: JointsOptimum
    separate: SeparateEmbodiment
    work_coordinated: float
    work_separate: float
    saving_J: float
    saving_work: float
    decoupled: bool

    def to_dict(self) -> dict:
        return asdict(self)


def coordination(problem: JointsProblem, *, engine: str | None = None, models=None,
                 n_out: int = 3001, **options) -> Coordination:
    """:func:`optimize_joints` and :func:`separate_joints` on ``problem``, and the motor
    work of both on the reference (:func:`vsa_embody.simulate.joints.motor_work`)."""
    from ..simulate.joints import motor_work

    opt = optimize_joints(problem, engine=engine, models=models, **options)
    sep = separate_joints(problem, engine=engine, models=models)
    e_opt = motor_work(simulate_joints(problem, opt.x3_0, n_out=n_out)).total
    e_sep = (motor_work(simulate_joints(problem, sep.x3_0, n_out=n_out)).total
             if math.isfinite(sep.J) else math.inf)
    return Coordination(opt, sep, e_opt, e_sep, sep.J - opt.J, e_sep - e_opt,
                        problem.is_decoupled())


def format_coordination(c: Coordination) -> str:
    """A text table of :func:`coordination`."""
    rows = [("coordinated", c.coordinated.x3_0, c.coordinated.J, c.work_coordinated),
            ("separate", c.separate.x3_0, c.separate.J, c.work_separate)]
    out = [f"{'embodiment':<12} {'x3_0':<28} {'J':>12} {'E_abs [J]':>11}"]
    for name, x3, J, E in rows:
        out.append(f"{name:<12} {'[' + ', '.join(f'{v:.6f}' for v in x3) + ']':<28} "
                   f"{J:12.6f} {E:11.4f}")
    out.append(f"{'saving':<12} {'':<28} {c.saving_J:12.6f} {c.saving_work:11.4f}")
    o = c.coordinated
    out.append(f"(joint optimum: {o.agree} of {len(o.starts)} Nelder-Mead starts agree within "
               f"{o.spread:.2g}; {o.grid_points}^{len(o.x3_0)} grid, {o.evaluations} runs, "
               f"engine {o.engine})")
    return "\n".join(out)
