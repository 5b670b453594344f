"""The peers over seeds: per learner, the robot time each goal took to the criterion, zero-shot
success on boxes nobody trained on, and study 3's ratio, with 95% bootstrap intervals; the table
of ``sweep.md`` and README, and the figure of time per run against robot time.

A robot time to the criterion exists only for the seeds that met it within the budget; the table
gives how many did, and the mean over those (a lower bound on what the others would have needed).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.ticker import ScalarFormatter

from expnet.report.figures import plt, save_figure
from expnet.studies.criterion import CUT_OFF, Criterion, outcome
from expnet.studies.learners import LEARNERS
from expnet.studies.peers import STEPS
from expnet.sweep.stats import bootstrap_ci, summarise

NAMES = {key: learner.label for key, learner in LEARNERS.items()}  # the learners' own facts
COLOURS = {key: learner.colour for key, learner in LEARNERS.items()}
TIMES = ("study1_criterion_s", "study2_criterion_s", "study2_fresh_criterion_s")
SHARES = ("study2_zero_shot_frozen", "study2_zero_shot_learning", "held_out_frozen", "held_out_learning")
COLUMNS = (
    ("study1_criterion_s", "study 1: robot time to criterion (min)"),
    ("study1_last5_s", "study 1: last 5 reached runs (s)"),
    ("study2_criterion_s", "study 2's box, from study 1 (min)"),
    ("study2_fresh_criterion_s", "study 2's box, from nothing (min)"),
    ("study2_zero_shot_frozen", "study 2's box, zero-shot, frozen: reached"),
    ("study2_zero_shot_learning", "study 2's box, zero-shot, learning: reached"),
    ("held_out_frozen", "3 held-out boxes, zero-shot, frozen: reached"),
    ("held_out_learning", "3 held-out boxes, zero-shot, learning: reached"),
    ("study3_ratio", "study 3: time in view ÷ wander's"),
)


def counted_runs(doc: dict[str, Any], part: dict[str, Any], name: str = "study 1") -> list[dict[str, Any]]:
    """A learning part's runs, each knowing the part's budget (to tell a cut-off run in a file from
    before 0.8, whose runs carry no outcome)."""
    budget = doc["budget"]
    hours = budget.get(STEPS[name].hours, budget["hours"])  # a pre-0.9 budget gave every part "hours"
    return [{**r, "budget_s": hours * 3600.0} for r in part["runs"]]


def criterion_s(doc: dict[str, Any], part: dict[str, Any], name: str = "study 1") -> float | None:
    """The robot time at which the part's criterion began to hold (``expnet.studies.criterion``),
    recomputed from its runs: the same definition as the protocol that stopped it."""
    criterion = Criterion(hold=doc["budget"]["hold"])
    return criterion.streak(counted_runs(doc, part, name), part["bound_s"])[0]


def _share(boxes: list[dict[str, Any]]) -> float:
    return sum(b["reached"] for b in boxes) / sum(len(b["runs"]) for b in boxes)


def seed_row(doc: dict[str, Any], method: str) -> dict[str, float | None]:
    """One learner's numbers on one seed (``None``: a criterion not met within the budget)."""
    parts = doc["learners"][method]["parts"]
    row: dict[str, float | None] = {
        "study1_criterion_s": criterion_s(doc, parts["study 1"]),
        "study1_last5_s": Criterion().last_runs_s(counted_runs(doc, parts["study 1"])),
    }
    for name, key in (("study 2", "study2_criterion_s"), ("study 2, fresh", "study2_fresh_criterion_s")):
        if name in parts:
            row[key] = criterion_s(doc, parts[name], name)
    for reading in ("frozen", "learning"):
        if (zero := parts.get(f"study 2, zero-shot, {reading}")) is not None:
            row[f"study2_zero_shot_{reading}"] = _share([zero])
        if (held := parts.get(f"held-out, {reading}")) is not None:
            row[f"held_out_{reading}"] = _share(held["boxes"])
    if "study 3" in parts:
        row["study3_ratio"] = parts["study 3"]["ratio"]
    return row


def summarise_peers(docs: list[dict[str, Any]]) -> dict[str, Any]:
    """Per learner and number: how many seeds have it, the mean, median and 95% interval over them
    (for a robot time to the criterion: over the seeds that met it; ``met`` of ``seeds``)."""
    rng = np.random.default_rng(0)  # the bootstrap's resampling: fixed, so the summary is reproducible
    methods = [m for m in NAMES if any(m in d["learners"] for d in docs)]
    out: dict[str, Any] = {"seeds": [d["seed"] for d in docs], "budget": docs[0]["budget"] if docs else None}
    learners: dict[str, Any] = {}
    for method in methods:
        rows = [seed_row(d, method) for d in docs if method in d["learners"]]
        stats: dict[str, Any] = {}
        for key, _ in COLUMNS:
            if not any(key in r for r in rows):
                continue
            values = [r.get(key) for r in rows]
            had = [float(v) for v in values if v is not None]
            stats[key] = {**summarise(had, rng), "met": len(had), "seeds": len(values)}
        learners[method] = stats
    out["learners"] = learners
    return out


