"""The Problem 1 controller inside the FMUs: the periodic null-space input v(t).

EmbodiedActuator with ``v_period`` and the Fourier coefficients reproduces the reference
simulator's J of the same loop u = u0(x) + n(x) v(t) at any communication step (its law
is evaluated at every RK4 stage), in FMI 2 (scalars v_a0 ...) and FMI 3 (one array
``v_coefficients``); the two-FMU loop with EmbodimentController gives it within its
step's error, second order, for the native and the pythonfmu controller.  The parameter
set ``vsa-embody bound --ssv/--params-json`` writes carries the FMUs' own names.  The
paper case itself (J = 131.826 at every step from 1e-4 to 0.1 s) is
``examples/periodic_fmu.py``'s.
"""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.ssp.ssd import read_ssv

from vsa_embody import Motion, Problem
from vsa_embody.app.bound import fmu_parameter_set, v_coefficient_names, write_parameter_files
from vsa_embody.cosim.master import cosimulate
from vsa_embody.errors import ProblemError
from vsa_embody.problem1.periodic import PeriodicInput
from vsa_embody.simulate.reference import simulate

pytestmark = [pytest.mark.fmu, pytest.mark.native]

HORIZON = 4.0
PERIOD = 3.5225
X3_0 = -0.05


@pytest.fixture(scope="module")
def case():
    """A smooth 20-harmonic v on the paper's Duffing case, its parameter set and the
    reference J of the loop."""
    p = Problem(Motion.duffing(), horizon=HORIZON)
    rng = np.random.default_rng(3)
    k = np.arange(1, 21)
    periodic = PeriodicInput(period=PERIOD, a0=0.03, a=0.1 * rng.normal(size=20) / k ** 2,
                             b=0.1 * rng.normal(size=20) / k ** 2, fit_rms=0.0, v_rms=0.0)
    x4_0 = p.stiffness_on_manifold(X3_0)
    study = SimpleNamespace(optimum=SimpleNamespace(problem=p, x3_0=X3_0, x4_0=x4_0),
                            cost="reported")
    values = fmu_parameter_set(study, periodic)
    ref = simulate(p, X3_0, x4_0, null_input=periodic)
    return p, periodic, values, ref.J


def _embodied_J(models, kind: str, step: float, start: dict) -> float:
    r = simulate_fmu(str(models / kind / "EmbodiedActuator.fmu"), stop_time=HORIZON,
                     step_size=step, output_interval=step, start_values=start,
                     output=["cost"])
    return float(r["cost"][-1])


def test_embodied_actuator_reproduces_the_reference_J(models, case) -> None:
    p, periodic, values, J_ref = case
    assert J_ref > 0
    for step in (1e-3, 1e-2, 0.1):
        assert abs(_embodied_J(models, "native", step, values) / J_ref - 1) <= 1e-6, step
    # FMI 3: the coefficients as one array, in the order a0, a1 ... aK, b1 ... bK
    names = v_coefficient_names()
    start3 = {k: v for k, v in values.items() if k not in names}
    start3["v_coefficients"] = np.array([values[n] for n in names])
    assert abs(_embodied_J(models, "native3", 0.1, start3) / J_ref - 1) <= 1e-6
    # v matters: without it J differs
    plain = {k: (0.0 if k in names else v) for k, v in values.items()}
    assert abs(_embodied_J(models, "native", 0.1, plain) / J_ref - 1) > 1e-3


def test_coefficients_without_a_period_are_refused(models, case, capfd) -> None:
    values = {**case[2], "v_period": 0.0}
    with pytest.raises(Exception, match="ExitInitializationMode"):
        _embodied_J(models, "native", 0.1, values)
    assert "v_a0 = 0.03 needs v_period > 0" in capfd.readouterr().out


def test_two_fmu_loop_gives_J_within_its_step_error(models, case) -> None:
    p, periodic, values, J_ref = case
    x4_0 = values["stiffness_start"]
    v_only = {k: v for k, v in values.items() if k.startswith("v_")}
    err = {}
    for kind in ("native", "python"):
        for step in (1e-2, 5e-3):
            r = cosimulate(p, X3_0, x4_0, step=step, fmus=kind, models_dir=models,
                           controller_parameters=v_only)
            err[kind, step] = r.J / J_ref - 1
    assert abs(err["native", 1e-2]) <= 1e-3
    assert 3.5 < err["native", 1e-2] / err["native", 5e-3] < 4.5  # second order
    for step in (1e-2, 5e-3):
        assert abs(err["python", step] - err["native", step]) <= 1e-9


def test_parameter_set_files(tmp_path, case) -> None:
    p, periodic, values, _ = case
    assert list(values)[-41:] == list(v_coefficient_names())
    assert values["v_period"] == PERIOD and values["v_a0"] == 0.03
    assert values["v_b20"] == periodic.b[-1] and values["equilibrium_start"] == X3_0
    with pytest.raises(ProblemError, match="21 harmonics; the FMUs take 20"):
        fmu_parameter_set(SimpleNamespace(optimum=SimpleNamespace(
            problem=p, x3_0=X3_0, x4_0=values["stiffness_start"])), PeriodicInput(
            period=1.0, a0=0.0, a=np.zeros(21), b=np.zeros(21), fit_rms=0, v_rms=0))
    ssv, js = tmp_path / "p.ssv", tmp_path / "p.json"
    write_parameter_files(values, "reported", str(ssv), str(js))
    assert json.loads(js.read_text()) == values
    assert {q.name: float(q.value) for q in read_ssv(str(ssv)).parameters} == values
