"""The equations of n joints, each a VSA, written once (docs/math.md, "n joints").

Joint i has x1_i, x2_i, x3_i = r̄_i and x4_i = k_i; the loads obey
M x1'' = diag(x4) (x3 - x1) with a constant symmetric positive definite n x n mass
matrix M; the desired behaviour is x1'' = phi(x1), an n-vector field; the input is
u = (r̄_1', k_1', r̄_2', k_2', ...) with the 2n x 2n metric W.

phi_i(x) = p_i(x_i) + sum_j K_ij x_j: a polynomial of the joint's own position (its
coefficients c_i, lowest power first, as :func:`vsa_embody.model.equations.phi`) plus a
linear coupling K (the coupled Duffing chain: K_{i,i+-1} = kappa, K_ii = -kappa times the
number of neighbours).

Everything is plain arithmetic on lists of scalars (``+ - * /``, no library), so each
function runs on Python floats and elementwise on numpy arrays (a trajectory at once).
The order of operations is chosen so that for n = 1 every function gives the bits of its
one-joint counterpart in :mod:`vsa_embody.model.equations` (tested): linear systems in M
are solved by Gaussian elimination without pivoting (M is SPD), which for n = 1 is one
division by m; sums start from their first term, never from 0.0; the metric enters through
a positive multiple Q of W^-1 (for 2 x 2 its adjugate, as the one-joint law writes it out).
"""

from __future__ import annotations

from collections.abc import Sequence

from . import equations as eq

Vector = list
Matrix = list


# --- linear algebra on lists (no pivoting: SPD matrices only) -------------------------

def _sum(terms):
    """Left-to-right sum of a non-empty sequence, starting from its first term."""
    it = iter(terms)
    acc = next(it)
    for t in it:
        acc = acc + t
    return acc


def solve_spd(M: Sequence[Sequence[float]], rhs: Sequence) -> list:
    """x with M x = rhs for a symmetric positive definite M (Gaussian elimination).

    Entries of ``rhs`` and of M may be scalars or numpy arrays (then each element is a
    separate system).  For n = 1 this is rhs[0] / M[0][0].
    """
    n = len(M)
    a = [list(row) for row in M]
    b = list(rhs)
    for k in range(n - 1):
        for i in range(k + 1, n):
            f = a[i][k] / a[k][k]
            for j in range(k + 1, n):
                a[i][j] = a[i][j] - f * a[k][j]
            b[i] = b[i] - f * b[k]
    x = [None] * n
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s = s - a[i][j] * x[j]
        x[i] = s / a[i][i]
    return x


def metric_inverse(W: Sequence[Sequence[float]]) -> Matrix:
    """Q, a positive multiple of W^-1: the law needs W^-1 only up to a factor, which cancels.

    For a 2 x 2 W it is the adjugate [[w22, -w12], [-w12, w11]] (no arithmetic, as the
    one-joint law writes it); larger W are inverted by Gauss-Jordan elimination.
    """
    n = len(W)
    if n == 2:
        return [[W[1][1], -W[0][1]], [-W[1][0], W[0][0]]]
    cols = [solve_spd(W, [1.0 if i == j else 0.0 for i in range(n)]) for j in range(n)]
    return [[cols[j][i] for j in range(n)] for i in range(n)]


# --- desired motion ------------------------------------------------------------------

def chain_coupling(n: int, kappa: float) -> Matrix:
    """K of springs kappa between neighbours, free ends: (K x)_i = kappa (x_{i-1} - x_i)
    + kappa (x_{i+1} - x_i) for the neighbours that exist."""
    K = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in (i - 1, i + 1):
            if 0 <= j < n:
                K[i][j] = kappa
                K[i][i] = K[i][i] - kappa
    return K


def phi(c: Sequence[Sequence[float]], K: Sequence[Sequence[float]], x1: Sequence) -> Vector:
    """phi_i(x1) = p_i(x1_i) + sum_j K_ij x1_j (zero entries of K skipped)."""
    n = len(x1)
    out = []
    for i in range(n):
        acc = eq.phi(c[i], x1[i], 0.0)
        for j in range(n):
            if K[i][j] != 0.0:
                acc = acc + K[i][j] * x1[j]
        out.append(acc)
    return out


def dphi(c: Sequence[Sequence[float]], K: Sequence[Sequence[float]], x1: Sequence) -> Matrix:
    """Jacobian dphi/dx1: diag(p_i'(x1_i)) + K (entries of K added where nonzero)."""
    n = len(x1)
    J = []
    for i in range(n):
        row = []
        for j in range(n):
            d = eq.dphi(c[i], x1[i], 0.0) if i == j else 0.0 * x1[j]
            if K[i][j] != 0.0:
                d = d + K[i][j]
            row.append(d)
        J.append(row)
    return J


# --- the n-joint actuator ------------------------------------------------------------

def spring_forces(x1, x3, x4) -> Vector:
    """tau_i = x4_i (x3_i - x1_i), the spring force on load i."""
    return [eq.spring_force(a, b, k) for a, b, k in zip(x1, x3, x4, strict=True)]


def accelerations(M, x1, x3, x4) -> Vector:
    """x1'' = M^-1 diag(x4) (x3 - x1)."""
    return solve_spd(M, spring_forces(x1, x3, x4))


