"""Regenerate the generated parts of README.md from real outputs.

Replaces the text between ``<!-- NAME:start -->`` and ``<!-- NAME:end -->``
with the content of a file, e.g. the reproduction table that
``vsa-embody reproduce`` wrote::

    python build_scripts/update_readme.py reproduction=results/reproduction.md

(The FMU variable tables, ``<!-- BEGIN generated: Model -->`` blocks, are written from the
contract by ``vsa-embody build-fmus``.)
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def replace_block(text: str, name: str, content: str) -> str:
    """Return ``text`` with the marked block ``name`` replaced by ``content``."""
    tag = re.escape(name)
    pattern = re.compile(rf"(<!-- {tag}:start -->\n).*?(<!-- {tag}:end -->)", re.S)
    if not pattern.search(text):
        raise SystemExit(f"README.md has no block <!-- {name}:start --> ... <!-- {name}:end -->")
    return pattern.sub(lambda m: m.group(1) + content.rstrip("\n") + "\n" + m.group(2), text)


def main(argv: list[str]) -> None:
    if not argv:
        raise SystemExit(__doc__)
    text = README.read_text(encoding="utf-8")
    for arg in argv:
        name, _, path = arg.partition("=")
        text = replace_block(text, name, Path(path).read_text(encoding="utf-8"))
    README.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main(sys.argv[1:])
