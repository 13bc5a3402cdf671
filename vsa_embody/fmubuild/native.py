"""Build the native C FMUs: every model whose contract has kind ``native``.

The C sources live in ``fmu_src/native/``: one shared FMI 2.0 layer
(``common/``), the equations once (``vsa_equations.{h,c}``, the C twin of
:mod:`vsa_embody.model.equations`; ``vsa_physical.{h,c}``, the C twin of
:mod:`vsa_embody.designs.plant_equations`) and a small folder per model
(``config.h``, ``model.c``; the model description, ``contract.h`` and
``buildDescription.xml`` are generated from the contract at build time).  Which
equations and further headers a model compiles is its contract's ``[build]`` table
(:class:`vsa_embody.contract.BuildFacts`).

:func:`build_native_fmus` turns them into source-code FMUs: each ``.fmu``
holds ``sources/`` (all C files, the FMI 2.0 headers and a
``buildDescription.xml``, the C files also listed as ``<SourceFiles>`` in the
model description, so ``fmpy compile`` can rebuild it) next to
``binaries/<platform>/<modelIdentifier>.so`` compiled from exactly those
sources with the system C compiler.  The resulting FMUs need no Python to run.

The FMI headers are taken from the installed fmpy package at build time
(``fmpy/c-code``); they are not part of this repository.
"""

from __future__ import annotations

import functools
import os
import shlex
import shutil
import subprocess
import tempfile
import uuid
import zipfile
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_EXCEPTION, ThreadPoolExecutor, wait
from pathlib import Path

from .._paths import source_root
from ..contract import build_fault, contract, model_names
from ..errors import VsaError
from .cache import (
    SOURCES_PLACEHOLDER,
    CompileCache,
    cacheable,
    compiler_identity,
    digest,
    key_lock,
    models_cache,
    preprocess,
)
from .generate import build_description, c_header, model_description
from .platforms import Target, host_platform
from .reference import stage_reference

#: FMI 2.0 headers copied from fmpy into every FMU's ``sources/``.
FMI_HEADERS: tuple[str, ...] = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")

#: C sources of one model, relative to ``fmu_src/native`` (``{model}`` is replaced);
#: ``{equations}`` is the stem its contract's ``[build] equations`` names.
C_SOURCES: tuple[str, ...] = ("common/fmi2_glue.c", "common/fmu_core.c", "{equations}.c",
                              "{model}/model.c")
#: Headers of one model, before those its contract's ``[build] headers`` adds.
C_HEADERS: tuple[str, ...] = ("common/fmu.h", "common/fmu_core.h", "vsa_api.h",
                              "{equations}.h", "{model}/config.h")
#: The generated header of each model (written from its contract into every build).
CONTRACT_HEADER = "contract.h"

#: Flags of the release build: warnings are errors, only fmi2* symbols exported.
RELEASE_FLAGS: tuple[str, ...] = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic",
                                  "-Werror", "-fvisibility=hidden")

#: Libraries every shared library links (after its objects).
LIBS: tuple[str, ...] = ("-lm",)

#: Flags of a build instrumented with AddressSanitizer and UBSan (tests).
SANITIZER_FLAGS: tuple[str, ...] = ("-std=c99", "-O1", "-g", "-Wall", "-Wextra", "-Werror",
                                    "-fsanitize=address,undefined,float-cast-overflow",
                                    "-fno-sanitize-recover=all",
                                    "-fno-omit-frame-pointer")


class NativeBuildError(VsaError, RuntimeError):
    """The native FMUs could not be built (no compiler, compile error, ...)."""


def source_dir() -> Path:
    """The folder ``fmu_src/native`` of this checkout.

    The C sources are not installed with the package; they are found next to
    it, which works for a source checkout and an editable install.
    """
    path = source_root() / "fmu_src" / "native"
    if not (path / "common" / "fmi2_glue.c").is_file():
        raise NativeBuildError(f"native FMU sources not found at {path} (they are in the "
                               "source tree, not in an installed wheel)")
    return path


