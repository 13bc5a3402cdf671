"""What the actuator should do after a disturbance: the strategies and their measures.

A force pulse on the load moves the motion to another level set of the desired energy
E = x2²/2 − Φ(x1) (:mod:`.disturbance`).  Three answers (docs/disturbance.md, the laws in
docs/math.md, "After a disturbance"):

- ``paper``: the law as it is (v = 0): the motion stays on the new level set;
- ``reembody``: when the pulse has passed, the optimiser re-chooses the embodiment for the
  orbit the motion is now on (the best x3° for the problem starting from the current
  (x1, x2) over the rest of the horizon, x4° on the manifold); the null-space input v
  then moves (x3, x4) along the manifold onto that embodiment's own history (v tracks its
  stiffness x4*(t), integrated alongside, with rate ``reembody.rate``), and the cost's
  reference becomes the new (x3°, x4°);
- ``restore``: energy shaping.  No null-space input changes E (on h = 0 the load follows
  x1'' = phi(x1) whatever v is), so the law embodies phĩ(x1, x2) = phi(x1) − κ x2 (E − E_d)
  instead, whose h̃ = 0 gives dE/dt = −κ x2² (E − E_d): the desired orbit E = E_d is the
  same and attracting.  κ = ``restore.rate`` / ∮ x2² dt of the desired orbit, so the energy
  error falls by e^rate per period;
- ``limitcycle``: the paper's law for another desired motion, an attracting limit cycle with
  the orbit's period and amplitude (:mod:`.matched_cycle`: a Van der Pol oscillator fitted
  by root-finding, whose perturbations fall by e^rate per period, ``restore.rate`` again),
  from its own best v = 0 embodiment; the push is forgotten by the motion itself.  Its
  "energy" is the cycle's radial measure :func:`.matched_cycle.cycle_energy`.

paper, restore and limitcycle also run inside the EmbodiedActuator and EmbodimentController
FMUs (:func:`fmu_law`: restore as phi with ``restore_gain`` κ and ``restore_energy`` E_d);
reembody's decision is the orchestrator's (:data:`REEMBODY_IN_ORCHESTRATOR`).

:func:`run_strategy` integrates the ideal actuator (eq. 10) under a strategy and a force
(scipy DOP853, one segment per piece of the force), :func:`physical_strategy` the physical
plant of a design under the same law (the motor work), :func:`measure` states the time until
E is within 1 % of E_d for good, J against the undisturbed J.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import InfeasibleError, ProblemError
from ..model import equations as eq
from ..model.problem import Motion, Problem, check_finite
from .disturbance import Disturbance, desired_energy

#: The strategies, in the order the study reports them.
STRATEGIES = ("paper", "reembody", "restore", "limitcycle")
#: Band of "restored": |E − E_d| <= BAND |E_d|.
BAND = 0.01


def min_norm(problem: Problem, x1, x3, x4, drive: float) -> tuple[float, float]:
    """u = −W⁻¹Aᵀ(AW⁻¹Aᵀ)⁻¹ drive: the least-norm rate with A u = −drive."""
    w11, w12, w22 = problem.metric
    a1, a2 = eq.input_map(problem.mass, x1, x3, x4)
    p1 = w22 * a1 - w12 * a2
    p2 = w11 * a2 - w12 * a1
    gain = drive / (a1 * p1 + a2 * p2)
    return -p1 * gain, -p2 * gain


def orbit_action(problem: Problem, n: int = 20001) -> tuple[float, float]:
    """(∮ x2² dt over one period of the desired motion, the period P) from (x1°, x2°)."""
    c = problem.motion.coefficients

    def f(_t, y):
        return [y[1], eq.phi(c, y[0], y[1]), y[1] * y[1]]

    def back(_t, y):  # x2 crosses x2° upwards again: one period
        return y[1] - problem.x2_0 if _t > 1e-6 else 1.0
    back.terminal, back.direction = True, 1.0 if problem.x2_0 <= 0 else -1.0
    sol = solve_ivp(f, (0.0, 1e3), [problem.x1_0, problem.x2_0, 0.0], method="DOP853",
                    rtol=1e-12, atol=1e-12, events=back)
    if not sol.t_events[0].size:
        raise ProblemError("the desired motion does not return to its start: no orbit")
    # two crossings of x2 = x2° in that direction per period for x2° = 0 turning points
    P = float(sol.t_events[0][0])
    return float(sol.y_events[0][0][2]), P


@dataclass
class Strategy:
    """A law u(t, x, z) with extra states z (reembody's x4*), switched on at ``t_on``."""

    name: str
    problem: Problem
    x3_0: float
    x4_0: float
    E_d: float
    kappa: float = 0.0
    reembody_rate: float = 5.0
    t_on: float = math.inf
    new_start: tuple[float, float] | None = None   # reembody's (x3, x4) chosen at t_on
    notes: dict = field(default_factory=dict)

    #: the cost's (x3°, x4°) when it is not the start (reembody's search from a mid state)
    cost_reference: tuple[float, float] | None = None
    #: restore keeps h̃ = 0 at this rate [1/s] (the pulse, which the law does not see,
    #: leaves h̃ off zero)
    restore_lambda: float = 2.0
    #: restore's phĩ table (:func:`restore_coefficients`); None for the other strategies
    law_coefficients: tuple | None = None
    #: limitcycle's cycle (its problem's motion), whose measure replaces the energy
    cycle: object | None = None

    def energy(self, x1, x2):
        """E = x2²/2 − Φ(x1) of the desired orbit, or the cycle's measure (limitcycle)."""
        if self.cycle is not None:
            return self.cycle.energy(self.E_d, x1, x2)
        return desired_energy(self.problem, x1, x2)

    def reference(self, t: float) -> tuple[float, float]:
        """The cost's (x3°, x4°): the embodiment's start, for every strategy."""
        return self.cost_reference or (self.x3_0, self.x4_0)

    def law(self, t: float, x1, x2, x3, x4, z) -> tuple[float, float]:
        p = self.problem
        m, c = p.mass, p.motion.coefficients
        if self.name == "restore":
            return self._restore(x1, x2, x3, x4)
        u1, u2 = eq.nominal_control(m, c, *p.metric, p.stabilisation, x1, x2, x3, x4)
        if self.name == "reembody" and t >= self.t_on:
            n1, n2 = eq.null_direction(*p.metric, x1, x3, x4)
            target_rate = self._star_rate(x1, x2, z[0])
            v = (target_rate - u2 - self.reembody_rate * (x4 - z[0])) / n2
            return u1 + n1 * v, u2 + n2 * v
        return u1, u2

    def _star_rate(self, x1, x2, x4s) -> float:
        """dx4*/dt of the new embodiment on the same (x1, x2): the v = 0 law there."""
        p = self.problem
        c = p.motion.coefficients
        x3s = eq.manifold_equilibrium(p.mass, c, x1, x2, x4s)
        return eq.nominal_control(p.mass, c, *p.metric, 0.0, x1, x2, x3s, x4s)[1]

    def extra_rhs(self, t: float, x1, x2, z) -> list[float]:
        if self.name == "reembody" and t >= self.t_on:
            return [self._star_rate(x1, x2, z[0])]
        return [0.0]

    def _restore(self, x1, x2, x3, x4) -> tuple[float, float]:
        """Energy shaping: the paper's law for phĩ(x1, x2) (:func:`restore_coefficients`)
        at rate λ_r, which keeps h̃ = h − g = 0 (the pulse, which the law does not see,
        leaves h̃ off zero)."""
        p = self.problem
        return eq.nominal_control(p.mass, self.law_coefficients, *p.metric,
                                  self.restore_lambda, x1, x2, x3, x4)


def restore_coefficients(c, kappa: float, E_d: float) -> tuple[tuple[float, ...], ...]:
    """The table c̃[i][j] of x1^i x2^j of phĩ = phi(x1) − κ x2 (x2²/2 − Φ(x1) − E_d),
    Φ(x1) = Σ c_i x1^(i+1)/(i+1): the restore strategy's desired dynamics, a polynomial in
    (x1, x2) like a limit cycle's (columns x2^0 … x2^3, rows x1^0 … x1^len(c));
    :func:`vsa_embody.model.equations.restore_coefficients`, which the FMUs evaluate from
    their ``restore_gain`` κ and ``restore_energy`` E_d."""
    return eq.restore_coefficients(c, kappa, E_d)


def make_strategy(name: str, problem: Problem, x3_0: float, *,
                  restore_rate: float = 1.0, reembody_rate: float = 5.0) -> Strategy:
    """The strategy ``name`` for the embodiment x3° of ``problem`` (E_d its start's energy);
    ``limitcycle`` runs its own problem and embodiment (:func:`limit_cycle_embodiment`)."""
    if name not in STRATEGIES:
        raise ProblemError(f"unknown strategy {name!r}; choose one of {', '.join(STRATEGIES)}")
    restore_rate = check_finite("restore rate", restore_rate, nonnegative=True)
    reembody_rate = check_finite("reembody rate", reembody_rate, positive=True)
    E_d = float(desired_energy(problem, problem.x1_0, problem.x2_0))
    if name == "limitcycle":
        cycle, lc_problem, lc_x3 = limit_cycle_embodiment(problem, restore_rate,
                                                          Strategy.restore_lambda)
        return Strategy(name, lc_problem, lc_x3, lc_problem.stiffness_on_manifold(lc_x3), E_d,
                        cycle=cycle)
    x4_0 = problem.stiffness_on_manifold(x3_0)
    kappa, table = 0.0, None
    if name == "restore":
        if problem.motion.velocity_dependent:
            raise ProblemError("restore shapes the energy x2²/2 − Φ(x1) of a motion "
                               "x1'' = phi(x1); this motion's phi depends on x2")
        action, _P = orbit_action(problem)
        kappa = restore_rate / action
        table = restore_coefficients(problem.motion.coefficients, kappa, E_d)
    return Strategy(name, problem, x3_0, x4_0, E_d, kappa=kappa, reembody_rate=reembody_rate,
                    law_coefficients=table)


@dataclass
class StrategyRun:
    """One run: the state on a grid, E, the (x3°, x4°) in force, J, and what was decided."""

    strategy: str
    t: np.ndarray
    x: np.ndarray          # (4, n)
    energy: np.ndarray
    J: float
    E_d: float
    new_start: tuple[float, float] | None
    motor_work: float | None = None


def _segments(disturbance: Disturbance, T: float) -> list[tuple[float, float, float]]:
    cuts = disturbance.breakpoints(T)
    return [(a, b, float(disturbance.force(a))) for a, b in zip(cuts[:-1], cuts[1:],
                                                                strict=True)]


def reembody_start(strategy: Strategy, t_on: float, x1: float, x2: float,
                   ) -> tuple[float, float]:
    """The optimiser's new embodiment at t_on for the orbit through (x1, x2): the x3 (x4 on
    the manifold) from which the paper's law over the rest of the horizon [t_on, T] costs
    least, J of the same cost (the reference (x3°, x4°) unchanged); bounded Brent over x3
    on the feasible side (:meth:`Problem.feasible_interval`), 0.02 to 4 from x1."""
    p = strategy.problem
    rest = p.with_(x1_0=float(x1), x2_0=float(x2), horizon=p.horizon - t_on)
    x3 = best_start(rest, strategy.reference(t_on))
    return x3, float(rest.stiffness_on_manifold(x3))


def best_start(problem: Problem, reference: tuple[float, float] | None = None) -> float:
    """The x3° (x4° on the manifold) from which the paper's law over ``problem``'s horizon
    costs least, J about ``reference`` (None: about the start itself); bounded Brent over
    x3 on the feasible side (:meth:`Problem.feasible_interval`), 0.02 to 4 from x1°."""
    from scipy.optimize import minimize_scalar
    x1 = problem.x1_0
    lo, hi = problem.feasible_interval()
    # the feasible side, from 0.02 to 4 (in x1's units) away from x1: x4 = m phi/(x3 - x1)
    lo, hi = (x1 + 0.02, x1 + 4.0) if math.isinf(hi) else (x1 - 4.0, x1 - 0.02)
    none = Disturbance("pulse", 0.0, problem.horizon, 1.0)

    def cost(x3: float) -> float:
        try:
            s = Strategy("paper", problem, x3, problem.stiffness_on_manifold(x3), 0.0,
                         cost_reference=reference)
            return run_strategy(s, none, n_out=2, rtol=1e-8, atol=1e-10).J
        except (InfeasibleError, ProblemError):
            return math.inf

    best = minimize_scalar(cost, bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-4})
    return float(best.x)


