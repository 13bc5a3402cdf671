"""The change of coordinates S: q -> (r̄, k) of eq. 4-8, for any design.

:class:`NumericCoordinates` computes, from nothing but a :class:`Design`,

- r̄(q) = argmin_r V(q, r), V = H_s o lambda (eq. 5): Newton's method on
  dV/dr = 0 from the design's guess (with d2V/dr2 as derivative), falling back
  to Brent minimisation (:func:`scipy.optimize.minimize_scalar`) when Newton
  fails or lands on a point that is not a minimum; for a design whose V is not
  convex in r this is the local minimum nearest the guess.  The Newton paths
  are plain arithmetic, so a warm-started S and S^-1 need no scipy;
- k(q) = +d2V/dr2 at r̄ (eq. 6-7).  **Sign:** the paper's eq. 7 writes
  k = -d2(H_s o lambda)/dr2, which would make the stiffness negative at a
  minimum of the energy.  A stable spring has k > 0 and the abstract model
  (docs/math.md, eq. 10) uses the force x4 (x3 - x1), i.e. k = +d2V/dr2; that is
  what is computed here;
- dS/dq (eq. 8) by **central differences** of S with step
  h_j = ``step`` * max(1, |q_j|) (default 1e-5).  The truncation error is
  O(h^2 |S'''|) and the round-off O(eps_S / h), with eps_S ~ 1e-15 relative
  because r̄ is polished by Newton to machine precision: about 1e-9 relative
  in practice (the tests compare it with the closed form to 1e-7);
- S^-1(r̄, k) by chord-Newton steps from a guess (the caller's, e.g. the
  previous solution in a simulation, else the design's ``configuration_guess``),
  with :func:`scipy.optimize.root` (MINPACK hybrid method with the Jacobian
  above) as fallback, raising :class:`InfeasibleError` naming (r̄, k) when the
  target is not reached.  S(q) and dS/dq are remembered for the last few exact
  q, so S^-1 warm-started at its previous solution (as in a simulation) starts
  from the S and the Jacobian already computed there: the same numbers, not
  recomputed.

On top of S the module gives the pseudo mass matrix M~ = (dS/dq)^-T M
(dS/dq)^-1 (eq. 9), which is the control metric W of the controller, and a
measure of how far Assumption 1 (dS/dq independent of q) fails over an
operating box.  S is a diffeomorphism only for n = 2 motors, so those
functions require two.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar, root

from ..errors import InfeasibleError, ProblemError
from ..model.problem import check_finite
from .base import Design, Matrix, Vector


class NumericCoordinates:
    """S, dS/dq and S^-1 of a design computed numerically (see module docstring).

    The object remembers its last few S(q) and dS/dq by q, so it assumes the design's
    parameters do not change after it is built: build a new one for a changed design
    (:func:`coordinates_for` does, per call).

    Args:
        design: the design (n = 2 motors).
        step: relative central-difference step of dS/dq.
        xtol: relative tolerance of S^-1.
    """

    exact = False
    #: How many guess-free S(q) the object remembers (see :meth:`S`).
    MEMO_SIZE = 4

    def __init__(self, design: Design, *, step: float = 1e-5, xtol: float = 1e-12) -> None:
        if design.n_motors != 2:
            raise ProblemError(f"the change of coordinates S: q -> (r̄, k) is a diffeomorphism "
                               f"only for 2 motors; design {design.name!r} has "
                               f"{design.n_motors}")
        self.design = design
        self.step = check_finite("step", step, positive=True)
        self.xtol = check_finite("xtol", xtol, positive=True)
        self._memo_S: dict[tuple[float, float], tuple[float, float]] = {}
        self._memo_jacobian: tuple[tuple[float, float], Matrix] | None = None

    # --- r̄(q), eq. 5 ----------------------------------------------------------
    def equilibrium(self, q: Sequence[float], guess: float | None = None) -> float:
        """r̄(q) = argmin_r (H_s o lambda)(q, r).

        Newton's method on dV/dr = 0 from ``guess`` (default: the design's
        ``equilibrium_guess``), plain arithmetic, stopping when the step is
        below 1e-13 relative; if it fails (non-positive curvature, no
        convergence in 30 steps) Brent minimisation of V
        (:func:`scipy.optimize.minimize_scalar`) finds the minimum, then Newton
        polishes it.
        """
        return self._solve(q, guess)[0]

    def _solve(self, q: Sequence[float], guess: float | None) -> tuple[float, float]:
        """(r̄, d2V/dr2 at r̄) by :meth:`equilibrium`'s method, the curvature from its Newton."""
        d = self.design
        r = d.equilibrium_guess(q) if guess is None else float(guess)
        newton = _newton_stationary(d, q, r)
        if newton is not None:
            return newton
        span = max(1.0, max(abs(v - r) for v in q))
        res = minimize_scalar(lambda x: d.potential(q, x), bracket=(r - span, r + span))
        if not res.success or not math.isfinite(res.x):
            raise InfeasibleError(f"no equilibrium found for q = {tuple(q)}: {res.message}")
        polished = _newton_stationary(d, q, float(res.x))
        if polished is not None:
            return polished
        r = float(res.x)
        return r, d.output_stiffness(q, r)

    def S(self, q: Sequence[float], guess: float | None = None) -> tuple[float, float]:
        """(r̄, k) at q: r̄ = argmin_r V(q, r) and k = +d2V/dr2 at r̄.

        The sign is the opposite of the paper's eq. 7 (whose minus sign would
        give k < 0 at an energy minimum); k > 0 is a stable spring, as eq. 10
        needs.  A configuration without a stable equilibrium (k <= 0) raises
        InfeasibleError.

        Without a ``guess`` the answer depends on q alone, so the last
        :attr:`MEMO_SIZE` of them are remembered by exact q: in a simulation
        S^-1 ends on S(q) and dS/dq at the same q asks for it again, as does the
        next S^-1 warm-started there.
        """
        key = (float(q[0]), float(q[1]))
        if guess is None:
            memo = self._memo_S.get(key)
            if memo is not None:
                return memo
        s = self._stable(key, guess)
        if guess is None:
            if len(self._memo_S) >= self.MEMO_SIZE:
                del self._memo_S[next(iter(self._memo_S))]  # the oldest
            self._memo_S[key] = s
        return s

    def _stable(self, q: tuple[float, float], guess: float | None) -> tuple[float, float]:
        """:meth:`S` at a tuple of floats q, not remembered."""
        r, k = self._solve(q, guess)
        if not k > 0.0:
            raise InfeasibleError(f"configuration q = {q} has no stable equilibrium "
                                  f"(stiffness {k:.6g} <= 0 at r = {r:.6g})", None, k)
        return r, k

    # --- dS/dq, eq. 8 -----------------------------------------------------------
    def jacobian(self, q: Sequence[float]) -> Matrix:
        """dS/dq by central differences (rows: r̄, k; columns: q1, q2).

        The last one is remembered by exact q: a simulation's S^-1, warm-started
        at the previous solution, takes it as its first chord matrix, which is
        what it would compute there anyway.
        """
        q1, q2 = float(q[0]), float(q[1])
        memo = self._memo_jacobian
        if memo is not None and memo[0] == (q1, q2):
            return memo[1]
        r0 = self.S((q1, q2))[0]
        h1 = self.step * max(1.0, abs(q1))
        h2 = self.step * max(1.0, abs(q2))
        stable = self._stable
        rp, kp = stable((q1 + h1, q2), r0)
        rm, km = stable((q1 - h1, q2), r0)
        r2p, k2p = stable((q1, q2 + h2), r0)
        r2m, k2m = stable((q1, q2 - h2), r0)
        J = (((rp - rm) / (2 * h1), (r2p - r2m) / (2 * h2)),
             ((kp - km) / (2 * h1), (k2p - k2m) / (2 * h2)))
        self._memo_jacobian = ((q1, q2), J)
        return J

    # --- S^-1 --------------------------------------------------------------------
    def inverse(self, equilibrium: float, stiffness: float,
                guess: Sequence[float] | None = None) -> Vector:
        """q with S(q) = (r̄, k), from ``guess`` (default: the design's guess).

        A few chord-Newton steps (Jacobian refreshed when the residual stops
        falling fast) settle a warm start cheaply, as in a simulation; if they do
        not reach ``xtol`` (relative residual), :func:`scipy.optimize.root`
        (MINPACK hybrid) takes over.  Unreached targets raise InfeasibleError.
        """
        target = (float(equilibrium), float(stiffness))
        if not target[1] > 0.0:
            raise InfeasibleError(f"stiffness k = {stiffness} must be > 0", None, stiffness)
        q0 = tuple(float(v) for v in guess) if guess is not None else \
            tuple(self.design.configuration_guess(*target))
        scale = (max(1.0, abs(target[0])), max(1.0, abs(target[1])))

        def residual(q):
            s = self.S(q)
            return ((s[0] - target[0]) / scale[0], (s[1] - target[1]) / scale[1])

        q = self._chord_newton(q0, residual, scale)
        if q is not None:
            return q

        def fun(q):
            try:
                return np.array(residual(tuple(q)))
            except InfeasibleError:
                return np.array([1e6, 1e6])

        def jac(q):
            try:
                J = np.array(self.jacobian(tuple(q)))
            except InfeasibleError:
                return np.eye(2)
            return J / np.array(scale)[:, None]

        sol = root(fun, np.array(q0, dtype=float), jac=jac, method="hybr",
                   options={"xtol": self.xtol})
        res = float(np.max(np.abs(fun(sol.x))))
        if not res <= 1e3 * self.xtol:
            # MINPACK's own message says "converged" when the residual overflows: name that
            why = (f"relative residual {res:.3g}; {sol.message}" if math.isfinite(res) else
                   f"S overflows at q = ({sol.x[0]:.6g}, {sol.x[1]:.6g}): the design's "
                   f"parameters {self.design.parameters()} are out of range")
            raise InfeasibleError(
                f"(r̄, k) = ({target[0]:.6g}, {target[1]:.6g}) is not reachable by design "
                f"{self.design.name!r}: S^-1 did not converge from q = {q0} ({why})",
                None, target[1])
        return tuple(float(v) for v in sol.x)

    def _chord_newton(self, q, residual, scale, max_iter: int = 8):
        """Chord-Newton iterations for S(q) = target; None if they do not converge."""
        try:
            f = residual(q)
            J = None
            for _ in range(max_iter):
                err = max(abs(f[0]), abs(f[1]))
                if err <= self.xtol:
                    return q
                if J is None:
                    Jq = self.jacobian(q)
                    J = tuple((Jq[i][0] / scale[i], Jq[i][1] / scale[i]) for i in range(2))
                dq = _solve2(J, f)
                q = (q[0] - dq[0], q[1] - dq[1])
                f = residual(q)
                if max(abs(f[0]), abs(f[1])) > 1e-2 * err:
                    J = None  # slow progress: refresh the Jacobian
        except (InfeasibleError, ZeroDivisionError, OverflowError):
            return None
        return None


