"""The peers' table and figure from ``peers.json`` files (``expnet peers``, one per seed), as
``expnet sweep --peers`` writes them into ``sweep.md``, with every seed's row beside them.

Run: python -m analyses.peers_table DIR/seed*/peers.json [--figure peers.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from expnet.studies.peer_runs import read_peers
from expnet.sweep.peers import COLUMNS, NAMES, learning_curves, peers_table, seed_row, summarise_peers


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+", type=Path)
    ap.add_argument("--figure", type=Path)
    args = ap.parse_args()
    docs = sorted((read_peers(path) for path in args.files), key=lambda d: d["seed"])
    print("\n".join(peers_table(summarise_peers(docs))))
    print()
    keys = [key for key, _ in COLUMNS]
    print("| seed, learner | " + " | ".join(keys) + " |")
    print("|---|" + "---:|" * len(keys))
    for doc in docs:
        for method in doc["learners"]:
            row = seed_row(doc, method)
            cells = ["–" if row.get(k) is None else f"{row[k]:.3g}" for k in keys]
            print(f"| {doc['seed']}, {NAMES[method]} | " + " | ".join(cells) + " |")
    if args.figure:
        print(f"\nwrote {learning_curves(docs, args.figure)}")


if __name__ == "__main__":
    main()