_CYCLES: dict[tuple, tuple] = {}


def limit_cycle_embodiment(problem: Problem, rate: float = 1.0, lam: float = 2.0):
    """(the matched cycle, its problem, its best v = 0 x3°) for the conservative
    ``problem`` (:func:`.matched_cycle.matched_vanderpol`, :func:`best_start`); memoised.

    The cycle's problem has the stabilisation λ = ``lam``: phi depends on x2, so a push
    on the load moves h (h = x4 (x3 − x1)/m − phi(x1, x2) jumps with x2), and with λ = 0
    the motion would keep that force error for good (x1'' = phi + h, another cycle).
    On the manifold λ changes nothing, so the best x3° is the same.
    """
    from .matched_cycle import matched_vanderpol
    key = (problem, float(rate), float(lam))
    if key not in _CYCLES:
        cycle = matched_vanderpol(problem, rate)
        lc = problem.with_(motion=cycle.motion, stabilisation=float(lam))
        _CYCLES[key] = (cycle, lc, best_start(lc))
    return _CYCLES[key]


def run_strategy(strategy: Strategy, disturbance: Disturbance, *, n_out: int = 4001,
                 rtol: float = 1e-10, atol: float = 1e-12) -> StrategyRun:
    """The ideal actuator (eq. 10) under ``strategy`` and the force; J of the cost in force.

    ``reembody`` decides at the end of the force (a pulse) from the state there.
    """
    s = strategy
    p = s.problem
    T, m = p.horizon, p.mass
    w = p.weights
    y = np.array([*p.initial_state(s.x3_0, s.x4_0), 0.0, 0.0, 0.0, 0.0])
    t_out = np.linspace(0.0, T, int(n_out))
    pieces = []
    for a, b, f in _segments(disturbance, T):
        if s.name == "reembody" and a == disturbance.end and s.new_start is None:
            s.t_on = a
            s.new_start = reembody_start(s, a, y[0], y[1])
            y[4] = s.new_start[1]
        ref3, ref4 = s.reference(a)

        def rhs(t, q, f=f, ref3=ref3, ref4=ref4):
            x1, x2, x3, x4, z = q[:5]
            u1, u2 = s.law(t, x1, x2, x3, x4, (z,))
            terms = eq.cost_terms(*p.metric, ref3, ref4, x3, x4, u1, u2)
            return [x2, x4 * (x3 - x1) / m + f / m, u1, u2, *s.extra_rhs(t, x1, x2, (z,)),
                    *terms]

        last = b == T
        mask = (t_out >= a) & ((t_out <= b) if last else (t_out < b))
        sol = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True)
        if not sol.success or not np.isfinite(sol.y[:, -1]).all() or not sol.y[3, -1] > 0:
            raise InfeasibleError(f"strategy {s.name}: the loop failed on [{a:g}, {b:g}] s: "
                                  f"{sol.message}, x4 = {sol.y[3, -1]:.3g}")
        if mask.any():
            pieces.append((t_out[mask], sol.sol(t_out[mask])))
        y = sol.y[:, -1].copy()
    t = np.concatenate([q[0] for q in pieces])
    x = np.concatenate([q[1] for q in pieces], axis=1)[:4]
    J = float(np.dot(w, y[5:8]))
    return StrategyRun(s.name, t, x, s.energy(x[0], x[1]), J, s.E_d, s.new_start)