def fmi_headers_dir() -> Path:
    """Folder with the FMI 2.0 headers (``fmi2Functions.h`` ...) shipped by fmpy."""
    import fmpy

    path = Path(fmpy.__file__).resolve().parent / "c-code"
    missing = [h for h in FMI_HEADERS if not (path / h).is_file()]
    if missing:
        raise NativeBuildError(f"fmpy at {path} lacks the FMI headers {', '.join(missing)}")
    return path


def platform_folder() -> tuple[str, str]:
    """(FMI 2.0 binaries folder, shared library suffix) of this machine, e.g. ('linux64', '.so')
    (:mod:`vsa_embody.fmubuild.platforms`)."""
    p = host_platform()
    return p.fmi2, p.suffix


def _check_model(model: str) -> None:
    native = model_names("native", arrays=True)
    if model not in native:
        raise NativeBuildError(f"unknown native model {model!r}; choose one of "
                               f"{', '.join(native)}")


def model_files(model: str) -> tuple[list[Path], list[Path]]:
    """(C sources, headers) of one model in ``fmu_src/native``, FMI headers excluded: the
    common layer, the equations and headers of its contract's ``[build]`` table, and its
    folder's ``model.c`` and ``config.h``.  NativeBuildError names the contract key of a
    file that is missing."""
    _check_model(model)
    root = source_dir()
    c = contract(model)
    names = {"model": model, "equations": c.build.equations}
    sources = [root / s.format(**names) for s in C_SOURCES]
    sources[-1:-1] = [root / s for s in c.build.sources]  # before model.c
    headers = [root / h.format(**names) for h in C_HEADERS]
    extra = [root / h for h in c.build.headers]
    for ext in (".c", ".h"):
        if not (root / f"{c.build.equations}{ext}").is_file():
            raise NativeBuildError(build_fault(c, "equations", f"{c.build.equations!r} names "
                                               f"no file {root / c.build.equations}{ext}"))
    for path in extra:
        if not path.is_file():
            raise NativeBuildError(build_fault(c, "headers", f"{path} does not exist"))
    for path in (*sources, *headers):
        if not path.is_file():
            raise NativeBuildError(f"{model}: {path} does not exist (a native model's "
                                   f"folder {root / model} holds model.c and config.h)")
    return sources, [*headers, *extra]


def c_files2(model: str) -> tuple[str, ...]:
    """Names of the C files of the FMI 2.0 build of ``model`` (flat, in ``sources/``)."""
    return tuple(p.name for p in model_files(model)[0])


def stage_sources(model: str, dest: str | os.PathLike) -> Path:
    """Copy everything needed to compile ``model`` into the flat folder ``dest``.

    That is the ``sources/`` folder of the FMU: the C files, the model's ``config.h``,
    the generated ``contract.h`` and ``buildDescription.xml``, and fmpy's FMI 2.0 headers.
    Returns ``dest``.
    """
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    sources, headers = model_files(model)
    for f in (*sources, *headers):
        shutil.copy2(f, dest / f.name)
    # generated from the contract at every build, so an FMU is never stale
    (dest / CONTRACT_HEADER).write_text(c_header(contract(model)), encoding="utf-8")
    (dest / "buildDescription.xml").write_text(
        build_description(contract(model), c_files2(model), "2.0"), encoding="utf-8")
    for h in FMI_HEADERS:
        shutil.copy2(fmi_headers_dir() / h, dest / h)
    return dest


def compiler() -> str:
    """The C compiler: ``$CC`` if set, else ``cc``; raises if it is not on PATH."""
    cc = os.environ.get("CC", "cc")
    if shutil.which(shlex.split(cc)[0]) is None:
        raise NativeBuildError(f"C compiler {cc!r} not found; install one (e.g. "
                               "build_scripts/install_system_deps.sh) or set CC")
    return cc


