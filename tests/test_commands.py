"""The commands the pages give can be pasted: every ``expnet`` line of a bash block in README and
the docs parses (its command and flags exist; ``--help`` is appended, so nothing runs), and a network
a line reads is one that a line before it on the page writes.

Synopses (lines with ``[optional]`` parts, ``a|b`` choices or upper-case placeholders) are not
pasteable and are left out; the tutorials' Python blocks run in full (tests/test_docs.py)."""

import re
import shlex
from pathlib import Path

import pytest
from typer.testing import CliRunner

from expnet.cli import app

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
BLOCK = re.compile(r"```bash\n(.*?)```", re.S)
PLACEHOLDER = re.compile(r"[\[\]|]|\b[A-Z]{2,}\b")


def commands(page: Path) -> list[list[str]]:
    found = []
    for block in BLOCK.findall(page.read_text(encoding="utf-8")):
        for line in block.splitlines():
            line = line.split(" #")[0].strip().rstrip("&").strip()
            if line.startswith("expnet ") and not PLACEHOLDER.search(line):
                found.append(shlex.split(line)[1:])
    return found


CASES = [(page.relative_to(ROOT).as_posix(), args) for page in PAGES for args in commands(page)]


def test_the_pages_give_commands_to_check():
    assert len(CASES) >= 20


@pytest.mark.parametrize(("page", "args"), CASES, ids=[f"{p}: {' '.join(a)[:60]}" for p, a in CASES])
def test_a_pasted_command_parses(page, args):
    result = CliRunner().invoke(app, [*args, "--help"])
    assert result.exit_code == 0, f"{page}: expnet {' '.join(args)}: {result.output.strip()[-300:]}"


@pytest.mark.parametrize("page", [p for p in PAGES if commands(p)], ids=lambda p: p.name)
def test_every_network_a_command_reads_was_written_before_it(page):
    written: set[str] = set()
    for args in commands(page):
        options = dict(zip(args, [*args[1:], ""], strict=True))
        if "--network" in options:
            wanted = options["--network"]
            assert wanted in written, f"{page.name}: --network {wanted} is written by no line before it"
        if "--save-network" in options:
            written.add(options["--save-network"])
        if "--out" in options and args[0] == "reproduce":
            written |= {
                f"{options['--out']}/networks/study1.json",
                f"{options['--out']}/networks/study2.json",
            }
