"""Hostile SSP packages and plant FMUs: bounded unpacking, sources inside the package, the
SSD's connections and bindings honoured, and ``simulate --ssp``'s flags and checks.

Every package is a copy of our ``VsaClosedLoop.ssp`` (built from the session's FMUs) with one thing
changed; the zip bombs are small on disk and never inflated (a highly compressible entry
whose declared size or ratio is past the limit).
"""

from __future__ import annotations

import dataclasses
import re
import shutil
import tempfile
import zipfile
from pathlib import Path

import pytest

from vsa_embody import settings as S
from vsa_embody.app.cli import main
from vsa_embody.cosim.archive import RATIO_FLOOR, extract_fmu, safe_name
from vsa_embody.errors import ProblemError
from vsa_embody.fmubuild.ssp import PAPER_X3_0, PARAMETER_SET, load_ssp, ssp_names, write_ssp

SSD = "SystemStructure.ssd"
BOMB = b"\0" * (8 << 20)          # 8 MiB of zeros: about 8 kB deflated, ratio ~1000


@pytest.fixture(scope="module")
def ssp(models, tmp_path_factory) -> Path:
    """Our VsaClosedLoop.ssp, built as ``build-fmus`` builds it, from the session's FMUs."""
    native = models / "native"
    path = write_ssp(tmp_path_factory.mktemp("ssp") / ssp_names()["VsaActuator"],
                     native / "VsaActuator.fmu", native / "EmbodimentController.fmu",
                     "VsaActuator")
    assert path.name == "VsaClosedLoop.ssp"
    return path


@pytest.fixture
def private_tmp(tmp_path, monkeypatch) -> Path:
    """A temporary folder of the test's own for everything unpacked, to see what is left."""
    folder = tmp_path / "tmp"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    return folder


