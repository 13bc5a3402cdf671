"""The embodiment problem: desired motion, actuator, metric, horizon and cost.

A :class:`Problem` gathers every number of Problem 1 of the paper and checks
them once, so simulators and optimizers can trust their input.  The maths is in
:mod:`vsa_embody.model.equations`; this module only validates and dispatches.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from .. import defaults as D
from ..errors import InfeasibleError, ProblemError
from . import equations as eq

#: Cost weights (equilibrium, stiffness, control) of the two named readings of eq. 13.
COST_PRESETS: dict[str, tuple[float, float, float]] = {
    "eq13": (0.5, 0.5, 0.5),
    "reported": (1.0, 1.0, 0.0),
}


def check_finite(name: str, value: float, *, positive: bool = False,
                 nonnegative: bool = False) -> float:
    """Return ``value`` as float, or raise ProblemError naming it.

    ``positive`` also refuses a subnormal value (below ``sys.float_info.min``, 2.2e-308):
    a mass, inertia or tolerance that small is a typo, and its reciprocal overflows.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ProblemError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ProblemError(f"{name} must be finite, got {v}")
    if positive and v <= 0.0:
        raise ProblemError(f"{name} must be > 0, got {v}")
    if positive and v < sys.float_info.min:
        raise ProblemError(f"{name} = {v} is below the smallest normal number "
                           f"{sys.float_info.min:.3g}")
    if nonnegative and v < 0.0:
        raise ProblemError(f"{name} must be >= 0, got {v}")
    return v


def check_metric(w11: float, w12: float, w22: float) -> tuple[float, float, float]:
    """(w11, w12, w22) as floats, or ProblemError unless they are finite and the symmetric
    W = [[w11, w12], [w12, w22]] is positive definite."""
    w11, w12, w22 = (check_finite(n, v) for n, v in
                     zip(("W11", "W12", "W22"), (w11, w12, w22), strict=True))
    if not (math.isfinite(w11 * w22) and math.isfinite(w12 * w12)):
        raise ProblemError(f"metric W = [[{w11}, {w12}], [{w12}, {w22}]] is too large: "
                           f"its determinant overflows")
    if w11 <= 0 or w22 <= 0 or w11 * w22 - w12 * w12 <= 0:
        raise ProblemError(f"metric W must be positive definite, got "
                           f"[[{w11}, {w12}], [{w12}, {w22}]]")
    return w11, w12, w22


def metric_condition(w11: float, w12: float, w22: float) -> float:
    """Condition number of the symmetric 2x2 metric W (ratio of its eigenvalues).

    W is scaled by its largest entry first (the ratio does not change), so that the sum of
    two huge entries cannot overflow."""
    scale = max(abs(w11), abs(w12), abs(w22))
    if scale > 0.0 and math.isfinite(scale):
        w11, w12, w22 = w11 / scale, w12 / scale, w22 / scale
    mean = 0.5 * (w11 + w22)
    radius = math.hypot(0.5 * (w11 - w22), w12)
    low = mean - radius
    if not low > 0.0:  # also catches a cancellation to 0 in a nearly singular W
        det = w11 * w22 - w12 * w12
        low = det / (mean + radius) if det > 0.0 else 0.0
    return (mean + radius) / low if low > 0.0 else math.inf


def _coefficient_table(coefficients) -> tuple[float, ...] | tuple[tuple[float, ...], ...]:
    """Validated coefficients: a flat tuple (phi(x1) = sum c_i x1^i) when no entry is a
    sequence, else the table c[i][j] of x1^i x2^j as rows padded with zeros to one length."""
    if isinstance(coefficients, (str, bytes)) or not hasattr(coefficients, "__len__"):
        raise ProblemError(f"motion coefficients must be a list of numbers or of rows "
                           f"c[i][j] (of x1^i x2^j), got {coefficients!r}")
    entries = list(coefficients)
    if not entries:
        raise ProblemError("motion polynomial needs at least one coefficient")
    if not any(isinstance(e, (list, tuple)) for e in entries):
        return tuple(check_finite(f"coefficient c{i}", e) for i, e in enumerate(entries))
    rows = [list(e) if isinstance(e, (list, tuple)) else [e] for e in entries]
    if any(not r for r in rows):
        raise ProblemError("every row c[i] of the motion's coefficient table needs at least "
                           "one entry (c[i][0], the coefficient of x1^i)")
    width = max(len(r) for r in rows)
    return tuple(tuple(check_finite(f"coefficient c[{i}][{j}]", r[j]) if j < len(r) else 0.0
                       for j in range(width)) for i, r in enumerate(rows))


