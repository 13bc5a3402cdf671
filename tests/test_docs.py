"""The documentation: each marked block that ``build_scripts/update_docs.py`` pastes real
output into is in exactly one page, the paste replaces only that block, and every relative
link of README.md, CHANGELOG.md and docs/ reaches an existing file and heading."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Each pasted block and the page that holds it.
BLOCKS = {
    "reproduction": "docs/reproduction.md",
    "design": "docs/designs.md",
    "design-workflow": "docs/designs.md",
    "bench-sweep": "docs/sweeps.md",
    "estimate": "docs/sweeps.md",
}


def _update_docs():
    spec = importlib.util.spec_from_file_location("update_docs",
                                                  ROOT / "build_scripts" / "update_docs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("name", sorted(BLOCKS))
def test_each_block_is_in_its_one_page(name):
    assert _update_docs().page_of(name).relative_to(ROOT).as_posix() == BLOCKS[name]


def test_paste_replaces_only_the_named_block(tmp_path):
    update_docs = _update_docs()
    (tmp_path / "docs").mkdir()
    page = tmp_path / "docs" / "page.md"
    page.write_text("a\n<!-- x:start -->\nold\n<!-- x:end -->\nb\n<!-- y:start -->\nkeep\n"
                    "<!-- y:end -->\n", encoding="utf-8")
    assert update_docs.page_of("x", tmp_path) == page
    text = update_docs.replace_block(page.read_text(encoding="utf-8"), "x", "new\n")
    assert text == ("a\n<!-- x:start -->\nnew\n<!-- x:end -->\nb\n<!-- y:start -->\nkeep\n"
                    "<!-- y:end -->\n")
    with pytest.raises(SystemExit, match="'z' must be in exactly one page"):
        update_docs.page_of("z", tmp_path)


def _slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _anchors(page: Path) -> set[str]:
    found: set[str] = set()
    seen: dict[str, int] = {}
    fenced = False
    for line in page.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            fenced = not fenced
        heading = None if fenced else re.match(r"#{1,6}\s+(.*)", line)
        if heading:
            slug = _slug(heading.group(1))
            found.add(f"{slug}-{seen[slug]}" if slug in seen else slug)
            seen[slug] = seen.get(slug, 0) + 1
    return found


def _pages() -> list[Path]:
    return [ROOT / "README.md", ROOT / "CHANGELOG.md", ROOT / "fmu_src" / "INTERFACE.md",
            *sorted((ROOT / "docs").rglob("*.md"))]


@pytest.mark.parametrize("page", _pages(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_relative_links_resolve(page):
    text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
    broken = []
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"[a-z]+:", target):
            continue
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists():
            broken.append(f"{target}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
            broken.append(f"{target}: no heading #{anchor}")
    assert not broken, broken