def physical_strategy(strategy: Strategy, disturbance: Disturbance, design, *,
                      rtol: float | None = None, atol: float | None = None,
                      engine: str | None = None) -> float:
    """Motor work E_abs = ∫ |τ·q'| dt [J] of ``design``'s physical plant under the strategy
    and the force on the load (the law sees r, r', r̄(q), k(q); reembody takes the ideal
    run's decision, ``strategy.new_start``, at the same time).

    ``engine``: ``"compiled"`` (``vsa_physical_piece`` of the compiled engine, one call per
    piece of the force), ``"reference"`` (scipy on the Python plant) or None (the compiled
    engine where it is built and has the design's spring law, else the reference).
    """
    from ..designs import plant_equations as pe
    from ..designs.physical import PhysicalPlant, Servo
    from ..settings import get
    s = strategy
    p = s.problem
    rtol, atol = get("physical.rtol", rtol), get("physical.atol", atol)
    servo = Servo.from_bandwidth(design, get("bandwidth", None), get("damping", None))
    plant = PhysicalPlant(design, servo, p.mass, "auto")
    x1, x2, x3, x4 = p.initial_state(s.x3_0, s.x4_0)
    u0 = s.law(0.0, x1, x2, x3, x4, (0.0,))
    start = plant.initial_state(x1, x2, x3, x4, *u0)
    n = len(start)                       # the plant's states; then z (x4*), the motor work
    z0 = s.new_start[1] if s.new_start is not None else 0.0
    if _physical_engine(engine, s, design):
        return _compiled_physical_strategy(s, disturbance, design, servo, start, z0, rtol,
                                           atol)
    y = np.array([*start, z0, 0.0])
    for a, b, f in _segments(disturbance, p.horizon):

        def rhs(t, q, f=f):
            q = q.tolist()
            yp, z = q[:n], (q[n],)
            rb, k = plant.actual_coordinates(yp)
            u1, u2 = s.law(t, q[0], q[1], rb, k, z)
            tau = plant.torques(yp, u1, u2)
            d = list(plant.derivatives(yp, u1, u2, tau))
            d[1] += f / p.mass
            return [*d, *s.extra_rhs(t, q[0], q[1], z),
                    pe.motor_work_rates(tau, (q[4], q[5]))[0]]

        sol = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=rtol, atol=atol)
        if not sol.success:
            raise InfeasibleError(f"strategy {s.name}: physical plant failed on "
                                  f"[{a:g}, {b:g}] s: {sol.message}")
        y = sol.y[:, -1].copy()
    return float(y[n + 1])


