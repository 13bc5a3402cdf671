#!/usr/bin/env python3
"""Study: what EmbodiedActuator's J error through fmpy's CVode comes from.

fmpy's ``CVodeSolver`` (BDF, dense Newton, absolute tolerance rtol x nominal, as
``simulate_fmu(fmi_type="ModelExchange")`` sets it up) integrates Python right-hand sides of
the paper's case (the EmbodiedActuator DefaultExperiment, 100 s), so the FMU's choices can be
varied one at a time: the nominals of the states (the cost integrals' and the motion's), the
state set (x3 taken from the manifold, h = 0 by construction), an exact Jacobian instead of
CVode's difference quotient (fmpy never sets one: ``CVodeSetJacFn`` is bound here through
ctypes), and the desired motion alone.  Prints J - J_ref (the scipy reference, DOP853 at
rtol 1e-12, the FMU's golden result) and x1(T) - x1_ref(T).

    python benchmarks/bench_cvode_study.py [--rtol 1e-10]
"""

from __future__ import annotations

import argparse
import time
from ctypes import CFUNCTYPE, POINTER, c_double, c_int, c_void_p

import numpy as np
from fmpy.sundials import CVodeSolver
from fmpy.sundials.libraries import sundials_cvode, sundials_sunmatrixdense
from fmpy.sundials.nvector_serial import NV_DATA_S
from fmpy.sundials.sundials_nvector import N_Vector
from fmpy.sundials.sundials_types import sunrealtype
from scipy.integrate import solve_ivp

from vsa_embody.contract import contract
from vsa_embody.fmubuild.golden import read_golden
from vsa_embody.model import equations as eq
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.simulate.reference import closed_loop_rhs

JacFn = CFUNCTYPE(c_int, sunrealtype, N_Vector, N_Vector, c_void_p, c_void_p, N_Vector,
                  N_Vector, N_Vector)
_set_jac = sundials_cvode.CVodeSetJacFn
_set_jac.argtypes, _set_jac.restype = [c_void_p, JacFn], c_int
_data = sundials_sunmatrixdense.SUNDenseMatrix_Data
_data.argtypes, _data.restype = [c_void_p], POINTER(c_double)


class _NoInput:
    def apply(self, t: float) -> None:
        pass


def jacobian(rhs, t: float, y: np.ndarray) -> np.ndarray:
    """d rhs / dy by fourth-order central differences (error ~1e-13 here)."""
    n, out = len(y), np.zeros((len(y), len(y)))
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1e-5 * max(1.0, abs(y[j]))

        def f(k, e=e):
            return np.asarray(rhs(t, y + k * e), float)

        out[:, j] = (8 * (f(1) - f(-1)) - (f(2) - f(-2))) / (12 * e[j])
    return out


