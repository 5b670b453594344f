"""The two-object page's figure, from its committed seeds.

    python tools/two_objects_figure.py

Writes docs/img/two-objects.png from docs/data/two-objects/seed-*.json (what ``expnet sweep
--two-objects`` writes as two-objects.png, over the committed seeds).
"""

from __future__ import annotations

from pathlib import Path

from expnet.core.params import Params
from expnet.studies.results import read_results
from expnet.sweep.two_objects import figure, summarise_two_objects

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    docs = [read_results(p) for p in sorted((ROOT / "docs" / "data" / "two-objects").glob("seed-*.json"))]
    summary = summarise_two_objects([{"seed": d["seed"], "results": d} for d in docs], False, Params())
    path = figure(summary, ROOT / "docs" / "img" / "two-objects.png")
    print(f"wrote {path.relative_to(ROOT)} ({len(docs)} seeds)")


if __name__ == "__main__":
    main()