def check_horizon(horizon) -> float:
    """The horizon T [s] as a float: finite, > 0 and within ``MAX_HORIZON``, or
    ProblemError naming it."""
    horizon = check_finite("horizon T", horizon, positive=True)
    if horizon > D.MAX_HORIZON:
        raise ProblemError(f"horizon T = {horizon:g} s is above the limit {D.MAX_HORIZON:g} s")
    return horizon


def check_stabilisation(stabilisation) -> float:
    """The stabilisation lambda [1/s] as a float: finite, >= 0 and within
    ``MAX_STABILISATION``, or ProblemError naming it."""
    stabilisation = check_finite("stabilisation lambda", stabilisation, nonnegative=True)
    if stabilisation > D.MAX_STABILISATION:
        raise ProblemError(f"stabilisation lambda = {stabilisation:g} 1/s is above the limit "
                           f"{D.MAX_STABILISATION:g} 1/s (a stiff loop)")
    return stabilisation


@dataclass(frozen=True)
class Motion:
    """Desired motion x1'' = phi(x1, x2), phi a polynomial.

    ``coefficients`` is either flat, phi(x1) = sum coefficients[i] x1**i (the paper's
    conservative motions), or a table, phi = sum coefficients[i][j] x1**i x2**j (rows of
    one length; velocity-dependent motions such as limit cycles).
    """

    name: str
    coefficients: tuple[float, ...] | tuple[tuple[float, ...], ...]
    parameters: dict[str, float] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "coefficients", _coefficient_table(self.coefficients))

    @classmethod
    def harmonic(cls, omega: float = D.OMEGA) -> Motion:
        """Harmonic oscillator phi = -omega^2 x1 (Section 6.1)."""
        omega = check_finite("omega", omega, positive=True)
        return cls("harmonic", eq.harmonic_coefficients(omega), {"omega": omega})

    @classmethod
    def duffing(cls, alpha: float = D.ALPHA, beta: float = D.BETA,
                gamma: float = D.GAMMA) -> Motion:
        """Undamped Duffing oscillator x1'' + beta x1 + alpha x1^3 = gamma (eq. 15)."""
        a = check_finite("alpha", alpha)
        b = check_finite("beta", beta)
        g = check_finite("gamma", gamma)
        return cls("duffing", eq.duffing_coefficients(a, b, g),
                   {"alpha": a, "beta": b, "gamma": g})

    @classmethod
    def vanderpol(cls, mu: float = D.MU, omega: float = D.OMEGA) -> Motion:
        """Van der Pol oscillator phi = mu (1 - x1^2) x2 - omega^2 x1: for mu > 0 an
        attracting limit cycle of amplitude near 2."""
        mu = check_finite("mu", mu, positive=True)
        omega = check_finite("omega", omega, positive=True)
        return cls("vanderpol", eq.vanderpol_coefficients(mu, omega),
                   {"mu": mu, "omega": omega})

    @classmethod
    def rayleigh(cls, mu: float = D.MU, omega: float = D.OMEGA) -> Motion:
        """Rayleigh oscillator phi = mu (x2 - x2^3/3) - omega^2 x1: for mu > 0 an
        attracting limit cycle (its velocity is the Van der Pol position's derivative)."""
        mu = check_finite("mu", mu, positive=True)
        omega = check_finite("omega", omega, positive=True)
        return cls("rayleigh", eq.rayleigh_coefficients(mu, omega),
                   {"mu": mu, "omega": omega})

    @classmethod
    def polynomial(cls, coefficients: Sequence[float] | Sequence[Sequence[float]]) -> Motion:
        """General polynomial: phi(x1) = sum c_i x1^i (flat, lowest power first), or the
        table c[i][j] of x1^i x2^j (row i lists the powers of x2, lowest first)."""
        return cls("polynomial", coefficients)  # type: ignore[arg-type]

    @classmethod
    def named(cls, name: str, **parameters: float) -> Motion:
        """Build a motion by name ('harmonic', 'duffing', 'vanderpol', 'rayleigh'), for the
        CLI and TOML files."""
        makers = {"harmonic": cls.harmonic, "duffing": cls.duffing,
                  "vanderpol": cls.vanderpol, "rayleigh": cls.rayleigh}
        if name not in makers:
            raise ProblemError(f"unknown motion {name!r}; choose one of "
                               f"{', '.join(sorted(makers))} or give polynomial coefficients")
        return makers[name](**parameters)

    @property
    def table(self) -> tuple[tuple[float, ...], ...]:
        """The coefficients as the rectangular table c[i][j] of x1^i x2^j (a flat motion
        is one column)."""
        c = self.coefficients
        if isinstance(c[0], tuple):
            return c  # type: ignore[return-value]
        return tuple((float(ci),) for ci in c)  # type: ignore[arg-type]

    @property
    def velocity_dependent(self) -> bool:
        """Whether phi depends on x2 (a coefficient of x1^i x2^j, j >= 1, is nonzero)."""
        return any(cij != 0.0 for row in self.table for cij in row[1:])

    def phi(self, x1, x2):
        """Desired acceleration at (x1, x2)."""
        return eq.phi(self.coefficients, x1, x2)