def budget_words(budget: dict[str, Any]) -> str:
    """``"10 robot h for study 1, 3 for each later part"`` (one figure when they agree)."""
    hours, later = budget["hours"], budget.get("later_hours", budget["hours"])
    if hours == later:
        return f"{hours:.3g} robot h a learning part"
    return f"{hours:.3g} robot h for study 1, {later:.3g} for each later learning part"


def _minutes(s: dict[str, Any]) -> str:
    if not s["met"]:
        return f"0/{s['seeds']} met"
    spread = f" [{s['ci_low'] / 60:.1f}, {s['ci_high'] / 60:.1f}]" if s["met"] > 1 else ""
    return f"{s['met']}/{s['seeds']} met: {s['mean'] / 60:.1f}{spread}"


def _plain(s: dict[str, Any], percent: bool) -> str:
    if not s["n"]:
        return "–"
    scale, unit = (100.0, "%") if percent else (1.0, "")
    spread = f" [{s['ci_low'] * scale:.3g}, {s['ci_high'] * scale:.3g}]" if s["n"] > 1 else ""
    return f"{s['mean'] * scale:.3g}{unit}{spread}"


def peers_table(summary: dict[str, Any]) -> list[str]:
    """The markdown table: one row per number, one column per learner (``–``: not asked of it)."""
    methods = list(summary["learners"])
    lines = [
        "| | " + " | ".join(NAMES[m] for m in methods) + " |",
        "|---|" + "---:|" * len(methods),
    ]
    for key, label in COLUMNS:
        cells = []
        for method in methods:
            s = summary["learners"][method].get(key)
            if s is None:
                cells.append("–")
            elif key in TIMES:
                cells.append(_minutes(s))
            else:
                cells.append(_plain(s, percent=key in SHARES))
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def _binned(runs: list[dict[str, Any]], edges: np.ndarray) -> np.ndarray:
    """A seed's mean time per run in each bin of robot time (by when the run ended); NaN: no run."""
    ends = np.array([r["robot_s"] for r in runs])
    times = np.array([r["time_s"] for r in runs])
    which = np.digitize(ends, edges) - 1
    return np.array(
        [times[which == k].mean() if np.any(which == k) else math.nan for k in range(len(edges) - 1)]
    )


def learning_curves(docs: list[dict[str, Any]], path: Path, bins: int = 16) -> Path:
    """Time per run against robot time (log x), studies 1 and 2 side by side: per learner the mean
    over seeds in bins of robot time and its 95% bootstrap band; the bound and 1.5× it."""
    budget_s = docs[0]["budget"]["hours"] * 3600.0 + docs[0]["budget"]["run_limit_s"]
    edges = np.geomspace(5.0, budget_s, bins + 1)
    centres = np.sqrt(edges[:-1] * edges[1:])
    rng = np.random.default_rng(0)
    # legible at a page's width (about 750 px): 10-inch wide, text 10–11 pt, the legend below both
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), sharey=True)
    panels = (("study 1", "study1", "Study 1: the beam, from nothing"),
              ("study 2", "study2", "Study 2's box, from what study 1 left"))  # fmt: skip
    for ax, (part, study, title) in zip(axes, panels, strict=True):
        for method in NAMES:
            have = [d for d in docs if method in d["learners"] and part in d["learners"][method]["parts"]]
            if not have:
                continue
            grid = np.array([
                _binned([r for r in counted_runs(d, d["learners"][method]["parts"][part], part)
                         if outcome(r) != CUT_OFF], edges)
                for d in have
            ])  # fmt: skip
            mean = np.array([np.nanmean(c) if np.any(~np.isnan(c)) else math.nan for c in grid.T])
            band = np.array([bootstrap_ci(c, rng, resamples=2000) for c in grid.T])
            ax.plot(centres, mean, "o-", ms=3, color=COLOURS[method], label=NAMES[method])
            ax.fill_between(centres, band[:, 0], band[:, 1], color=COLOURS[method], alpha=0.15, lw=0)
        bound = float(np.mean([d["bounds"][study] for d in docs]))
        ax.axhline(bound, color="0.3", lw=1, label="hand-written controller (the bound)")
        ax.axhline(
            Criterion().factor * bound, color="0.3", lw=1, ls="--", label="1.5 × the bound (the criterion)"
        )
        ax.set(xscale="log", yscale="log", xlim=(edges[0], edges[-1]))
        ax.set_xlabel("robot time spent (s)", fontsize=11)
        ax.set_title(title, fontsize=11)
        ax.tick_params(labelsize=10)
        ax.yaxis.set_major_formatter(ScalarFormatter())
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("time per run (s)", fontsize=11)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=10, frameon=False)
    fig.suptitle(f"Time per run against robot time, {len(docs)} seed{'' if len(docs) == 1 else 's'}, {budget_words(docs[0]['budget'])} "
                 "(mean and 95% bootstrap band per bin)", fontsize=11)  # fmt: skip
    fig.tight_layout(rect=(0, 0.13, 1, 1))
    return save_figure(fig, path)
