"""Properties of the CLI's argument and scenario parsing under random input (hypothesis),
with bounded budgets so the suite stays fast; random FMI call sequences are
tests/test_fmu_bad_calls.py.

Invariants: no traceback, exit status in {0, 1, 2}, no file created or changed other
than the named outputs, no non-finite number in a written result.
"""

from __future__ import annotations

import os

import pytest
from cli_run import run_cli
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vsa_embody.app.scenario import (
    DEFAULTS,
    check_settings,
    merge_settings,
    problem_from_settings,
)
from vsa_embody.errors import InfeasibleError, ProblemError
from vsa_embody.simulate import reference

#: Examples per property (VSA_FUZZ_EXAMPLES raises it for a longer local run).
EXAMPLES = int(os.environ.get("VSA_FUZZ_EXAMPLES", "60"))
BUDGET = settings(max_examples=EXAMPLES, deadline=None, database=None,
                  suppress_health_check=list(HealthCheck))

NUMBER_TEXT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["-1e-1", "1e308", "-1e308", "5e-324", "1e999", "nan", "-inf", "0",
                     "-0", "1e-300", "", "x", "--", "1,5", "0x10", " 2"]),
    st.integers(-10**6, 10**6).map(str))
FLAGS = ["--omega", "--alpha", "--beta", "--gamma", "--mass", "--x1-0", "--x2-0",
         "--stabilisation", "--rtol", "--atol", "--x3-0", "--x4-0", "--n-out", "--step",
         "--max-step", "--metric", "--weights", "--coefficients", "--horizon"]
WORDS = st.sampled_from(["--motion", "--cost", "--engine", "--design", "--fmus"])
WORD_VALUES = st.sampled_from(["harmonic", "duffing", "polynomial", "eq13", "reported",
                               "reference", "fmu", "batch", "compiled", "native", "bogus", "",
                               "antagonistic-quadratic"])


@st.composite
def argv(draw):
    args: list[str] = []
    for _ in range(draw(st.integers(0, 5))):
        if draw(st.booleans()):
            args += [draw(st.sampled_from(FLAGS)),
                     *draw(st.lists(NUMBER_TEXT, min_size=1, max_size=3))]
        else:
            args += [draw(WORDS), draw(WORD_VALUES)]
    return args


def _bounded_simulate(real):
    def simulate(*a, **k):  # the fuzz checks parsing, not long runs
        k.update(max_seconds=1.0, max_rhs=200_000)
        return real(*a, **k)
    return simulate


@BUDGET
@given(args=argv())
def test_cli_simulate_arguments(args, tmp_path_factory, monkeypatch_session):
    folder = tmp_path_factory.mktemp("fz")
    csv = folder / "out.csv"
    full = ["simulate", "--horizon", "1", "--n-out", "3", *args, "--csv", str(csv)]
    p = run_cli(*full)
    rc = p.returncode
    assert rc in (0, 1, 2), (full, rc, p.stderr)
    assert "Traceback" not in p.stderr
    assert {p.name for p in folder.iterdir()} <= {"out.csv"}, (full, list(folder.iterdir()))
    if rc == 0:
        text = csv.read_text()
        assert "nan" not in text and "inf" not in text, full


@pytest.fixture(scope="module")
def monkeypatch_session():
    mp = pytest.MonkeyPatch()
    for name in ("simulate", "desired_mean"):
        mp.setattr(reference, name, _bounded_simulate(getattr(reference, name)))
    yield mp
    mp.undo()


VALUES = st.one_of(st.none(), st.booleans(), st.integers(-10**20, 10**20),
                   st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                   st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
                   st.dictionaries(st.text(max_size=4), st.integers(), max_size=2))


@BUDGET
@given(data=st.dictionaries(st.one_of(st.sampled_from(sorted(DEFAULTS)), st.text(max_size=6)),
                            VALUES, max_size=6))
def test_scenario_settings_fail_only_with_our_errors(data):
    data = {k: v for k, v in data.items() if v is not None}
    try:
        settings_ = merge_settings(check_settings(data, where="fuzz"))
        problem_from_settings(settings_)
    except (ProblemError, InfeasibleError) as exc:
        assert str(exc) and "\n" not in str(exc)