def _solve2(J, b):
    """x with J x = b for a 2x2 J (Cramer's rule)."""
    det = J[0][0] * J[1][1] - J[0][1] * J[1][0]
    return ((J[1][1] * b[0] - J[0][1] * b[1]) / det, (J[0][0] * b[1] - J[1][0] * b[0]) / det)


def _newton_stationary(design: Design, q: Sequence[float], r: float,
                       max_iter: int = 30) -> tuple[float, float] | None:
    """Newton on dV/dr = 0 from r: (root, d2V/dr2 there) if the root is a minimum, else None.

    The curvature at each new iterate serves both as the next Newton derivative and,
    after the last step, as the stiffness k returned with the root (one evaluation
    per iterate, not two).
    """
    scale = max(1.0, abs(r))
    tol = 1e-13 * scale
    try:
        curvature = design.output_stiffness(q, r)
        for _ in range(max_iter):
            if not curvature > 0.0:
                return None
            step = design.output_reaction(q, r) / curvature
            r -= step
            curvature = design.output_stiffness(q, r)
            if abs(step) <= tol:
                return (r, curvature) if curvature > 0.0 and math.isfinite(r) else None
    except (ZeroDivisionError, OverflowError, ValueError):
        return None
    return None


def coordinates_for(design: Design, kind: str = "auto"):
    """The change of coordinates of ``design``.

    ``kind``: ``"analytic"`` (the design's closed form; ProblemError if it has
    none), ``"numeric"`` (:class:`NumericCoordinates`) or ``"auto"`` (analytic
    when available).  An already built coordinates object is passed through.
    """
    if not isinstance(kind, str):
        return kind
    if kind not in ("auto", "analytic", "numeric"):
        raise ProblemError(f"unknown coordinates kind {kind!r}; choose auto, analytic or numeric")
    if kind == "numeric":
        return NumericCoordinates(design)
    analytic = design.analytic_coordinates()
    if analytic is None:
        if kind == "analytic":
            raise ProblemError(f"design {design.name!r} has no closed-form change of "
                               "coordinates; use 'numeric'")
        return NumericCoordinates(design)
    return analytic


