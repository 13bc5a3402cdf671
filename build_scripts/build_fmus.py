"""Build the pythonfmu FMUs into models/python/ (or --out DIR/python/).

    python build_scripts/build_fmus.py [--out DIR] [--docs docs/fmus.md]

The same as ``vsa-embody build-fmus``; ``--docs`` also regenerates the variable tables of
docs/fmus.md from the built model descriptions.
"""

from __future__ import annotations

import argparse
import sys

from vsa_embody.errors import VsaError
from vsa_embody.fmus import build_python_fmus, update_docs


def main(argv: list[str] | None = None) -> int:
    """Parse the arguments, build, print the FMUs' paths."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=None,
                        help="models folder (default: $VSA_EMBODY_MODELS or ./models)")
    parser.add_argument("--docs", default=None,
                        help="Markdown file whose generated variable tables to refresh")
    args = parser.parse_args(argv)
    try:
        paths = build_python_fmus(args.out)
        for path in paths:
            print(path)
        if args.docs and update_docs(args.docs, paths):
            print(f"updated {args.docs}")
    except VsaError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
