"""Build our FMUs into models/native/ and models/python/ (or --out DIR/...).

    python build_scripts/build_fmus.py [--out DIR] [--kind native|python ...] [--docs FILE]

The same as ``vsa-embody build-fmus``; ``--docs`` also regenerates the variable tables of
docs/fmus.md from the built model descriptions.
"""

from __future__ import annotations

import sys

from vsa_embody.app.cli import main

if __name__ == "__main__":
    sys.exit(main(["build-fmus", *sys.argv[1:]]))
