"""``vsa-embody build-fmus``: its flags and its runner (the build is :mod:`vsa_embody.fmubuild`)."""

from __future__ import annotations

import argparse
import sys

from ..errors import ProblemError
from .io import check_output_dir


def create_command_parser(sub) -> None:
    p = sub.add_parser("build-fmus", help="build our FMUs (native C and pythonfmu)")
    p.add_argument("--out", metavar="DIR", help="models folder (default $VSA_EMBODY_MODELS "
                   "or the project's models/); FMUs go to DIR/native/ and DIR/python/")
    p.add_argument("--kind", nargs="+", choices=("native", "python"),
                   default=["native", "python"], help="which kinds to build (both)")
    p.add_argument("--no-generate", dest="generate", action="store_false",
                   help="do not rewrite the files generated from the contract (C headers, "
                        "variable tables of fmu_src/INTERFACE.md, stale "
                        "golden results)")
    p.add_argument("--platform", nargs="+", metavar="NAME", default=["all"],
                   help="platforms the native FMUs carry binaries for: 'all' (default: every "
                        "platform whose toolchain is present; the others are listed as "
                        "skipped), 'host', or FMI 3.0 tuples x86_64-linux, aarch64-linux, "
                        "x86_64-windows, x86_64-darwin, aarch64-darwin (see "
                        "docs/native-fmus.md)")
    p.add_argument("--dist", metavar="DIR",
                   help="also write the compatibility-information tree of the native FMUs "
                        "(FMI cross-check layout: DIR/fmus/<2.0|3.0>/cs/<platform>/vsa-embody/"
                        "<version>/<Model>/ with the FMU, <Model>_ref.csv, <Model>_in.csv, "
                        "<Model>_ref.opt, ReadMe.md)")
    p.add_argument("--no-cache", dest="cache", action="store_false",
                   help="compile everything, neither reading nor writing the compile cache "
                        "DIR/.build-cache (see docs/native-fmus.md)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..fmubuild import build_fmus
    from ..fmubuild.generate import write_generated
    from ..fmus import models_dir

    def log(line: str) -> None:
        print(line, file=sys.stderr, flush=True)

    if args.out is not None:
        check_output_dir(args.out, "--out")
    if args.dist is not None:
        check_output_dir(args.dist, "--dist")
        if "native" not in args.kind:
            raise ProblemError("--dist writes the native FMUs' tree: add native to --kind")
    targets = None
    if "native" in args.kind:
        from ..fmubuild.platforms import resolve
        targets, skipped = resolve(args.platform)
        log("native binaries for: " + ", ".join(t.name for t in targets))
        for name, why in skipped.items():
            log(f"skipped platform {name}: {why}")
    if "python" in args.kind:
        from ..fmubuild.python_fmus import forwarder_gaps
        for folder, why in forwarder_gaps().items():
            log(f"pythonfmu binaries/{folder} stay pythonfmu's own, which crash on a NULL "
                f"component: {why}")
    if args.generate:
        from ..fmubuild.golden import write_golden
        for path in write_generated():
            log(f"regenerated {path}")
        for path in write_golden():
            log(f"wrote golden {path}")
    built = build_fmus(args.out, kinds=args.kind, log=log, use_cache=args.cache,
                       targets=targets)
    for paths in built.values():
        for path in paths:
            print(path)
    if args.dist is not None:
        from ..fmubuild.reference import write_dist
        folders = write_dist(models_dir(args.out), args.dist)
        log(f"wrote the cross-check tree of {len(folders)} FMU/platform pairs into {args.dist}")
    if args.out is None:
        log(f"(models folder {models_dir()})")
    return 0
