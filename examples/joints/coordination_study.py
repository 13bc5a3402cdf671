"""Coordinated against separate embodiment of two joints (docs/joints.md).

Two cases of the coupled Duffing chain over 30 s under the ``reported`` cost: one where the
mass matrix M, the metric W and the motion phi couple the joints, and one where none does
(M diagonal, W block-diagonal, kappa = 0; there the saving must be zero).  For each: the
joint optimum of x3° ∈ R^2 (batched scan and Nelder-Mead on the compiled engine), each joint
embodied alone, their J and motor work, and the n-joint pointwise bound of Problem 1.
Needs `vsa-embody build-fmus` (the compiled engine).
Run: python examples/joints/coordination_study.py
"""

from __future__ import annotations

from vsa_embody.model.joints import JointsMotion, JointsProblem
from vsa_embody.problem1.joints import pointwise_bound_joints
from vsa_embody.search.joints import coordination, format_coordination

ALPHA, BETA, GAMMA = [1.0, 0.8], [-2.0, -1.5], [3.0, 2.0]
CASES = {
    "coupled M, W and phi": JointsProblem(
        JointsMotion.coupled_duffing(ALPHA, BETA, GAMMA, 0.5), [[1.2, 0.3], [0.3, 0.8]],
        [-2.0, -1.8], [0.0, 0.0],
        [[1, 0.2, 0, 0.3], [0.2, 4, 0.4, 0], [0, 0.4, 1.5, 0], [0.3, 0, 0, 3]], horizon=30.0),
    "uncoupled": JointsProblem(
        JointsMotion.coupled_duffing(ALPHA, BETA, GAMMA, 0.0), [[1.2, 0.0], [0.0, 0.8]],
        [-2.0, -1.8], [0.0, 0.0],
        [[1, 0.2, 0, 0], [0.2, 4, 0, 0], [0, 0, 1.5, 0], [0, 0, 0, 3]], horizon=30.0),
}


def main() -> None:
    for name, problem in CASES.items():
        c = coordination(problem)
        bound = pointwise_bound_joints(problem)
        print(f"## {name} (decoupled: {c.decoupled})")
        print(format_coordination(c))
        print(f"saving: J {c.saving_J:.3e} ({100 * c.saving_J / c.separate.J:.2f} %), "
              f"motor work {c.saving_work:.3e} J")
        print(f"Problem 1 pointwise bound (any null-space input): J >= {bound.J:.6f}\n")


if __name__ == "__main__":
    main()
