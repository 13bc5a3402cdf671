"""The closed loop under an external force on the load: the disturbance and the reference.

The paper leaves open what the embodied behaviour is under a disturbance.  Here a force
F_d(t) acts on the load, m x1'' = x4 (x3 - x1) + F_d, and the embodiment law (eq. 14) keeps
running without knowing F_d.  Two engines integrate the same system:

- :func:`simulate_disturbed` (here): scipy's ``solve_ivp`` (DOP853), one segment per piece
  of F_d so that the integrator never steps over its jumps;
- :func:`vsa_embody.cosim.disturbance.fmu_disturbed`: the native ``EmbodiedActuator`` FMU
  (law inside its RK4 integrator), stepped by fmpy with F_d set at the start of every
  communication step (an adapter, so it lives in :mod:`vsa_embody.cosim`).

Both report the state, the manifold residual h, the energy of the desired dynamics
E = x2²/2 - Φ(x1) (Φ' = φ; E is constant along x1'' = φ(x1), so a change of E is a move to
another level set), the control power uᵀWu and J.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import InfeasibleError, ProblemError
from ..model import equations as eq
from ..model.problem import Problem, check_finite
from ..settings import get
from .reference import closed_loop_rhs

#: Disturbance shapes: a rectangular pulse, or a step that stays on.
KINDS = ("pulse", "step")


@dataclass(frozen=True)
class Disturbance:
    """An external force on the load: ``amplitude`` [N] from ``start`` [s], for
    ``duration`` [s] (pulse) or for ever (step; ``duration`` is not used)."""

    kind: str
    amplitude: float
    start: float
    duration: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ProblemError(f"disturbance kind {self.kind!r} is not one of {', '.join(KINDS)}")
        check_finite("disturbance amplitude", self.amplitude)
        check_finite("disturbance start", self.start, nonnegative=True)
        check_finite("disturbance duration", self.duration, nonnegative=True)
        if self.kind == "pulse" and not self.duration > 0.0:
            raise ProblemError(f"a pulse needs a duration > 0, got {self.duration}")
        if self.kind == "pulse" and not self.start + self.duration > self.start:
            raise ProblemError(f"a pulse of {self.duration:g} s from {self.start:g} s ends "
                               f"where it starts in floating point: give a longer duration")

    @classmethod
    def parse(cls, text: str) -> Disturbance:
        """From ``KIND:AMPLITUDE:START[:DURATION]``, e.g. ``pulse:1:20:0.5``."""
        parts = text.split(":")
        if len(parts) not in (3, 4) or parts[0] not in KINDS:
            raise ProblemError(f"--disturbance {text!r}: expected KIND:AMPLITUDE:START[:DURATION]"
                               f" with KIND one of {', '.join(KINDS)}")
        try:
            numbers = [float(p) for p in parts[1:]]
        except ValueError:
            raise ProblemError(f"--disturbance {text!r}: amplitude, start and duration must "
                               "be numbers") from None
        return cls(parts[0], *numbers)

    @property
    def end(self) -> float:
        """When the force switches off (inf for a step)."""
        return self.start + self.duration if self.kind == "pulse" else math.inf

    def force(self, t):
        """F_d(t), right-continuous (on at ``start``, off at ``end``)."""
        t = np.asarray(t, dtype=float)
        return np.where((t >= self.start) & (t < self.end), self.amplitude, 0.0)

    def breakpoints(self, horizon: float) -> list[float]:
        """0, the switching times inside (0, horizon), horizon."""
        inside = [b for b in (self.start, self.end) if 0.0 < b < horizon]
        return [0.0, *inside, horizon]


@dataclass
class DisturbedRun:
    """A disturbed closed-loop run on a time grid: columns plus J."""

    t: np.ndarray
    x: np.ndarray            # (4, n)
    force: np.ndarray        # F_d(t)
    h: np.ndarray            # manifold residual
    energy: np.ndarray       # E = x2^2/2 - Phi(x1)
    power: np.ndarray        # u^T W u
    J: float
    engine: str

    def columns(self) -> dict[str, np.ndarray]:
        """Named columns for CSV output, time first."""
        return {"time": self.t, "r": self.x[0], "v": self.x[1], "equilibrium": self.x[2],
                "stiffness": self.x[3], "disturbance_force": self.force, "h": self.h,
                "energy": self.energy, "control_power": self.power}


def potential(c, x1):
    """Φ(x1) = Σ c_i x1^(i+1)/(i+1), the antiderivative of φ with Φ(0) = 0.

    For a table c[i][j] (φ depends on x2) Φ is that of the velocity-free terms c[i][0].
    """
    x1 = np.asarray(x1, dtype=float)
    return sum((ci[0] if isinstance(ci, tuple) else ci) * x1 ** (i + 1) / (i + 1)
               for i, ci in enumerate(c))


def desired_energy(problem: Problem, x1, x2):
    """E = x2²/2 - Φ(x1), constant along a desired motion x1'' = φ(x1); for a φ that
    depends on x2 (a limit cycle) the energy of its velocity-free part, which the velocity
    terms change along the motion."""
    return 0.5 * np.asarray(x2) ** 2 - potential(problem.motion.coefficients, x1)


def disturbed_run(problem: Problem, t, x, u, force, J: float, engine: str) -> DisturbedRun:
    """The :class:`DisturbedRun` of a state history ``x`` (4, n) under the control ``u``
    (2, n) and the force ``force`` on the grid ``t``: h, E and uᵀWu derived from them."""
    c = problem.motion.coefficients
    return DisturbedRun(t=t, x=x, force=force,
                        h=eq.manifold_residual(problem.mass, c, x[0], x[1], x[2], x[3]),
                        energy=desired_energy(problem, x[0], x[1]),
                        power=eq.control_norm2(*problem.metric, u[0], u[1]), J=J, engine=engine)


def simulate_disturbed(problem: Problem, x3_0: float, disturbance: Disturbance, *,
                       n_out: int | None = None, rtol: float | None = None,
                       atol: float | None = None) -> DisturbedRun:
    """The reference: solve_ivp of (x, I_eq, I_k, I_u), one segment per piece of F_d.

    None: the registry's default (``n_out``, ``disturbance.rtol``, ``disturbance.atol``).
    """
    n_out = get("n_out", n_out)
    rtol, atol = get("disturbance.rtol", rtol), get("disturbance.atol", atol)
    y = np.array([*problem.initial_state(x3_0, None), 0.0, 0.0, 0.0])
    x4_0 = float(y[3])
    T, m = problem.horizon, problem.mass
    t_out = np.linspace(0.0, T, int(n_out))
    pieces = []
    cuts = disturbance.breakpoints(T)
    undisturbed = closed_loop_rhs(problem, x3_0, x4_0)
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        f = float(disturbance.force(a))

        def rhs(t, s, f=f):
            d = undisturbed(t, s)
            d[1] = d[1] + f / m   # the external force on the load
            return d

        last = b == T
        mask = (t_out >= a) & ((t_out <= b) if last else (t_out < b))
        sol = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True)
        if not sol.success or not np.isfinite(sol.y[:, -1]).all() or not sol.y[3, -1] > 0:
            raise InfeasibleError(f"disturbed closed loop failed on [{a:g}, {b:g}] s: "
                                  f"{sol.message}, x4 = {sol.y[3, -1]:.3g}")
        pieces.append((t_out[mask], sol.sol(t_out[mask])))
        y = sol.y[:, -1]
    t = np.concatenate([p[0] for p in pieces])
    s = np.concatenate([p[1] for p in pieces], axis=1)
    u = np.array(problem.control(*s[:4]))
    J = float(np.dot(problem.weights, y[4:7]))
    return disturbed_run(problem, t, s[:4], u, disturbance.force(t), J, "reference")
