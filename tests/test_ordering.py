"""The controller is right under any master ordering: Gauss-Seidel and Jacobi.

Under Jacobi ordering (ecos, fmpy's simulate_ssp, libcosim) the controller's inputs are one
step old when its output is read; the controller then predicts the plant state one step with
the control it held (docs/math.md, "Any master ordering").  The bounds: the
paper run (x3° = -0.14110, 100 s) within 1e-5 of the reference J at a 1e-3 s step and within
2e-3 at 1e-2 s, both orderings, both stiffness modes.
"""

from __future__ import annotations

import pytest

from vsa_embody import InfeasibleError, Motion, Problem
from vsa_embody.cosim.master import CosimRunner
from vsa_embody.simulate import simulate
from vsa_embody.simulate.sampled import sampled_closed_loop

PAPER = Problem(Motion.duffing(1.0, -2.0, 3.0))
X3_PAPER = -0.14110
BOUND = {1e-3: 1e-5, 1e-2: 2e-3}
ORDERINGS = ("gauss-seidel", "jacobi")


@pytest.fixture(scope="module")
def references():
    """Reference J of the paper run, variable and fixed stiffness."""
    return {fixed: simulate(PAPER.with_(fixed_stiffness=fixed), X3_PAPER).J
            for fixed in (False, True)}


def _relative_error(models, fmus, fixed, step, ordering, references):
    problem = PAPER.with_(fixed_stiffness=fixed)
    with CosimRunner(problem, step=step, models_dir=models, fmus=fmus,
                     ordering=ordering) as runner:
        J = runner.cost(X3_PAPER)
    return (J - references[fixed]) / references[fixed]


@pytest.mark.parametrize("ordering", ORDERINGS)
@pytest.mark.parametrize("fixed", [False, True])
@pytest.mark.parametrize("step", [1e-3, 1e-2])
def test_native_within_the_bounds(models, references, step, fixed, ordering):
    """Native FMUs: the paper run within the bound of its step under either ordering."""
    err = _relative_error(models, "native", fixed, step, ordering, references)
    assert abs(err) < BOUND[step], f"relative error {err:+.2e}"


@pytest.mark.parametrize("fixed", [False, True])
def test_python_within_the_bound_at_the_coarse_step(models, references, fixed):
    """pythonfmu FMUs at 1e-2 s under Gauss-Seidel (the slow kind; the fine step is checked
    once below)."""
    err = _relative_error(models, "python", fixed, 1e-2, "gauss-seidel", references)
    assert abs(err) < BOUND[1e-2], f"relative error {err:+.2e}"


# The pythonfmu pair under Jacobi (more than 5 % off without the prediction) is not run over
# the whole 100 s here, at either step: it is exactly sampled.py's Jacobi scheme (next test,
# 1e-3 and 1e-2 s, both stiffness modes), whose 100 s error the native FMUs, exact to the
# same scheme, bound above (test_native_within_the_bounds).


@pytest.mark.parametrize("fmus", ["native", "python"])
@pytest.mark.parametrize("fixed", [False, True])
@pytest.mark.parametrize("step", [1e-3, 1e-2])
def test_fmus_compute_sampled_py_scheme_under_jacobi(models, fmus, fixed, step):
    """The FMUs under our Jacobi master are exactly sampled.py's Jacobi scheme (10 s)."""
    problem = PAPER.with_(fixed_stiffness=fixed, horizon=10.0)
    with CosimRunner(problem, step=step, models_dir=models, fmus=fmus,
                     ordering="jacobi") as runner:
        res = runner.run(X3_PAPER, output_interval=10.0)
    want = sampled_closed_loop(problem, X3_PAPER, step=step, ordering="jacobi")
    assert res.J == pytest.approx(want.J, rel=1e-11)
    last = res.result[-1]
    assert [last[n] for n in ("position", "velocity", "equilibrium", "stiffness")] == \
        pytest.approx(list(want.x), rel=1e-10, abs=1e-12)


@pytest.mark.slow
def test_without_the_prediction_jacobi_is_off_and_diverges(references):
    """What the prediction repairs (sampled.py, predict=False): more than 5 % off
    at 1e-3 s, and divergence (stiffness through zero) at 1e-2 s."""
    ref = references[False]
    naive = sampled_closed_loop(PAPER, X3_PAPER, step=1e-3, ordering="jacobi", predict=False)
    assert (naive.J - ref) / ref > 0.05
    with pytest.raises(InfeasibleError, match="stiffness x4 reached zero"):
        sampled_closed_loop(PAPER, X3_PAPER, step=1e-2, ordering="jacobi", predict=False)
    good = sampled_closed_loop(PAPER, X3_PAPER, step=1e-2, ordering="jacobi")
    assert abs(good.J - ref) / ref < BOUND[1e-2]


def test_unknown_ordering_is_refused(models):
    from vsa_embody import ProblemError
    with pytest.raises(ProblemError, match="unknown ordering 'parallel'"):
        CosimRunner(PAPER, models_dir=models, ordering="parallel")
    with pytest.raises(ProblemError, match="unknown ordering"):
        sampled_closed_loop(PAPER, X3_PAPER, ordering="parallel")