#: The values of ``physical_strategy(engine=...)``.
PHYSICAL_ENGINES = ("reference", "compiled")


def law_problem(s: Strategy) -> Problem:
    """The problem whose paper's law (its phi, its lambda) is the strategy's law without v:
    restore's phĩ at λ_r (its table, :func:`restore_coefficients`), the problem itself for
    the others (limitcycle's is its cycle at its λ); the compiled physical engine runs it.
    The FMUs take restore as phi with a gain and an energy instead (:func:`fmu_law`)."""
    if s.law_coefficients is None:
        return s.problem
    return s.problem.with_(motion=Motion.polynomial(s.law_coefficients),
                           stabilisation=s.restore_lambda)


#: Why the reembody strategy runs in the orchestrator and in no FMU (one line).
REEMBODY_IN_ORCHESTRATOR = (
    "strategy reembody runs in the orchestrator, not in an FMU: at the end of the pulse "
    "the optimiser re-chooses x3, x4 from the state there (a search over whole runs) and "
    "v tracks that embodiment's stiffness history, which no FMU parameter holds")


def fmu_law(s: Strategy) -> tuple[Problem, tuple[float, float]]:
    """(problem, (restore_gain, restore_energy)): what the EmbodiedActuator and
    EmbodimentController FMUs run for the strategy: the problem's c<i>, c<i>_<j>
    (``cosim.wiring.phi_parameters`` of its motion) and ``stabilisation`` / ``lambda``,
    and the restore parameters, from which the FMUs build phĩ themselves
    (``equations.restore_coefficients``), so restore runs for any phi whose own table
    fits theirs (the Duffing's phĩ has an x1^4 x2 term, beyond their c<i>_<j>).

    paper: the problem, (0, 0); restore: its phi at λ_r, (κ, E_d); limitcycle: its cycle
    at its λ, (0, 0).  reembody: a ProblemError (:data:`REEMBODY_IN_ORCHESTRATOR`).
    """
    if s.name == "reembody":
        raise ProblemError(REEMBODY_IN_ORCHESTRATOR)
    if s.name == "restore":
        return s.problem.with_(stabilisation=s.restore_lambda), (s.kappa, s.E_d)
    return s.problem, (0.0, 0.0)