def cost_weights(cost: str | Sequence[float]) -> tuple[str, tuple[float, float, float]]:
    """Resolve a preset name or three explicit weights to (label, weights)."""
    if isinstance(cost, str):
        if cost not in COST_PRESETS:
            raise ProblemError(f"unknown cost preset {cost!r}; choose one of "
                               f"{', '.join(COST_PRESETS)} or give three weights")
        return cost, COST_PRESETS[cost]
    weights = tuple(cost)
    if len(weights) != 3:
        raise ProblemError(f"cost weights need three values (equilibrium, stiffness, "
                           f"control), got {len(weights)}")
    names = ("equilibrium", "stiffness", "control")
    w = tuple(check_finite(f"cost weight {n}", v, nonnegative=True)
              for n, v in zip(names, weights, strict=True))
    for name, preset in COST_PRESETS.items():
        if w == preset:
            return name, preset
    return "custom", w  # type: ignore[return-value]


class CostReading:
    """The cost reading of a problem's ``cost`` field (a preset name or three weights),
    for :class:`Problem` and the n-joint problem alike."""

    cost: str | tuple[float, float, float]

    @property
    def weights(self) -> tuple[float, float, float]:
        """Weights of the (equilibrium, stiffness, control) cost terms."""
        return cost_weights(self.cost)[1]

    @property
    def cost_label(self) -> str:
        """Name of the cost reading: a preset name or 'custom'."""
        return cost_weights(self.cost)[0]


