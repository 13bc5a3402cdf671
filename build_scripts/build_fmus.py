"""Build our FMUs into models/native/ and models/python/ (or --out DIR/...).

    python build_scripts/build_fmus.py [--out DIR] [--kind native|python ...]

The same as ``vsa-embody build-fmus`` (which also rewrites the files generated from the
contract, among them the variable tables of fmu_src/INTERFACE.md).
"""

from __future__ import annotations

import sys

from vsa_embody.app.cli import main

if __name__ == "__main__":
    sys.exit(main(["build-fmus", *sys.argv[1:]]))
