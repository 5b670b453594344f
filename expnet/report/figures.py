"""The paper's figures drawn again from our results: Fig. 5 (networks), Figs. 6–8 (time per run,
exploring and following), Figs. 9–10 (time in view and collisions per trial, EN vs wander)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only, never a window
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes

from expnet.core.goals import GoalLike
from expnet.core.network import ExperienceNetwork
from expnet.core.planning import plan

IMAGE_W, IMAGE_H = 320, 240
EXPLORE, FOLLOW = "#9ecae1", "#08519c"


def save_figure(fig: plt.Figure, path: str | Path) -> Path:
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(path)  # atomic: a reader never sees half a PNG
    return path


def draw_network(
    ax: Axes, net: ExperienceNetwork, goal: GoalLike, title: str = "", labels: bool = True
) -> None:
    """Figure 5's drawing: experiences at their (x, y) in the image (goal experiences filled gold,
    those with the beam cut green), labelled id / T (s) / P(goal) unless ``labels`` is off; link
    width by traversal count; links to the undetected experience as short red stubs pointing away
    from the image centre."""
    route = plan(net, goal)
    a = net.arrays()
    detected = a["flags"][:, net.sensor.flags.index("detected")]
    haptic = (
        a["flags"][:, net.sensor.flags.index("haptic")] if "haptic" in net.sensor.flags else detected & False
    )
    xy = a["values"][:, :2]
    counts = a["link_counts"].astype(float)
    width = 0.4 + 2.6 * np.sqrt(counts / counts.max()) if len(counts) else counts
    for k in range(net.n_links):
        s, t = a["source"][k], a["target"][k]
        if not detected[s] or s == t:
            continue  # links from the undetected experience have no position; stalls go nowhere
        x0, y0 = xy[s]
        if detected[t]:
            x1, y1 = xy[t]
            ax.annotate(
                "", (x1, y1), (x0, y0),
                arrowprops={"arrowstyle": "-|>", "lw": width[k], "color": "0.35", "alpha": 0.6, "shrinkA": 4, "shrinkB": 4},
            )  # fmt: skip
        else:
            dx, dy = x0 - IMAGE_W / 2, y0 - IMAGE_H / 2
            norm = math.hypot(dx, dy) or 1.0
            ax.plot([x0, x0 + 18 * dx / norm], [y0, y0 + 18 * dy / norm], color="crimson", lw=width[k])
    shown = detected
    colours = np.where(route.is_goal[shown], "gold", np.where(haptic[shown], "seagreen", "white"))
    ax.scatter(xy[shown, 0], xy[shown, 1], s=60, c=colours, edgecolors="k", zorder=3)
    hz = net.params.frame_rate_hz
    for i in np.flatnonzero(shown) if labels else []:
        t = route.time[i]
        label = f"{i}/{'∞' if math.isinf(t) else f'{t / hz:.0f}'}/{route.probability[i]:.2f}"
        ax.annotate(label, xy[i], xytext=(4, 4), textcoords="offset points", fontsize=6)
    ax.set_xlim(0, IMAGE_W)
    ax.set_ylim(IMAGE_H, 0)  # image coordinates: y down
    ax.set_aspect("equal")
    ax.set_xlabel("x (px)")
    ax.set_ylabel("y (px)")
    ax.set_title(title or f"{net.n_experiences} experiences, {net.n_links} links", fontsize=9)


def figure5(
    networks: Sequence[tuple[str, ExperienceNetwork]], goal: GoalLike, path: str | Path, labels: bool = True
) -> Path:
    """Figure 5: the networks side by side (``labels`` off: no per-experience labels, for a page)."""
    fig, axes = plt.subplots(1, len(networks), figsize=(5.2 * len(networks), 4.4), squeeze=False)
    for ax, (name, net) in zip(axes[0], networks, strict=True):
        draw_network(ax, net, goal, f"{name}: {net.n_experiences} experiences, {net.n_links} links", labels)
    what = "labels id / time to goal (s) / P(goal); " if labels else ""
    fig.suptitle(
        f"Experiences at their (x, y) in the image; {what}gold: goal, green: beam cut; red: links to 'undetected'",
        fontsize=9 if labels else 12,
    )
    return save_figure(fig, path)


def time_per_run(
    runs: Sequence[dict[str, Any]],
    title: str,
    path: str | Path,
    references: Sequence[tuple[float, str]] = (),
) -> Path:
    """Figs. 6–8: time to the goal per run, stacked exploring and following; unreached runs hatched
    (and named in the legend); ``references``: horizontal lines (value s, label), such as the
    paper's time and the hand-written controller's."""
    fig, ax = plt.subplots(figsize=(8, 3.4))
    n = np.array([r["run"] for r in runs])
    explore = np.array([r["explore_s"] for r in runs])
    follow = np.array([r["follow_s"] for r in runs])
    ax.bar(n, explore, color=EXPLORE, label="exploring")
    ax.bar(n, follow, bottom=explore, color=FOLLOW, label="following")
    failed = [r for r in runs if not r["reached"]]
    for r in failed:
        ax.bar(r["run"], r["time_s"], fill=False, hatch="//", edgecolor="crimson", lw=0)
    for (value, label), style in zip(references, ("--", ":", "-."), strict=False):
        ax.axhline(value, color="0.2", lw=1, ls=style, label=label)
    ax.set_xlabel("run")
    ax.set_ylabel("time to goal (s)")
    ax.set_xticks(n)
    ax.set_title(title, fontsize=10)
    extra = [_hatched("//", "crimson", "did not reach the goal (cut off)")] if failed else []
    _legend(ax, extra)
    return save_figure(fig, path)


def _hatched(hatch: str, colour: str, label: str) -> Any:
    from matplotlib.patches import Patch

    return Patch(facecolor="none", hatch=hatch, edgecolor=colour, label=label)


def _legend(ax: Axes, extra: Sequence[Any] = ()) -> None:
    """The legend beside the axes, never over the bars."""
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(
        handles=[*handles, *extra], frameon=False, loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8
    )


def trials(
    en: Sequence[float],
    wander: Sequence[float],
    ylabel: str,
    title: str,
    path: str | Path,
    carried: tuple[Sequence[float], Sequence[float]] | None = None,
    counts: bool = False,
    reference: tuple[float, str] | None = None,
) -> Path:
    """Figs. 9–10: one value per pair of trials, EN beside wander only (the same pose); with
    ``carried``, the part of each bar during carries (the object held between the paddles) hatched.
    ``counts``: whole numbers on the axis."""
    from matplotlib.ticker import MaxNLocator

    fig, ax = plt.subplots(figsize=(6.2, 3.2))
    k = np.arange(1, len(en) + 1)
    ax.bar(k - 0.18, en, width=0.36, color=FOLLOW, label="EN")
    ax.bar(k + 0.18, wander, width=0.36, color="0.45", label="wander only")
    if carried is not None:
        for x, part in ((k - 0.18, carried[0]), (k + 0.18, carried[1])):
            ax.bar(x, part, width=0.36, fill=False, hatch="///", edgecolor="white", linewidth=0)
    if reference is not None:
        ax.axhline(reference[0], color="0.2", lw=1, ls="--", label=reference[1])
    ax.set_xticks(k)
    ax.set_xlabel("pair of trials (same start pose)")
    ax.set_ylabel(ylabel)
    if counts:
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_title(title, fontsize=10)
    _legend(ax, [_hatched("///", "0.2", "of it carried (beam on)")] if carried is not None else [])
    return save_figure(fig, path)


def study_figures(which: int, section: dict[str, Any], out: Path) -> None:
    """``expnet study N``'s figures: Figure 6 (study 1), Figures 7 and 8 (study 2); none for study 3."""
    if which == 1:
        time_per_run(section["runs"], "Study 1: goal haptic", out / "fig6_study1.png")
    elif which == 2:
        time_per_run(
            section["pregrounded"]["runs"], "Study 2, pre-grounded EN", out / "fig7_study2_pregrounded.png"
        )
        time_per_run(section["fresh"]["runs"], "Study 2, fresh EN", out / "fig8_study2_fresh.png")
