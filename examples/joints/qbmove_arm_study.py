"""A two-joint arm of qbmoves: coordinated against separate embodiment, with motor work.

Each joint is a qbmove (vsa_embody.designs.qbmove: antagonistic exponential springs,
tau = k sinh(a s), a = 8.9992 1/rad, k = 0.0019 N m, motors of 0.0233 kg m^2), rotary
units throughout (rad, kg m^2, N m/rad).  The arm's links have a constant coupled inertia
matrix M; the desired motion is the coupled Duffing chain, the paper's Duffing scaled to
a quarter (x in rad: gamma_i = 3/4, 1/2 rad/s^2, alpha_i = 16, 12 1/(rad^2 s^2)) with a
coupling spring kappa.  W's 2 x 2 block per joint is the qbmove's M~ (eq. 9) at its
operating point (r̄, k) = (0, 0.4 N m/rad); the motors do not couple the joints.

For each case: the joint optimum of x3° (batched scan and Nelder-Mead on the compiled
engine, `reported` cost, 10 s), each joint embodied alone, and for each start that runs
the horizon its motor work E_abs on the qbmove per joint and the least stiffness against
the qbmove's floor k_min = 2 k a.  Needs `vsa-embody build-fmus` (the compiled engine).
Run: python examples/joints/qbmove_arm_study.py
"""

from __future__ import annotations

import math

from vsa_embody.designs.coordinates import metric_at
from vsa_embody.designs.qbmove import QbMove
from vsa_embody.errors import InfeasibleError
from vsa_embody.model.joints import JointsMotion, JointsProblem
from vsa_embody.search.joints import optimize_joints, separate_joints
from vsa_embody.simulate.joints import motor_work, simulate_joints

QBMOVE = QbMove()
W11, W12, W22 = metric_at(QBMOVE, *QBMOVE.default_point)
W = [[W11, W12, 0.0, 0.0], [W12, W22, 0.0, 0.0], [0.0, 0.0, W11, W12], [0.0, 0.0, W12, W22]]
ALPHA, BETA, GAMMA = [16.0, 12.0], [-2.0, -1.5], [0.75, 0.5]
X1_0 = [-0.5, -0.45]
#: (name, link inertia matrix M [kg m^2], coupling kappa [1/s^2]).
CASES = [("coupled arm", [[0.12, 0.03], [0.03, 0.06]], 0.5),
         ("coupled arm, weaker spring", [[0.12, 0.03], [0.03, 0.06]], 0.2),
         ("uncoupled links", [[0.12, 0.0], [0.0, 0.06]], 0.0)]


def _run(problem: JointsProblem, x3) -> str:
    """J, E_abs per joint and the least stiffness of the run from x3°, or why it fails."""
    try:
        run = simulate_joints(problem, x3, n_out=4001)
    except InfeasibleError as exc:
        return f"infeasible on the arm: {exc}"
    floor = ", ".join(f"{v:.4f}" for v in run.x4.min(axis=1))
    try:
        work = motor_work(run, [QBMOVE] * problem.n)
    except InfeasibleError:  # the ideal run asks for less stiffness than the springs have
        return (f"J = {run.J:.6f}; least stiffness {floor} N m/rad, below the qbmove's "
                f"k_min {QBMOVE.min_stiffness:.4f}: no qbmove realises it (no motor work)")
    return (f"J = {run.J:.6f}, E_abs = {work.total:.4f} J (per joint "
            f"{', '.join(f'{v:.4f}' for v in work.per_joint)}), least stiffness {floor} "
            f"N m/rad (k_min {QBMOVE.min_stiffness:.4f})")


def main() -> None:
    for name, M, kappa in CASES:
        problem = JointsProblem(JointsMotion.coupled_duffing(ALPHA, BETA, GAMMA, kappa), M,
                                X1_0, [0.0, 0.0], W, horizon=10.0, cost="reported")
        opt = optimize_joints(problem)
        sep = separate_joints(problem)
        print(f"## {name}: M = {M}, kappa = {kappa} (decoupled: {problem.is_decoupled()})")
        print(f"coordinated x3° = [{', '.join(f'{v:.6f}' for v in opt.x3_0)}]: "
              f"{_run(problem, opt.x3_0)}")
        print(f"  ({opt.agree} of {len(opt.starts)} Nelder-Mead starts agree within "
              f"{opt.spread:.2g}; {opt.grid_points}^2 grid, {opt.evaluations} runs)")
        print(f"separate    x3° = [{', '.join(f'{v:.6f}' for v in sep.x3_0)}]: "
              f"{_run(problem, sep.x3_0)}")
        if math.isfinite(sep.J):
            print(f"saving of coordination: J {sep.J - opt.J:.6f} "
                  f"({100 * (sep.J - opt.J) / sep.J:.2f} %)")
        print()


if __name__ == "__main__":
    main()