def _physical_engine(engine: str | None, s: Strategy, design) -> bool:
    """Whether :func:`physical_strategy` runs on the compiled engine."""
    if engine is not None and engine not in PHYSICAL_ENGINES:
        raise ProblemError(f"unknown engine {engine!r} for the physical plant; choose "
                           f"{' or '.join(PHYSICAL_ENGINES)} (or leave it out)")
    if engine == "reference":
        return False
    from . import compiled_physical as cp
    reason = cp.unsupported_reason(law_problem(s), design)
    if engine == "compiled":
        if reason is not None:
            raise ProblemError(f"engine='compiled' cannot run this physical plant: {reason}")
        cp.load()
        return True
    return reason is None and cp.availability()[0]


def _compiled_physical_strategy(s: Strategy, disturbance: Disturbance, design, servo, start,
                                z0: float, rtol: float, atol: float) -> float:
    """:func:`physical_strategy` on the compiled engine, one ``vsa_physical_piece`` per piece."""
    from . import compiled as C
    from .compiled_physical import PhysicalPieces
    p = s.problem
    run = PhysicalPieces(law_problem(s), design, servo, [*start, 0.0, 0.0, 0.0, 0.0, 0.0, z0],
                         rtol=rtol, atol=atol)
    for a, b, f in _segments(disturbance, p.horizon):
        rate = s.reembody_rate if s.name == "reembody" and a >= s.t_on else 0.0
        rec = run.advance(b - a, f, s.x3_0, s.x4_0, rate)
        if int(rec["status"]) != C.OK:
            raise InfeasibleError(f"strategy {s.name}: physical plant failed on "
                                  f"[{a:g}, {b:g}] s: {C.STATUS.get(int(rec['status']))} "
                                  f"after {float(rec['t_end']):.6g} s")
    return float(run.state[8])


