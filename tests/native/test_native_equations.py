"""The C equations (fmu_src/native/vsa_equations.c) agree with vsa_embody.model.equations.

vsa_equations.c is compiled alone into a shared library with its functions
visible and called through ctypes on random states, coefficients and metrics.
"""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np
import pytest
from native_helpers import D, P, agree, arr, load_c_twin, out

from vsa_embody.fmubuild.native import source_dir
from vsa_embody.model import equations as eq

RTOL = 1e-14
N_SAMPLES = 300
#: The (rows, powers of x2) pair that follows phi's table in every C signature.
NV = [ctypes.c_int, ctypes.c_int]


@pytest.fixture(scope="module")
def lib(tmp_path_factory: pytest.TempPathFactory) -> ctypes.CDLL:
    signatures = {
        "vsa_phi": (D, [P, ctypes.c_int, ctypes.c_int, D, D]),
        "vsa_dphi": (D, [P, ctypes.c_int, ctypes.c_int, D, D]),
        "vsa_dphi_dx2": (D, [P, ctypes.c_int, ctypes.c_int, D, D]),
        "vsa_spring_force": (D, [D] * 3),
        "vsa_actuator_rhs": (None, [D] * 7 + [P]),
        "vsa_manifold_residual": (D, [D, P, *NV, D, D, D, D]),
        "vsa_drift_derivative": (D, [D, P, *NV, D, D, D, D]),
        "vsa_input_map": (None, [D] * 4 + [P]),
        "vsa_nominal_control": (None, [D, P, *NV] + [D] * 8 + [P]),
        "vsa_fixed_stiffness_control": (None, [D, P, *NV] + [D] * 5 + [P]),
        "vsa_control_norm2": (D, [D] * 5),
        "vsa_manifold_stiffness": (D, [D, P, *NV, D, D, D]),
        "vsa_cost_terms": (None, [D] * 9 + [P]),
        "vsa_running_cost": (D, [P] + [D] * 9),
        "vsa_held_cost_integrals": (None, [D] * 10 + [P]),
        "vsa_duffing_coefficients": (None, [D] * 3 + [P]),
        "vsa_harmonic_coefficients": (None, [D, P]),
        "vsa_vanderpol_coefficients": (None, [D, D, P]),
        "vsa_rayleigh_coefficients": (None, [D, D, P]),
        "vsa_actuator_step": (D, [D] * 5 + [P]),
        "vsa_control_law": (None, [D, P, *NV] + [D] * 4 + [ctypes.c_int] + [D] * 4 + [P]),
        "vsa_held_control": (None, [D, P, *NV] + [D] * 4 + [ctypes.c_int] + [D] * 5 + [P]),
        "vsa_manifold_equilibrium": (D, [D, P, *NV, D, D, D]),
        "vsa_manifold_rates": (None, [D, P, *NV] + [D] * 4 + [P]),
        "vsa_metric_inner": (D, [D] * 7),
        "vsa_null_direction": (None, [D] * 6 + [P]),
        "vsa_null_input": (D, [D] * 8),
        "vsa_restore_coefficients": (None, [P, *NV, D, D, P]),
    }
    return load_c_twin("vsa_equations.c", tmp_path_factory.mktemp("twin"), signatures)


def close(c_value, py_value) -> bool:
    return agree(c_value, py_value, RTOL)


def samples():
    """Random states, polynomials (1 to 8 coefficients of x1, flat, or tables of 1 to 4
    powers of x2 per row: phi(x1, x2)), SPD metrics and weights.  ``c`` is the Python
    coefficients, ``flat`` the C table (row-major) and ``n`` the pair (rows, powers)."""
    rng = np.random.default_rng(20240604)
    for k in range(N_SAMPLES):
        rows = int(rng.integers(1, 9))
        if k % 2:
            nv = int(rng.integers(1, 5))
            c = tuple(tuple(float(v) for v in rng.normal(0, 1, nv)) for _ in range(rows))
            flat = [v for row in c for v in row]
        else:
            nv = 1
            c = tuple(float(v) for v in rng.normal(0, 3, rows))
            flat = list(c)
        x1, x2, x3 = (float(v) for v in rng.normal(0, 2, 3))
        x4 = float(rng.uniform(0.05, 20))
        m = float(rng.uniform(0.1, 5))
        w11, w22 = (float(v) for v in rng.uniform(0.2, 5, 2))
        w12 = float(rng.uniform(-0.9, 0.9) * np.sqrt(w11 * w22))
        lam = float(rng.choice([0.0, rng.uniform(0, 10)]))
        u1, u2 = (float(v) for v in rng.normal(0, 3, 2))
        weights = tuple(float(v) for v in rng.uniform(0, 1, 3))
        yield dict(n=(rows, nv), flat=flat, c=c, x1=x1, x2=x2, x3=x3, x4=x4, m=m,
                   w=(w11, w12, w22), lam=lam, u1=u1, u2=u2, weights=weights,
                   x3_0=float(rng.normal()), x4_0=float(rng.uniform(0.1, 10)))