def shared_library_command(sources_dir: str | os.PathLike, c_files: Sequence[str],
                           output: str | os.PathLike, *, cc: str | None = None,
                           flags: Sequence[str] = RELEASE_FLAGS,
                           link_flags: Sequence[str] = (),
                           libs: Sequence[str] = LIBS) -> list[str]:
    """The compiler command line building the shared library ``output`` from the C files
    ``c_files`` of ``sources_dir`` (an FMU's binary, the closed-loop engine); ``link_flags``
    are the target's (:meth:`vsa_embody.fmubuild.platforms.Target.link_flags`), ``libs``
    the libraries it links."""
    sources_dir = Path(sources_dir)
    return [*shlex.split(cc or compiler()), "-shared", "-fPIC", *flags,
            f"-I{sources_dir}", *(str(sources_dir / name) for name in c_files), "-o",
            str(output), *link_flags, *libs]


def _unit_options(sources_dir: str | os.PathLike, cc: str | None,
                  flags: Sequence[str]) -> list[str]:
    """Compiler and options of one translation unit, as :func:`shared_library_command`
    compiles it."""
    return [*shlex.split(cc or compiler()), "-fPIC", *flags, f"-I{sources_dir}"]


def object_command(sources_dir: str | os.PathLike, c_file: str, output: str | os.PathLike, *,
                   cc: str | None = None, flags: Sequence[str] = RELEASE_FLAGS) -> list[str]:
    """The command compiling the C file ``c_file`` of ``sources_dir`` to the object
    ``output``."""
    return [*_unit_options(sources_dir, cc, flags), "-c", str(Path(sources_dir) / c_file),
            "-o", str(output)]


def preprocess_command(sources_dir: str | os.PathLike, c_file: str, *, cc: str | None = None,
                       flags: Sequence[str] = RELEASE_FLAGS) -> list[str]:
    """The command writing the C file ``c_file`` of ``sources_dir`` preprocessed, without
    line markers (so without paths), to stdout: the text a cache key hashes."""
    return [*_unit_options(sources_dir, cc, flags), "-E", "-P",
            str(Path(sources_dir) / c_file)]


def link_command(objects: Sequence[str | os.PathLike], output: str | os.PathLike, *,
                 cc: str | None = None, flags: Sequence[str] = RELEASE_FLAGS,
                 link_flags: Sequence[str] = (), libs: Sequence[str] = LIBS) -> list[str]:
    """The command linking ``objects`` (in the order of the C files) into the shared
    library ``output``; with :func:`object_command` it gives the bytes
    :func:`shared_library_command` gives (the compiler driver does the same steps;
    tests/test_build_cache.py compares them)."""
    return [*shlex.split(cc or compiler()), "-shared", "-fPIC", *flags,
            *(str(o) for o in objects), "-o", str(output), *link_flags, *libs]


def build_shared_library(sources_dir: str | os.PathLike, c_files: Sequence[str],
                         output: str | os.PathLike, what: str, *, cc: str | None = None,
                         flags: Sequence[str] = RELEASE_FLAGS, libs: Sequence[str] = LIBS,
                         cache: CompileCache | None = None,
                         link_flags: Sequence[str] = ()) -> Path:
    """Compile the shared library ``output`` from the C files ``c_files`` of ``sources_dir``
    (``link_flags`` and ``libs`` as for :func:`shared_library_command`).

    Without ``cache`` (or with ``-g`` in ``flags``) this is one run of
    :func:`shared_library_command`.  With it, the library is taken from the cache if one of
    the same objects, flags and compiler was linked before, and otherwise linked from objects
    that are each taken from the cache or compiled (and stored); the keys are those of
    :mod:`vsa_embody.fmubuild.cache`, so only a change of the preprocessed code, the flags or the
    toolchain compiles anything.  A file the preprocessor rejects is compiled uncached, so the
    compiler reports its error.
    """
    output = Path(output)
    sources_dir = Path(sources_dir)
    cc = cc or compiler()
    if cache is None or not cacheable(flags):
        run_compiler(shared_library_command(sources_dir, c_files, output, cc=cc, flags=flags,
                                            link_flags=link_flags, libs=libs), what)
        return output
    identity = compiler_identity(tuple(shlex.split(cc)))
    object_keys = []
    for name in c_files:
        text = preprocess(preprocess_command(sources_dir, name, cc=cc, flags=flags))
        if text is None:
            return build_shared_library(sources_dir, c_files, output, what, cc=cc, flags=flags,
                                        link_flags=link_flags, libs=libs)
        shape = object_command(SOURCES_PLACEHOLDER, name, "<output>", cc=cc, flags=flags)
        object_keys.append(digest("object", identity, *shape, text))
    library_key = digest("library", identity,
                         *link_command(object_keys, "<output>", cc=cc, flags=flags,
                                       link_flags=link_flags, libs=libs))
    if cache.fetch(library_key, output):
        cache.touch(*object_keys)   # used too: a partial rebuild of this library needs them
        return output
    with tempfile.TemporaryDirectory(prefix="vsa-objects-") as tmp:
        objects = []
        for name, key in zip(c_files, object_keys, strict=True):
            obj = Path(tmp) / f"{Path(name).stem}.o"
            with key_lock(key):
                if not cache.fetch(key, obj):
                    run_compiler(object_command(sources_dir, name, obj, cc=cc, flags=flags),
                                 what)
                    cache.store(key, obj)
            objects.append(obj)
        run_compiler(link_command(objects, output, cc=cc, flags=flags, link_flags=link_flags,
                                  libs=libs), what)
    cache.store(library_key, output)
    return output


