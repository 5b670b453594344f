"""``sweep.md``: the statistics over seeds as tables and interval plots, EN beside the Q-learner."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from expnet.io.files import write_atomic
from expnet.report.paper import BY_KEY, PAPER

# the other statistics over seeds: headline → (label, what the paper says of it, if anything); the
# paper's headlines take their label and claim from expnet.report.paper.HEADLINES
LABELS = {
    "study2_pregrounded_reached": (
        "Study 2: pre-grounded runs reaching the goal (fraction)",
        PAPER["study2_reached"],
    ),
    "study2_fresh_reached": ("Study 2: fresh runs reaching the goal (fraction)", PAPER["study2_reached"]),
    "study2_pregrounded_loop_s": ("Study 2: pre-grounded, time in A–B–A–B loops per run (s)", ""),
    "study2_pregrounded_loop_follow_share": ("Study 2: ... of it following the plan (share)", ""),
    "study2_pregrounded_lost_episodes": (
        "Study 2: pre-grounded, episodes ended with the object lost, per run",
        "",
    ),
    "study2_pregrounded_approach_s": (
        "Study 2: pre-grounded, final approach from one radius of the box (s)",
        "",
    ),
    "study3_en_in_view_s": ("Study 3: EN, time with the object in view per trial (s)", ""),
    "study3_wander_in_view_s": ("Study 3: wander only, time in view per trial (s)", ""),
    "study3_later_in_view_ratio": ("Study 3: time in view, EN / wander, paired trials 4 on", ""),
    "study3_en_carried_s": ("Study 3: EN, time in view carried per trial (s)", ""),
    "study3_wander_carried_s": ("Study 3: wander only, time in view carried per trial (s)", ""),
    "study3_en_carries": ("Study 3: EN, carries (trials 1–3)", ""),
    "study3_wander_carries": ("Study 3: wander only, carries (trials 1–3)", ""),
    "study3_backward_exits": ("Study 3: the EN's exits backing away, per trial", ""),
    "study3_backward_exits_lasting": ("Study 3: ... of them lasting 2 s (share)", ""),
    "study3_forward_exits": ("Study 3: the EN's exits driving forward, per trial", ""),
    "study3_forward_exits_lasting": ("Study 3: ... of them lasting 2 s (share)", ""),
    "study3_turn_exits": ("Study 3: the EN's exits turning, per trial", ""),
    "study3_turn_exits_lasting": ("Study 3: ... of them lasting 2 s (share)", ""),
    "study3_en_collisions": (
        "Study 3: EN, collisions (trials 1–3; head-on since 0.15, front contacts before)",
        PAPER["study3_collisions"],
    ),
    "study3_en_in_view_avoid_s": ("Study 3: EN, in view while the wall avoidance drove, per trial (s)", ""),
    "study3_en_in_view_hold_s": (
        "Study 3: EN, in view while the hold after a wall turn drove, per trial (s)",
        "",
    ),
    "study3_en_contact_in_view_s": ("Study 3: EN, in view touching the front, per trial (s)", ""),
    "study3_en_head_on_collisions": ("Study 3: EN, head-on collisions (trials 1–3)", ""),
    "study3_en_side_collisions": ("Study 3: EN, side collisions (trials 1–3)", ""),
    "study3_wander_in_view_avoid_s": ("Study 3: wander only, in view while the wall avoidance drove (s)", ""),
    "study3_wander_in_view_hold_s": (
        "Study 3: wander only, in view during a hold (s; 0: nothing to hold off)",
        "",
    ),
    "study3_wander_contact_in_view_s": (
        "Study 3: wander only, in view touching the front, per trial (s)",
        "",
    ),
    "study3_wander_head_on_collisions": ("Study 3: wander only, head-on collisions (trials 1–3)", ""),
    "study3_wander_side_collisions": ("Study 3: wander only, side collisions (trials 1–3)", ""),
    "study3_wander_collisions": ("Study 3: wander only, collisions (trials 1–3; as the EN's)", ""),
    "study2_pre_over_study1": ("Study 2: pre-grounded per run / that seed's study-1 grounded", "≈1"),
    "grounded_runs_following_over_120s": ("Grounded runs following for over 120 s, per seed", ""),
    "study1_short_link_share": ("Study 1 network: traversals on links of ≤ 2 frames (share)", ""),
    "study3_nearest_edge_share": (
        "Study 3: best action at an edge leaves by the nearest edge (share)",
        '"closest visual edge"',
    ),
    "q_study1_last5_s": ("Q-learning, study 1: mean of the last 5 runs (s)", ""),
    "q_study1_reached": ("Q-learning, study 1: runs reaching the goal (fraction)", ""),
    "q_study2_switched_s": ("Q-learning, study 2 with its study-1 table: mean time per run (s)", ""),
    "q_study2_switched_reached": ("Q-learning, study 2 with its study-1 table: runs reaching the goal", ""),
    "q_study2_fresh_first10_s": ("Q-learning, study 2 from an empty table: first 10 runs (s)", ""),
    "q_study3_in_view_s": ("Q-learning, study 3: time in view per trial (s)", ""),
    "q_study3_collisions": ("Q-learning, study 3: collisions (all trials; as the EN's)", ""),
}


def _fmt(x: float | None) -> str:
    return "–" if x is None else f"{x:.3g}" if abs(x) < 100 else f"{x:.0f}"


def table(summary: dict[str, Any]) -> list[str]:
    lines = ["| quantity | paper | n | mean | median | 95% CI of the mean |", "|---|---|---|---|---|---|"]
    for key, s in summary["headlines"].items():
        label, paper = (
            (BY_KEY[key].label, BY_KEY[key].paper.text) if key in BY_KEY else LABELS.get(key, (key, ""))
        )
        ci = f"[{_fmt(s['ci_low'])}, {_fmt(s['ci_high'])}]"
        lines.append(f"| {label} | {paper} | {s['n']} | {_fmt(s['mean'])} | {_fmt(s['median'])} | {ci} |")
    return lines


def write_sweep_report(
    summary: dict[str, Any],
    out: Path,
    elapsed_s: float | None = None,
    peers: list[dict[str, Any]] | None = None,
) -> Path:
    """Figures and ``sweep.md`` in ``out`` (with the peers' table and figure, given their
    ``peers.json`` documents); returns the report's path."""
    from expnet.sweep.figures import headline_intervals, study_bands

    figures = {}
    figures["Study 1 over seeds: time per run (mean and 95% CI), EN and Q-learning"] = study_bands(
        summary, ["en_study1", "q_study1"], "Study 1: goal haptic", out / "sweep_study1.png",
        reference=summary["headlines"].get("study1_random_s"),
    ).name  # fmt: skip
    figures["Study 2 over seeds: the new goal, with the study-1 network/table and from scratch"] = (
        study_bands(
            summary,
            ["en_study2_pregrounded", "en_study2_fresh", "q_study2_switched", "q_study2_fresh"],
            "Study 2: goal box (50, 80) ± 15 px",
            out / "sweep_study2.png",
        ).name
    )
    figures["Headlines with 95% bootstrap intervals"] = headline_intervals(
        summary, out / "sweep_headlines.png"
    ).name
    seeds = summary["seeds"]
    lines = [
        "# expnet sweep: the paper's studies over many seeds",
        "",
        f"{len(seeds)} seeds ({_ranges(seeds)}), "
        f"{'quick mode (short runs: a smoke test, not the paper’s protocol)' if summary['quick'] else 'full protocol'}, "
        f"expnet {summary['version']}"
        + (f", {elapsed_s:.0f} s of computing." if elapsed_s is not None else "."),
        "Intervals: percentile bootstrap of the mean over seeds (10,000 resamples). Ratios are per seed",
        "(a seed where the denominator is 0 is left out of that ratio).",
        "",
    ]
    if summary.get("failed"):
        lines += ["**Failed seeds** (after one retry):", ""]
        lines += [f"- seed {f['seed']}: {f['error']}" for f in summary["failed"]]
        lines.append("")
    if summary.get("retried"):
        lines += [f"Seeds retried once: {', '.join(map(str, summary['retried']))}.", ""]
    lines += table(summary)
    lines += [
        "",
        "## What transfers and what must be re-learned",
        "",
        *transfer(summary["headlines"]),
        "",
    ]
    if peers and summary.get("peers"):
        lines += peers_section(summary["peers"], peers, out)
    lines += ["## Figures", ""]
    for caption, name in figures.items():
        lines += [f"### {caption}", "", f"![{caption}]({name})", ""]
    path = out / "sweep.md"
    write_atomic(path, "\n".join(lines) + "\n")
    return path


