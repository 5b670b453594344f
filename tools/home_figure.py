"""The home page's figure: Figure 5 of a reproduce run's study-1 networks, without the per-experience
labels (unreadable at page width).

    python tools/home_figure.py RUN_DIR      # e.g. the folder of expnet reproduce --seed 0

Writes docs/img/fig5_networks.png from RUN_DIR/networks/study1_run01.json, _run05 and _run20.
"""

from __future__ import annotations

import sys
from pathlib import Path

from expnet.core.goals import goal
from expnet.io.network_file import load
from expnet.report.figures import figure5

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    if len(sys.argv) != 2 or not Path(sys.argv[1]).is_dir():
        print("usage: python tools/home_figure.py RUN_DIR (a folder expnet reproduce wrote)", file=sys.stderr)
        return 2
    run = Path(sys.argv[1])
    networks = [(f"after run {k}", load(run / "networks" / f"study1_run{k:02d}.json")) for k in (1, 5, 20)]
    path = figure5(networks, goal(haptic=True), ROOT / "docs" / "img" / "fig5_networks.png", labels=False)
    print(f"wrote {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