def run_compiler(cmd: Sequence[str], what: str) -> None:
    """Run the compiler command ``cmd``; NativeBuildError with its output if it fails."""
    proc = subprocess.run(list(cmd), capture_output=True, text=True)
    if proc.returncode != 0:
        raise NativeBuildError(f"compiling {what} failed ({shlex.join(cmd)}):\n"
                               f"{proc.stdout}{proc.stderr}")


def compile_binary(sources_dir: str | os.PathLike, model: str, output: str | os.PathLike, *,
                   cc: str | None = None, flags: Sequence[str] = RELEASE_FLAGS,
                   c_files: Sequence[str] | None = None,
                   cache: CompileCache | None = None,
                   link_flags: Sequence[str] = ()) -> Path:
    """Compile the shared library of ``model`` from a staged ``sources_dir``: ``c_files``
    are the names of its C files there (default the FMI 2.0 build's, :func:`c_files2`; the
    FMI 3.0 one's are :func:`vsa_embody.fmubuild.native3.c_files3`), ``cache`` and
    ``link_flags`` as for :func:`build_shared_library`."""
    _check_model(model)
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    names = c_files if c_files is not None else c_files2(model)
    return build_shared_library(sources_dir, names, output, model, cc=cc, flags=flags,
                                cache=cache, link_flags=link_flags)


def build_native_fmu(model: str, out_dir: str | os.PathLike, *, cc: str | None = None,
                     cache: CompileCache | None = None,
                     targets: Sequence[Target] | None = None) -> Path:
    """Build ``<out_dir>/<model>.fmu`` with sources and a binary for each of ``targets``
    (default this machine's, compiled by ``cc``; :func:`vsa_embody.fmubuild.platforms.resolve`
    gives the others), compiled through ``cache``, if given (:func:`build_shared_library`)."""
    _check_model(model)
    c_files = c_files2(model)
    return package_fmu(model, out_dir, stage=stage_sources,
                       description=model_description(contract(model), "native",
                                                     source_files=c_files),
                       fmi=2, targets=targets or [host_target(cc)], c_files=c_files,
                       cache=cache)


def host_target(cc: str | None = None) -> Target:
    """This machine's platform with the compiler ``cc`` (default :func:`compiler`)."""
    return Target(host_platform(), cc or compiler())


