"""The docs' tables come from committed data: each is what tools/tables.py makes of its data, and no
results table in README or the results pages sits outside the generated blocks."""

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("tables", ROOT / "tools" / "tables.py")
tables = importlib.util.module_from_spec(spec)
spec.loader.exec_module(tables)

RESULTS_PAGES = ("README.md", "docs/paper.md", "docs/index.md", "docs/two-objects.md")


def test_every_table_is_what_its_data_gives():
    stale = [str(page.relative_to(ROOT)) for page, _ in tables.stale_pages()]
    assert not stale, f"tables differ from their data in {stale}: python tools/tables.py"


@pytest.mark.parametrize("page", RESULTS_PAGES)
def test_no_table_of_numbers_outside_the_generated_blocks(page):
    text = (ROOT / page).read_text(encoding="utf-8")
    outside = tables.MARK.sub("", text)
    measured = re.compile(r"\d\.\d|\d\s?(s|%|×)(?![\w-])")  # a decimal, or a number in seconds, % or ×
    rows = [line for line in outside.splitlines() if line.startswith("|") and measured.search(line)]
    assert not rows, f"{page}: a table with numbers typed by hand: {rows[0]}"


def test_every_block_names_a_known_table_and_every_table_is_on_a_page():
    names = set()
    for page in tables.PAGES:
        names |= {m["name"] for m in tables.MARK.finditer(page.read_text(encoding="utf-8"))}
    assert names == set(tables.TABLES)


def test_a_statistic_reads_as_mean_and_interval_in_its_unit():
    s = {"n": 30, "mean": 1.5, "median": 1.4, "ci_low": 1.25, "ci_high": 1.8}
    assert tables.cell(s, "x") == "1.5× [1.25, 1.8]"
    assert tables.cell(s, "s") == "1.5 s [1.25, 1.8]"
    assert tables.cell({**s, "mean": 0.823, "ci_low": 0.79, "ci_high": 0.845}, "%") == "82.3% [79, 84.5]"
    assert tables.cell({**s, "mean": -2.0, "ci_low": -4.5, "ci_high": 0.25}, "+") == "-2 [-4.5, +0.25]"
    assert tables.cell({**s, "n": 0}, "x") == "–"


def test_a_block_is_rewritten_between_its_markers_only():
    text = "before\n<!-- table:seed0 -->\nold\n<!-- /table:seed0 -->\nafter\n"
    made = {"seed0": "new\n"}
    assert tables.rewrite(text, made) == "before\n<!-- table:seed0 -->\nnew\n<!-- /table:seed0 -->\nafter\n"


def test_a_pages_simulators_are_those_its_tables_data_name():
    """Files since 0.15 name their simulator; older ones are "not recorded", by version; the
    seed-0 table's is the golden file's."""
    new = {"version": "0.15.0", "environment": {"simulator": "abc"}}
    old = {"version": "0.12.0", "environment": {"code": "x"}}
    assert tables.simulators([new, new, old]) == {"abc", "not recorded (expnet 0.12.0)"}
    golden = tables.read_results(tables.GOLDEN)["environment"]["simulator"]
    assert golden in tables.page_simulators()[ROOT / "docs" / "paper.md"]


def test_no_page_shows_data_from_two_recorded_simulators():
    """A page's tables and figures come from one simulator. Data from before the fingerprint was
    recorded ("not recorded") are the old runs being made again; two fingerprints on one page are a
    page made from two simulators."""
    for page, sims in tables.page_simulators().items():
        recorded = sorted(s for s in sims if not s.startswith("not recorded"))
        assert len(recorded) <= 1, f"{page.relative_to(ROOT)}: data from {', '.join(recorded)}"


def test_the_front_page_comes_from_one_simulator():
    """README's tables and figures all come from one recorded simulator: none from before the
    fingerprint was recorded."""
    sims = tables.page_simulators()[tables.ROOT / "README.md"]
    assert len(sims) == 1 and not next(iter(sims)).startswith("not recorded"), sorted(sims)
