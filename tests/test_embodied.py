"""The EmbodiedActuator FMU: J independent of the communication step and equal to the
scipy reference, its parameter checks, and the disturbed runs against the reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

from vsa_embody.contract import fmu_starts
from vsa_embody.cosim.disturbance import fmu_disturbed
from vsa_embody.errors import ProblemError
from vsa_embody.model import equations as eq
from vsa_embody.model.problem import Motion, Problem
from vsa_embody.simulate import reference
from vsa_embody.simulate.disturbance import Disturbance, simulate_disturbed

STARTS = fmu_starts()
HORIZON = 5.0


@pytest.fixture(scope="module")
def fmu(models):
    """The session's native EmbodiedActuator FMU (FMI 2.0)."""
    return models / "native" / "EmbodiedActuator.fmu"


def problem(horizon: float = HORIZON, stabilisation: float = 0.0) -> Problem:
    """The FMU's default case: the paper's Duffing motion and its DefaultExperiment cost."""
    return Problem(Motion.duffing(), cost=(STARTS["w_eq"], STARTS["w_k"], STARTS["w_u"]),
                   horizon=horizon, stabilisation=stabilisation)


@pytest.fixture(scope="module")
def reference_J() -> float:
    return reference.simulate(problem(), STARTS["x3_0"], rtol=1e-12, atol=1e-14).J


@pytest.mark.parametrize("step", [1e-4, 1e-3, 1e-2, 0.1])
def test_J_matches_the_reference_at_any_step(fmu, reference_J, step):
    res = simulate_fmu(str(fmu), stop_time=HORIZON, output_interval=step,
                       output=["cost", "residual"])
    assert res["time"][-1] == pytest.approx(HORIZON)
    assert abs(res["cost"][-1] - reference_J) <= 1e-8
    assert np.max(np.abs(res["residual"])) < 1e-9


def test_initial_stiffness_is_the_manifold_one(fmu, capfd):
    res = simulate_fmu(str(fmu), stop_time=0.1, output=["stiffness"])
    assert res["stiffness"][0] == pytest.approx(STARTS["x4_0"], rel=1e-15)
    ok = simulate_fmu(str(fmu), stop_time=0.1, output=["stiffness"],
                      start_values={"stiffness_start": STARTS["x4_0"]})
    assert ok["stiffness"][-1] == res["stiffness"][-1]
    with pytest.raises(FMICallException, match="ExitInitializationMode"):
        simulate_fmu(str(fmu), stop_time=0.1, start_values={"stiffness_start": 3.0})
    assert "stiffness_start = 3 is off the manifold value" in capfd.readouterr().out


def test_bad_inputs_are_errors(fmu):
    for name, value in (("disturbance_force", math.nan), ("stabilisation", -1.0),
                        ("mass", 0.0), ("W11", -1.0)):
        with pytest.raises(FMICallException):
            simulate_fmu(str(fmu), stop_time=0.1, start_values={name: value})


def test_control_power_is_the_metric_norm(fmu):
    res = simulate_fmu(str(fmu), stop_time=1.0, output_interval=0.1,
                       output=["equilibrium_rate", "stiffness_rate", "control_power"])
    norm = eq.control_norm2(STARTS["W11"], STARTS["W12"], STARTS["W22"],
                            res["equilibrium_rate"], res["stiffness_rate"])
    np.testing.assert_allclose(res["control_power"], norm, rtol=1e-14)
    assert np.max(res["control_power"]) > 0


@pytest.mark.parametrize("lam", [0.0, 1.0])
def test_disturbed_fmu_agrees_with_the_reference(fmu, lam):
    p = problem(horizon=12.0, stabilisation=lam)
    d = Disturbance("pulse", 1.0, 4.0, 0.5)
    ref = simulate_disturbed(p, STARTS["x3_0"], d, n_out=121)
    run = fmu_disturbed(p, STARTS["x3_0"], d, fmu, step=0.01, n_out=121)
    np.testing.assert_allclose(run.t, ref.t, atol=1e-9)
    assert np.max(np.abs(run.x - ref.x)) < 1e-6
    assert abs(run.J - ref.J) < 1e-6
    # the force changes the energy level of the desired dynamics, not the manifold
    assert abs(ref.energy[-1] - ref.energy[0]) > 0.1
    assert np.max(np.abs(ref.h)) < 1e-8


def test_disturbance_parsing():
    d = Disturbance.parse("pulse:2:1:0.5")
    assert (d.kind, d.amplitude, d.start, d.duration, d.end) == ("pulse", 2.0, 1.0, 0.5, 1.5)
    np.testing.assert_array_equal(d.force([0.9, 1.0, 1.49, 1.5]), [0, 2, 2, 0])
    assert Disturbance.parse("step:-1:3").end == math.inf
    for bad in ("pulse:1:2", "kick:1:2:3", "pulse:a:1:1", "step:1:-1", "pulse:nan:1:1"):
        with pytest.raises(ProblemError):
            Disturbance.parse(bad)


def test_cli_simulate_disturbance(fmu, tmp_path, monkeypatch, capsys):
    from vsa_embody.app.cli import main
    models = tmp_path / "models"
    (models / "native").mkdir(parents=True)
    (models / "native" / fmu.name).write_bytes(fmu.read_bytes())
    monkeypatch.setenv("VSA_EMBODY_MODELS", str(models))
    csv = tmp_path / "d.csv"
    assert main(["simulate", "--horizon", "8", "--n-out", "81", "--x3-0", "-0.1",
                 "--disturbance", "pulse:1:2:0.5", "--csv", str(csv)]) == 0
    out = capsys.readouterr().out
    assert "E 6 -> " in out and "FMU: J off by" in out
    header = csv.read_text().splitlines()[0]
    assert "energy" in header and "fmu_h" in header
    assert main(["simulate", "--disturbance", "pulse:1:2", "--csv", str(csv)]) == 2
    assert "a pulse needs a duration > 0, got 0.0" in capsys.readouterr().err
    assert main(["simulate", "--disturbance", "kick:1:2:3", "--csv", str(csv)]) == 2
    assert "expected KIND:AMPLITUDE:START[:DURATION]" in capsys.readouterr().err


def test_the_embodied_fmu_is_found_like_the_others(models, tmp_path):
    """fmu_path knows the native-only model, refuses a pythonfmu twin of it, and names the
    build command when it is missing."""
    from vsa_embody.fmus import EMBODIED, fmu_path
    assert fmu_path(EMBODIED, "native", models) == models / "native" / "EmbodiedActuator.fmu"
    with pytest.raises(ProblemError, match="built natively only"):
        fmu_path(EMBODIED, "python", models)
    with pytest.raises(ProblemError, match="vsa-embody build-fmus"):
        fmu_path(EMBODIED, "native", tmp_path)