def package_fmu(model: str, out_dir: str | os.PathLike, *,
                stage: Callable[[str, Path], Path], description: str, fmi: int,
                targets: Sequence[Target], c_files: Sequence[str],
                cache: CompileCache | None = None) -> Path:
    """Build ``<out_dir>/<model>.fmu`` of FMI version ``fmi`` (2 or 3) from its parts.

    ``stage(model, dest)`` fills ``sources/``, ``description`` is the text of
    ``modelDescription.xml`` and ``c_files`` the C files to compile; for each of
    ``targets`` the binary ``binaries/<folder>/<model><suffix>`` (the folder FMI ``fmi``
    names the platform by, :class:`vsa_embody.fmubuild.platforms.Platform`) is compiled
    from exactly the staged sources (through ``cache``, if given), the model's reference
    result packed as FMI-LS-REF (:func:`vsa_embody.fmubuild.reference.stage_reference`) and
    the FMU zipped atomically (:func:`zip_fmu`).
    """
    _check_model(model)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"{model}-") as tmp:
        root = Path(tmp)
        sources = stage(model, root / "sources")
        (root / "modelDescription.xml").write_text(description, encoding="utf-8")
        stage_reference(model, root)
        for target in targets:
            name = f"{model}{target.platform.suffix}"
            compile_binary(sources, model, root / "binaries" / target.platform.folder(fmi) / name,
                           cc=target.cc, flags=(*RELEASE_FLAGS, *target.compile_flags),
                           c_files=c_files, cache=cache, link_flags=target.link_flags(name))
        return zip_fmu(root, out_dir / f"{model}.fmu")


def zip_fmu(root: str | os.PathLike, fmu: str | os.PathLike) -> Path:
    """Zip the staged FMU folder ``root`` into ``fmu`` atomically (both FMI versions).

    The archive is written under a unique temporary name next to ``fmu`` and renamed
    over it, so a half-written FMU never stands under the final name and two builds
    into one folder do not collide.
    """
    root, fmu = Path(root), Path(fmu)
    partial = fmu.with_name(f".{fmu.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.partial")
    with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as zf:
        for path in sorted(p for p in root.rglob("*") if p.is_file()):
            zf.write(path, path.relative_to(root).as_posix())
    partial.replace(fmu)
    return fmu


def build_native_fmus(out_dir: str | os.PathLike | None = None, *,
                      cc: str | None = None, use_cache: bool = True,
                      targets: Sequence[Target] | None = None) -> list[Path]:
    """Build our native FMUs into ``<out_dir>/native/``; returns their paths
    (in the order of :func:`~vsa_embody.contract.model_names`).

    ``out_dir`` is the models folder (default :func:`vsa_embody.fmus.models_dir`),
    as for :func:`vsa_embody.fmubuild.python_fmus.build_python_fmus`; ``use_cache`` compiles
    through its cache ``<out_dir>/.build-cache`` (:mod:`vsa_embody.fmubuild.cache`);
    ``targets`` as for :func:`build_native_fmu`.
    """
    from ..fmus import models_dir
    root = models_dir(out_dir)
    return build_each(build_native_fmu, model_names("native", fmi=2), root / "native",
                      cc=cc, cache=models_cache(root, use_cache), targets=targets)


def run_jobs(jobs: Sequence[Callable[[], Path]], workers: int | None = None) -> list[Path]:
    """``[job() for job in jobs]`` on a pool of ``workers`` threads (default one per core).

    Each build job stages its sources in its own temporary folder and runs the compiler as
    a process, so threads suffice.  At the first failure the queued jobs are cancelled and
    that failure is raised once the running ones end.
    """
    workers = max(1, min(len(jobs), workers or os.cpu_count() or 1))
    with ThreadPoolExecutor(workers) as pool:
        futures = [pool.submit(job) for job in jobs]
        try:
            done, _ = wait(futures, return_when=FIRST_EXCEPTION)
        except BaseException:  # a Ctrl-C: the queued jobs are dropped too
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        failed = next((f for f in futures if f in done and f.exception() is not None), None)
        if failed is not None:
            pool.shutdown(wait=True, cancel_futures=True)
            raise failed.exception()
        return [f.result() for f in futures]


def build_each(build: Callable[..., Path], models: Sequence[str], dest: Path, *,
               cc: str | None = None, cache: CompileCache | None = None,
               targets: Sequence[Target] | None = None) -> list[Path]:
    """``[build(model, dest, cc=cc, cache=cache, targets=targets) for model in models]``
    by :func:`run_jobs`, up to one model per core at a time."""
    return run_jobs([functools.partial(build, model, dest, cc=cc, cache=cache, targets=targets)
                     for model in models])
