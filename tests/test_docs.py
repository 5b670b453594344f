"""The tutorials run (and the two-object page's spec): every ```python block of each page under docs/tutorials, in order, in one
namespace per page (a page's blocks build on each other), in an empty working folder."""

import importlib.util
import re
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parent.parent / "docs"
FENCE = re.compile(r"^```python\n(.*?)^```$", re.MULTILINE | re.DOTALL)
PAGES = [*sorted((DOCS / "tutorials").glob("*.md")), DOCS / "two-objects.md"]


def blocks(page: Path) -> list[tuple[int, str]]:
    """(line of the fence, code) of each python block of a page."""
    text = page.read_text(encoding="utf-8")
    return [(text.count("\n", 0, m.start()) + 1, m.group(1)) for m in FENCE.finditer(text)]


def test_the_collector_finds_blocks_and_their_lines(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("# t\n\n```python\nx = 1\n```\n\ntext\n\n```bash\nls\n```\n```python\ny = x + 1\n```\n")
    assert blocks(page) == [(3, "x = 1\n"), (12, "y = x + 1\n")]


spec = importlib.util.spec_from_file_location("tutorials", DOCS.parent / "tools" / "tutorials.py")
tutorials = importlib.util.module_from_spec(spec)
spec.loader.exec_module(tutorials)


@pytest.mark.parametrize("page", PAGES, ids=[p.stem for p in PAGES])
def test_a_tutorial_runs_and_prints_what_it_shows(page):
    """Every block runs, in order, as a reader's script would; a block followed by a ```text block
    prints exactly that (tools/tutorials.py writes them)."""
    assert blocks(page), f"{page.name} has no python blocks"
    outputs = tutorials.run(page)
    assert len(outputs) == len(blocks(page))
    assert tutorials.differences(page, outputs) == []


def test_a_block_that_prints_otherwise_is_named(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("```python\nprint(1 + 1)\n```\n\n```text\n3\n```\n\n```python\nx = 1\n```\n")
    outputs = tutorials.run(page)
    assert [printed for _, printed in outputs] == ["2\n", ""]
    assert tutorials.written(page, outputs).startswith("```python\nprint(1 + 1)\n```\n\n```text\n2\n```\n")


ROOT = DOCS.parent
HISTORY = re.compile(
    r"\b(?:since|before|until|in|from|as of) v?0\.\d+(?:\.\d+)?\b(?![\d.]*\s?(?:s|m|ms|px|h|%|mm|rad|Hz|kg)\b)"
    r"|\bv?0\.\d+(?:\.\d+)?'s (?:code|protocol|defaults?|simulator|data|sweep|reading|runs?)\b",
    re.IGNORECASE,
)


def history_phrases(text):
    """Each phrase of ``text`` that dates a statement by version ("since 0.5", "0.9's protocol")."""
    return [m[0] for m in HISTORY.finditer(text)]


def test_the_history_detector_finds_versions_not_quantities():
    assert history_phrases("on by default since 0.3; 0.9's protocol; before 0.13 mended it") == [
        "since 0.3",
        "0.9's protocol",
        "before 0.13",
    ]
    assert history_phrases("a turn before 0.5 s; from 0.4 m away; E_t = 0.5 until 0.9 px; γ = 0.99") == []


@pytest.mark.parametrize(
    "page", ["README.md", *sorted(p.relative_to(ROOT).as_posix() for p in DOCS.rglob("*.md"))]
)
def test_a_page_says_what_is_true_now_not_what_was_true_of_a_version(page):
    """History lives in CHANGELOG.md; a page dates a figure by the code that measured it, not a
    statement by the version it became true in."""
    text = (ROOT / page).read_text(encoding="utf-8")
    assert history_phrases(text) == [], f"{page}: dated by version; history goes to CHANGELOG.md"
