"""Every relative link and image of README.md and docs/*.md points at a file of the repository.

The README is the front door and sends its reader to docs/ for every detail, so a moved or renamed
page must not leave a dead link behind. Web addresses and in-page anchors are not checked here.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

# [text](target) and ![alt](target); the target ends at whitespace (a title) or the parenthesis.
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)[^)]*\)")
FENCE = re.compile(r"^```.*?^```", re.MULTILINE | re.DOTALL)


def relative_links(text: str) -> list[str]:
    """The link targets of a Markdown text outside fenced code blocks, without web addresses,
    mail addresses or pure anchors, and with any ``#anchor`` cut off."""
    targets = []
    for target in LINK.findall(FENCE.sub("", text)):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
            continue
        targets.append(target.split("#", 1)[0])
    return targets


def dead_links(page: Path) -> list[str]:
    """The relative link targets of ``page`` that name no existing file or folder."""
    return [
        target
        for target in relative_links(page.read_text(encoding="utf-8"))
        if not (page.parent / target).exists()
    ]


@pytest.mark.parametrize("page", PAGES, ids=lambda page: page.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves(page: Path) -> None:
    assert dead_links(page) == []


def test_the_readme_links_to_its_docs() -> None:
    targets = set(relative_links((ROOT / "README.md").read_text(encoding="utf-8")))
    for doc in ("simulation.md", "rfwr.md", "hardware.md", "results.md", "training.md"):
        assert f"docs/{doc}" in targets


def test_a_dead_link_is_found(tmp_path: Path) -> None:
    (tmp_path / "there.md").write_text("x", encoding="utf-8")
    page = tmp_path / "page.md"
    page.write_text(
        "[ok](there.md#part) ![gone](images/missing.png) [web](https://example.org/x)\n"
        "[anchor](#top) [title](there.md \"a title\")\n"
        "```\n[in code](not/checked.md)\n```\n",
        encoding="utf-8",
    )
    assert dead_links(page) == ["images/missing.png"]
