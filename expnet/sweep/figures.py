"""Interval plots over seeds: time-per-run curves with 95% bands (Figs. 6–8 over seeds) and the
headlines with their bootstrap intervals."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from matplotlib.ticker import MaxNLocator

from expnet.report.figures import plt, save_figure

STYLE = {
    "en_study1": ("EN", "#08519c"),
    "q_study1": ("Q-learning", "#d94801"),
    "en_study2_pregrounded": ("EN, network from study 1", "#08519c"),
    "en_study2_fresh": ("EN, empty network", "#6baed6"),
    "q_study2_switched": ("Q-learning, table from study 1", "#d94801"),
    "q_study2_fresh": ("Q-learning, empty table", "#fdae6b"),
}


def study_bands(
    summary: dict[str, Any], keys: list[str], title: str, path: Path, reference: dict[str, Any] | None = None
) -> Path:
    """Mean time per run over seeds with its 95% band, one line per key of ``summary["bands"]``."""
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for key in keys:
        band = summary["bands"].get(key)
        if not band:
            continue
        label, colour = STYLE[key]
        runs = range(1, len(band["mean"]) + 1)
        ax.plot(runs, band["mean"], "o-", ms=3, color=colour, label=label)
        ax.fill_between(runs, band["ci_low"], band["ci_high"], color=colour, alpha=0.2, lw=0)
    if reference and reference.get("mean") is not None:
        ax.axhspan(reference["ci_low"], reference["ci_high"], color="0.6", alpha=0.25, lw=0)
        ax.axhline(reference["mean"], color="0.4", ls="--", lw=1, label="random exploration (mean, 95% CI)")
    ax.set(xlabel="run", ylabel="time to goal (s)", title=f"{title} — {len(summary['seeds'])} seeds")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.legend(fontsize=8, frameon=False)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


GROUPS = [
    ("time to goal (s)", ["study1_random_s", "study1_grounded_s", "q_study1_last5_s"],
     ["random", "EN grounded", "Q last 5"]),
    ("study 2, time per run (s)", ["study2_pregrounded_s", "study2_fresh_first10_s", "q_study2_switched_s", "q_study2_fresh_first10_s"],
     ["EN pre-grounded", "EN fresh (first 10)", "Q switched", "Q fresh (first 10)"]),
    ("study 3, time in view (s)", ["study3_en_in_view_s", "study3_wander_in_view_s", "q_study3_in_view_s"],
     ["EN", "wander", "Q"]),
    ("study 3, front-on collisions", ["study3_en_collisions", "study3_wander_collisions", "q_study3_collisions"],
     ["EN", "wander", "Q"]),
]  # fmt: skip


def headline_intervals(summary: dict[str, Any], path: Path) -> Path:
    """Each headline's mean (dot) and 95% bootstrap interval (bar), in four panels."""
    fig, axes = plt.subplots(1, len(GROUPS), figsize=(13, 3.4))
    stats = summary["headlines"]
    for ax, (ylabel, keys, names) in zip(axes, GROUPS, strict=True):
        shown = [(k, n) for k, n in zip(keys, names, strict=True) if stats.get(k, {}).get("mean") is not None]
        for x, (k, _) in enumerate(shown):
            s = stats[k]
            colour = (
                "#d94801" if k.startswith("q_") else "0.45" if "random" in k or "wander" in k else "#08519c"
            )
            ax.errorbar(
                x, s["mean"], yerr=[[s["mean"] - s["ci_low"]], [s["ci_high"] - s["mean"]]],
                fmt="o", color=colour, capsize=4,
            )  # fmt: skip
        ax.set_xticks(range(len(shown)), [n for _, n in shown], rotation=25, ha="right", fontsize=8)
        ax.set_title(ylabel, fontsize=9)
        ax.set_xlim(-0.6, len(shown) - 0.4)
        ax.set_ylim(bottom=0)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(f"Means over {len(summary['seeds'])} seeds with 95% bootstrap intervals", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)
