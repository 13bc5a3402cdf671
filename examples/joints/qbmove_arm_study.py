"""A two-joint arm of qbmoves: coordinated against separate embodiment, with motor work.

Each joint is a qbmove (vsa_embody.designs.qbmove: antagonistic exponential springs,
tau = k sinh(a s), a = 8.9992 1/rad, k = 0.0019 N m, motors of 0.0233 kg m^2), rotary
units throughout (rad, kg m^2, N m/rad).  Its stiffness k(q) = 2 k a cosh(a d) never falls
below k_min = 2 k a = 0.0342 N m/rad, so every optimisation and run here stops a candidate
whose stiffness reaches k_min (``stiffness_floor``): the optima are the ones a qbmove can
realise.

The arm: link inertias M = [[0.24, 0.04], [0.04, 0.12]] kg m^2; the desired motion the
coupled Duffing chain at the amplitude of the one-joint qbmove study of docs/designs.md
(the paper's Duffing at 1/20 in rad: alpha = 400, 300 1/(rad^2 s^2), beta = -2, -1.5 1/s^2,
gamma = 0.15, 0.1 rad/s^2, x1° = (-0.1, -0.09) rad) with a coupling spring kappa; W's 2 x 2
block per joint the qbmove's M~ (eq. 9) at (r̄, k) = (0, 0.4 N m/rad); 10 s, `reported`.

For each case: the joint optimum of x3° (41^2 scan and Nelder-Mead on the compiled engine,
repeated on an 81^2 scan), every basin the starts ended in, each joint embodied alone, and
for both starts the motor work E_abs on the qbmove per joint at two resolutions (4001
samples at the reference's tolerances, 16001 samples at rtol 1e-12), with the range of
stiffness, preset and motor angles the run asks of the qbmoves.  The last block shows why
the quarter-amplitude arm (M = [[0.12, 0.03], [0.03, 0.06]]) has no separate qbmove
embodiment to compare with, and why its motor work does not converge near the floor.
Needs `vsa-embody build-fmus` (the compiled engine).
Run: python examples/joints/qbmove_arm_study.py
"""

from __future__ import annotations

import math
import time

import numpy as np

from vsa_embody.designs.coordinates import metric_at
from vsa_embody.designs.qbmove import QbMove
from vsa_embody.errors import InfeasibleError
from vsa_embody.model.joints import JointsMotion, JointsProblem
from vsa_embody.search.joints import optimize_joints, separate_joints
from vsa_embody.simulate.joints import motor_work, simulate_joints

QBMOVE = QbMove()
K_MIN = QBMOVE.min_stiffness
A = QBMOVE.spring_rate
W11, W12, W22 = metric_at(QBMOVE, *QBMOVE.default_point)
W = [[W11, W12, 0.0, 0.0], [W12, W22, 0.0, 0.0], [0.0, 0.0, W11, W12], [0.0, 0.0, W12, W22]]
ALPHA, BETA, GAMMA = [400.0, 300.0], [-2.0, -1.5], [0.15, 0.1]
X1_0 = [-0.1, -0.09]
#: (name, link inertia matrix M [kg m^2], coupling kappa [1/s^2]).
CASES = [("coupled arm", [[0.24, 0.04], [0.04, 0.12]], 0.5),
         ("uncoupled links", [[0.24, 0.0], [0.0, 0.12]], 0.0)]


def _fmt(v, digits: int = 6) -> str:
    return "[" + ", ".join(f"{x:.{digits}f}" for x in v) + "]"


def _run(problem: JointsProblem, x3) -> tuple[str, float]:
    """What the run from x3° asks of the qbmoves, and its motor work E_abs at two
    resolutions (the finer one is returned; +inf when no qbmove realises the run)."""
    try:
        coarse = simulate_joints(problem, x3, n_out=4001, stiffness_floor=K_MIN)
        fine = simulate_joints(problem, x3, n_out=16001, rtol=1e-12, stiffness_floor=K_MIN)
    except InfeasibleError as exc:
        return f"  not on a qbmove: {exc}", math.inf
    e1, e2 = (motor_work(r, [QBMOVE] * problem.n) for r in (coarse, fine))
    d = np.arccosh(fine.x4 / K_MIN) / A  # preset: half the motor angle difference
    q = np.abs(np.concatenate([fine.x3 - d, fine.x3 + d]))
    return (f"  J = {fine.J:.6f} (4001 samples: {coarse.J:.6f})\n"
            f"  E_abs = {e2.total:.6f} J (per joint {_fmt(e2.per_joint, 6)}); at 4001 samples "
            f"{e1.total:.6f} J, relative difference {abs(e1.total - e2.total) / e2.total:.1e}\n"
            f"  stiffness {_fmt(fine.x4.min(axis=1), 3)} .. {_fmt(fine.x4.max(axis=1), 3)} "
            f"N m/rad (k_min {K_MIN:.4f}); preset d {d.min():.3f} .. {d.max():.3f} rad; "
            f"|q| <= {q.max():.3f} rad; a |x3 - x1| <= "
            f"{_fmt(A * np.abs(fine.x3 - fine.x1).max(axis=1), 2)}"), e2.total