def test_scalar_functions_agree(lib: ctypes.CDLL) -> None:
    for s in samples():
        c, n, m = arr(s["flat"]), s["n"], s["m"]
        x1, x2, x3, x4 = s["x1"], s["x2"], s["x3"], s["x4"]
        assert close(lib.vsa_phi(c, *n, x1, x2), eq.phi(s["c"], x1, x2))
        assert close(lib.vsa_dphi(c, *n, x1, x2), eq.dphi(s["c"], x1, x2))
        assert close(lib.vsa_dphi_dx2(c, *n, x1, x2), eq.dphi_dx2(s["c"], x1, x2))
        assert close(lib.vsa_spring_force(x1, x3, x4), eq.spring_force(x1, x3, x4))
        assert close(lib.vsa_manifold_residual(m, c, *n, x1, x2, x3, x4),
                     eq.manifold_residual(m, s["c"], x1, x2, x3, x4))
        assert close(lib.vsa_drift_derivative(m, c, *n, x1, x2, x3, x4),
                     eq.drift_derivative(m, s["c"], x1, x2, x3, x4))
        assert close(lib.vsa_control_norm2(*s["w"], s["u1"], s["u2"]),
                     eq.control_norm2(*s["w"], s["u1"], s["u2"]))
        assert close(lib.vsa_manifold_stiffness(m, c, *n, x1, x2, x3),
                     eq.manifold_stiffness(m, s["c"], x1, x2, x3))
        args = (*s["w"], s["x3_0"], s["x4_0"], x3, x4, s["u1"], s["u2"])
        assert close(lib.vsa_running_cost(arr(s["weights"]), *args),
                     eq.running_cost(s["weights"], *args))


def test_vector_functions_agree(lib: ctypes.CDLL) -> None:
    for s in samples():
        c, n, m = arr(s["flat"]), s["n"], s["m"]
        x = (s["x1"], s["x2"], s["x3"], s["x4"])
        r = out(4)
        lib.vsa_actuator_rhs(m, *x, s["u1"], s["u2"], r)
        assert close(list(r), eq.actuator_rhs(m, *x, s["u1"], s["u2"]))
        r = out(2)
        lib.vsa_input_map(m, x[0], x[2], x[3], r)
        assert close(list(r), eq.input_map(m, x[0], x[2], x[3]))
        lib.vsa_nominal_control(m, c, *n, *s["w"], s["lam"], *x, r)
        assert close(list(r), eq.nominal_control(m, s["c"], *s["w"], s["lam"], *x))
        lib.vsa_fixed_stiffness_control(m, c, *n, s["lam"], *x, r)
        assert close(list(r), eq.fixed_stiffness_control(m, s["c"], s["lam"], *x))
        for fixed in (0, 1):
            lib.vsa_control_law(m, c, *n, *s["w"], s["lam"], fixed, *x, r)
            assert close(list(r), eq.control_law(m, s["c"], *s["w"], s["lam"], bool(fixed), *x))
            lib.vsa_held_control(m, c, *n, *s["w"], s["lam"], fixed, 1e-3, *x, r)
            assert close(list(r), eq.held_control(m, s["c"], *s["w"], s["lam"], bool(fixed),
                                                  1e-3, *x))
        r = out(4)
        for i, v in enumerate(x):
            r[i] = v
        elapsed = lib.vsa_actuator_step(m, s["u1"], s["u2"], 0.0123, 1e-3, r)
        assert close([*r, elapsed], eq.actuator_step(m, *x, s["u1"], s["u2"], 0.0123, 1e-3))
        r = out(3)
        args = (*s["w"], s["x3_0"], s["x4_0"], x[2], x[3], s["u1"], s["u2"])
        lib.vsa_cost_terms(*args, r)
        assert close(list(r), eq.cost_terms(*args))
        lib.vsa_held_cost_integrals(*args, 0.0123, r)
        assert close(list(r), eq.held_cost_integrals(*args, 0.0123))
        # the manifold parametrised by the stiffness, the null direction (reduced Problem 1)
        assert close(lib.vsa_manifold_equilibrium(m, c, *n, x[0], x[1], x[3]),
                     eq.manifold_equilibrium(m, s["c"], x[0], x[1], x[3]))
        r = out(2)
        lib.vsa_manifold_rates(m, c, *n, x[0], x[1], x[3], s["u1"], r)
        assert close(list(r), eq.manifold_rates(m, s["c"], x[0], x[1], x[3], s["u1"]))
        assert close(lib.vsa_metric_inner(*s["w"], x[0], x[1], s["u1"], s["u2"]),
                     eq.metric_inner(*s["w"], x[0], x[1], s["u1"], s["u2"]))
        lib.vsa_null_direction(*s["w"], x[0], x[2], x[3], r)
        assert close(list(r), eq.null_direction(*s["w"], x[0], x[2], x[3]))
        assert close(lib.vsa_null_input(*s["w"], x[0], x[2], x[3], s["u1"], s["u2"]),
                     eq.null_input(*s["w"], x[0], x[2], x[3], s["u1"], s["u2"]))