# --- eq. 9 and Assumption 1 ------------------------------------------------------

def pseudo_mass_matrix(design: Design, q: Sequence[float], coordinates=None) -> np.ndarray:
    """M~ = (dS/dq)^-T M (dS/dq)^-1 at q (eq. 9), a 2x2 SPD array."""
    coords = coordinates_for(design, "auto" if coordinates is None else coordinates)
    J = np.array(coords.jacobian(q), dtype=float)
    if abs(np.linalg.det(J)) < 1e-12 * max(1.0, np.abs(J).max()) ** 2:
        raise InfeasibleError(f"dS/dq is singular at q = {tuple(q)}: S is not a "
                              "diffeomorphism there")
    Jinv = np.linalg.inv(J)
    Mt = Jinv.T @ np.diag(design.inertia) @ Jinv
    return 0.5 * (Mt + Mt.T)


def metric_entries(Mt) -> tuple[float, float, float]:
    """(w11, w12, w22) of a symmetric 2x2 matrix, for ``Problem(metric=...)``."""
    Mt = np.asarray(Mt, dtype=float)
    return float(Mt[0, 0]), float(0.5 * (Mt[0, 1] + Mt[1, 0])), float(Mt[1, 1])


def metric_at(design: Design, equilibrium: float, stiffness: float,
              coordinates=None) -> tuple[float, float, float]:
    """The control metric W = M~ at the operating point (r̄, k) as (w11, w12, w22)."""
    coords = coordinates_for(design, "auto" if coordinates is None else coordinates)
    q = coords.inverse(equilibrium, stiffness)
    return metric_entries(pseudo_mass_matrix(design, q, coords))


