"""The two-FMU loop's J is second order in the communication step, under both orderings.

The controller charges each step with the exact integral of the cost terms along u held
(``equations.held_cost_integrals``: x3 and x4 are linear in time then), so the remaining
error of J is the hold-compensated loop's, second order.  Shown through our master
(:func:`vsa_embody.cosim.cosimulate`) with the native FMUs on the paper case and on two
asymmetric polynomial motions (several non-zero terms, m != 1, non-diagonal W, every
cost weight non-zero in one of them), Gauss-Seidel and Jacobi, against the scipy
reference at rtol 1e-10: within 1e-5 relative at 1e-3 s, and halving the step divides the
error by at least 3.5.  Horizons of 10 to 12 s keep the runs short; the error's scaling is
clean there (ratios 3.98 to 4.00).  The left rectangle's first-order error is the boundary
term -h/2 (g(T) - g(0)) of the integrand g, so the horizons are ones where g(T) is large: a
left-rectangle controller fails these cases (measured with sampled.py's loop charging the
left rectangle: -7.9e-5 and -7.5e-5 at 1e-3 s with ratios 2.01 on the asymmetric cases, a
ratio -0.46 on the paper case).
"""

from __future__ import annotations

import pytest

from vsa_embody import Motion, Problem
from vsa_embody.cosim import cosimulate
from vsa_embody.model import equations as eq
from vsa_embody.simulate import simulate
from vsa_embody.simulate.sampled import sampled_closed_loop

HORIZON = 10.0        # the quartic runs 12 s (see the top)
STEPS = (1e-3, 5e-4)
BOUND = 1e-5          # relative J error at 1e-3 s
MIN_RATIO = 3.5       # error(h) / error(h / 2), second order gives 4
ORDERINGS = ("gauss-seidel", "jacobi")

CASES = {
    "paper": (Problem(Motion.duffing(1.0, -2.0, 3.0), horizon=HORIZON), -0.14110),
    # phi = 0.5 - x1 + 0.3 x1^2 - 0.2 x1^3, eq. 13 as printed (u^T W u counts)
    "asymmetric cubic": (Problem(Motion.polynomial((0.5, -1.0, 0.3, -0.2)), mass=0.7,
                                 x1_0=1.5, x2_0=0.3, metric=(1.0, 0.3, 2.0),
                                 horizon=HORIZON, cost="eq13"), 0.4),
    # phi = 0.8 - 1.5 x1 + 0.2 x1^2 - 0.3 x1^3 + 0.05 x1^4, W12 < 0, custom weights
    "asymmetric quartic": (Problem(Motion.polynomial((0.8, -1.5, 0.2, -0.3, 0.05)),
                                   mass=1.4, x1_0=1.2, x2_0=-0.4, metric=(1.5, -0.5, 0.8),
                                   horizon=12.0, cost=(1.0, 0.5, 0.2)), 0.25),
}


@pytest.fixture(scope="module")
def references():
    """The scipy reference J of each case (rtol 1e-10, the registry's default)."""
    return {name: simulate(problem, x3_0, rtol=1e-10).J
            for name, (problem, x3_0) in CASES.items()}


@pytest.fixture(scope="module")
def native_runs(models):
    """J of the native FMUs through our master, by (case, ordering, step)."""
    return {(name, ordering, step): cosimulate(problem, x3_0, step=step, models_dir=models,
                                               fmus="native", ordering=ordering,
                                               output_interval=problem.horizon).J
            for name, (problem, x3_0) in CASES.items()
            for ordering in ORDERINGS for step in STEPS}


@pytest.mark.parametrize("ordering", ORDERINGS)
@pytest.mark.parametrize("case", CASES)
def test_native_loop_is_second_order(native_runs, references, case, ordering):
    ref = references[case]
    err = {step: (native_runs[case, ordering, step] - ref) / ref for step in STEPS}
    assert abs(err[1e-3]) <= BOUND, f"{case}, {ordering}: {err[1e-3]:+.2e} at 1e-3 s"
    ratio = err[1e-3] / err[5e-4]
    assert ratio >= MIN_RATIO, (f"{case}, {ordering}: {err[1e-3]:+.2e} at 1e-3 s, "
                                f"{err[5e-4]:+.2e} at 5e-4 s, ratio {ratio:.2f}")


@pytest.mark.parametrize("ordering", ORDERINGS)
@pytest.mark.parametrize("case", CASES)
def test_sampled_py_is_the_fmus_scheme(native_runs, case, ordering):
    """sampled.py computes the native FMUs' J to rounding, at 1e-3 s: any difference of
    the two schemes changes J by a power of the step, orders above the 1e-11 asserted at
    either step, and sampled.py steps in Python (a run at 5e-4 s costs two at 1e-3 s)."""
    problem, x3_0 = CASES[case]
    step = STEPS[0]
    want = sampled_closed_loop(problem, x3_0, step=step, ordering=ordering).J
    assert native_runs[case, ordering, step] == pytest.approx(want, rel=1e-11)


@pytest.mark.parametrize("ordering", ORDERINGS)
def test_python_fmus_charge_the_same_cost(models, ordering):
    """The pythonfmu controller integrates the cost as the native one and sampled.py do
    (2 s of the asymmetric quartic at 1e-3 s: the pure-Python FMUs are slow)."""
    problem, x3_0 = CASES["asymmetric quartic"]
    problem = problem.with_(horizon=2.0)
    got = cosimulate(problem, x3_0, step=1e-3, models_dir=models, fmus="python",
                     ordering=ordering, output_interval=2.0)
    want = sampled_closed_loop(problem, x3_0, step=1e-3, ordering=ordering)
    assert got.J == pytest.approx(want.J, rel=1e-11)
    assert list(got.cost_terms) == pytest.approx(list(want.cost_terms), rel=1e-11)


def test_held_cost_integrals_are_the_integrals_along_the_held_control():
    """The step's cost equals the integral of cost_terms along eq. 10 with u held,
    computed independently (composite Simpson on the RK4 trajectory, exact for these
    quadratics), and is 0 for a zero step."""
    w, x3_0, x4_0 = (1.5, -0.5, 0.8), 0.25, 2.0
    x, u, step = (0.9, -0.3, 0.6, 1.7), (-0.8, 0.45), 0.05
    n = 8                                   # Simpson panels
    samples = [x]
    for _ in range(2 * n):
        samples.append(eq.actuator_step(1.4, *samples[-1], *u, step / (2 * n),
                                        step / (2 * n))[:4])
    terms = [eq.cost_terms(*w, x3_0, x4_0, s[2], s[3], *u) for s in samples]
    simpson = [step / (6 * n) * sum((1 if k in (0, 2 * n) else 4 if k % 2 else 2)
                                    * t[i] for k, t in enumerate(terms))
               for i in range(3)]
    got = eq.held_cost_integrals(*w, x3_0, x4_0, x[2], x[3], *u, step)
    assert list(got) == pytest.approx(simpson, rel=1e-13)
    # and it is not the left rectangle, which misses the terms' change over the step
    rectangle = [step * t for t in terms[0]]
    assert abs(got[0] - rectangle[0]) > 1e-3 * abs(got[0])
    assert list(eq.held_cost_integrals(*w, x3_0, x4_0, x[2], x[3], *u, 0.0)) == [0.0] * 3