def peers_section(stats: dict[str, Any], docs: list[dict[str, Any]], out: Path) -> list[str]:
    """``sweep.md``'s section on the peers: the table over seeds and the learning curves."""
    from expnet.sweep.peers import budget_words, learning_curves, peers_table

    figure = learning_curves(docs, out / "sweep_peers.png").name
    budget = stats["budget"]
    return [
        "## The peers: the same protocol, in robot time",
        "",
        f"{budget_words(budget)}; a part stops early once its criterion (5 runs",
        f"averaging within 1.5× the hand-written controller's time) has held for {budget['hold']} runs.",
        "A robot time to the criterion is the mean over the seeds that met it, in minutes, with its",
        f"95% interval; zero-shot: {budget['zero_shot_runs']} runs a box, each within "
        f"{budget['zero_shot_limit_s']:g} s; study 3: {budget['trials']} trials of {budget['duration_s']:g} s",
        "against the wander alone on the same poses.",
        "",
        *peers_table(stats),
        "",
        f"![Time per run against robot time]({figure})",
        "",
    ]


def transfer(h: dict[str, Any]) -> list[str]:
    """The comparison of re-use across goals, in words, from the numbers."""

    def m(key: str) -> float | None:
        return h.get(key, {}).get("mean")

    lines = [
        "The EN's network holds no goal: study 2 plans to the new goal over the experiences and links",
        "grounded in study 1 (Eq. 5–8). The Q-learner's table holds the values of the goal it learned: switched",
        "to study 2 it starts from study 1's values, which were learned for the gripper, not for the box.",
        "",
    ]
    pairs = [
        ("EN", "study2_pregrounded_s", "study2_fresh_first10_s", "its study-1 network", "an empty network"),
        (
            "Q-learning",
            "q_study2_switched_s",
            "q_study2_fresh_first10_s",
            "its study-1 table",
            "an empty table",
        ),
    ]
    for who, reused, fresh, with_, without in pairs:
        a, b = m(reused), m(fresh)
        if a is not None and b is not None and b > 0:
            lines.append(
                f"- Study 2, {who}: {a:.1f} s per run with {with_} against {b:.1f} s for the first runs "
                f"from {without} ({a / b:.2f}×)."
            )
    en, wa, q = m("study3_en_in_view_s"), m("study3_wander_in_view_s"), m("q_study3_in_view_s")
    if en is not None and wa is not None and q is not None:
        lines.append(
            f"- Study 3 (goal: the object out of view): time in view per trial {en:.1f} s for the EN, "
            f"{q:.1f} s for Q-learning with its study-2 table, {wa:.1f} s for the wander alone."
        )
    return lines


def _ranges(seeds: list[int]) -> str:
    parts, start = [], None
    for k, s in enumerate(seeds):
        if start is None:
            start = s
        if k + 1 == len(seeds) or seeds[k + 1] != s + 1:
            parts.append(f"{start}" if start == s else f"{start}–{s}")
            start = None
    return ", ".join(parts)
