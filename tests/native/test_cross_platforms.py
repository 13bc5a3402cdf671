"""The native FMUs' binaries for the other platforms (vsa_embody/fmubuild/platforms.py).

The layout (every native FMU, FMI 2 and 3, with a binary for each of the five platforms in
the folder its FMI version names, each compiled by its platform's toolchain) is checked
with the compiler replaced by a stub, so it costs no compile.  The real cross compiles
are those that run or are inspected here, through the compile cache the sessions keep
(tests/kept_cache.py):

- the FMI 2 and FMI 3 binaries of every native FMU for Windows and for Linux aarch64:
  the C hosts (host.c for FMI 2, host3.c for FMI 3) built with mingw-w64 run the DLLs
  under wine, built with aarch64-linux-gnu-gcc they run the aarch64 libraries under
  qemu-user, and both give the numbers the x86_64 Linux host gives to 1e-12 (they give
  them to the last digit) in the three runs of :data:`RUNS`, with the session's FMUs (the
  x86_64 Linux build `vsa-embody build-fmus` makes);
- the macOS libraries of EmbodiedActuator (FMI 2 and FMI 3; the FMI layer and the
  link flags are the same for every model), which cannot run here: their Mach-O headers,
  their exports (every function the FMI standard requires) and the libraries they link
  (libSystem only) are checked.

A platform whose toolchain is missing skips its tests, naming what is missing
(build_scripts/install_system_deps.sh installs them all).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import zipfile
from functools import partial
from pathlib import Path

import pytest
from binary_formats import MH_DYLIB, macho_dylib, required_functions
from fmpy import read_model_description
from kept_cache import KEPT_CACHE
from native_helpers import X3_0, parse_host_output

from vsa_embody.contract import model_names
from vsa_embody.fmubuild import native
from vsa_embody.fmubuild.cache import CompileCache
from vsa_embody.fmubuild.native import build_native_fmu, fmi_headers_dir, run_jobs
from vsa_embody.fmubuild.native3 import build_native3_fmu
from vsa_embody.fmubuild.platforms import BY_NAME, PLATFORMS, Target, binary_platform, resolve

pytestmark = pytest.mark.subprocess

HOST_SOURCE = Path(__file__).with_name("host.c")
#: The FMI 3 twin of host.c (the closed loop and --alone runs).
HOST3_SOURCE = Path(__file__).with_name("host3.c")
HOST_FLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-Wpedantic")
#: (the FMU folders, the arguments of host.c after them): the paper's loop with each plant
#: (2000 steps of 1e-3 s) and the one-block loops alone (200 steps of 0.01 s; EmbodiedJoints
#: at its default two joints), 2 s each.
RUNS = {
    "VsaActuator loop": (("VsaActuator", "EmbodimentController"), (str(X3_0), "2", "1e-3")),
    "PhysicalActuator loop": (("PhysicalActuator", "EmbodimentController"),
                              (str(X3_0), "2", "1e-3")),
    "EmbodiedActuator alone": (("EmbodiedActuator",), ("2", "0.01", "cost", "position")),
    "EmbodiedJoints alone": (("EmbodiedJoints",), ("2", "0.01", "cost", "control_power")),
}
WINE_PREFIX = Path(os.environ.get("VSA_EMBODY_WINEPREFIX",
                                  Path.home() / ".cache" / "vsa-embody" / "wine"))


#: The other platforms whose binaries run here, and the model whose macOS binaries are
#: inspected.
RUN_PLATFORMS = ("x86_64-windows", "aarch64-linux")
MACOS = ("x86_64-darwin", "aarch64-darwin")
INSPECTED = "EmbodiedActuator"


def _native(fmi: int) -> tuple[str, ...]:
    """Every native FMU of FMI version ``fmi``, the models with array variables too."""
    return model_names("native", fmi=fmi, arrays=True)


@pytest.fixture(scope="module")
def cross(models: Path, tmp_path_factory: pytest.TempPathFactory):
    """(root, {skipped platform: why}): the FMI 2 FMUs in root/native and the FMI 3 FMUs in
    root/native3 with the binaries of :data:`RUN_PLATFORMS` (and :data:`MACOS` for
    :data:`INSPECTED`), each where its toolchain is present."""
    targets, skipped = resolve(["all"])
    chosen = {t.name: t for t in targets}
    root = tmp_path_factory.mktemp("cross")
    cache = CompileCache(KEPT_CACHE)   # merged and pruned by the session's build

    def pick(names):
        return [chosen[n] for n in names if n in chosen]

    jobs = [partial(build, m, root / folder, cache=cache,
                    targets=pick(RUN_PLATFORMS + (MACOS if m == INSPECTED else ())))
            for fmi, build, folder in ((2, build_native_fmu, "native"),
                                       (3, build_native3_fmu, "native3"))
            for m in _native(fmi)]
    run_jobs(jobs)
    return root, skipped


def _need(cross, platform: str) -> None:
    why = cross[1].get(platform)
    if why:
        pytest.skip(f"no toolchain for {platform}: {why}")


def _fmus(cross) -> list[tuple[int, Path]]:
    root = cross[0]
    return ([(2, p) for p in sorted((root / "native").glob("*.fmu"))]
            + [(3, p) for p in sorted((root / "native3").glob("*.fmu"))])


def _binaries(fmu: Path) -> dict[str, str]:
    """{binaries folder: library name} of the FMU."""
    with zipfile.ZipFile(fmu) as zf:
        names = [n.split("/")[1:] for n in zf.namelist() if n.startswith("binaries/")]
    return {parts[0]: parts[1] for parts in names if len(parts) == 2}


def test_every_native_fmu_carries_every_platform(tmp_path: Path, monkeypatch) -> None:
    """Five platforms per FMU in the folders of its FMI version, each compiled by its own
    toolchain (a stub stands for every compiler here: it writes the library it is asked
    for and records the command)."""
    runs: list[list[str]] = []

    def stub(cmd, what):
        runs.append(list(cmd))
        Path(cmd[cmd.index("-o") + 1]).write_bytes(b"stub")

    monkeypatch.setattr(native, "run_compiler", stub)
    targets = [Target(p, f"cc-for-{p.name}") for p in PLATFORMS]
    for fmi, build, models in ((2, build_native_fmu, _native(2)),
                               (3, build_native3_fmu, _native(3))):
        for model in models:
            fmu = build(model, tmp_path / str(fmi), targets=targets)
            assert _binaries(fmu) == {p.folder(fmi): f"{model}{p.suffix}"
                                      for p in PLATFORMS}, fmu
    assert {cmd[0] for cmd in runs} == {t.cc for t in targets}
    for cmd in runs:
        darwin = "darwin" in cmd[0]
        assert ("-Wno-strict-prototypes" in cmd) == darwin
        assert any(a.startswith("-Wl,-install_name,@rpath/") for a in cmd) == darwin
    # the folder names FMI 2.0.4 standardises for x86_64, FMI 3.0's tuples for the rest
    assert [p.folder(2) for p in PLATFORMS] == ["linux64", "aarch64-linux", "win64",
                                                "darwin64", "aarch64-darwin"]
    assert [p.folder(3) for p in PLATFORMS] == ["x86_64-linux", "aarch64-linux",
                                                "x86_64-windows", "x86_64-darwin",
                                                "aarch64-darwin"]


def test_build_models_gives_every_native_fmu_the_targets(tmp_path: Path, monkeypatch) -> None:
    """`vsa-embody build-fmus` (``build_models``) hands its targets to the build of every
    native FMU, FMI 2 and 3, the models with array variables too (the builds recorded, not
    run; the engine is built for this machine only)."""
    from vsa_embody.fmubuild import build_models, native3
    from vsa_embody.fmubuild import engine as engine_module

    targets = [Target(p, f"cc-for-{p.name}") for p in PLATFORMS]
    calls: list[tuple[int, str, object]] = []

    def recorder(fmi):
        def build(model, out_dir, cache=None, targets=None):
            calls.append((fmi, model, targets))
            return Path(out_dir) / f"{model}.fmu"
        return build

    monkeypatch.setattr(native, "build_native_fmu", recorder(2))
    monkeypatch.setattr(native3, "build_native3_fmu", recorder(3))
    monkeypatch.setattr(engine_module, "build_engine", lambda root, **_kw: Path(root))
    build_models(tmp_path, kinds=("native",), targets=targets)
    assert sorted((fmi, m) for fmi, m, _t in calls) == sorted(
        (fmi, m) for fmi in (2, 3) for m in _native(fmi))
    assert all(t is targets for _fmi, _m, t in calls), calls


def test_each_binary_is_built_for_its_platform(cross, tmp_path: Path) -> None:
    checked = 0
    for fmi, fmu in _fmus(cross):
        with zipfile.ZipFile(fmu) as zf:
            zf.extractall(tmp_path / f"{fmi}-{fmu.stem}", [n for n in zf.namelist()
                                                             if n.startswith("binaries/")])
        for folder, name in _binaries(fmu).items():
            p = next(p for p in PLATFORMS if p.folder(fmi) == folder)
            lib = tmp_path / f"{fmi}-{fmu.stem}" / "binaries" / folder / name
            assert binary_platform(lib.read_bytes()) == p, lib
            checked += 1
    assert checked >= len(_native(2)) * (len(RUN_PLATFORMS)
                                                           - len(cross[1]))


@pytest.mark.parametrize("platform", ["x86_64-darwin", "aarch64-darwin"])
def test_macos_binaries_export_the_standard_and_link_only_libsystem(cross, platform: str,
                                                                     tmp_path: Path) -> None:
    _need(cross, platform)
    p = BY_NAME[platform]
    for fmi, fmu in (f for f in _fmus(cross) if f[1].stem == INSPECTED):
        md = read_model_description(fmu)
        interfaces = {name for name, kind in (("ModelExchange", md.modelExchange),
                                              ("CoSimulation", md.coSimulation)) if kind}
        member = f"binaries/{p.folder(fmi)}/{fmu.stem}{p.suffix}"
        with zipfile.ZipFile(fmu) as zf:
            zf.extract(member, tmp_path / f"{fmi}")
        dylib = macho_dylib(tmp_path / f"{fmi}" / member)
        assert (dylib.cpu, dylib.filetype) == (p.arch, MH_DYLIB)
        assert dylib.linked == ("/usr/lib/libSystem.B.dylib",), (fmu, dylib.linked)
        required = required_functions(fmi_headers_dir(), fmi, interfaces)
        assert len(required) > 30
        missing = required - dylib.exported
        assert not missing, f"{fmu} {platform} lacks {sorted(missing)}"
        # hidden visibility: nothing but the FMI functions and the two symbols the macOS
        # linker defines in every library is exported
        assert {s for s in dylib.exported if not s.startswith(f"fmi{fmi}")} <= {
            "_mh_dylib_header", "__dso_handle"}


#: The FMU folder of the cross fixture and the C host source of each FMI version.
HOSTS = {2: ("native", HOST_SOURCE), 3: ("native3", HOST3_SOURCE)}


def _unzipped(models: Path, root: Path, fmi: int = 2) -> dict[str, Path]:
    """{model: folder} of the FMUs :data:`RUNS` takes from ``models``, extracted."""
    dirs = {}
    for model in {m for fmus, _args in RUNS.values() for m in fmus}:
        dirs[model] = root / model
        with zipfile.ZipFile(models / HOSTS[fmi][0] / f"{model}.fmu") as zf:
            zf.extractall(dirs[model])
    return dirs


def _run(prefix: list[str], host: Path, dirs: dict[str, Path], env=None) -> dict:
    results = {}
    for name, (fmus, args) in RUNS.items():
        cmd = [*prefix, str(host), *(["--alone"] if len(fmus) == 1 else []),
               *(str(dirs[m]) for m in fmus), *args]
        # output to files, not pipes: the wineserver a wine run starts inherits them and
        # stays a few seconds after the run, and a pipe would wait for it
        with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
            proc = subprocess.run(cmd, stdout=out, stderr=err, timeout=300, env=env)
            out.seek(0)
            err.seek(0)
            stdout, stderr = out.read(), err.read()
        assert proc.returncode == 0, f"{cmd}: {stdout}{stderr}"
        out = parse_host_output(stdout)
        out.pop("wall_time", None)
        results[name] = out
    return results


@pytest.fixture(scope="module")
def linux_results(models: Path, host: Path, tmp_path_factory) -> dict:
    """{FMI version: what the x86_64 Linux host gives with the session's FMUs}."""
    root = tmp_path_factory.mktemp("cross-linux")
    host3 = _compile("cc", root / "host3", "-ldl", fmi=3)
    return {2: _run([], host, _unzipped(models, root / "2")),
            3: _run([], host3, _unzipped(models, root / "3", fmi=3))}


def _same(results: dict, reference: dict) -> None:
    assert results.keys() == reference.keys()
    for run, values in reference.items():
        assert "J" in values or "cost" in values
        assert results[run].keys() == values.keys(), run
        for key, value in values.items():
            assert results[run][key] == pytest.approx(value, rel=1e-12, abs=1e-300), \
                (run, key)


def _compile(compiler: str, out: Path, *libs: str, fmi: int = 2) -> Path:
    proc = subprocess.run([compiler, *HOST_FLAGS, f"-I{fmi_headers_dir()}", str(HOSTS[fmi][1]),
                           "-o", str(out), *libs, "-lm"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return out


def _wine() -> str | None:
    return shutil.which("wine64") or shutil.which("wine") or (
        "/usr/lib/wine/wine64" if Path("/usr/lib/wine/wine64").is_file() else None)


@pytest.mark.parametrize("fmi", [2, 3])
def test_windows_binaries_under_wine_give_the_linux_numbers(cross, linux_results, fmi: int,
                                                            tmp_path: Path) -> None:
    _need(cross, "x86_64-windows")
    wine = _wine()
    if wine is None:
        pytest.skip("wine64 not installed (build_scripts/install_system_deps.sh)")
    host = _compile("x86_64-w64-mingw32-gcc", tmp_path / "host.exe", fmi=fmi)
    env = dict(os.environ, WINEPREFIX=str(WINE_PREFIX), WINEDEBUG="-all")
    WINE_PREFIX.mkdir(parents=True, exist_ok=True)
    _same(_run([wine], host, _unzipped(cross[0], tmp_path, fmi), env=env), linux_results[fmi])


@pytest.mark.parametrize("fmi", [2, 3])
def test_aarch64_binaries_under_qemu_give_the_linux_numbers(cross, linux_results, fmi: int,
                                                            tmp_path: Path) -> None:
    _need(cross, "aarch64-linux")
    sysroot = Path("/usr/aarch64-linux-gnu")
    if shutil.which("qemu-aarch64") is None or not (sysroot / "lib").is_dir():
        pytest.skip("qemu-user or the aarch64 C library (libc6-dev-arm64-cross) missing")
    host = _compile("aarch64-linux-gnu-gcc", tmp_path / "host", "-ldl", fmi=fmi)
    _same(_run(["qemu-aarch64", "-L", str(sysroot)], host, _unzipped(cross[0], tmp_path, fmi)),
          linux_results[fmi])
