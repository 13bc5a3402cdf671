#!/usr/bin/env python3
"""Build the native C FMUs into models/native/ (or --out).

A thin wrapper of :func:`vsa_embody.native.build_native_fmus`; the CLI
command ``vsa-embody build-fmus`` is meant to call the same function.
"""

from __future__ import annotations

import argparse
import sys

from vsa_embody.native import NativeBuildError, build_native_fmus


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="models/native", help="output folder (models/native)")
    parser.add_argument("--cc", default=None, help="C compiler (default: $CC or cc)")
    args = parser.parse_args(argv)
    try:
        paths = build_native_fmus(args.out, cc=args.cc)
    except NativeBuildError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    for path in paths:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
