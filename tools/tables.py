"""The docs' tables, written from committed data between markers in the Markdown.

    python tools/tables.py           # rewrite every table in README.md and docs/
    python tools/tables.py --check   # exit 1, naming each table that differs from its data

A table sits between ``<!-- table:NAME -->`` and ``<!-- /table:NAME -->``; everything between
is rewritten. Its data:

- ``sweep``: the 30-seed sweep, one ``results.json`` per seed in ``docs/data/sweep/``;
- ``equivalence-…``: the rule for a change that moved results (``expnet.sweep.equivalence``): the
  sweeps before and after it, each a folder of ``docs/data/`` (``EQUIVALENCE``);
- ``seed0``: the golden seed, ``tests/golden/results-seed0.json`` (what ``expnet reproduce`` gives
  under the lock, checked in CI);
- ``peers``: ``docs/data/peers/seed*.json``, one ``peers.json`` per seed;
- ``two-objects``: ``docs/data/two-objects/seed-*.json``, one two-object ``results.json`` per seed.

Each table ends with a line naming the data, the expnet version and the code that made it, and the
versions of the packages it ran on (from the files' ``environment``). tests/test_tables.py fails when
a table differs from what its data gives.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

from expnet.io.files import write_atomic
from expnet.report.paper import HEADLINES as PAPER_HEADLINES
from expnet.report.report import comparison_rows
from expnet.studies.peer_runs import read_peers
from expnet.studies.results import read_results
from expnet.sweep.equivalence import compare_sweeps, summaries, verdict
from expnet.sweep.peers import NAMES, budget_words, peers_table, seed_row, summarise_peers
from expnet.sweep.two_objects import seed_lines, summarise_two_objects, table_lines

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "docs" / "data"
SWEEP = DATA / "sweep"
PEERS = ROOT / "docs" / "data" / "peers"
TWO_OBJECTS = ROOT / "docs" / "data" / "two-objects"
GOLDEN = ROOT / "tests" / "golden" / "results-seed0.json"
FIGURES = ROOT / "docs" / "img" / "figures.json"  # tools/figures.py: each figure's data and simulator
PAGES = (ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md")))
MARK = re.compile(r"(<!-- table:(?P<name>[\w.-]+) -->\n)(?P<body>.*?)(<!-- /table:(?P=name) -->)", re.S)


@cache
def sweep_results(folder: Path = SWEEP) -> list[dict[str, Any]]:
    """A sweep's results files, each validated (a damaged one is refused in one line)."""
    return [read_results(p) for p in sorted(folder.glob("seed-*.json"))]


@cache
def peers_docs(folder: Path = PEERS) -> list[dict[str, Any]]:
    return [read_peers(p) for p in sorted(folder.glob("seed*.json"), key=lambda p: int(p.stem[4:]))]


def _seeds(seeds: list[int]) -> str:
    return (
        f"{seeds[0]}–{seeds[-1]}"
        if seeds == list(range(seeds[0], seeds[-1] + 1))
        else ", ".join(map(str, seeds))
    )


def provenance(docs: list[dict[str, Any]], what: str) -> str:
    """The line under a table: its data, and the version, code and packages that made it."""
    envs = [d.get("environment") for d in docs]
    versions = sorted({d["version"] for d in docs})
    if not all(envs):
        return f"*{what}; expnet {', '.join(versions)}; environment not recorded.*"
    codes = sorted({e["code"] for e in envs})
    packages = envs[0]["packages"]
    same = all(e["packages"] == packages for e in envs)
    shown = ", ".join(
        f"{n} {v}"
        for n, v in packages.items()
        if n in ("mujoco", "numpy", "scipy", "opencv-python-headless", "jax", "skrl")
    )
    sims = sorted({e.get("simulator", "not recorded") for e in envs})
    return (
        f"*{what}; expnet {', '.join(versions)} (code {', '.join(codes)}; simulator {', '.join(sims)}), "
        f"{envs[0]['implementation']} {envs[0]['python']}, {shown}"
        f"{'' if same else ' (versions differ between files)'}; the lock: `expnet/constraints.txt`.*"
    )


def simulators(docs: list[dict[str, Any]]) -> set[str]:
    """The simulators that made ``docs``: each file's ``environment.simulator``, or, for a file from
    before 0.15, "not recorded (expnet VERSION)"."""
    return {
        (d.get("environment") or {}).get("simulator") or f"not recorded (expnet {d['version']})" for d in docs
    }


