"""The restore strategy and the periodic null-space input together in the controller.

With ``restore_gain`` not 0 the law embodies the energy-shaped phĩ, while v's phase
(``v_motion_phase``) follows the desired motion of phi itself: the native controller and its
pythonfmu twin must agree on both at once, not only on each alone.
"""

from __future__ import annotations

import pytest

from vsa_embody import Motion, Problem
from vsa_embody.cosim.master import cosimulate
from vsa_embody.simulate.disturbance import desired_energy

pytestmark = [pytest.mark.fmu, pytest.mark.native]

X3_0 = -0.11667


def test_native_and_python_controllers_agree_on_restore_with_v(models) -> None:
    p = Problem(Motion.duffing(), horizon=2.0, stabilisation=2.0)
    x4_0 = p.stiffness_on_manifold(X3_0)
    E_d = 1.1 * float(desired_energy(p, p.x1_0, p.x2_0))
    params = {"restore_gain": 0.1, "restore_energy": E_d, "v_period": 1.7, "v_a0": 0.02,
              "v_a1": 0.05, "v_b1": -0.03}
    runs = {kind: cosimulate(p, X3_0, x4_0, step=0.01, fmus=kind, models_dir=models,
                             controller_parameters=params)
            for kind in ("native", "python")}
    plain = cosimulate(p, X3_0, x4_0, step=0.01, fmus="native", models_dir=models,
                       controller_parameters={"restore_gain": 0.1, "restore_energy": E_d})
    J = {kind: r.J for kind, r in runs.items()}
    assert abs(J["python"] - J["native"]) < 1e-9 * J["native"]
    for name in ("equilibrium", "stiffness"):
        assert runs["python"].result[name][-1] == pytest.approx(
            runs["native"].result[name][-1], rel=1e-9)
    assert abs(J["native"] - plain.J) > 1e-6 * plain.J          # v acts on the law
