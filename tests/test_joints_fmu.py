"""The EmbodiedJoints FMU: n joints under the n-joint law, FMI 3 with array variables (n the
structural parameter ``joints``) and FMI 2 with the arrays as scalars at n = 2, each run in
fmpy against the scipy reference (vsa_embody.simulate.joints)."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from vsa_embody.model.joints import JointsMotion, JointsProblem
from vsa_embody.simulate.joints import simulate_joints

pytestmark = pytest.mark.fmu

#: The coupled case: M, W and phi couple the joints (W also across joints).
M = [[1.2, 0.3], [0.3, 0.8]]
W = [[1.0, 0.2, 0.0, 0.1], [0.2, 4.0, 0.0, 0.0], [0.0, 0.0, 1.5, 0.0], [0.1, 0.0, 0.0, 3.0]]
ALPHA, BETA, GAMMA, KAPPA = [1.0, 0.8], [-2.0, -1.5], [3.0, 2.0], 0.5
X1, X3 = [-2.0, -1.8], [-0.3, -0.2]
T, H = 0.5, 0.01


def _reference(n=2, M=M, W=W, alpha=ALPHA, beta=BETA, gamma=GAMMA, x1=X1, x3=X3):
    problem = JointsProblem(JointsMotion.coupled_duffing(alpha, beta, gamma, KAPPA), M, x1,
                            [0.0] * n, W, horizon=T, cost="reported")
    return simulate_joints(problem, x3)


def _slave3(models, log):
    path = str(models / "native3" / "EmbodiedJoints.fmu")
    md = read_model_description(path)
    f = FMU3Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.modelName,
                  instanceName="joints")
    f.instantiate(logMessage=lambda _env, _status, _cat, message: log.append(message.decode()))
    return f, {v.name: v.valueReference for v in md.modelVariables}


def _run3(f, vr, n, M, W, alpha, beta, gamma, x1, x3):
    f.enterConfigurationMode()
    f.setUInt64([vr["joints"]], [n])
    f.exitConfigurationMode()
    f.setFloat64([vr[k] for k in ("mass_matrix", "metric", "alpha", "beta", "gamma",
                                  "coupling", "position_start", "equilibrium_start")],
                 [*sum(M, []), *sum(W, []), *alpha, *beta, *gamma, KAPPA, *x1, *x3])
    f.enterInitializationMode(startTime=0.0)
    f.exitInitializationMode()
    for i in range(round(T / H)):
        f.doStep(i * H, H)
    return f.getFloat64([vr["cost"], vr["position"], vr["stiffness"]], 1 + 2 * n)


def test_fmi3_array_fmu_validates_and_agrees_with_the_reference(models):
    assert validate_fmu(str(models / "native3" / "EmbodiedJoints.fmu")) == []
    log: list[str] = []
    f, vr = _slave3(models, log)
    got = _run3(f, vr, 2, M, W, ALPHA, BETA, GAMMA, X1, X3)
    ref = _reference()
    assert got[0] == pytest.approx(ref.J, rel=1e-9)
    assert got[1:3] == pytest.approx(list(ref.x1[:, -1]), rel=1e-9)
    assert got[3:] == pytest.approx(list(ref.x4[:, -1]), rel=1e-9)
    assert log == []


def test_fmi3_structural_parameter_sizes_the_arrays(models):
    """Three joints of a chain, set through ``joints``; a wrong nValues and a joints set
    after initialisation are refused with their reasons."""
    M3 = [[1.0, 0.2, 0.0], [0.2, 1.1, 0.1], [0.0, 0.1, 0.9]]
    W3 = [[2.0 if a == b else 0.0 for b in range(6)] for a in range(6)]
    W3[0][3] = W3[3][0] = 0.3
    args = dict(M=M3, W=W3, alpha=[1.0, 0.8, 1.2], beta=[-2.0, -1.5, -1.8],
                gamma=[3.0, 2.0, 2.5], x1=[-2.0, -1.8, -1.9], x3=[-0.3, -0.2, -0.4])
    log: list[str] = []
    f, vr = _slave3(models, log)
    got = _run3(f, vr, 3, **args)
    ref = _reference(3, **args)
    assert got[0] == pytest.approx(ref.J, rel=1e-9)
    assert got[1:4] == pytest.approx(list(ref.x1[:, -1]), rel=1e-9)
    with pytest.raises(FMICallException):
        f.getFloat64([vr["position"]], 2)
    with pytest.raises(FMICallException):
        f.setUInt64([vr["joints"]], [2])
    assert any("nValues = 2" in m and "hold 3" in m for m in log)
    assert any("joints can be set only in Instantiated or Configuration Mode" in m
               for m in log)


def test_fmi2_two_joint_fmu_agrees_with_the_reference(models):
    path = str(models / "native" / "EmbodiedJoints.fmu")
    assert validate_fmu(path) == []
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    assert "joints" not in vr and "position[2]" in vr and "metric[2,2,2,2]" in vr
    f = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.modelName,
                  instanceName="joints2")
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    values = {"coupling": KAPPA}
    for i in range(2):
        values.update({f"alpha[{i + 1}]": ALPHA[i], f"beta[{i + 1}]": BETA[i],
                       f"gamma[{i + 1}]": GAMMA[i], f"position_start[{i + 1}]": X1[i],
                       f"equilibrium_start[{i + 1}]": X3[i]})
        values.update({f"mass_matrix[{i + 1},{j + 1}]": M[i][j] for j in range(2)})
    values.update({f"metric[{a // 2 + 1},{a % 2 + 1},{b // 2 + 1},{b % 2 + 1}]": W[a][b]
                   for a in range(4) for b in range(4)})
    f.setReal([vr[k] for k in values], list(values.values()))
    f.enterInitializationMode()
    f.exitInitializationMode()
    for i in range(round(T / H)):
        f.doStep(i * H, H)
    got = f.getReal([vr[k] for k in ("cost", "position[1]", "position[2]")])
    ref = _reference()
    assert got[0] == pytest.approx(ref.J, rel=1e-9)
    assert got[1:] == pytest.approx(list(ref.x1[:, -1]), rel=1e-9)


def test_the_golden_file_is_the_reference_and_the_fmu_follows_it(models):
    """The packed reference of the DefaultExperiment (two uncoupled joints): its generator
    gives the stored rows, and the FMI 2 FMU's run follows them (first 0.5 s)."""
    from fmpy import simulate_fmu

    from vsa_embody.fmubuild.golden import golden_result, read_golden, tolerance
    names, stored = read_golden("EmbodiedJoints")
    fresh_names, fresh = golden_result("EmbodiedJoints", until=0.5)
    assert names == fresh_names and names[1:3] == ["position[1]", "position[2]"]
    np.testing.assert_allclose(fresh, stored[:len(fresh)], rtol=1e-9, atol=1e-12)
    res = simulate_fmu(str(models / "native" / "EmbodiedJoints.fmu"), stop_time=0.5,
                       output_interval=0.1, output=names[1:])
    got = np.array([list(r) for r in res])[:, 1:]
    err = np.abs(got - fresh[:, 1:]) / (1 + np.abs(fresh[:, 1:]))
    assert got.shape == fresh[:, 1:].shape and err.max() <= tolerance("EmbodiedJoints")


def test_fmi3_a_refused_set_leaves_every_array_as_it_was(models):
    """A set whose last variable is refused (an output) changes nothing, the array set
    before it in the same call included, as for the scalar FMUs."""
    log: list[str] = []
    f, vr = _slave3(models, log)
    f.enterInitializationMode(startTime=0.0)
    before = f.getFloat64([vr["alpha"], vr["coupling"]], 3)
    with pytest.raises(FMICallException):
        f.setFloat64([vr["alpha"], vr["coupling"], vr["position"]], [9.0, 9.0, 9.0, 0.0, 0.0])
    assert f.getFloat64([vr["alpha"], vr["coupling"]], 3) == before
    assert 9.0 not in before
    f.setFloat64([vr["alpha"]], [9.0, 8.0])
    assert f.getFloat64([vr["alpha"]], 2) == [9.0, 8.0]