# -- how a statistic reads ----------------------------------------------------------------------


def _g(x: float) -> str:
    return f"{x:.3g}" if abs(x) < 1000 else f"{x:,.0f}"


def cell(s: dict[str, float], kind: str) -> str:
    """A statistic over seeds as "mean [95% CI]" in its unit (``s``, ``x``, ``%``, ``n``, ``+``)."""
    if not s["n"]:
        return "–"
    scale = 100.0 if kind == "%" else 1.0
    mean, low, high = (s[k] * scale for k in ("mean", "ci_low", "ci_high"))
    if kind == "+":
        return f"{mean:+.3g} [{low:+.3g}, {high:+.3g}]"
    unit = {"s": " s", "x": "×", "%": "%", "n": ""}[kind]
    return f"{_g(mean)}{unit} [{_g(low)}, {_g(high)}]"


@cache
def sweep_stats() -> dict[str, dict[str, float]]:
    """Every headline over the sweep's seeds, as ``expnet sweep`` summarises them (the same fixed
    resampling), computed once for all the tables."""
    return summaries(sweep_results())


# -- the tables ---------------------------------------------------------------------------------

HEADLINES = tuple(
    (h.key, h.label, h.paper.text, h.unit) for h in PAPER_HEADLINES
)  # (key, label, paper's, unit)


def headline_table(results: list[dict[str, Any]], stats: dict[str, dict[str, float]]) -> list[str]:
    seeds = [r["seed"] for r in results]
    lines = [f"| quantity | paper | ours, seeds {_seeds(seeds)} |", "|---|---|---|"]
    lines += [f"| {label} | {paper} | {cell(stats[key], unit)} |" for key, label, paper, unit in HEADLINES]
    return [*lines, "", provenance(results, f"{len(seeds)} seeds, the full protocol, `docs/data/sweep/`")]


STUDY3 = (  # (label, EN's headline, wander's headline, unit)
    ("time with the object in view, per trial", "study3_en_in_view_s", "study3_wander_in_view_s", "s"),
    ("of it carried (the object held between the paddles), per trial", "study3_en_carried_s",
     "study3_wander_carried_s", "s"),
    ("carries, in 3 trials", "study3_en_carries", "study3_wander_carries", "n"),
    ("front-on collisions, in 3 trials", "study3_en_collisions", "study3_wander_collisions", "n"),
)  # fmt: skip
EXITS = (
    ("backing away", "study3_backward_exits"),
    ("driving forward", "study3_forward_exits"),
    ("turning", "study3_turn_exits"),
)


def study3_table(results: list[dict[str, Any]], stats: dict[str, dict[str, float]]) -> list[str]:
    lines = ["| study 3, 3 pairs of 5-minute trials | EN | wander alone |", "|---|---|---|"]
    lines += [f"| {label} | {cell(stats[a], u)} | {cell(stats[b], u)} |" for label, a, b, u in STUDY3]
    for how, key in EXITS:
        lines.append(
            f"| the EN's exits {how}, per trial; the share that lasted 2 s | "
            f"{cell(stats[key], 'n')}; {cell(stats[key + '_lasting'], '%')} | – |"
        )
    lines.append(
        "| best action at an edge experience leaves by the nearest edge (study 2's network) | "
        f"{cell(stats['study3_nearest_edge_share'], '%')} | – |"
    )
    return [*lines, "", provenance(results, f"{len(results)} seeds, `docs/data/sweep/`")]


EQUIVALENCE = {  # a change that moved results: its table, (the sweep before it, the sweep after it)
    "equivalence-10ms": ("step-5ms", "step-10ms"),  # a 10 ms physics step against 5 ms, not adopted
}


def equivalence_table(before: str, after: str) -> list[str]:
    """The rule's table for one change: every headline over the seeds both sweeps hold (a change
    found wanting may have stopped short of 30), before and after it."""
    a, b = sweep_results(DATA / before), sweep_results(DATA / after)
    both = {r["seed"] for r in a} & {r["seed"] for r in b}
    a, b = [r for r in a if r["seed"] in both], [r for r in b if r["seed"] in both]
    rows = compare_sweeps(a, b, [key for key, *_ in HEADLINES])
    lines = [
        f"| headline | before (`{before}`) | after (`{after}`) | after's mean in before's interval "
        "| before's in after's | conclusion |",
        "|---|---|---|---|---|---|",
    ]
    for row, (_, label, _, unit) in zip(rows, HEADLINES, strict=True):
        said = row.conclusion_before
        if said != row.conclusion_after:
            said = f"{row.conclusion_before} → {row.conclusion_after}"
        lines.append(
            f"| {label} | {cell(row.before, unit)} | {cell(row.after, unit)} | "
            f"{'yes' if row.after_in_before else '**no**'} | {'yes' if row.before_in_after else '**no**'} | "
            f"{said or '–'} |"
        )
    seeds = _seeds([r["seed"] for r in a])
    return [
        *lines,
        "",
        f"**{verdict(rows)}** (seeds {seeds}).",
        "",
        provenance(a, f"before: `docs/data/{before}/`"),
        "",
        provenance(b, f"after: `docs/data/{after}/`"),
    ]


