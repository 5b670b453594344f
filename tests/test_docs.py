"""The tutorials run (and the two-object page's spec): every ```python block of each page under docs/tutorials, in order, in one
namespace per page (a page's blocks build on each other), in an empty working folder."""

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


@pytest.mark.parametrize("page", PAGES, ids=[p.stem for p in PAGES])
def test_a_tutorial_runs(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    found = blocks(page)
    assert found, f"{page.name} has no python blocks"
    namespace: dict = {"__name__": "__main__"}  # as a reader's script would run
    for line, code in found:
        try:
            exec(compile(code, f"{page.name}:{line}", "exec"), namespace)
        except Exception as err:
            raise AssertionError(f"{page.relative_to(DOCS)}, the block at line {line}: {err!r}") from err
