"""The pythonfmu FMUs' fast paths give what the plain paths give, bit for bit.

The FMUs (``fmu_src/python/``) cache the controller's law per state, probe the outputs
after a step through one ``_output_values()`` call and exchange a master's per-step
variables through one function (the blocks of ``GuardedSlave.guard_variables``).  Here the
FMU classes run in this process, unpacked from the session's build, and every fast path is
compared with the slow one it replaces: the getters one by one, single-reference get/set
calls, and the law evaluated afresh (``equations.held_control``) at the inputs the
controller was given.
Comparisons are of ``repr`` (so also the sign of a zero).  Co-simulation through fmpy is
tests/test_cosim.py and the bad calls tests/test_fmu_bad_calls.py, test_python_fmu_guard.py.
"""

from __future__ import annotations

import importlib.util
import sys
import zipfile
from pathlib import Path

import pytest

SCRIPTS = {"VsaActuator": "vsa_actuator.py",
           "EmbodimentController": "embodiment_controller.py",
           "PhysicalActuator": "physical_actuator.py"}
STATE = ("position", "velocity", "equilibrium", "stiffness")
RATES = ("equilibrium_rate", "stiffness_rate")


@pytest.fixture(scope="module")
def unpacked(models, tmp_path_factory) -> dict[str, Path]:
    """{model: resources folder} of the session's pythonfmu FMUs, unpacked."""
    root = tmp_path_factory.mktemp("unpacked")
    folders = {}
    for model in SCRIPTS:
        with zipfile.ZipFile(models / "python" / f"{model}.fmu") as zf:
            zf.extractall(root / model)
        folders[model] = root / model / "resources"
    return folders


def instantiate(unpacked, model: str):
    """A fresh instance of ``model``'s slave class, loaded from its FMU's resources."""
    folder = unpacked[model]
    saved = sys.modules.pop("vsa_fmu_common", None)
    sys.path.insert(0, str(folder))
    try:
        spec = importlib.util.spec_from_file_location(f"_fastpath_{model}",
                                                      folder / SCRIPTS[model])
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(folder))
        sys.modules.pop("vsa_fmu_common", None)
        if saved is not None:
            sys.modules["vsa_fmu_common"] = saved
    return getattr(module, model)(instance_name=model, resources=str(folder))


def vrs(slave, names) -> list[int]:
    by_name = {v.name: vr for vr, v in slave.vars.items()}
    return [by_name[n] for n in names]


def outputs_by_getters(slave) -> list[str]:
    return [repr(v.getter()) for v in slave.vars.values() if v.causality.name == "output"]


def start(*slaves, x3_0: float = -0.11) -> None:
    for s in slaves:
        s.setup_experiment(0.0)
        s.enter_initialization_mode()
        s.set_real(vrs(s, ["equilibrium_start"]), [x3_0])
        s.exit_initialization_mode()


def exchange(plant, ctrl, jacobi: bool, one_by_one: bool) -> tuple[list, list]:
    """One communication point's exchange, as our master does it: (x set, u read)."""
    def get(s, names):
        if one_by_one:
            return [s.get_real([vr])[0] for vr in vrs(s, names)]
        return s.get_real(vrs(s, names))

    def set_(s, names, values):
        if one_by_one:
            for vr, value in zip(vrs(s, names), values, strict=True):
                s.set_real([vr], [value])
        else:
            s.set_real(vrs(s, names), values)

    x = get(plant, STATE)
    if jacobi:
        u = get(ctrl, RATES)
        set_(ctrl, STATE, x)
    else:
        set_(ctrl, STATE, x)
        u = get(ctrl, RATES)
    set_(plant, RATES, u)
    return x, u


def fresh_law(ctrl, x, hold: float) -> tuple[float, float]:
    """u of ``equations.held_control`` at x with the controller's parameters."""
    v = ctrl._values
    c = [v[f"c{i}"] for i in range(8)]
    return ctrl._eq.held_control(v["mass"], c, v["W11"], v["W12"], v["W22"], v["lambda"],
                                 bool(v["fixed_stiffness"]),
                                 hold if v["hold_compensation"] else 0.0, *x)