def seed0_table(golden: dict[str, Any]) -> list[str]:
    lines = ["| quantity | paper | ours, seed 0 |", "|---|---|---|"]
    lines += [f"| {q} | {p} | {o} |" for q, p, o in comparison_rows(golden)]
    return [
        *lines,
        "",
        provenance([golden], "`expnet reproduce --seed 0`, `tests/golden/results-seed0.json`"),
    ]


def peers_summary_table(docs: list[dict[str, Any]], folder: Path = PEERS) -> list[str]:
    where = folder.relative_to(ROOT).as_posix()
    what = f"seeds {_seeds([d['seed'] for d in docs])}, {budget_words(docs[0]['budget'])}, `{where}/`"
    return [*peers_table(summarise_peers(docs)), "", provenance(docs, what)]


PER_SEED = (
    ("study1_criterion_s", "study 1 to criterion (min)", 1 / 60),
    ("study1_last5_s", "study 1, last 5 reached (s)", 1.0),
    ("study2_criterion_s", "study 2 from study 1 (min)", 1 / 60),
    ("study2_fresh_criterion_s", "study 2 from nothing (min)", 1 / 60),
    ("held_out_frozen", "held-out reached, frozen", 100.0),
    ("held_out_learning", "held-out reached, learning", 100.0),
    ("study3_ratio", "study 3, in view ÷ wander's", 1.0),
)


def peers_seed_table(docs: list[dict[str, Any]]) -> list[str]:
    lines = ["| learner | seed | " + " | ".join(label for _, label, _ in PER_SEED) + " |",
             "|---|---:|" + "---:|" * len(PER_SEED)]  # fmt: skip
    for method, name in NAMES.items():
        for d in docs:
            if method not in d["learners"]:
                continue
            row = seed_row(d, method)
            cells = []
            for key, _, scale in PER_SEED:
                v = row.get(key)
                if key not in row:
                    cells.append("–")
                elif v is None or (isinstance(v, float) and math.isnan(v)):
                    cells.append("not met" if key.endswith("criterion_s") else "–")
                else:
                    cells.append(f"{v * scale:.3g}{'%' if scale == 100.0 else ''}")
            lines.append(f"| {name} | {d['seed']} | " + " | ".join(cells) + " |")
    return [*lines, "", provenance(docs, "`docs/data/peers/`")]


def two_objects_table(lines: Callable[[dict[str, Any]], list[str]] = table_lines) -> list[str]:
    """The two-object study over its committed seeds (``expnet sweep --two-objects``): its
    statistics over seeds, or (``lines=seed_lines``) each seed's numbers."""
    docs = [read_results(p) for p in sorted(TWO_OBJECTS.glob("seed-*.json"))]
    if not docs:
        return ["*No seed of the two-object study is committed yet (`docs/data/two-objects/`).*"]
    from expnet.core.params import Params

    summary = summarise_two_objects([{"seed": d["seed"], "results": d} for d in docs], False, Params())
    what = f"{len(docs)} seeds, `expnet sweep --two-objects`, `docs/data/two-objects/`"
    return [*lines(summary), "", provenance(docs, what)]


def dqn_settings_table() -> list[str]:
    """The DQNs' settings (``expnet.peers.dqn.DQNSettings``) and each one's source."""
    from dataclasses import fields

    from expnet.peers.dqn import SOURCES, DQNSettings

    chosen = DQNSettings()
    rows = ["| setting | value | source |", "|---|---|---|"]
    for f in fields(chosen):
        value = getattr(chosen, f.name)
        shown = (
            " × ".join(map(str, value))
            if isinstance(value, tuple)
            else f"{value:g}"
            if isinstance(value, float)
            else value
        )
        rows.append(f"| `{f.name}` | {shown} | {SOURCES[f.name]} |")
    lag = chosen.target_lag_frames
    return [
        *rows,
        "",
        f"*`expnet.peers.dqn.DQNSettings()`: {chosen.updates_per_frame:g} gradient steps a frame, the target's lag {lag:g} frames.*",
    ]