def edited(src: Path, dst: Path, ssd=None, ssv=None, extra=(), replace=None) -> Path:
    """A copy of the archive ``src`` with its SSD / parameter set text passed through
    ``ssd`` / ``ssv``, the entries of ``replace`` ({name: bytes}) replaced and the
    (ZipInfo or name, bytes) pairs of ``extra`` added."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == SSD and ssd is not None:
                data = ssd(data.decode()).encode()
            if info.filename == PARAMETER_SET and ssv is not None:
                data = ssv(data.decode()).encode()
            data = (replace or {}).get(info.filename, data)
            zout.writestr(info.filename, data)
        for name, data in extra:
            zout.writestr(name, data)
    return dst


def run(capsys, *argv) -> tuple[int, str, str]:
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def refused(capsys, *argv, needle: str) -> str:
    """Run the CLI; assert exit 2 with one line on stderr containing ``needle``."""
    rc, out, err = run(capsys, *argv)
    assert rc == 2, (out, err)
    assert len(err.strip().splitlines()) == 1, err
    assert needle in err, err
    assert "internal error" not in err
    return err


def simulate_ssp(path, tmp_path, *more):
    return ("simulate", "--ssp", str(path), "--step", "1e-2", "--csv",
            str(tmp_path / "run.csv"), *more)


def limit(monkeypatch, name: str, value) -> None:
    monkeypatch.setitem(S.REGISTRY, name, dataclasses.replace(S.REGISTRY[name], default=value))


def connections(text: str, new: str) -> str:
    return re.sub(r"<ssd:Connections>.*</ssd:Connections>", new, text, flags=re.S)


# --- unpacking --------------------------------------------------------------------------

def test_ssp_ratio_bomb_is_refused_before_anything_is_unpacked(ssp, tmp_path, capsys,
                                                             private_tmp):
    bomb = edited(ssp, tmp_path / "bomb.ssp", extra=[("resources/unused.bin", BOMB)])
    assert bomb.stat().st_size < ssp.stat().st_size + 100_000
    err = refused(capsys, *simulate_ssp(bomb, tmp_path), needle="limits.max_archive_ratio")
    assert str(bomb) in err and "resources/unused.bin" in err
    assert list(private_tmp.iterdir()) == []
    assert not (tmp_path / "run.csv").exists()


def test_a_bomb_fmu_inside_an_ssp_is_refused(ssp, plant_fmu, tmp_path, capsys, private_tmp):
    bomb = edited(plant_fmu, tmp_path / "bomb.fmu", extra=[("resources/bomb.bin", BOMB)])
    bad = edited(ssp, tmp_path / "nested.ssp",
                 replace={"resources/VsaActuator.fmu": bomb.read_bytes()})
    err = refused(capsys, *simulate_ssp(bad, tmp_path), needle="limits.max_archive_ratio")
    assert "plant FMU" in err
    assert list(private_tmp.iterdir()) == []


def test_ssp_past_the_total_size_is_refused(ssp, tmp_path, capsys, monkeypatch):
    limit(monkeypatch, "limits.max_archive_bytes", 100_000)   # the package holds ~121 kB
    refused(capsys, *simulate_ssp(ssp, tmp_path), needle="limits.max_archive_bytes")


def test_ssp_with_too_many_entries_is_refused(ssp, tmp_path, capsys):
    n = S.default("limits.max_archive_entries")
    many = edited(ssp, tmp_path / "many.ssp", extra=[(f"e/{i}", b"") for i in range(n)])
    refused(capsys, *simulate_ssp(many, tmp_path), needle="limits.max_archive_entries")


def test_only_the_named_component_sources_are_unpacked(ssp, tmp_path, private_tmp):
    extra = edited(ssp, tmp_path / "extra.ssp", extra=[("resources/unused.bin", b"x" * 1000),
                                                       ("../outside.txt", b"x")])
    case = load_ssp(extra)
    with case.folder:
        files = sorted(p.relative_to(case.folder.name).as_posix()
                       for p in Path(case.folder.name).rglob("*") if p.is_file())
        assert files == ["controller/resources/EmbodimentController.fmu",
                         "plant/resources/VsaActuator.fmu"]
    assert list(private_tmp.iterdir()) == []
    assert not (tmp_path / "outside.txt").exists()


@pytest.mark.parametrize("source", ["/tmp/VsaActuator.fmu", "../../VsaActuator.fmu",
                                    "resources/../../VsaActuator.fmu",
                                    "file:///tmp/VsaActuator.fmu"])
def test_a_component_source_outside_the_package_is_refused(ssp, tmp_path, capsys, source):
    bad = edited(ssp, tmp_path / "escape.ssp",
                 ssd=lambda t: t.replace('source="resources/VsaActuator.fmu"',
                                         f'source="{source}"'))
    refused(capsys, *simulate_ssp(bad, tmp_path), needle="component plant source")


@pytest.mark.parametrize("entry", ["/tmp/vsa_evil.txt", "../vsa_evil.txt",
                                   "resources/../../vsa_evil.txt"])
def test_a_plant_fmu_with_an_escaping_entry_is_a_usage_error(plant_fmu, built_default, tmp_path,
                                                             capsys, private_tmp, entry):
    bad = edited(plant_fmu, tmp_path / "evil.fmu", extra=[(zipfile.ZipInfo(entry), b"x")])
    err = refused(capsys, "simulate", "--engine", "fmu", "--plant", str(bad), "--step",
                  "1e-2", "--csv", str(tmp_path / "run.csv"),
                  needle="not a relative path inside the archive")
    assert entry in err
    assert list(private_tmp.iterdir()) == []


def test_a_plant_fmu_bomb_is_refused_by_verify_too(plant_fmu, built_default, tmp_path, capsys,
                                                     private_tmp):
    bomb = edited(plant_fmu, tmp_path / "bomb.fmu", extra=[("resources/bomb.bin", BOMB)])
    refused(capsys, "verify", "--plant", str(bomb), "--junit", str(tmp_path / "j.xml"),
            needle="limits.max_archive_ratio")
    assert list(private_tmp.iterdir()) == []


def test_extract_fmu_unpacks_a_good_fmu_whole(plant_fmu):
    folder = Path(extract_fmu(plant_fmu, "plant FMU"))
    try:
        with zipfile.ZipFile(plant_fmu) as z:
            names = {i.filename for i in z.infolist() if not i.is_dir()}
        assert {p.relative_to(folder).as_posix() for p in folder.rglob("*")
                if p.is_file()} == names
    finally:
        shutil.rmtree(folder)


def test_small_compressible_entries_are_below_the_ratio_floor(tmp_path):
    path = tmp_path / "small.fmu"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("a.txt", b" " * RATIO_FLOOR)          # ratio ~1000, but only 1 MiB
    shutil.rmtree(extract_fmu(path, "FMU"))


@pytest.mark.parametrize("name", ["", "/a", "..", "a/../../b", "C:x", "a\\b", "./"])
def test_safe_name_refuses_what_leaves_the_archive(name):
    with pytest.raises(ProblemError):
        safe_name(name, "archive")


# --- the SSD's connections ---------------------------------------------------------------

def test_our_package_is_wired_by_its_connections(ssp):
    case = load_ssp(ssp)
    with case.folder:
        assert case.variable_map == {n: n for n in ("position", "velocity", "equilibrium",
                                                    "stiffness", "equilibrium_rate",
                                                    "stiffness_rate")}


def _cross(text: str) -> str:
    text = text.replace('startConnector="position" endElement="controller" '
                        'endConnector="position"',
                        'startConnector="position" endElement="controller" '
                        'endConnector="TMP"')
    text = text.replace('startConnector="velocity" endElement="controller" '
                        'endConnector="velocity"',
                        'startConnector="velocity" endElement="controller" '
                        'endConnector="position"')
    return text.replace('endConnector="TMP"', 'endConnector="velocity"')


@pytest.mark.subprocess  # the package's FMUs are not the default models': a child
def test_cross_wired_position_and_velocity_do_not_give_the_real_J(ssp, tmp_path, capsys):
    rc, out, _ = run(capsys, *simulate_ssp(ssp, tmp_path))
    assert rc == 0
    real = float(out.split("J = ")[1].split()[0])
    crossed = edited(ssp, tmp_path / "cross.ssp", ssd=_cross)
    case = load_ssp(crossed)
    with case.folder:
        assert case.variable_map["velocity"] == "position"
        assert case.variable_map["position"] == "velocity"
    # the controller reads x2 as x1 and x1 as x2: another closed loop, which diverges
    # (the stiffness crosses zero) instead of giving the real package's J
    rc, out, err = run(capsys, *simulate_ssp(crossed, tmp_path))
    assert (rc, out) == (1, ""), (out, err, real)
    assert "infeasible: co-simulation failed" in err and "stiffness" in err, err


def test_a_connection_to_a_missing_variable_is_refused(ssp, tmp_path, capsys):
    bad = edited(ssp, tmp_path / "missing.ssp",
                 ssd=lambda t: t.replace('endConnector="stiffness"', 'endConnector="nosuch"'))
    refused(capsys, *simulate_ssp(bad, tmp_path),
            needle="connection plant.stiffness -> controller.nosuch: the controller FMU has "
                   "no variable 'nosuch'")


def test_a_package_without_connections_is_refused(ssp, tmp_path, capsys):
    bad = edited(ssp, tmp_path / "none.ssp", ssd=lambda t: connections(t, ""))
    refused(capsys, *simulate_ssp(bad, tmp_path), needle="has no connections")


def test_a_package_missing_one_connection_is_refused(ssp, tmp_path, capsys):
    bad = edited(ssp, tmp_path / "open.ssp", ssd=lambda t: re.sub(
        r'<ssd:Connection startElement="controller" startConnector="stiffness_rate"[^>]*/>',
        "", t))
    refused(capsys, *simulate_ssp(bad, tmp_path),
            needle="no connection controller.stiffness_rate -> plant")


def test_one_plant_output_feeding_two_inputs_is_refused(ssp, tmp_path, capsys):
    bad = edited(ssp, tmp_path / "fan.ssp", ssd=lambda t: t.replace(
        'startConnector="velocity" endElement="controller"',
        'startConnector="position" endElement="controller"'))
    refused(capsys, *simulate_ssp(bad, tmp_path),
            needle="plant.position is in another connection too")


@pytest.mark.parametrize("connection, needle", [
    ('<ssd:Connection startElement="plant" startConnector="position" '
     'endElement="controller" endConnector="velocity" />',
     "controller.velocity is in another connection too"),
    ('<ssd:Connection startElement="controller" startConnector="cost" '
     'endElement="plant" endConnector="equilibrium_rate" />', "not 'cost'"),
    ('<ssd:Connection startElement="plant" startConnector="mass" '
     'endElement="controller" endConnector="velocity" />', "is parameter, not an output"),
    ('<ssd:Connection startElement="plant" startConnector="position" '
     'endElement="plant" endConnector="equilibrium_rate" />', "not a component to itself"),
])
def test_connections_the_master_cannot_realise_are_refused(ssp, tmp_path, capsys,
                                                           connection, needle):
    bad = edited(ssp, tmp_path / "odd.ssp", ssd=lambda t: t.replace(
        "</ssd:Connections>", connection + "</ssd:Connections>"))
    refused(capsys, *simulate_ssp(bad, tmp_path), needle=needle)


# --- parameters and the experiment ---------------------------------------------------------

def test_bindings_win_over_the_fmus_starts_and_fill_in_from_them(ssp, tmp_path, plant_fmu):
    from fmpy import read_model_description
    starts = {v.name: v.start for v in read_model_description(str(plant_fmu)).modelVariables}
    assert float(starts["equilibrium_start"]) != PAPER_X3_0
    case = load_ssp(ssp)
    with case.folder:
        assert case.x3_0 == PAPER_X3_0            # the binding, not the FMU's start
    # unbound everywhere: controller.lambda is the controller FMU's start
    unbound = edited(ssp, tmp_path / "unbound.ssp",
                     ssd=lambda t: re.sub(r'<ssv:Parameter name="lambda">.*?</ssv:Parameter>',
                                          "", t, flags=re.S),
                     ssv=lambda t: re.sub(r'<ssv:Parameter name="controller.lambda">.*?'
                                          r"</ssv:Parameter>", "", t, flags=re.S))
    case = load_ssp(unbound)
    with case.folder:
        assert case.problem.stabilisation == 0.0


def test_two_bindings_that_disagree_are_refused(ssp, tmp_path, capsys):
    bad = edited(ssp, tmp_path / "two.ssp", ssv=lambda t: re.sub(
        r'(name="plant.mass">\s*<ssv:Real value=")1.0', r"\g<1>2.0", t))
    refused(capsys, *simulate_ssp(bad, tmp_path),
            needle="parameter plant.mass is bound twice with different values")


def test_a_binding_the_master_cannot_honour_is_refused(ssp, tmp_path, capsys):
    def two(t):
        return re.sub(r'(name="controller.mass">\s*<ssv:Real value=")1.0', r"\g<1>2.0", t)

    def inline(t):   # the controller's own binding of mass, the second "mass" of the SSD
        head, _, tail = t.partition('<ssd:Component name="controller"')
        return head + _ + re.sub(r'(name="mass">\s*<ssv:Real value=")1.0', r"\g<1>2.0",
                                 tail, count=1)

    bad = edited(ssp, tmp_path / "mass.ssp", ssd=inline, ssv=two)
    refused(capsys, *simulate_ssp(bad, tmp_path), needle="controller.mass = 2.0 disagrees")


@pytest.mark.parametrize("name", ["plant.nosuch", "controller.cost"])
def test_a_binding_of_no_parameter_is_refused(ssp, tmp_path, capsys, name):
    bad = edited(ssp, tmp_path / "param.ssv", ssv=lambda t: t.replace(
        "</ssv:Parameters>", f'<ssv:Parameter name="{name}"><ssv:Real value="1.0" />'
        "</ssv:Parameter></ssv:Parameters>"))
    refused(capsys, *simulate_ssp(bad, tmp_path),
            needle=f"parameter binding {name}: the {name.split('.')[0]} FMU has no parameter")


def test_a_package_without_a_default_experiment_is_a_usage_error(ssp, tmp_path, capsys):
    bad = edited(ssp, tmp_path / "noexp.ssp",
                 ssd=lambda t: re.sub(r"<ssd:DefaultExperiment[^>]*/>", "", t))
    refused(capsys, *simulate_ssp(bad, tmp_path), needle="has no DefaultExperiment stopTime")


# --- simulate --ssp: its flags and checks ----------------------------------------------------

@pytest.mark.parametrize("flags, needle", [
    (("--n-out", "1"), "n_out in --n-out must be in [2"),
    (("--n-out", "0"), "n_out in --n-out must be in [2"),
    (("--disturbance", "pulse:1:0.5:0.1"), "--disturbance cannot be used with --ssp"),
    (("--mass", "2"), "--mass cannot be used with --ssp"),
    (("--x3-0", "-0.2"), "--x3-0 cannot be used with --ssp"),
    (("--plot", "x.png"), "--plot cannot be used with --ssp"),
    (("--engine", "reference"), "--engine cannot be used with --ssp"),
    (("--scenario", "s.toml"), "--scenario cannot be used with --ssp"),
    (("--disturbance", ""), "--disturbance is empty"),
    (("--scenario", ""), "--scenario is empty"),
])
def test_simulate_ssp_flags_it_cannot_honour_are_usage_errors(ssp, tmp_path, capsys,
                                                              monkeypatch, flags, needle):
    import vsa_embody.fmubuild.ssp as ssp_module

    def never(_path):
        raise AssertionError("the package was read before the flags were checked")

    monkeypatch.setattr(ssp_module, "load_ssp", never)
    refused(capsys, *simulate_ssp(ssp, tmp_path), *flags, needle=needle)


def test_simulate_ssp_checks_the_csv_before_the_run(ssp, tmp_path, capsys, monkeypatch):
    import vsa_embody.fmubuild.ssp as ssp_module
    monkeypatch.setattr(ssp_module, "load_ssp", lambda _p: pytest.fail("read too early"))
    (tmp_path / "file").write_text("")
    refused(capsys, "simulate", "--ssp", str(ssp), "--csv", str(tmp_path / "file" / "x.csv"),
            needle="--csv")


def test_the_empty_flags_are_usage_errors_without_ssp(capsys):
    refused(capsys, "simulate", "--disturbance", "", needle="--disturbance is empty")
    refused(capsys, "simulate", "--scenario", " ", needle="--scenario is empty")


@pytest.mark.subprocess  # the package's FMUs are not the default models': a child
def test_simulate_ssp_n_out_sets_the_rows(ssp, tmp_path, capsys):
    rc, _, err = run(capsys, *simulate_ssp(ssp, tmp_path, "--n-out", "11"))
    assert rc == 0, err
    assert len((tmp_path / "run.csv").read_text().splitlines()) == 1 + 11
