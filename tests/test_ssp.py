"""SSP 1.0 packages of the closed loop, run by third-party engines: fmpy and ecos.

fmpy's ``simulate_ssp`` and ecos (``ecospy``) are Jacobi masters: they step every FMU and
exchange values afterwards; fmpy also sets every connector to 0 before the first step.  The
paper run (x3° = -0.14110, 100 s) must give the reference J within 1e-5 at 1e-3 s and 2e-3
at 1e-2 s (fmpy's 1e-3 s run: its first 20 s, see :data:`FMPY_HORIZON`).
ecos's ``step_until(T)`` stops one step short, so the steps are counted.
"""

from __future__ import annotations

import zipfile

import pytest

from vsa_embody.cosim.master import CosimRunner
from vsa_embody.fmubuild.ssp import (
    PAPER_X3_0,
    PARAMETER_SET,
    build_ssps,
    paper_problem,
    ssp_names,
)
from vsa_embody.simulate import simulate

BOUND = {1e-3: 1e-5, 1e-2: 2e-3}
T = 100.0


@pytest.fixture(scope="module")
def ssps(models):
    """{plant: path} of the two SSPs built from the session's native FMUs."""
    built = dict(zip(ssp_names(), build_ssps(models, "native"), strict=True))
    assert set(built) == {"VsaActuator", "PhysicalActuator"}
    return built


@pytest.fixture(scope="module")
def reference():
    return simulate(paper_problem(), PAPER_X3_0).J


def test_ssp_content_validates_against_fmpys_schema(ssps):
    from fmpy.ssp.ssd import read_ssd, read_ssv

    for path in ssps.values():
        with zipfile.ZipFile(path) as z:
            names = set(z.namelist())
        assert {"SystemStructure.ssd", PARAMETER_SET,
                "resources/EmbodimentController.fmu"} <= names
        ssd = read_ssd(str(path))                 # validates against the SSP 1.0 schema
        assert ssd.version == "1.0"
        ssv = read_ssv(str(path), resource=PARAMETER_SET)   # validates too
        values = {p.name: float(p.value) for p in ssv.parameters if p.type == "Real"}
        assert values["plant.equilibrium_start"] == values["controller.equilibrium_start"] \
            == PAPER_X3_0


#: fmpy's master steps in Python: the 1e-3 s run covers the paper run's first 20 s (2 s
#: instead of 20 s of the suite), where the relative error of J at that step has settled to
#: the paper run's (6.3e-6 at 20 s, 6.8e-6 at 100 s; 1.1e-5 at 10 s, while J is still small).
FMPY_HORIZON = {1e-2: T, 1e-3: 20.0}


@pytest.mark.parametrize("step", [1e-2, 1e-3])
def test_fmpy_simulate_ssp_reproduces_the_reference(ssps, reference, step):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv

    stop = FMPY_HORIZON[step]
    if stop != T:
        reference = simulate(paper_problem().with_(horizon=stop), PAPER_X3_0).J
    path = str(ssps["VsaActuator"])
    ssv = read_ssv(path, resource=PARAMETER_SET)
    result = simulate_ssp(path, stop_time=stop, step_size=step, parameter_set=ssv)
    assert result["time"][-1] + step == pytest.approx(stop)   # the last row is after that step
    J = result["controller.cost"][-1]
    assert abs(J - reference) / reference < BOUND[step], f"J = {J}"


@pytest.fixture(autouse=True)
def _ecos_scratch(tmp_path, monkeypatch):
    """ecos unpacks each SSP into a folder under $TMPDIR that it leaves behind; point it at
    the test's own temporary folder, so the runs do not litter /tmp."""
    monkeypatch.setenv("TMPDIR", str(tmp_path))


def _ecos():
    try:
        import ecospy
    except OSError as exc:   # the library is there but libtbb12 is not
        pytest.skip(f"ecospy cannot load its engine ({exc}); install libtbb12 with "
                    f"build_scripts/install_system_deps.sh")
    except ImportError:
        pytest.skip("ecospy is not installed (pip install -e '.[test]')")
    return ecospy


