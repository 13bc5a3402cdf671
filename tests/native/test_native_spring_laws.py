"""The spring laws of the physical plant (vsa_physical.c's vsa_law_*) against
vsa_embody.designs.plant_equations through ctypes, for the power law and the qbmove's
sinh law, and the plant's right-hand side and RK4 step with the sinh law."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from native_helpers import D, P, agree, arr, load_c_twin, out

from vsa_embody.designs import plant_equations as pe

RTOL = 1e-14
INT = ctypes.c_int


class Params(ctypes.Structure):
    """VsaPlantParams of vsa_physical.h."""

    _fields_ = [("mass", D), ("a", D), ("p", D), ("inertia", D * 2), ("kp", D * 2),
                ("kd", D * 2), ("feedforward", INT), ("law", INT)]


PP = ctypes.POINTER(Params)


@pytest.fixture(scope="module")
def lib(tmp_path_factory: pytest.TempPathFactory) -> ctypes.CDLL:
    signatures = {
        "vsa_law_tensions": (None, [INT] + [D] * 5 + [P]),
        "vsa_law_stiffness": (D, [INT] + [D] * 5),
        "vsa_law_min_stiffness": (D, [INT, D, D]),
        "vsa_law_S": (INT, [INT] + [D] * 4 + [P]),
        "vsa_law_S_inverse": (INT, [INT] + [D] * 4 + [P]),
        "vsa_law_S_jacobian": (None, [INT] + [D] * 4 + [P]),
        "vsa_power_law_parameters": (None, [D] * 7 + [INT, INT, PP]),
        "vsa_power_law_rhs": (INT, [PP, P, D, D, P, P]),
        "vsa_power_law_step": (INT, [PP, P, P, D, D, D, D, P]),
    }
    return load_c_twin("vsa_physical.c", tmp_path_factory.mktemp("laws"), signatures)


LAWS = [(pe.LAW_POWER, 0.125, 2.0), (pe.LAW_POWER, 0.02, 3.0), (pe.LAW_SINH, 0.0019, 8.9992),
        (pe.LAW_SINH, 0.01, 3.0)]


@pytest.mark.parametrize("law,a,p", LAWS)
def test_law_functions_agree(lib, law, a, p) -> None:
    rng = np.random.default_rng(7)
    assert agree(lib.vsa_law_min_stiffness(law, a, p), pe.law_min_stiffness(law, a, p), RTOL)
    for _ in range(50):
        rb, d = float(rng.normal(0.0, 0.5)), float(rng.uniform(0.05, 0.6))
        q1, q2, r = rb - d, rb + d, float(rb + rng.normal(0.0, 0.2))
        f = out(2)
        lib.vsa_law_tensions(law, a, p, q1, q2, r, f)
        assert all(agree(x, y, RTOL) for x, y in zip(f, pe.law_tensions(law, a, p, q1, q2, r)))
        assert agree(lib.vsa_law_stiffness(law, a, p, q1, q2, r),
                     pe.law_stiffness(law, a, p, q1, q2, r), RTOL)
        s = out(2)
        assert lib.vsa_law_S(law, a, p, q1, q2, s) == pe.OK
        rbk = pe.law_S(law, a, p, q1, q2)
        assert all(agree(x, y, RTOL) for x, y in zip(s, rbk))
        q = out(2)
        assert lib.vsa_law_S_inverse(law, a, p, *rbk, q) == pe.OK
        assert all(agree(x, y, RTOL) for x, y in zip(q, pe.law_S_inverse(law, a, p, *rbk)))
        J = out(4)
        lib.vsa_law_S_jacobian(law, a, p, q1, q2, J)
        Jp = pe.law_S_jacobian(law, a, p, q1, q2)
        assert all(agree(x, y, RTOL) for x, y in zip(J, (*Jp[0], *Jp[1])))
    kmin = pe.law_min_stiffness(law, a, p)
    assert lib.vsa_law_S_inverse(law, a, p, 0.0, kmin, out(2)) == pe.DEMAND_STIFFNESS
    assert lib.vsa_law_S(law, a, p, 0.1, 0.1, out(2)) == pe.CONFIGURATION
    with pytest.raises(pe.DomainError):
        pe.law_S_inverse(law, a, p, 0.0, kmin)


def test_sinh_plant_rhs_and_step_agree(lib) -> None:
    params = pe.power_law_parameters(0.1, 0.0019, 8.9992, (0.0233, 0.03), 100.0, 1.0,
                                     True, pe.LAW_SINH)
    cp = Params()
    lib.vsa_power_law_parameters(0.1, 0.0019, 8.9992, 0.0233, 0.03, 100.0, 1.0, 1,
                                 pe.LAW_SINH, ctypes.byref(cp))
    assert cp.law == pe.LAW_SINH
    y = list(pe.power_law_initial_state(params, 0.05, 0.1, 0.02, 0.4, 0.3, -0.2))
    y[2] += 0.003  # a servo error
    dy, tau = out(8), out(2)
    assert lib.vsa_power_law_rhs(ctypes.byref(cp), arr(y), 0.3, -0.2, dy, tau) == pe.OK
    d_py, tau_py = pe.power_law_rhs(params, y, 0.3, -0.2)
    assert all(agree(x, v, RTOL) for x, v in zip(dy, d_py))
    assert all(agree(x, v, RTOL) for x, v in zip(tau, tau_py))
    cy, cw, elapsed = arr(y), arr((0.0, 0.0)), D()
    status = lib.vsa_power_law_step(ctypes.byref(cp), cy, cw, 0.3, -0.2, 0.01, 1e-3,
                                    ctypes.byref(elapsed))
    y_py, w_py, e_py, s_py = pe.power_law_step(params, y, (0.0, 0.0), 0.3, -0.2, 0.01, 1e-3)
    assert status == s_py == pe.OK and elapsed.value == e_py
    assert all(agree(x, v, 1e-12) for x, v in zip([*cy, *cw], [*y_py, *w_py]))
    # a stiffness demand run down to the law's least stiffness stops the step there
    y_low = list(pe.power_law_initial_state(params, 0.0, 0.0, 0.0, 0.0345, 0.0, -1.0))
    y_py, _, e_py, s_py = pe.power_law_step(params, y_low, (0.0, 0.0), 0.0, -1.0, 0.01, 1e-4)
    cy = arr(y_low)
    status = lib.vsa_power_law_step(ctypes.byref(cp), cy, arr((0.0, 0.0)), 0.0, -1.0, 0.01,
                                    1e-4, ctypes.byref(elapsed))
    assert status == s_py == pe.DEMAND_STIFFNESS and 0.0 < e_py < 0.01
    assert agree(elapsed.value, e_py, RTOL)
