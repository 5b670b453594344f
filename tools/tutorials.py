"""What the tutorials' code prints, written under each block that prints, and the check of it.

    python tools/tutorials.py           # run every tutorial; write each block's output below it
    python tools/tutorials.py --check   # exit 1 naming each block whose output differs

A tutorial's ```python blocks run in order in one namespace, in an empty folder (as
tests/test_docs.py runs them). A block that prints is followed by a ```text block holding what it
printed; ``--check`` (and tests/test_docs.py) fail when the code prints something else.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import re
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGES = [
    *sorted((ROOT / "docs" / "tutorials").glob("*.md")),
    ROOT / "docs" / "two-objects.md",
]  # as tests/test_docs.py
BLOCK = re.compile(r"^```python\n(?P<code>.*?)^```\n(?:\n```text\n(?P<printed>.*?)^```\n)?", re.M | re.S)


def run(page: Path) -> list[tuple[re.Match[str], str]]:
    """Each python block of ``page`` with what it printed, run in order in an empty folder."""
    found = []
    namespace: dict[str, object] = {"__name__": "__main__"}
    text = page.read_text(encoding="utf-8")
    here = Path.cwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        try:
            for match in BLOCK.finditer(text):
                line = text.count("\n", 0, match.start()) + 1
                out = io.StringIO()
                with contextlib.redirect_stdout(out):
                    exec(compile(match["code"], f"{page.name}:{line}", "exec"), namespace)
                found.append((match, out.getvalue()))
        finally:
            os.chdir(here)
    return found


def written(page: Path, outputs: list[tuple[re.Match[str], str]]) -> str:
    """The page's text with each printing block's ```text block set to what it printed."""
    text, parts, at = page.read_text(encoding="utf-8"), [], 0
    for match, printed in outputs:
        parts.append(text[at : match.end("code") + len("```\n")])
        if printed:
            parts.append(f"\n```text\n{printed}```\n")
        at = match.end()
    return "".join(parts) + text[at:]


def differences(page: Path, outputs: list[tuple[re.Match[str], str]]) -> list[str]:
    """One line per block whose ```text block is not what it printed."""
    text = page.read_text(encoding="utf-8")
    found = []
    for match, printed in outputs:
        if (match["printed"] or "") != printed:
            line = text.count("\n", 0, match.start()) + 1
            where = page.relative_to(ROOT) if page.is_relative_to(ROOT) else page
            found.append(f"{where}, the block at line {line}: prints {printed!r}")
    return found


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only say which blocks print otherwise")
    args = parser.parse_args()
    bad = []
    for page in PAGES:
        outputs = run(page)
        if args.check:
            bad += differences(page, outputs)
        elif differences(page, outputs):
            page.write_text(written(page, outputs), encoding="utf-8")
            print(f"wrote what {page.relative_to(ROOT)} prints")
    for line in bad:
        print(line)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