def test_coefficients_and_padding(lib: ctypes.CDLL) -> None:
    """Coefficient helpers, and trailing zero coefficients (the FMU has 8) change nothing."""
    r = out(4)
    lib.vsa_duffing_coefficients(1.0, -2.0, 3.0, r)
    assert list(r) == list(eq.duffing_coefficients(1.0, -2.0, 3.0))
    r = out(2)
    lib.vsa_harmonic_coefficients(1.7, r)
    assert list(r) == list(eq.harmonic_coefficients(1.7))
    r = out(6)
    lib.vsa_vanderpol_coefficients(0.8, 1.3, r)
    assert list(r) == [v for row in eq.vanderpol_coefficients(0.8, 1.3) for v in row]
    r = out(8)
    lib.vsa_rayleigh_coefficients(0.8, 1.3, r)
    assert list(r) == [v for row in eq.rayleigh_coefficients(0.8, 1.3) for v in row]
    duffing = eq.duffing_coefficients(1.0, -2.0, 3.0)
    padded = arr(list(duffing) + [0.0] * 4)
    # the FMUs' table: 8 rows of the powers x2^0 ... x2^3, the velocity terms 0
    table = arr([v for ci in list(duffing) + [0.0] * 4 for v in (ci, 0.0, 0.0, 0.0)])
    for x1 in np.linspace(-3, 3, 61):
        x1 = float(x1)
        assert lib.vsa_phi(padded, 8, 1, x1, 0.7) == eq.phi(duffing, x1, 0.7)
        assert lib.vsa_dphi(padded, 8, 1, x1, 0.7) == eq.dphi(duffing, x1, 0.7)
        assert lib.vsa_phi(table, 8, 4, x1, 0.7) == eq.phi(duffing, x1, 0.7)
        assert lib.vsa_dphi(table, 8, 4, x1, 0.7) == eq.dphi(duffing, x1, 0.7)
        assert lib.vsa_dphi_dx2(table, 8, 4, x1, 0.7) == 0.0


def test_restore_coefficients_agree(lib: ctypes.CDLL) -> None:
    """The restore strategy's table phĩ (n + 1 rows, 4 or more powers of x2) is the same,
    bit for bit, and phĩ's value is phi - kappa x2 (E - E_d) (E = x2²/2 - Φ(x1))."""
    rng = np.random.default_rng(7)
    for _ in range(40):
        rows, nv = int(rng.integers(1, 9)), int(rng.integers(4, 6))
        c = tuple(tuple(float(v) for v in rng.normal(0, 1, nv)) for _ in range(rows))
        kappa, energy = float(rng.uniform(0, 2)), float(rng.normal())
        r = out((rows + 1) * nv)
        lib.vsa_restore_coefficients(arr([v for row in c for v in row]), rows, nv, kappa,
                                     energy, r)
        table = eq.restore_coefficients(c, kappa, energy)
        assert list(r) == [v for row in table for v in row]
        x1, x2 = (float(v) for v in rng.normal(0, 1.5, 2))
        potential = sum(row[0] * x1 ** (i + 1) / (i + 1) for i, row in enumerate(c))
        shaped = eq.phi(c, x1, x2) - kappa * x2 * (0.5 * x2 * x2 - potential - energy)
        assert abs(eq.phi(table, x1, x2) - shaped) <= 1e-12 * (1 + abs(shaped))
    flat = eq.duffing_coefficients(1.0, -2.0, 3.0)   # a flat phi(x1): padded to 4 powers
    assert eq.restore_coefficients(flat, 0.0, 5.0)[:4] == tuple(
        (ci, 0.0, 0.0, 0.0) for ci in flat)


#: Twins that are ``static inline`` in vsa_equations.h, so no library exports them: each is
#: checked through the exported function that uses it.
INLINE_TWINS = {"substep_count": "vsa_actuator_step (tests/test_substep_count.py)"}


def test_c_twin_has_every_python_function(lib: ctypes.CDLL) -> None:
    """Every public function of equations.py has its vsa_ twin in the compiled C library
    (or, inline, in the exported function that uses it)."""
    names = [n for n, v in vars(eq).items() if callable(v) and not n.startswith("_")
             and getattr(v, "__module__", None) == eq.__name__]
    missing = [n for n in names if not hasattr(lib, f"vsa_{n}") and n not in INLINE_TWINS]
    assert names and not missing, f"C twins missing for {missing}"
    for name, user in INLINE_TWINS.items():
        assert name in names and hasattr(lib, user.split()[0]), (name, user)


def test_equations_file_is_the_one_in_the_fmus(native_fmus: dict[str, Path]) -> None:
    import zipfile

    from vsa_embody.contract import contract, model_names

    assert {m for m in model_names() if contract(m).build.equations == "vsa_equations"} == \
        {"VsaActuator", "EmbodimentController", "EmbodiedActuator"}
    for model, fmu in native_fmus.items():
        for ext in (".c", ".h"):
            name = contract(model).build.equations + ext
            with zipfile.ZipFile(fmu) as zf:
                assert zf.read(f"sources/{name}") == (source_dir() / name).read_bytes(), name
