"""The C twins of the periodic null-space input (vsa_equations.c) agree with equations.py.

vsa_fourier_series, vsa_control_with_null_input, vsa_held_control_with_null_input,
vsa_closed_loop_rhs_with_null_input, vsa_desired_step and vsa_motion_lag against their
Python twins on random states, polynomials, metrics and series, to 1e-14 relative.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from native_helpers import D, P, agree, arr, load_c_twin, out

from vsa_embody.model import equations as eq

RTOL = 1e-14
INT = ctypes.c_int


@pytest.fixture(scope="module")
def lib(tmp_path_factory: pytest.TempPathFactory) -> ctypes.CDLL:
    signatures = {
        "vsa_fourier_series": (D, [D, P, INT, D]),
        "vsa_control_with_null_input": (None, [D, P, INT, INT] + [D] * 4 + [INT] + [D] * 5 + [P]),
        "vsa_held_control_with_null_input": (None, [D, P, INT, INT] + [D] * 4 + [INT] + [D] * 7
                                             + [P]),
        "vsa_closed_loop_rhs_with_null_input": (None, [D, P, INT, INT] + [D] * 4 + [INT] + [D] * 4
                                                + [P, P]),
        "vsa_closed_loop_rhs": (None, [D, P, INT, INT] + [D] * 4 + [INT] + [D] * 3 + [P, P]),
        "vsa_desired_step": (None, [P, INT, INT, D, ctypes.c_long, P]),
        "vsa_motion_lag": (D, [P, INT, INT] + [D] * 5),
    }
    return load_c_twin("vsa_equations.c", tmp_path_factory.mktemp("twin_v"), signatures)


def test_fourier_series_agrees_and_is_the_series(lib: ctypes.CDLL) -> None:
    rng = np.random.default_rng(7)
    for _ in range(200):
        k = int(rng.integers(0, 25))
        coef = tuple(float(v) for v in rng.normal(0, 1, 2 * k + 1))
        period, t = float(rng.uniform(0.1, 10)), float(rng.uniform(-50, 200))
        py = eq.fourier_series(period, coef, t)
        assert agree(lib.vsa_fourier_series(period, arr(coef), k, t), py, RTOL)
        theta = 2 * np.pi * t / period
        direct = coef[0] + sum(coef[i] * np.cos(i * theta) + coef[k + i] * np.sin(i * theta)
                               for i in range(1, k + 1))
        assert abs(py - direct) <= 1e-11 * max(1.0, float(np.sum(np.abs(coef))))
    assert eq.fourier_series(0.0, (1.0, 2.0, 3.0), 0.3) == 0.0
    assert lib.vsa_fourier_series(0.0, arr((1.0, 2.0, 3.0)), 1, 0.3) == 0.0


def test_law_with_null_input_agrees(lib: ctypes.CDLL) -> None:
    rng = np.random.default_rng(11)
    for _ in range(200):
        n, nv = int(rng.integers(1, 9)), int(rng.integers(1, 5))
        table = rng.normal(0, 3, (n, nv))      # phi(x1, x2): c[i][j] of x1^i x2^j
        c = tuple(tuple(float(v) for v in row) for row in table)
        flat = [float(v) for v in table.ravel()]
        x = (*(float(v) for v in rng.normal(0, 2, 3)), float(rng.uniform(0.05, 20)))
        m = float(rng.uniform(0.1, 5))
        w11, w22 = (float(v) for v in rng.uniform(0.2, 5, 2))
        w = (w11, float(rng.uniform(-0.9, 0.9) * np.sqrt(w11 * w22)), w22)
        lam, v, v_mid = float(rng.uniform(0, 3)), float(rng.normal()), float(rng.normal())
        r = out(2)
        for fixed in (0, 1):
            lib.vsa_control_with_null_input(m, arr(flat), n, nv, *w, lam, fixed, v, *x, r)
            py = eq.control_with_null_input(m, c, *w, lam, bool(fixed), v, *x)
            assert agree(list(r), py, RTOL)
            for hold in (0.0, 1e-2):
                lib.vsa_held_control_with_null_input(m, arr(flat), n, nv, *w, lam, fixed, hold, v,
                                                     v_mid, *x, r)
                py = eq.held_control_with_null_input(m, c, *w, lam, bool(fixed), hold, v,
                                                     v_mid, *x)
                assert agree(list(r), py, RTOL)
        # v moves u along the null space of A only, and by v in the metric
        u0 = eq.control_law(m, c, *w, lam, False, *x)
        u = eq.control_with_null_input(m, c, *w, lam, False, v, *x)
        a = eq.input_map(m, x[0], x[2], x[3])
        scale = 1.0 + abs(v) + abs(u0[0]) + abs(u0[1])
        assert abs(a[0] * (u[0] - u0[0]) + a[1] * (u[1] - u0[1])) <= 1e-12 * scale
        assert abs(eq.null_input(*w, x[0], x[2], x[3], u[0] - u0[0], u[1] - u0[1]) - v) \
            <= 1e-12 * scale
        # the closed loop's rhs: with v = 0 bit for bit the engine's
        y = arr((*x, 0.0, 0.0, 0.0))
        d0, dv = out(7), out(7)
        lib.vsa_closed_loop_rhs(m, arr(flat), n, nv, *w, lam, 0, 0.1, 2.0, 0.3, y, d0)
        lib.vsa_closed_loop_rhs_with_null_input(m, arr(flat), n, nv, *w, lam, 0, 0.0, 0.1, 2.0, 0.3,
                                                y, dv)
        assert list(d0) == list(dv)
        lib.vsa_closed_loop_rhs_with_null_input(m, arr(flat), n, nv, *w, lam, 0, v, 0.1, 2.0, 0.3,
                                                y, dv)
        assert agree(list(dv)[2:4], u, RTOL)


def test_desired_step_and_motion_lag_agree(lib: ctypes.CDLL) -> None:
    rng = np.random.default_rng(13)
    for _ in range(100):
        n, nv = int(rng.integers(1, 5)), int(rng.integers(1, 4))
        table = rng.normal(0, 1, (n, nv))
        c = tuple(tuple(float(v) for v in row) for row in table)
        flat = arr([float(v) for v in table.ravel()])
        x1d, x2d, x1, x2 = (float(v) for v in rng.normal(0, 1, 4))
        step, sub = float(rng.uniform(1e-3, 0.1)), int(rng.integers(1, 12))
        xd = out(2)
        xd[0], xd[1] = x1d, x2d
        lib.vsa_desired_step(flat, n, nv, step, sub, xd)
        py = eq.desired_step(c, x1d, x2d, step, sub)
        assert agree(xd[0], py[0], RTOL) and agree(xd[1], py[1], RTOL)
        period = float(rng.uniform(0.5, 10))
        assert agree(lib.vsa_motion_lag(flat, n, nv, period, x1d, x2d, x1, x2),
                     eq.motion_lag(c, period, x1d, x2d, x1, x2), RTOL)
    # on the orbit a step behind, the lag is that step (to first order)
    c = eq.harmonic_coefficients(2.0)
    late = eq.desired_step(c, 1.0, 0.0, 1e-4, 1)
    assert abs(eq.motion_lag(c, np.pi, *late, 1.0, 0.0) - 1e-4) <= 1e-10
