"""One cell of study 3's factorial, for ``expnet sweep --study``.

Study 1 and study 2's pre-grounded runs grow the network, then study 3's pairs of trials (the EN
steering the wander, and the wander alone), all under the cell's parameters. A cell is chosen with
``--set``:

    expnet sweep --study analyses/study3_cell.py:Cell --seeds 0-29 --out CELL_DIR \
        --set avoid_handover=steer --set avoid_turn_until=slow

Its headlines per seed: the paired ratios of time in view (all, and not carried), each side's time
in view carried, and the collisions, EN − wander, in all, head-on and side on, and by who drove at
their onset (``expnet.studies.protocol.attribution``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from expnet.report.pairs import study3_ratio
from expnet.studies.engine import Part
from expnet.studies.parts import PRE, STUDY1, Paper, en_part, wander_part
from expnet.studies.protocol import DRIVERS
from expnet.studies.setup import Budget


@dataclass(frozen=True)
class Cell:
    """Studies 1, 2 (pre-grounded) and 3 under ``budget``: the parts of ``expnet reproduce`` that
    study 3 needs, and study 3's headlines."""

    budget: Budget

    def parts(self) -> list[Part]:
        trials = range(self.budget.trials)
        keep = {STUDY1, PRE, *(en_part(k) for k in trials), *(wander_part(k) for k in trials)}
        return [part for part in Paper(self.budget).parts() if part.name in keep]

    def headlines(self, outputs: dict[str, Any]) -> dict[str, float]:
        trials = range(self.budget.trials)
        en = [outputs[en_part(k)]["trial"] for k in trials]
        wander = [outputs[wander_part(k)] for k in trials]
        section = {"en": {"trials": en}, "wander": {"trials": wander}}
        out = {
            "in view, EN / wander (paired)": study3_ratio(section, trials=slice(None)),
            "in view not carried, EN / wander (paired)": study3_ratio(section, "not carried", slice(None)),
        }
        for side, runs in (("EN", en), ("wander", wander)):
            out[f"{side}: in view (s a trial)"] = sum(t["time_in_view_s"] for t in runs) / len(runs)
            out[f"{side}: in view carried (s a trial)"] = sum(t["carried_in_view_s"] for t in runs) / len(
                runs
            )
            out[f"{side}: in view touching the front (s a trial)"] = sum(
                t["attribution"]["contact_in_view_s"] for t in runs
            ) / len(runs)
            out[f"{side}: in view while the wall avoidance drove (s a trial)"] = sum(
                t["attribution"]["in_view_s"]["avoid"] for t in runs
            ) / len(runs)

        def total(runs: list[dict[str, Any]], *path: str) -> float:
            found = 0.0
            for t in runs:
                value: Any = t["attribution"]
                for key in path:
                    value = value[key]
                found += value
            return found

        out["collisions, EN − wander"] = float(
            sum(t["collisions"] for t in en) - sum(t["collisions"] for t in wander)
        )
        for kind in ("head_on_collisions", "side_collisions"):
            name = kind.replace("_collisions", "").replace("_", "-")
            out[f"{name} collisions, EN − wander"] = total(en, kind) - total(wander, kind)
        for driver in DRIVERS:
            out[f"EN's collisions begun while {driver} drove"] = total(en, "collisions", driver)
        return out
