"""The Model Exchange references (vsa_embody/fmubuild/me_reference.py): each ``me`` folder of
the cross-check tree replayed by fmpy's Model Exchange with CVode at its ``_ref.opt``
tolerance, and the reference packed for Model Exchange inside each FMU."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv, read_ref_opt_file

from vsa_embody.contract import contract, model_names
from vsa_embody.fmubuild.golden import read_golden, to_csv, tolerance
from vsa_embody.fmubuild.me_reference import (
    agreement,
    has_model_exchange,
    interpolating_me_instance,
    me_input_name,
    me_input_table,
    me_reference_name,
    me_result,
    packs_own_reference,
)
from vsa_embody.fmubuild.reference import folder_files, read_packed

pytestmark = pytest.mark.fmu

ME_MODELS = [m for m in model_names("native", fmi=2) if has_model_exchange(m)]
FOLDERS = {2: "native", 3: "native3"}
#: The replayed head of each 100 s experiment (seconds), and the FMI version each model's
#: reference is replayed with (both versions' me folders hold the same reference; keeps
#: the test cheap).
REPLAY = 2.0
VERSION = {"VsaActuator": 3, "PhysicalActuator": 2, "EmbodiedActuator": 3,
           "EmbodimentController": 2}


def test_every_actuator_and_the_controller_have_model_exchange():
    assert sorted(ME_MODELS) == sorted(VERSION)


@pytest.mark.parametrize("model", ME_MODELS)
def test_me_folder_replays_through_cvode(models: Path, tmp_path: Path, model: str) -> None:
    """The me folder's files as write_dist writes them: fmpy's ModelExchange with CVode at
    RelTol, the inputs from _in.csv, agrees with _ref.csv within the ReadMe's relative
    agreement |a - b| / (1 + |b|)."""
    for name, text in folder_files(contract(model), "me").items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    opt = read_ref_opt_file(str(tmp_path / f"{model}_ref.opt"))
    assert opt["StepSize"] == 0.0  # a variable-step solver
    ref = read_csv(str(tmp_path / f"{model}_ref.csv"))
    names = list(ref.dtype.names[1:])
    fmu = str(models / FOLDERS[VERSION[model]] / f"{model}.fmu")
    signals = read_csv(str(tmp_path / f"{model}_in.csv"))
    instance = interpolating_me_instance(fmu, signals)
    res = simulate_fmu(fmu, fmi_type="ModelExchange", solver="CVode",
                       relative_tolerance=opt["RelTol"], start_time=opt["StartTime"],
                       stop_time=REPLAY, output_interval=opt["OutputIntervalLength"],
                       input=signals, output=names, fmu_instance=instance)
    instance.freeInstance()
    head = ref[ref["time"] <= REPLAY + 1e-9]
    assert len(res) == len(head) > 10
    np.testing.assert_allclose(res["time"], head["time"], rtol=0, atol=1e-9)
    err = max(np.max(np.abs(res[n] - head[n]) / (1 + np.abs(head[n]))) for n in names)
    assert err <= agreement(model)


def test_controller_me_inputs_are_the_closed_loop():
    """The controller's Model Exchange inputs move (the plant state along the loop of its
    law), so its reference integrates a cost; it is the cost of the interpolated state."""
    c = contract("EmbodimentController")
    names, x = me_input_table(c)
    assert names[1:] == list(c.names("input")) and len(x) == 1001
    assert x[0, 1:].tolist() == [float(v.start) for v in c.variables if v.causality == "input"]
    assert np.ptp(x[:, 1]) > 3  # the position swings
    out, rows = me_result("EmbodimentController")
    J = rows[-1, out.index("cost")]
    _, loop = read_golden("EmbodiedActuator")  # the closed loop of the same case
    assert 0.9 < J / loop[-1, 1 + list(contract("EmbodiedActuator").names("output"))
                           .index("cost")] < 1.0


@pytest.mark.parametrize("model", ME_MODELS)
def test_packed_reference_serves_model_exchange(models: Path, model: str) -> None:
    """Each native FMU with Model Exchange carries a reference of that interface: its own
    file where the co-simulation reference is not the exact solution, else the packed
    _ref.csv, which then agrees with the exact solution within the co-simulation
    tolerance."""
    names, exact = me_result(model)
    for folder in FOLDERS.values():
        packed = read_packed(models / folder / f"{model}.fmu")
        if packs_own_reference(model):
            assert packed[me_reference_name(model)] == to_csv(names, exact)
            assert packed[me_input_name(model)] == to_csv(*me_input_table(contract(model)))
            assert me_reference_name(model) in packed["fmi-ls-manifest.xml"]
        else:
            assert me_reference_name(model) not in packed
    _, golden = read_golden(model)
    err = np.max(np.abs(exact - golden) / (1 + np.abs(golden)))
    # the controller's co-simulation run advances its own prediction: far from it
    assert (err <= tolerance(model)) == (not packs_own_reference(model))