@dataclass(frozen=True)
class Problem(CostReading):
    """One instance of Problem 1 (paper Section 3) with the choices of Section 6.

    Attributes:
        motion: the desired motion (phi).
        mass: output inertia m [kg], > 0.
        x1_0, x2_0: initial output position r° [m] and velocity [m/s].
        metric: control metric W as (w11, w12, w22), symmetric positive definite
            (the paper's pseudo mass matrix M~ of eq. 9; Table 1: diag(1, 4)).
        horizon: cost horizon T [s] (the paper integrates over 100 s).
        cost: preset name ('eq13', 'reported') or weights of the three terms.
        fixed_stiffness: the comparison case u2 = 0.
        stabilisation: gain lambda >= 0 [1/s] making dh/dt = -lambda h (0 = paper).
    """

    motion: Motion
    mass: float = D.MASS
    x1_0: float = D.X1_0
    x2_0: float = D.X2_0
    metric: tuple[float, float, float] = D.METRIC
    horizon: float = D.HORIZON
    cost: str | tuple[float, float, float] = D.COST
    fixed_stiffness: bool = False
    stabilisation: float = D.STABILISATION

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if not isinstance(self.motion, Motion):
            raise ProblemError(f"motion must be a Motion, got {self.motion!r}")
        set_(self, "mass", check_finite("mass m", self.mass, positive=True))
        set_(self, "x1_0", check_finite("x1_0", self.x1_0))
        set_(self, "x2_0", check_finite("x2_0", self.x2_0))
        set_(self, "horizon", check_horizon(self.horizon))
        set_(self, "stabilisation", check_stabilisation(self.stabilisation))
        metric = tuple(self.metric)
        if len(metric) == 2:  # diagonal given
            metric = (metric[0], 0.0, metric[1])
        if len(metric) != 3:
            raise ProblemError(f"metric W needs (w11, w22) or (w11, w12, w22), got {metric!r}")
        w11, w12, w22 = check_metric(*metric)
        cond = metric_condition(w11, w12, w22)
        if not cond <= D.MAX_METRIC_CONDITION:
            raise ProblemError(f"metric W = [[{w11}, {w12}], [{w12}, {w22}]] is ill-conditioned "
                               f"(condition number {cond:.3g} > {D.MAX_METRIC_CONDITION:g})")
        set_(self, "metric", (w11, w12, w22))
        label, weights = cost_weights(self.cost)
        set_(self, "cost", label if label != "custom" else weights)
        set_(self, "fixed_stiffness", bool(self.fixed_stiffness))

    # -- derived quantities ---------------------------------------------------
    def with_(self, **changes) -> Problem:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def control(self, x1, x2, x3, x4):
        """Control (u1, u2) of this problem's law at state x."""
        return eq.control_law(self.mass, self.motion.coefficients, *self.metric,
                              self.stabilisation, self.fixed_stiffness, x1, x2, x3, x4)

    def stiffness_on_manifold(self, x3_0: float) -> float:
        """x4° = m phi(x1°, x2°)/(x3° - x1°), raising on x3° = x1° or x4° <= 0."""
        x3_0 = check_finite("x3_0", x3_0)
        if x3_0 == self.x1_0:
            raise InfeasibleError(
                f"x3_0 = x1_0 = {x3_0}: the manifold stiffness m phi(x1)/(x3 - x1) "
                f"is undefined there", 0.0, x3_0)
        x4_0 = eq.manifold_stiffness(self.mass, self.motion.coefficients, self.x1_0,
                                     self.x2_0, x3_0)
        self.check_start_scale("x3_0", x3_0)
        force = self.mass * self.phi_start
        if math.isinf(x4_0) or not math.isfinite(force):
            raise ProblemError(f"x3_0 = {x3_0} gives a stiffness x4_0 that overflows "
                               f"(m phi(x1_0, x2_0) = {force:g} with mass m = "
                               f"{self.mass:g}, x1_0 = {self.x1_0:g}, x2_0 = {self.x2_0:g})")
        if not x4_0 > 0.0:
            raise InfeasibleError(
                f"x3_0 = {x3_0} gives stiffness x4_0 = {x4_0:.6g} <= 0 on the manifold; "
                f"feasible x3_0 lie {self.feasible_side()}", 0.0, x4_0)
        self._check_stiffness_floor(x3_0, x4_0)
        return x4_0

    def length_scale(self) -> float:
        """max(1 m, |x1°|): the length a start's distance from x1° is measured in."""
        return max(1.0, abs(self.x1_0))

    def check_start_scale(self, name: str, value: float, *, distance: bool = False) -> None:
        """ProblemError unless x3° = ``value`` (or, with ``distance``, a step of the
        search) lies within ``limits.max_start_ratio`` length scales of x1°.

        Farther out the float resolution of x3° (|x3°| times 2.2e-16) swallows the
        motion's changes of x3, and the manifold stiffness m phi(x1°)/(x3° - x1°) heads for
        underflow: the run would report a cost that measures nothing."""
        from ..settings import get
        ratio = get("limits.max_start_ratio")
        span = abs(value) if distance else abs(value - self.x1_0)
        if not span <= ratio * self.length_scale():
            what = "is" if distance else "lies"
            where = "" if distance else " from x1_0"
            raise ProblemError(f"{name} = {value:g} {what} past the problem's scale: at most "
                               f"{ratio * self.length_scale():g} m{where} "
                               f"(limits.max_start_ratio = {ratio:g} times "
                               f"max(1 m, |x1_0|))")

    @staticmethod
    def _check_stiffness_floor(x3_0: float, x4_0: float) -> None:
        """ProblemError for a start stiffness whose changes would underflow: below
        2.2e-308 / 2.2e-16 = 1e-292 N/m, a change of x4 by its own rounding unit is a
        subnormal number, and the run can miss x4's zero crossing."""
        floor = sys.float_info.min / sys.float_info.epsilon
        if x4_0 < floor:
            raise ProblemError(f"x3_0 = {x3_0:g} gives a start stiffness x4_0 = {x4_0:.3g} "
                               f"N/m that underflows (below {floor:.3g} N/m)")

    def manifold_stiffnesses(self, x3_0):
        """x4° on the manifold for an array of candidates x3° (the batched engines): NaN
        where x3° = x1° (undefined), and left <= 0 or inf where it is, for the caller to
        mark those candidates infeasible."""
        import numpy as np
        x3 = np.asarray(x3_0, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(x3 != self.x1_0, eq.manifold_stiffness(
                self.mass, self.motion.coefficients, self.x1_0, self.x2_0, x3), np.nan)

    @property
    def phi_start(self) -> float:
        """phi(x1°, x2°), the desired acceleration at the start, whose sign decides the
        feasible side of x3°."""
        return float(self.motion.phi(self.x1_0, self.x2_0))

    def feasible_side(self) -> str:
        """Describe the half-line of x3° with positive manifold stiffness."""
        p = self.phi_start
        if p > 0:
            return f"above x1_0 = {self.x1_0}"
        if p < 0:
            return f"below x1_0 = {self.x1_0}"
        return ("nowhere: phi(x1_0, x2_0) = 0, so only x3_0 = x1_0 with a free x4_0 is on the "
                "manifold")

    def feasible_interval(self) -> tuple[float, float]:
        """Open interval of x3° whose manifold stiffness is positive."""
        p = self.phi_start
        if p > 0:
            return self.x1_0, math.inf
        if p < 0:
            return -math.inf, self.x1_0
        where = (f"phi(x1_0, x2_0) = 0 at (x1_0, x2_0) = ({self.x1_0}, {self.x2_0})"
                 if self.motion.velocity_dependent else f"phi(x1_0) = 0 at x1_0 = {self.x1_0}")
        raise InfeasibleError(f"{where}: no x3_0 != x1_0 has a positive manifold stiffness",
                              0.0, self.x1_0)

    def initial_state(self, x3_0: float, x4_0: float | None = None) -> tuple[float, ...]:
        """Initial state (x1°, x2°, x3°, x4°) on the manifold.

        With ``x4_0`` omitted it comes from the manifold; given, it must be
        positive and the state must lie on the manifold (|h| small).
        """
        if x4_0 is None:
            x4_0 = self.stiffness_on_manifold(x3_0)
        else:
            x3_0 = check_finite("x3_0", x3_0)
            x4_0 = check_finite("x4_0", x4_0)
            if x4_0 <= 0:
                raise InfeasibleError(f"stiffness x4_0 = {x4_0} must be > 0", 0.0, x4_0)
            self.check_start_scale("x3_0", x3_0)
            self._check_stiffness_floor(x3_0, x4_0)
            h = eq.manifold_residual(self.mass, self.motion.coefficients, self.x1_0,
                                     self.x2_0, x3_0, x4_0)
            scale = max(1.0, abs(self.phi_start))
            if abs(h) > 1e-9 * scale:
                raise ProblemError(
                    f"(x3_0, x4_0) = ({x3_0}, {x4_0}) is off the manifold: h = {h:.3g}; "
                    f"on it x4_0 = m phi(x1_0, x2_0)/(x3_0 - x1_0)")
        return self.x1_0, self.x2_0, x3_0, x4_0