def settle_time(run: StrategyRun, after: float, band: float = BAND) -> float:
    """First time from which |E − E_d| <= band |E_d| to the horizon (inf: never)."""
    bad = np.abs(run.energy - run.E_d) > band * abs(run.E_d)
    if bad[-1]:
        return math.inf
    idx = np.nonzero(bad)[0]
    t0 = float(run.t[idx[-1] + 1]) if idx.size else float(run.t[0])
    return max(t0 - after, 0.0)


def pulse_for(problem: Problem, x3_0: float, fraction: float, start: float,
              duration: float) -> Disturbance:
    """The pulse of ``duration`` from ``start`` that changes E by ``fraction`` E_d under the
    paper's law (v = 0): its amplitude by the secant method on the energy change (E is
    affine in F only to first order)."""
    short = problem.with_(horizon=start + duration + 1e-3)
    paper = make_strategy("paper", short, x3_0)

    def change(F: float) -> float:
        r = run_strategy(paper, Disturbance("pulse", F, start, duration), n_out=2)
        return float(r.energy[-1] - paper.E_d) - fraction * paper.E_d

    f0, f1 = 0.0, 0.1
    c0, c1 = change(f0), change(f1)
    for _ in range(30):
        if c1 == c0:
            break
        f0, f1, c0 = f1, f1 - c1 * (f1 - f0) / (c1 - c0), c1
        c1 = change(f1)
        if abs(c1) <= 1e-10 * abs(paper.E_d):
            break
    return Disturbance("pulse", float(f1), start, duration)


__all__ = ["BAND", "REEMBODY_IN_ORCHESTRATOR", "STRATEGIES", "Strategy", "StrategyRun",
           "best_start", "fmu_law", "law_problem", "limit_cycle_embodiment", "make_strategy",
           "min_norm", "orbit_action", "physical_strategy", "pulse_for", "reembody_start",
           "restore_coefficients", "run_strategy", "settle_time"]
