"""Paste real outputs into the marked blocks of the documentation.

Replaces the text between ``<!-- NAME:start -->`` and ``<!-- NAME:end -->`` with the content
of a file, in the one page of ``docs/`` (or README.md) that holds the block NAME, e.g. the
reproduction table that ``vsa-embody reproduce`` wrote::

    python build_scripts/update_docs.py reproduction=results/reproduction.md

The blocks: ``reproduction`` (docs/reproduction.md), ``design`` and ``design-workflow``
(docs/designs.md), ``bench-sweep`` and ``estimate`` (docs/sweeps.md).  The FMU variable
tables, the ``<!-- BEGIN generated: Model -->`` blocks of fmu_src/INTERFACE.md, are written
from the contract by ``vsa-embody build-fmus`` instead.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def pages(root: Path = ROOT) -> list[Path]:
    """The documents that may hold marked blocks: README.md and docs/**/*.md."""
    return [root / "README.md", *sorted((root / "docs").rglob("*.md"))]


def _pattern(name: str) -> re.Pattern[str]:
    tag = re.escape(name)
    return re.compile(rf"(<!-- {tag}:start -->\n).*?(<!-- {tag}:end -->)", re.S)


def replace_block(text: str, name: str, content: str) -> str:
    """Return ``text`` with the marked block ``name`` replaced by ``content``."""
    pattern = _pattern(name)
    if not pattern.search(text):
        raise SystemExit(f"no block <!-- {name}:start --> ... <!-- {name}:end -->")
    return pattern.sub(lambda m: m.group(1) + content.rstrip("\n") + "\n" + m.group(2), text)


def page_of(name: str, root: Path = ROOT) -> Path:
    """The one page that holds the block ``name``; a clear error when none or several do."""
    holders = [p for p in pages(root)
               if p.is_file() and _pattern(name).search(p.read_text(encoding="utf-8"))]
    if len(holders) != 1:
        where = ", ".join(str(p.relative_to(root)) for p in holders) or "no page"
        raise SystemExit(f"block {name!r} must be in exactly one page of README.md and docs/, "
                         f"found in {where}")
    return holders[0]


def main(argv: list[str]) -> None:
    if not argv:
        raise SystemExit(__doc__)
    for arg in argv:
        name, sep, source = arg.partition("=")
        if not sep or not name or not source:
            raise SystemExit(f"expected NAME=FILE, got {arg!r}")
        page = page_of(name)
        text = replace_block(page.read_text(encoding="utf-8"), name,
                             Path(source).read_text(encoding="utf-8"))
        page.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main(sys.argv[1:])