@dataclass
class Assumption1Report:
    """How far Assumption 1 (dS/dq independent of q) fails over an operating box.

    Attributes:
        measure: max over the box of ||dS/dq(q) - dS/dq(q0)||_2 / ||dS/dq(q0)||_2,
            q0 = S^-1 of the box centre (0 when Assumption 1 holds).
        metric_variation: the same for M~ (what the controller's W misses).
        worst_point: (r̄, k) where ``measure`` is attained.
        center, box, points: the box (r̄ range, k range), its centre and grid size.
        jacobian_center: dS/dq at q0.
    """

    measure: float
    metric_variation: float
    worst_point: tuple[float, float]
    center: tuple[float, float]
    box: tuple[tuple[float, float], tuple[float, float]]
    points: int
    jacobian_center: list[list[float]] = field(default_factory=list)

    def to_dict(self) -> dict:
        """JSON-ready dictionary."""
        return {"measure": self.measure, "metric_variation": self.metric_variation,
                "worst_point": list(self.worst_point), "center": list(self.center),
                "box": [list(self.box[0]), list(self.box[1])], "points": self.points,
                "jacobian_center": self.jacobian_center}


def check_box(box) -> tuple[tuple[float, float], tuple[float, float]]:
    """Validate an operating box ((r̄_lo, r̄_hi), (k_lo, k_hi)) with k_lo > 0."""
    try:
        (r_lo, r_hi), (k_lo, k_hi) = box
    except (TypeError, ValueError):
        raise ProblemError(f"operating box must be ((rbar_lo, rbar_hi), (k_lo, k_hi)), "
                           f"got {box!r}") from None
    r_lo, r_hi = check_finite("rbar_lo", r_lo), check_finite("rbar_hi", r_hi)
    k_lo, k_hi = check_finite("k_lo", k_lo, positive=True), check_finite("k_hi", k_hi)
    if not (r_lo <= r_hi and k_lo <= k_hi):
        raise ProblemError(f"operating box needs lo <= hi, got {box!r}")
    return (r_lo, r_hi), (k_lo, k_hi)


def assumption1_measure(design: Design, box, *, points: int = 5,
                        coordinates=None) -> Assumption1Report:
    """Max relative variation of dS/dq (and of M~) over a grid on the box.

    The grid has ``points`` x ``points`` nodes of (r̄, k) including the corners;
    each node is mapped to q by S^-1 (warm-started from its neighbour).
    """
    box = check_box(box)
    if int(points) < 2:
        raise ProblemError(f"points must be >= 2, got {points}")
    coords = coordinates_for(design, "auto" if coordinates is None else coordinates)
    (r_lo, r_hi), (k_lo, k_hi) = box
    center = (0.5 * (r_lo + r_hi), 0.5 * (k_lo + k_hi))
    q0 = coords.inverse(*center)
    J0 = np.array(coords.jacobian(q0))
    M0 = pseudo_mass_matrix(design, q0, coords)
    n0, m0 = np.linalg.norm(J0, 2), np.linalg.norm(M0, 2)
    worst, worst_pt, mworst = 0.0, center, 0.0
    guess = q0
    for rb in np.linspace(r_lo, r_hi, int(points)):
        for k in np.linspace(k_lo, k_hi, int(points)):
            q = coords.inverse(float(rb), float(k), guess)
            guess = q
            J = np.array(coords.jacobian(q))
            v = float(np.linalg.norm(J - J0, 2) / n0)
            mv = float(np.linalg.norm(pseudo_mass_matrix(design, q, coords) - M0, 2) / m0)
            if v > worst:
                worst, worst_pt = v, (float(rb), float(k))
            mworst = max(mworst, mv)
    return Assumption1Report(measure=worst, metric_variation=mworst, worst_point=worst_pt,
                             center=center, box=box, points=int(points),
                             jacobian_center=J0.tolist())