TABLES: dict[str, Callable[[], list[str]]] = {
    "dqn-settings": dqn_settings_table,
    "headlines": lambda: headline_table(sweep_results(), sweep_stats()),
    "study3": lambda: study3_table(sweep_results(), sweep_stats()),
    "seed0": lambda: seed0_table(read_results(GOLDEN)),
    "peers": lambda: peers_summary_table(peers_docs()),
    "peers-per-seed": lambda: peers_seed_table(peers_docs()),
    "two-objects": two_objects_table,
    "two-objects-per-seed": lambda: two_objects_table(seed_lines),
    **{name: (lambda pair=pair: equivalence_table(*pair)) for name, pair in EQUIVALENCE.items()},
}


DATA_OF: dict[str, Callable[[], list[dict[str, Any]]]] = {
    "headlines": sweep_results,
    "study3": sweep_results,
    "seed0": lambda: [read_results(GOLDEN)],
    "peers": peers_docs,
    "peers-per-seed": peers_docs,
    "two-objects": lambda: [read_results(p) for p in sorted(TWO_OBJECTS.glob("seed-*.json"))],
    "two-objects-per-seed": lambda: [read_results(p) for p in sorted(TWO_OBJECTS.glob("seed-*.json"))],
}
"""Each table's data, for ``page_simulators``; the equivalence tables compare two simulators on
purpose and are left out."""


def page_simulators() -> dict[Path, set[str]]:
    """Each page with generated tables or figures, and the simulators their data came from: a
    table's from its files' ``environment``, a figure's as ``docs/img/figures.json`` records it
    (``tools/figures.py``)."""
    found: dict[Path, set[str]] = {}
    cache: dict[str, set[str]] = {}
    manifest = json.loads(FIGURES.read_text(encoding="utf-8")) if FIGURES.exists() else {}
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for match in MARK.finditer(text):
            name = match["name"]
            if name in DATA_OF:
                if name not in cache:
                    cache[name] = simulators(DATA_OF[name]())
                found.setdefault(page, set()).update(cache[name])
        for target in re.findall(r"!\[[^\]]*\]\(([^)\s]+)", text):
            where = (page.parent / target).resolve()
            entry = manifest.get(where.relative_to(ROOT).as_posix()) if where.is_relative_to(ROOT) else None
            if entry is not None:
                found.setdefault(page, set()).update(entry["simulators"] or ["not recorded"])
    return found


def rewrite(text: str, made: dict[str, str]) -> str:
    """``text`` with every marked table's body replaced by its data's."""

    def body(match: re.Match[str]) -> str:
        name = match["name"]
        if name not in TABLES:
            raise SystemExit(f"unknown table {name!r}: one of {', '.join(TABLES)}")
        if name not in made:
            made[name] = "\n".join(TABLES[name]()) + "\n"
        return match[1] + made[name] + match[4]

    return MARK.sub(body, text)


def stale_pages() -> list[tuple[Path, str]]:
    """Each page whose tables differ from their data, with its text as the data gives it."""
    made: dict[str, str] = {}
    changed = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        new = rewrite(text, made)
        if new != text:
            changed.append((page, new))
    return changed


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only say which pages differ from their data")
    parser.add_argument(
        "--simulators",
        action="store_true",
        help="say which simulators each page's data came from; fail on two",
    )
    args = parser.parse_args()
    if args.simulators:
        mixed = 0
        for page, sims in page_simulators().items():
            one = len(sims) == 1 and not next(iter(sims)).startswith("not recorded")
            mixed += not one
            print(
                f"{page.relative_to(ROOT)}: {'one simulator' if one else 'MIXED'}: {', '.join(sorted(sims))}"
            )
        return 1 if mixed else 0
    changed = stale_pages()
    for page, new in changed:
        if args.check:
            print(f"{page.relative_to(ROOT)}: a table differs from its data (python tools/tables.py)")
        else:
            write_atomic(page, new)
            print(f"rewrote {page.relative_to(ROOT)}")
    if not changed:
        print("every generated table matches its committed data")
    return 1 if args.check and changed else 0


if __name__ == "__main__":
    sys.exit(main())
