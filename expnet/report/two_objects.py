"""The two-object study's report: a figure per goal (time per run, pre-grounded against fresh), the
network's growth with one object against two, and ``report.md`` with the numbers."""

from __future__ import annotations

from pathlib import Path
from statistics import mean
from typing import Any

import numpy as np

from expnet.io.files import write_atomic
from expnet.report.figures import plt, save_figure

PRE, FRESH, ONE = "#0072B2", "#E69F00", "#009E73"  # Okabe–Ito


def goal_figure(part: dict[str, Any], title: str, path: str | Path) -> Path:
    """Time per run to one goal, from the learned network (pre-grounded) and from an empty one
    (fresh); runs cut off by the time limit drawn hollow."""
    fig, ax = plt.subplots(figsize=(8, 3.2))
    for k, (side, colour, label) in enumerate(
        (("pregrounded", PRE, "pre-grounded"), ("fresh", FRESH, "fresh"))
    ):
        runs = part[side]["runs"]
        n = np.array([r["run"] for r in runs]) + (k - 0.5) * 0.4
        times = [r["time_s"] for r in runs]
        reached = [r["reached"] for r in runs]
        ax.bar(n, times, width=0.4, color=[colour if ok else "none" for ok in reached],
               edgecolor=colour, label=label)  # fmt: skip
    ax.set_xlabel("run")
    ax.set_ylabel("time to goal (s)")
    ax.set_title(title, fontsize=10)
    ax.legend(frameon=False, fontsize=8, title="hollow: cut off", title_fontsize=8)
    return save_figure(fig, path)


def growth_figure(section: dict[str, Any], path: str | Path) -> Path:
    """Experiences and links against the robot time of learning, with one object (study 1) and
    with two."""
    fig, axes = plt.subplots(1, 2, figsize=(8, 3.0))
    for runs, colour, label in (
        (section["one_object"]["runs"], ONE, "one object (study 1)"),
        (section["learning"]["runs"], PRE, "two objects"),
    ):
        t = np.cumsum([r["time_s"] for r in runs]) / 60.0
        for ax, key in zip(axes, ("experiences", "links"), strict=True):
            ax.plot(t, [r[key] for r in runs], "o-", ms=3, color=colour, label=label)
            ax.set_xlabel("robot time learning (min)")
            ax.set_ylabel(key)
    axes[0].legend(frameon=False, fontsize=8)
    fig.suptitle("The network's growth while learning the gripper goal", fontsize=10)
    return save_figure(fig, path)


def _reached(runs: list[dict[str, Any]]) -> str:
    return f"{sum(r['reached'] for r in runs)}/{len(runs)}"


def _first(runs: list[dict[str, Any]], n: int = 10) -> float:
    return mean(r["time_s"] for r in runs[:n])


def within_limit(section: dict[str, Any]) -> dict[str, dict[str, float]]:
    """Per goal, the share of the first ``runs`` runs (the DQN's budget) that reached the goal within
    its ``limit_s``: the EN's pre-grounded and fresh runs (grounding as they go) and the
    goal-conditioned DQN's zero-shot (greedy, frozen) and fine-tuned ones."""
    g = section["gcdqn"]
    n, limit = g["budget"]["runs"], g["budget"]["limit_s"]

    def share(runs: list[dict[str, Any]]) -> float:
        return mean(float(r["reached"] and r["time_s"] <= limit) for r in runs[:n])

    return {
        name: {
            "en_pre": share(part["pregrounded"]["runs"]),
            "en_fresh": share(part["fresh"]["runs"]),
            "gcdqn_zero": share(g["zero_shot"][name]),
            "gcdqn_tuned": share(g["fine_tuned"][name]),
        }
        for name, part in section["transfer"].items()
    }


def report_lines(section: dict[str, Any]) -> list[str]:
    """The markdown of the study's numbers."""
    learning, one = section["learning"], section["one_object"]
    lines = [
        "## Learning the gripper goal",
        "",
        "| | one object (study 1) | two objects |",
        "|---|---:|---:|",
        f"| runs reached | {_reached(one['runs'])} | {_reached(learning['runs'])} |",
        f"| mean of the last 5 runs (s) | {mean(r['time_s'] for r in one['runs'][-5:]):.1f} | "
        f"{mean(r['time_s'] for r in learning['runs'][-5:]):.1f} |",
        f"| robot time learning (min) | {sum(r['time_s'] for r in one['runs']) / 60:.1f} | "
        f"{sum(r['time_s'] for r in learning['runs']) / 60:.1f} |",
    ]
    for key in ("experiences", "links", "close_pairs"):
        lines.append(
            f"| {key.replace('_', ' ')} | {one['separation'][key]} | {learning['separation'][key]} |"
        )
    lines += [
        "",
        "Close pairs: experiences with the same flags that Eq. 1 no longer tells apart (their score "
        "reaches E_t).",
        "",
        "![growth](fig_two_objects_growth.png)",
        "",
        "## Transfer to goals never trained on (no new learning rule)",
        "",
        "| goal | reached, pre-grounded | reached, fresh | first 10 runs, pre-grounded (s) | first 10, fresh (s) |",
        "|---|---:|---:|---:|---:|",
    ]
    for name, part in section["transfer"].items():
        pre, fresh = part["pregrounded"]["runs"], part["fresh"]["runs"]
        lines.append(
            f"| {name}: `{part['goal']}` | {_reached(pre)} | {_reached(fresh)} | "
            f"{_first(pre):.1f} | {_first(fresh):.1f} |"
        )
    lines.append("")
    for name in section["transfer"]:
        lines += [f"![{name}](fig_two_objects_{name}.png)", ""]
    if "gcdqn" in section:
        g = section["gcdqn"]
        b = g["budget"]
        lines += [
            "## Against the goal-conditioned DQN",
            "",
            f"{b['learn_hours']:g} robot hour{'' if b['learn_hours'] == 1 else 's'} learning the gripper goal (reached in {g['learning']['reached']} "
            f"of {len(g['learning']['runs'])} runs), then {b['runs']} runs of at most {b['limit_s']:g} s per "
            f"goal. Reached within {b['limit_s']:g} s, of the first {b['runs']} runs:",
            "",
            "| goal | EN, pre-grounded | EN, fresh | DQN, zero-shot | DQN, fine-tuned |",
            "|---|---:|---:|---:|---:|",
        ]
        for name, shares in within_limit(section).items():
            cells = " | ".join(f"{round(v * b['runs'])}/{b['runs']}" for v in shares.values())
            lines.append(f"| {name} | {cells} |")
        lines.append("")
    return lines


def write_report(results: dict[str, Any], out: str | Path) -> Path:
    """The figures and ``report.md`` of a two-object results document, in ``out``."""
    out = Path(out)
    section = results["two_objects"]
    growth_figure(section, out / "fig_two_objects_growth.png")
    for name, part in section["transfer"].items():
        goal_figure(part, f"Two objects, goal {name}", out / f"fig_two_objects_{name}.png")
    head = [
        f"# Two objects, one network — seed {results['seed']}",
        "",
        f"expnet {results['version']}. The blue marker fits the gripper and slides; the red drum is too "
        "wide for it and can only be pushed. The network learns the gripper goal with both in the "
        f"scene, then meets three goals it was never given. Touching the drum: its blob at row ≥ "
        f"{section['touch_y']:.1f} px.",
        "",
    ]
    path = out / "report.md"
    write_atomic(path, "\n".join(head + report_lines(section)) + "\n")
    return path