def _case(name: str, M, kappa: float) -> None:
    problem = JointsProblem(JointsMotion.coupled_duffing(ALPHA, BETA, GAMMA, kappa), M, X1_0,
                            [0.0, 0.0], W, horizon=10.0, cost="reported")
    print(f"## {name}: M = {M}, kappa = {kappa} (decoupled: {problem.is_decoupled()})")
    opt = optimize_joints(problem, stiffness_floor=K_MIN)
    fine = optimize_joints(problem, grid_points=81, starts=8, stiffness_floor=K_MIN)
    for o in (opt, fine):
        basins = "; ".join(f"J = {b['J']:.8f} at {_fmt(b['x3_0'])} ({b['starts']} starts)"
                           for b in o.basins())
        print(f"{o.grid_points}^2 grid (best grid J {o.grid_best['J']:.6f}), {len(o.starts)} "
              f"Nelder-Mead starts, {o.evaluations} runs: {basins}")
    print(f"the two scans' optima differ by {np.linalg.norm(np.subtract(opt.x3_0, fine.x3_0)):.1e}"
          f" in x3°, {abs(opt.J - fine.J):.1e} in J")
    print(f"coordinated x3° = {_fmt(opt.x3_0)}, x4° = {_fmt(opt.x4_0)}")
    text, e_opt = _run(problem, opt.x3_0)
    print(text)
    sep = separate_joints(problem, stiffness_floor=K_MIN)
    print(f"separate    x3° = {_fmt(sep.x3_0)} (each alone J = {_fmt(sep.J_alone)})")
    text, e_sep = _run(problem, sep.x3_0)
    print(text)
    if math.isfinite(sep.J) and math.isfinite(e_sep):
        print(f"saving of coordination: J {sep.J - opt.J:.3g} "
              f"({100 * (sep.J - opt.J) / sep.J:.2f} %), E_abs {e_sep - e_opt:.3g} J "
              f"({100 * (e_sep - e_opt) / e_sep:.2f} %)")
    print()


def _quarter_amplitude() -> None:
    """The arm at a quarter of the paper's amplitude: what the qbmove cannot do there."""
    M = [[0.12, 0.03], [0.03, 0.06]]
    print("## quarter amplitude (alpha = 16, 12; gamma = 0.75, 0.5; x1° = (-0.5, -0.45)), "
          f"M = {M}")
    for kappa in (0.0, 0.2, 0.5):
        problem = JointsProblem(JointsMotion.coupled_duffing([16.0, 12.0], BETA, [0.75, 0.5],
                                                             kappa), M, [-0.5, -0.45],
                                [0.0, 0.0], W, horizon=10.0, cost="reported")
        free = optimize_joints(problem)  # without the floor: the linear model's optimum
        try:
            simulate_joints(problem, free.x3_0, n_out=2, stiffness_floor=K_MIN)
            free_msg = "stays above k_min"
        except InfeasibleError as exc:
            free_msg = f"crosses k_min at t = {exc.time:.4f} s"
        sep = separate_joints(problem, stiffness_floor=K_MIN)
        try:
            run = simulate_joints(problem, sep.x3_0, n_out=2, stiffness_floor=K_MIN)
            sep_msg = f"J = {run.J:.6f}"
        except InfeasibleError as exc:
            sep_msg = f"x4[{str(exc).split('x4[')[1][0]}] reaches k_min at t = {exc.time:.4f} s"
        print(f"kappa = {kappa}: optimum without the floor {_fmt(free.x3_0, 4)} {free_msg}; "
              f"separate on qbmoves {_fmt(sep.x3_0, 4)}: {sep_msg}")
        if kappa == 0.5:  # the samples miss the dip below k_min: E_abs is no number
            runs = [simulate_joints(problem, free.x3_0, n_out=n) for n in (3001, 4001, 16001)]
            work = []
            for run in runs:
                try:
                    work.append(f"{motor_work(run, [QBMOVE] * 2).total:.2f} J")
                except InfeasibleError:
                    work.append("none (a sample below k_min)")
            print(f"  on 3001 / 4001 / 16001 samples: least x4[0] "
                  f"{' / '.join(f'{r.x4[0].min():.4f}' for r in runs)} N m/rad, "
                  f"E_abs {' / '.join(work)}")


def main() -> None:
    start = time.perf_counter()
    for name, M, kappa in CASES:
        _case(name, M, kappa)
    _quarter_amplitude()
    print(f"\n({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