def cvode(rhs, y0, nominals, rtol: float, stop: float, exact_jacobian: bool = False,
          interval: float = 0.1) -> np.ndarray:
    """The state at ``stop`` through fmpy's CVodeSolver, output points every ``interval``."""
    state = {"x": np.array(y0, float), "t": 0.0}
    n = len(y0)

    def get_x(px, nx):
        for i in range(nx):
            px[i] = state["x"][i]

    def set_x(px, nx):
        state["x"] = np.array([px[i] for i in range(nx)])

    def get_dx(pdx, nx):
        for i, v in enumerate(rhs(state["t"], state["x"])):
            pdx[i] = v

    def get_nominals(px, nx):
        for i in range(nx):
            px[i] = nominals[i]

    def set_time(t):
        state["t"] = t

    solver = CVodeSolver(nx=n, nz=0, get_x=get_x, set_x=set_x, get_dx=get_dx, get_z=None,
                         get_nominals=get_nominals, set_time=set_time, input=_NoInput(),
                         startTime=0.0, maxStep=stop / 50, relativeTolerance=rtol)
    if exact_jacobian:
        def jac(t, y, _fy, matrix, _ud, _t1, _t2, _t3):
            py = NV_DATA_S(y)
            dense, d = jacobian(rhs, t, np.array([py[i] for i in range(n)])), _data(matrix)
            for j in range(n):
                for i in range(n):
                    d[j * n + i] = dense[i, j]  # column-major
            return 0
        solver.jac_ = JacFn(jac)  # kept alive with the solver
        assert _set_jac(solver.cvode_mem, solver.jac_) == 0
    t, k = 0.0, 0
    while t < stop - 1e-9:
        k += 1
        _, _, t = solver.step(t, min(k * interval, stop))
        set_time(t)
    return state["x"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rtol", type=float, default=1e-10)
    args = parser.parse_args()
    c = contract("EmbodiedActuator")
    s, stop = c.starts(), c.stop_time
    coeffs = [s[f"c{i}"] for i in range(8)]
    names, golden = read_golden("EmbodiedActuator")
    col = {n: golden[:, names.index(n)] for n in names}
    x0 = [col[n][0] for n in ("position", "velocity", "equilibrium", "stiffness")]
    J_ref, x1_ref = col["cost"][-1], col["position"][-1]
    weights = (s["weight_equilibrium"], s["weight_stiffness"], s["weight_control"])
    problem = Problem(Motion.polynomial(coeffs), mass=s["mass"], cost=weights, horizon=stop,
                      metric=(s["W11"], s["W12"], s["W22"]))
    full = closed_loop_rhs(problem, x0[2], x0[3])

    def x3_on_manifold(x1, x2, x4):  # h is affine in x3
        h0 = eq.manifold_residual(s["mass"], coeffs, x1, x2, 0.0, x4)
        return -h0 / (eq.manifold_residual(s["mass"], coeffs, x1, x2, 1.0, x4) - h0)

    def reduced(t, y):
        d = full(t, np.array([y[0], y[1], x3_on_manifold(y[0], y[1], y[2]), y[2], 0, 0, 0]))
        return [d[0], d[1], d[3], d[4], d[5], d[6]]

    def cost(y):
        return float(np.dot(weights, y[-3:]))

    print(f"EmbodiedActuator, {stop:g} s, fmpy CVodeSolver rtol {args.rtol:g}; "
          f"J_ref = {J_ref:.9f}")
    runs = [("FMU's choices: 7 states, nominals 1", full, [*x0, 0, 0, 0], [1] * 7, False),
            ("cost nominals 1e-4 (tighter atol)", full, [*x0, 0, 0, 0], [1] * 4 + [1e-4] * 3,
             False),
            ("cost nominals 1e4", full, [*x0, 0, 0, 0], [1] * 4 + [1e4] * 3, False),
            ("cost nominals 1e10 (J not error-tested)", full, [*x0, 0, 0, 0],
             [1] * 4 + [1e10] * 3, False),
            ("motion nominals 1e-2", full, [*x0, 0, 0, 0], [1e-2] * 4 + [1] * 3, False),
            ("exact Jacobian (CVodeSetJacFn)", full, [*x0, 0, 0, 0], [1] * 7, True),
            ("x3 from the manifold (6 states)", reduced, [x0[0], x0[1], x0[3], 0, 0, 0],
             [1] * 6, False)]
    for label, rhs, y0, nominals, exact in runs:
        t = time.perf_counter()
        y = cvode(rhs, y0, nominals, args.rtol, stop, exact)
        print(f"{label:<42} J - J_ref {cost(y) - J_ref:+.2e}  x1(T) - x1_ref "
              f"{y[0] - x1_ref:+.2e}  {time.perf_counter() - t:5.1f} s", flush=True)

    def duffing(_t, y):
        return [y[1], problem.motion.phi(y[0], y[1])]

    exact = solve_ivp(duffing, (0.0, stop), x0[:2], method="DOP853", rtol=1e-13,
                      atol=1e-15).y[0, -1]
    y = cvode(duffing, x0[:2], [1, 1], args.rtol, stop)
    print(f"{'the desired motion alone (2 states)':<42} {'':>19}  x1(T) - exact "
          f"{y[0] - exact:+.2e}")


if __name__ == "__main__":
    main()