def actuator_rhs(M, x1, x2, x3, x4, u) -> tuple[Vector, Vector, Vector, Vector]:
    """(x1', x2', x3', x4') of the n-joint actuator; u is per joint (r̄_i', k_i')."""
    n = len(x1)
    return (list(x2), accelerations(M, x1, x3, x4), [u[2 * i] for i in range(n)],
            [u[2 * i + 1] for i in range(n)])


def manifold_residual(M, c, K, x1, x3, x4) -> Vector:
    """h = M^-1 diag(x4)(x3 - x1) - phi(x1), n components."""
    acc = accelerations(M, x1, x3, x4)
    p = phi(c, K, x1)
    return [a - b for a, b in zip(acc, p, strict=True)]


def input_map(M, x1, x3, x4) -> Matrix:
    """A = M^-1 B (n x 2n) with B_{i,2i} = x4_i, B_{i,2i+1} = x3_i - x1_i: dh/dt = L_f h + A u."""
    n = len(x1)
    cols = []
    for j in range(n):
        zero = 0.0 * x1[j]
        for value in (x4[j], x3[j] - x1[j]):
            cols.append(solve_spd(M, [value if i == j else zero for i in range(n)]))
    return [[cols[k][i] for k in range(2 * n)] for i in range(n)]


def drift_derivative(M, c, K, x1, x2, x4, A=None) -> Vector:
    """L_f h = (-M^-1 diag(x4) - dphi(x1)) x2; M^-1 diag(x4) is A's even columns."""
    n = len(x1)
    if A is None:
        A = input_map(M, x1, x1, x4)
    D = dphi(c, K, x1)
    return [_sum((-A[i][2 * j] - D[i][j]) * x2[j] for j in range(n)) for i in range(n)]


def nominal_control(M, c, K, Q, lam: float, x1, x2, x3, x4) -> Vector:
    """Minimum-norm u in W keeping dh/dt = -lam h (eq. 14, v = 0), Q ∝ W^-1:

    u = -Q A^T (A Q A^T)^-1 (L_f h + lam h), A = M^-1 B; Q's scale cancels.
    """
    n = len(x1)
    A = input_map(M, x1, x3, x4)
    lf = drift_derivative(M, c, K, x1, x2, x4, A)
    h = manifold_residual(M, c, K, x1, x3, x4)
    drive = [a + lam * b for a, b in zip(lf, h, strict=True)]
    m2 = 2 * n
    P = [[_sum(Q[k][j] * A[i][j] for j in range(m2)) for i in range(n)] for k in range(m2)]
    G = [[_sum(A[i][k] * P[k][j] for k in range(m2)) for j in range(n)] for i in range(n)]
    g = solve_spd(G, drive)
    return [-_sum(P[k][j] * g[j] for j in range(n)) for k in range(m2)]


def control_norm2(W, u) -> object:
    """u^T W u as sum_k (W_kk u_k u_k + sum_{l>k} 2 W_kl u_k u_l), left to right."""
    m2 = len(u)
    terms = []
    for k in range(m2):
        terms.append(W[k][k] * u[k] * u[k])
        for l_ in range(k + 1, m2):
            terms.append(2.0 * W[k][l_] * u[k] * u[l_])
    return _sum(terms)


def cost_terms(W, x3_0, x4_0, x3, x4, u) -> tuple:
    """(sum_i (x3_i - x3_i°)^2, sum_i (x4_i - x4_i°)^2, u^T W u): eq. 13's terms."""
    d3 = [a - b for a, b in zip(x3, x3_0, strict=True)]
    d4 = [a - b for a, b in zip(x4, x4_0, strict=True)]
    return _sum(d * d for d in d3), _sum(d * d for d in d4), control_norm2(W, u)


def manifold_stiffness(M, c, K, x1, x3) -> Vector:
    """x4_i° = (M phi(x1°))_i / (x3_i° - x1_i°): the start on the manifold."""
    n = len(x1)
    p = phi(c, K, x1)
    return [_sum(M[i][j] * p[j] for j in range(n)) / (x3[i] - x1[i]) for i in range(n)]


def closed_loop_rhs(M, c, K, Q, W, lam, x3_0, x4_0, y) -> list:
    """d/dt of (x1[n], x2[n], x3[n], x4[n], I_eq, I_k, I_u) under the law: 4n + 3 states."""
    n = len(x3_0)
    x1, x2, x3, x4 = y[:n], y[n:2 * n], y[2 * n:3 * n], y[3 * n:4 * n]
    u = nominal_control(M, c, K, Q, lam, x1, x2, x3, x4)
    d1, d2, d3, d4 = actuator_rhs(M, x1, x2, x3, x4, u)
    return [*d1, *d2, *d3, *d4, *cost_terms(W, x3_0, x4_0, x3, x4, u)]


# --- the null space (Problem 1 in n joints) -------------------------------------------

def null_basis(x1, x3, x4) -> Matrix:
    """2n x n basis N of ker A(x): column i is (x1_i - x3_i, x4_i) in joint i's slots.

    ker A = ker B (M is invertible) and B's row i touches joint i's inputs only, so the
    null space has dimension n, one direction per joint, whatever M and W are.
    """
    n = len(x1)
    N = [[0.0 * x1[i] for i in range(n)] for _ in range(2 * n)]
    for i in range(n):
        N[2 * i][i] = x1[i] - x3[i]
        N[2 * i + 1][i] = x4[i] + 0.0 * x1[i]
    return N