@pytest.mark.parametrize("model", list(SCRIPTS))
def test_the_after_step_probe_reads_what_the_getters_read(unpacked, model):
    slave = instantiate(unpacked, model)
    assert [repr(v) for v in slave._output_values()] == outputs_by_getters(slave)
    start(slave)
    h = 1e-3
    for k in range(20):
        if model != "EmbodimentController":
            slave.set_real(vrs(slave, RATES), [0.3, -0.2])
        assert slave.do_step(k * h, h)
        assert [repr(v) for v in slave._output_values()] == outputs_by_getters(slave)
    if model == "EmbodimentController":  # a degenerate input: u = 0, the probe agrees
        slave.set_real(vrs(slave, ["stiffness"]), [-1.0])
        assert [repr(v) for v in slave._output_values()] == outputs_by_getters(slave)
        assert slave._output_values()[:2] == (0.0, 0.0)


@pytest.mark.parametrize("plant_model", ["VsaActuator", "PhysicalActuator"])
@pytest.mark.parametrize("jacobi", [False, True], ids=["gauss-seidel", "jacobi"])
def test_block_exchange_matches_single_references(unpacked, plant_model, jacobi):
    runs = []
    for one_by_one in (False, True):
        plant, ctrl = instantiate(unpacked, plant_model), instantiate(unpacked,
                                                                       "EmbodimentController")
        start(plant, ctrl)
        for k in range(200):
            exchange(plant, ctrl, jacobi, one_by_one)
            assert ctrl.do_step(k * 1e-3, 1e-3) and plant.do_step(k * 1e-3, 1e-3)
        runs.append((outputs_by_getters(plant), outputs_by_getters(ctrl)))
    assert runs[0] == runs[1]
    assert runs[0][1][3] != repr(0.0)  # the cost ran


@pytest.mark.parametrize("max_step", [1e-3, 3e-4], ids=["estimate-is-state", "sub-steps"])
@pytest.mark.parametrize("jacobi", [False, True], ids=["gauss-seidel", "jacobi"])
def test_cached_control_is_the_law_at_the_inputs(unpacked, max_step, jacobi):
    """Each u read equals the law evaluated afresh at the state it belongs to: the inputs
    (Gauss-Seidel) or the prediction (Jacobi); with sub-stepping plants they differ."""
    plant, ctrl = instantiate(unpacked, "VsaActuator"), instantiate(unpacked,
                                                                     "EmbodimentController")
    plant.max_step = max_step
    start(plant, ctrl)
    h, hold, misses = 1e-3, 0.0, 0
    for k in range(100):
        estimate = list(ctrl._estimate)
        x, u = exchange(plant, ctrl, jacobi, one_by_one=False)
        at = estimate if (jacobi and k > 0) else x
        assert [repr(v) for v in u] == [repr(v) for v in fresh_law(ctrl, at, hold)], k
        misses += estimate != x
        assert ctrl.do_step(k * h, h) and plant.do_step(k * h, h)
        hold = h
    assert (misses > 50) == (max_step < h)  # the reuse is tested, and the other path too


def test_a_zero_is_not_taken_for_its_negative(unpacked):
    """The by-value cache never reuses a state with a zero component: 0.0 == -0.0."""
    ctrl = instantiate(unpacked, "EmbodimentController")
    start(ctrl)
    x = [0.0, 0.5, -0.11, 3.0]
    for x2 in (0.5, 0.0, -0.0, 0.0):
        x[1] = x2
        ctrl.set_real(vrs(ctrl, STATE), x)
        u = ctrl.get_real(vrs(ctrl, RATES))
        assert [repr(v) for v in u] == [repr(v) for v in fresh_law(ctrl, x, 0.0)], x2


def test_a_parameter_set_drops_the_cached_law(unpacked):
    ctrl = instantiate(unpacked, "EmbodimentController")
    x = [-2.0, 0.1, -0.11, 3.0]
    ctrl.set_real(vrs(ctrl, STATE), x)
    before = ctrl.get_real(vrs(ctrl, RATES))
    ctrl.set_real(vrs(ctrl, ["lambda"]), [5.0])
    after = ctrl.get_real(vrs(ctrl, RATES))
    assert after != before
    assert [repr(v) for v in after] == [repr(v) for v in fresh_law(ctrl, x, 0.0)]
