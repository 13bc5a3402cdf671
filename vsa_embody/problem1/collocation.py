"""Direct collocation of the reduced Problem 1, solved by IPOPT through CasADi.

The one unknown function is the stiffness x4(t) on the known desired motion.
It is a continuous piecewise polynomial of degree d on N equal intervals,
represented by its values at each interval's start and d Radau collocation
points (the last one is the interval's end, so continuity is built in).  The
collocation equations x4' = u2 are satisfied by construction: u2 is the
polynomial's derivative at the collocation points.  The cost is the Radau
quadrature (exact to degree 2d - 2) of the integrand of eq. 13, with x3, u1
from the manifold (:mod:`.reduced`), so the manifold holds exactly at every
collocation point.  Decision variables: the N d + 1 node values, bounded by
x4 >= x4_min; the first is the free start x4°.

Why CasADi + IPOPT: exact sparse first and second derivatives of the whole
transcription come from algorithmic differentiation of the same equations the
simulators use (they are plain arithmetic, so they accept CasADi symbols), and
IPOPT's interior point handles the bound and thousands of variables in a few
iterations; with scipy we would hand-code the Hessian or lose convergence speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InfeasibleError
from ..model.problem import Problem
from .motion import DesiredMotion
from .reduced import integrands


@dataclass
class Mesh:
    """N equal intervals of [0, T] with d Radau points each."""

    intervals: int
    degree: int
    horizon: float

    @property
    def h(self) -> float:
        """Interval length [s]."""
        return self.horizon / self.intervals

    @property
    def tau(self) -> np.ndarray:
        """Nodes of one interval on [0, 1]: 0 and the d Radau points."""
        return np.append(0.0, ca.collocation_points(self.degree, "radau"))

    def node_times(self) -> np.ndarray:
        """Times of all N d + 1 nodes [s], increasing."""
        k = np.arange(self.intervals)[:, None]
        t = (k + self.tau[None, 1:]) * self.h
        return np.append(0.0, t.ravel())

    def lagrange(self) -> tuple[np.ndarray, np.ndarray]:
        """Coefficients (ascending powers of s in [0, 1]) of the Lagrange basis on
        :attr:`tau` and of its derivative, both shape (d + 1, d + 1): row r, power p."""
        if getattr(self, "_lagrange", None) is None:
            tau = self.tau
            d = self.degree
            C = np.zeros((d + 1, d + 1))
            dC = np.zeros((d + 1, d + 1))
            for r in range(d + 1):
                poly = np.poly1d([1.0])
                for q in range(d + 1):
                    if q != r:
                        poly *= np.poly1d([1.0, -tau[q]]) / (tau[r] - tau[q])
                C[r] = poly.coeffs[::-1]
                dC[r, :d] = np.polyder(poly).coeffs[::-1] if d > 0 else 0.0
            self._lagrange = (C, dC)
        return self._lagrange

    def basis(self) -> tuple[np.ndarray, np.ndarray]:
        """(D, B): D[j, r] = derivative at Radau point j+1 of the Lagrange basis r
        (on [0, 1]); B[j] the Radau quadrature weights."""
        tau = self.tau
        d = self.degree
        D = np.zeros((d, d + 1))
        B = np.zeros(d)
        for r in range(d + 1):
            coeff = np.poly1d([1.0])
            for s in range(d + 1):
                if s != r:
                    coeff *= np.poly1d([1.0, -tau[s]]) / (tau[r] - tau[s])
            deriv = np.polyder(coeff)
            D[:, r] = deriv(tau[1:])
            if r > 0:
                B[r - 1] = np.polyint(coeff)(1.0)
        return D, B

    def node_index(self) -> np.ndarray:
        """Index (into the node vector) of node r of interval k, shape (d + 1, N)."""
        k = np.arange(self.intervals)[None, :]
        r = np.arange(self.degree + 1)[:, None]
        return k * self.degree + r


@dataclass
class CollocationSolution:
    """Node values of x4, the mesh, and what IPOPT said."""

    mesh: Mesh
    x4_nodes: np.ndarray
    J: float
    terms: np.ndarray
    status: str
    iterations: int
    success: bool


def solve_on_mesh(problem: Problem, motion: DesiredMotion, mesh: Mesh, x4_guess: np.ndarray,
                  x4_min: float, *, tol: float = 1e-10, max_iter: int = 500
                  ) -> CollocationSolution:
    """Solve the transcription on one mesh from the node guess ``x4_guess``."""
    D, B = mesh.basis()
    idx = mesh.node_index()
    d, N, h = mesh.degree, mesh.intervals, mesh.h
    tc = ((np.arange(N)[None, :] + mesh.tau[1:, None]) * h)  # (d, N) collocation times
    x1, x2 = motion(tc.ravel(order="F"))
    x1 = ca.DM(x1.reshape((d, N), order="F"))
    x2 = ca.DM(x2.reshape((d, N), order="F"))
    z = ca.MX.sym("x4", N * d + 1)
    P = ca.reshape(z[idx.ravel(order="F").tolist()], d + 1, N)
    x4c = P[1:, :]
    rate = ca.mtimes(ca.DM(D), P) / h
    t3, t4, tu = integrands(problem, x1, x2, x4c, rate, z[0])
    q = ca.DM(np.tile(B[:, None] * h, (1, N)))
    terms = ca.vertcat(ca.sum1(ca.sum2(q * t3)), ca.sum1(ca.sum2(q * t4)),
                       ca.sum1(ca.sum2(q * tu)))
    w = problem.weights
    J = w[0] * terms[0] + w[1] * terms[1] + w[2] * terms[2]
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.tol": tol, "ipopt.max_iter": int(max_iter), "expand": True}
    solver = ca.nlpsol("problem1", "ipopt", {"x": z, "f": J}, opts)
    guess = np.maximum(np.asarray(x4_guess, dtype=float), x4_min * 1.01)
    sol = solver(x0=guess, lbx=x4_min, ubx=np.inf)
    stats = solver.stats()
    x4 = np.asarray(sol["x"]).ravel()
    if not np.all(np.isfinite(x4)):
        raise InfeasibleError(f"IPOPT returned a non-finite stiffness on {N} intervals "
                              f"({stats['return_status']})")
    term_values = np.asarray(ca.Function("terms", [z], [terms])(x4)).ravel()
    return CollocationSolution(mesh=mesh, x4_nodes=x4, J=float(sol["f"]), terms=term_values,
                               status=str(stats["return_status"]),
                               iterations=int(stats["iter_count"]),
                               success=bool(stats["success"]))


def evaluate(mesh: Mesh, x4_nodes: np.ndarray, t) -> tuple[np.ndarray, np.ndarray]:
    """(x4(t), x4'(t)) of the piecewise polynomial at arbitrary times t in [0, T]."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    k = np.clip((t / mesh.h).astype(int), 0, mesh.intervals - 1)
    s = t / mesh.h - k
    coeffs, dcoeffs = mesh.lagrange()
    nodes = x4_nodes[mesh.node_index()][:, k]  # (d + 1, n)
    powers = s[None, :] ** np.arange(mesh.degree + 1)[:, None]  # (d + 1, n), s^p
    val = np.einsum("rn,rp,pn->n", nodes, coeffs, powers)
    der = np.einsum("rn,rp,pn->n", nodes, dcoeffs, powers) / mesh.h
    return val, der