def _run_ecos(sim, step: float) -> float:
    n = round(T / step)
    sim.step(n)                               # not step_until(T): it stops one step short
    assert sim.get_time() == pytest.approx(T)
    return sim.get_real("controller::cost")


@pytest.mark.parametrize("step", [1e-3, 1e-2])
def test_ecos_runs_the_ssp(ssps, reference, step):
    ecospy = _ecos()
    with ecospy.EcosSimulation(ssp_path=str(ssps["VsaActuator"]), step_size=step) as sim:
        sim.init(parameter_set="paper")
        assert sim.get_real("plant::equilibrium_start") == PAPER_X3_0
        J = _run_ecos(sim, step)
    assert abs(J - reference) / reference < BOUND[step], f"J = {J}"


@pytest.mark.parametrize("step", [1e-3, 1e-2])
def test_ecos_python_api_runs_the_closed_loop(models, reference, step):
    """The closed loop built with ecos's own structure API (no SSP)."""
    ecospy = _ecos()
    from vsa_embody.fmubuild.ssp import RATES, STATE, parameter_values

    structure = ecospy.EcosSimulationStructure()
    structure.add_model("plant", str(models / "native" / "VsaActuator.fmu"))
    structure.add_model("controller", str(models / "native" / "EmbodimentController.fmu"))
    for n in STATE:
        structure.make_real_connection(f"plant::{n}", f"controller::{n}")
    for n in RATES:
        structure.make_real_connection(f"controller::{n}", f"plant::{n}")
    values = {k.replace(".", "::", 1): v
              for k, v in parameter_values(paper_problem(), PAPER_X3_0).items()}
    structure.add_parameter_set("paper", values)
    with ecospy.EcosSimulation(structure=structure, step_size=step) as sim:
        sim.init(parameter_set="paper")
        J = _run_ecos(sim, step)
    assert abs(J - reference) / reference < BOUND[step], f"J = {J}"


def test_physical_plant_ssp_in_ecos_is_our_jacobi_master(models, ssps):
    """The PhysicalActuator SSP in ecos gives what our master gives in Jacobi ordering (an
    SSP knows no step, so its controller announces none: hold_start 0 for ours too)."""
    ecospy = _ecos()
    step = 1e-2
    with ecospy.EcosSimulation(ssp_path=str(ssps["PhysicalActuator"]), step_size=step) as sim:
        sim.init(parameter_set="paper")
        J = _run_ecos(sim, step)
    with CosimRunner(paper_problem(), step=step, models_dir=models,
                     plant=models / "native" / "PhysicalActuator.fmu",
                     ordering="jacobi", controller_parameters={"hold_start": 0.0}) as runner:
        ours = runner.cost(PAPER_X3_0)
    assert J == pytest.approx(ours, rel=1e-12)


def test_simulate_ssp_through_our_master(ssps, reference, tmp_path, capsys, in_process_fmus):
    from vsa_embody.app.cli import main

    csv = tmp_path / "run.csv"
    assert main(["simulate", "--ssp", str(ssps["VsaActuator"]), "--step", "1e-2",
                 "--ordering", "jacobi", "--csv", str(csv)]) == 0
    out = capsys.readouterr().out
    J = float(out.split("J = ")[1].split()[0])
    assert abs(J - reference) / reference < BOUND[1e-2]
    assert csv.read_text().startswith("time,")


def test_simulate_ssp_rejects_a_file_that_is_not_ours(tmp_path, capsys):
    from vsa_embody.app.cli import main

    bad = tmp_path / "x.ssp"
    bad.write_text("not a zip")
    assert main(["simulate", "--ssp", str(bad)]) == 2
    assert "is not a closed loop of vsa-embody" in capsys.readouterr().err
