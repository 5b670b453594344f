"""``report.md``: the paper's numbers beside ours, the figures, and the parameters used."""

from __future__ import annotations

import json
import math
from pathlib import Path
from statistics import mean
from typing import Any

from expnet.io.files import write_atomic
from expnet.report.pairs import PAPER_TRIALS, study3_ratio
from expnet.report.paper import PAPER


def _runs_mean(runs: list[dict[str, Any]], first: int | None = None, last: int | None = None) -> float:
    chosen = runs[:first] if first else runs[-last:] if last else runs
    return mean(r["time_s"] for r in chosen)


def comparison_rows(results: dict[str, Any]) -> list[tuple[str, str, str]]:
    """(quantity, paper, ours) rows for the headline numbers present in ``results``."""
    rows: list[tuple[str, str, str]] = []
    s1 = results.get("study1")
    if s1:
        random = s1["random"]["mean_time_s"]
        grounded = s1["grounded_time_s"]
        last_n = min(5, len(s1["runs"]))  # quick mode has fewer runs than five
        rows.append(
            ("Study 1: random exploration, mean time to goal", PAPER["study1_random_s"], f"{random:.1f} s")
        )
        rows.append(
            (
                f"Study 1: grounded EN, mean of the last {last_n} runs",
                PAPER["study1_grounded_s"],
                f"{grounded:.1f} s",
            )
        )
        rows.append(("Study 1: random / grounded", PAPER["study1_speedup"], f"{random / grounded:.1f}×"))
        bound = results.get("bounds", {}).get("study1")
        if bound:
            rows.append((
                "Study 1: grounded EN / bound (a hand-written controller, Table 3's actions, same set-up)",
                PAPER["study1_over_bound"],
                f"{grounded:.1f} s / {bound['mean_time_s']:.1f} s = {grounded / bound['mean_time_s']:.2f}×",
            ))  # fmt: skip
        rows.append((
            f"Study 1: time following, last {last_n} runs", PAPER["study1_following"], _share(following(s1["runs"][-5:]))
        ))  # fmt: skip
        last = s1["runs"][-1]
        rows.append(
            (
                "Study 1: final network",
                PAPER["study1_network"],
                f"{last['experiences']} experiences, {last['links']} links",
            )
        )
    s2 = results.get("study2")
    if s2:
        g = s2["pregrounded"]
        rows.append(
            (
                "Study 2: pre-grounded network growth",
                PAPER["study2_growth"],
                f"{g['experiences_before']} → {g['experiences_after']} experiences, {g['links_before']} → {g['links_after']} links",
            )
        )
        bound = results.get("bounds", {}).get("study2")
        pre = _runs_mean(g["runs"])
        if bound:
            rows.append((
                "Study 2: pre-grounded EN / bound (a hand-written controller, same set-up)",
                PAPER["study2_over_bound"],
                f"{pre:.1f} s / {bound['mean_time_s']:.1f} s = {pre / bound['mean_time_s']:.2f}×",
            ))  # fmt: skip
        rows.append(
            (
                "Study 2: time following, pre-grounded runs",
                PAPER["study2_following"],
                _share(following(g["runs"])),
            )
        )
        first = min(10, len(s2["fresh"]["runs"]))
        rows.append(
            (
                "Study 2: pre-grounded EN, mean time per run",
                PAPER["study2_pregrounded_s"],
                f"{_runs_mean(g['runs']):.1f} s",
            )
        )
        rows.append(
            (
                f"Study 2: fresh EN, mean of its first {first} runs",
                PAPER["study2_fresh_first10_s"],
                f"{_runs_mean(s2['fresh']['runs'], first=first):.1f} s",
            )
        )
        reached = sum(r["reached"] for r in g["runs"]), sum(r["reached"] for r in s2["fresh"]["runs"])
        rows.append(
            (
                "Study 2: runs that reached the goal (pre-grounded, fresh)",
                PAPER["study2_reached"],
                f"{reached[0]}/{len(g['runs'])}, {reached[1]}/{len(s2['fresh']['runs'])}",
            )
        )
    s3 = results.get("study3")
    if s3:
        en, wa = s3["en"]["trials"][:PAPER_TRIALS], s3["wander"]["trials"][:PAPER_TRIALS]
        n = len(en)
        ratio = study3_ratio(s3)
        shown = "n/a (a side never saw it)" if math.isnan(ratio) else f"{ratio:.2f}×"
        seen = mean(t["time_in_view_s"] for t in en), mean(t["time_in_view_s"] for t in wa)
        rows.append(
            (
                f"Study 3: time with the object in view, EN / wander (paired, trials 1–{n})",
                PAPER["study3_in_view_ratio"],
                f"{seen[0]:.1f} s / {seen[1]:.1f} s per trial; per pair {shown}",
            )
        )
        loose = study3_ratio(s3, "not carried")
        rows.append(
            (
                "Study 3: the same, time not carried (the object not held between the paddles)",
                "",
                "n/a" if math.isnan(loose) else f"{loose:.2f}×",
            )
        )
        ce, cw = sum(t["collisions"] for t in en), sum(t["collisions"] for t in wa)
        rows.append(
            (
                f"Study 3: collisions with the object, EN vs wander (trials 1–{n})",
                PAPER["study3_collisions"],
                f"{ce} vs {cw}",
            )
        )
    return rows


def trial_lines(results: dict[str, Any]) -> list[str]:
    """report.md's study-3 table: each pair of trials, from the same pose, EN beside wander."""
    s3 = results.get("study3")
    if not s3:
        return []
    lines = [
        "",
        "## Study 3, trial by trial",
        "",
        "Pair k starts the EN and the wander alone from the same pose with the same wander draws; the",
        "EN's trials are a chain, each grounding on from the network the one before ended with. Carried:",
        "in view while the object was held between the paddles (the break-beam on for "
        f"{results['params']['carry_min_s']:g} s or more).",
        "",
        "| trial | EN: in view (carried) | wander: in view (carried) | EN / wander | carries, EN / wander |"
        " collisions, EN / wander | EN's exits that lasted 2 s: backing, forward, turning |",
        "|---:|---|---|---:|---|---|---|",
    ]
    for k, (a, b) in enumerate(zip(s3["en"]["trials"], s3["wander"]["trials"], strict=True), start=1):
        r = a["time_in_view_s"] / b["time_in_view_s"] if b["time_in_view_s"] > 0 else math.nan
        lines.append(
            f"| {k} | {a['time_in_view_s']:.1f} s ({a['carried_in_view_s']:.1f} s) | "
            f"{b['time_in_view_s']:.1f} s ({b['carried_in_view_s']:.1f} s) | {r:.2f}× | "
            f"{a['carries']} / {b['carries']} | {a['collisions']} / {b['collisions']} | "
            + ", ".join(f"{kept} of {made}" for made, kept in a["exits"].values())
            + " |"
        )
    return lines + attribution_lines(s3)


def attribution_lines(s3: dict[str, Any]) -> list[str]:
    """report.md's table of who drove while the object was in view and at each collision, and what
    touched, over each side's trials (``protocol.attribution``); none for files from before 0.14."""
    sides = {
        side: [t["attribution"] for t in s3[side]["trials"] if "attribution" in t]
        for side in ("en", "wander")
    }
    if not all(sides.values()):
        return []
    drivers = list(sides["en"][0]["in_view_s"])

    def total(side: str, key: str, driver: str | None = None) -> float:
        return sum(a[key][driver] if driver else a[key] for a in sides[side])

    lines = [
        "",
        "### Study 3: who drove, and what touched",
        "",
        "Over each side's trials: the time with the object in view and the collisions (onsets of front",
        "contact) by who drove the frame (the EN following or exploring, the wall avoidance, the hold",
        "after a wall turn that keeps the EN off, the wander); collisions head-on (the contact's normal",
        "within 45° of the heading) or side ones; time in view with the object against the front.",
        "",
        "| | " + " | ".join(drivers) + " | head-on / side collisions | in view touching the front |",
        "|---|" + "---:|" * (len(drivers) + 2),
    ]
    for side, name in (("en", "EN"), ("wander", "wander alone")):
        seen = " | ".join(
            f"{total(side, 'in_view_s', d):.0f} s, {total(side, 'collisions', d):.0f}" for d in drivers
        )
        lines.append(
            f"| {name}: in view, collisions | {seen} | {total(side, 'head_on_collisions'):.0f} / "
            f"{total(side, 'side_collisions'):.0f} | {total(side, 'contact_in_view_s'):.0f} s |"
        )
    return lines


def write_report(
    results: dict[str, Any], figures: dict[str, str], path: str | Path, elapsed_s: float | None = None
) -> None:
    """Write the markdown report; ``figures`` maps a caption to a PNG file name beside the report."""
    lines = [
        "# expnet: the paper's studies reproduced in simulation",
        "",
        f"Glover, Schulz, Wyeth & Wiles (ACRA 2010) on a simulated Pioneer 3-DX (MuJoCo). Seed {results['seed']}, "
        f"{'quick mode (a smoke test, not the paper’s protocol)' if results['quick'] else 'full protocol'}, expnet {results['version']}"
        + (f", {elapsed_s:.0f} s of computing." if elapsed_s is not None else "."),
        "",
        "| quantity | paper | ours |",
        "|---|---|---|",
    ]
    lines += [f"| {q} | {p} | {o} |" for q, p, o in comparison_rows(results)]
    lines += [
        "",
        "One seed, like the paper's one robot, is not evidence: rerun with other `--seed`s to see the spread.",
        "Where this run departs from the paper's literal text, or reads it where it is silent (each a",
        'parameter, listed in full below; "Where we differ" in the project\'s docs, paper.md):',
        "",
        *(f"- {what}: `{name} = {results['params'].get(name)!r}`" for name, what in CHOICES),
    ]
    lines += trial_lines(results)
    lines += health_lines(results)
    lines += time_lines(results)
    lines += story_lines(results, Path(path).parent)
    lines += ["", "## Figures", ""]
    for caption, name in figures.items():
        lines += [f"### {caption}", "", f"![{caption}]({name})", ""]
    lines += ["## Parameters", "", "| parameter | value |", "|---|---|"]
    lines += [f"| `{k}` | {v} |" for k, v in results["params"].items()]
    lines += environment_lines(results.get("environment"))
    write_atomic(path, "\n".join(lines) + "\n")


def environment_lines(env: dict[str, Any] | None) -> list[str]:
    """report.md's "Environment" section: what a seed's numbers depend on besides the code."""
    if env is None:
        return ["", "## Environment", "", "Not recorded (a results file from before 0.8)."]
    lines = [
        "",
        "## Environment",
        "",
        "A seed's numbers are the same bit for bit under the same versions.",
        "",
    ]
    lines += ["| | |", "|---|---|"]
    lines += [
        f"| Python | {env['implementation']} {env['python']} |",
        f"| platform | {env['platform']} |",
        f"| code fingerprint | `{env['code']}` |",
    ]
    lines += [f"| {name} | {version} |" for name, version in env["packages"].items()]
    return lines


def following(runs: list[dict[str, Any]]) -> float | None:
    """The share of the runs' time spent following (§3.2.3), or ``None`` for no time at all."""
    total = sum(r["time_s"] for r in runs)
    return sum(r["follow_s"] for r in runs) / total if total > 0 else None


def _share(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.0f}%"


CHOICES = (  # (parameter, what it decides): our choices, in docs/paper.md's order
    ("forward_speed", "Table 3's translational speed, mm/s (the paper prints 10)"),
    ("motor_source", "what links ground"),
    ("restart_links", "a link holds one action"),
    ("separate_goal", "small goals kept apart in recognition"),
    ("recognition_prior", "how Eq. 1's prior is read"),
    ("unseen_outcomes", "Eq. 6's weight for outcomes not seen yet"),
    ("unseen_share", "how Eq. 6's unseen share is estimated"),
    ("p_goal_unseen", "Eq. 8's P(goal) counts the unseen share as failure"),
    ("stall_outcomes", "an E_timeout without a change is an outcome"),
    ("goal_centre", "a box goal's centre is a goal experience"),
    ("unseen_in_time", "Eq. 5's time counts the unseen share"),
    ("consolidate_held", "Eq. 2 consolidates an experience the prior holds"),
    ("explore_after_stall", "a stalled follow is followed by exploring"),
)


def health_lines(results: dict[str, Any]) -> list[str]:
    """The network-health table of report.md: one row per study (part) that has diagnostics."""
    parts = [
        ("Study 1", results.get("study1", {}).get("diagnostics")),
        ("Study 2, pre-grounded", results.get("study2", {}).get("pregrounded", {}).get("diagnostics")),
        ("Study 2, fresh", results.get("study2", {}).get("fresh", {}).get("diagnostics")),
        ("Study 3, EN trials", results.get("study3", {}).get("en", {}).get("diagnostics")),
    ]
    rows = []
    for name, d in parts:
        if not d:
            continue
        hist = d["p_goal_at_decisions"]
        if name.startswith("Study 3"):
            trials = results["study3"]["en"]["trials"]
            shown = sum(t["time_in_view_s"] for t in trials)
            steered = sum(t["steered_in_view_s"] for t in trials) / shown if shown else None
            name += f" (the EN steers {_share(steered)} of the time in view)"
        high = sum(hist[9:]) / sum(hist) if sum(hist) else None
        edge = _share(d["nearest_edge_share"]) if "nearest_edge_share" in d else ""
        rows.append(
            f"| {name} | {_share(d['short_link_share'])} | {_share(d['returns_share'])} "
            f"({d['returns_to_previous']} of {d['experience_changes']}) | {d['following_over_15s']} | "
            f"{_share(high)} of {sum(hist)} | {edge} |"
        )
    if not rows:
        return []
    return [
        "",
        "## Network health",
        "",
        'Symptoms of a network that dithers instead of acting (docs/design.md, "Diagnostics"): the share',
        "of link traversals on links of 2 frames or fewer (flicker at experience boundaries), the share",
        "of experience changes that go straight back to the one before, following episodes over 15 s,",
        "how many decisions saw P(goal) ≥ 0.9, and in study 3 how often the best action at an edge",
        "experience leaves the view through the image's nearest edge.",
        "",
        "| part | links ≤ 2 frames | changes straight back | following > 15 s | decisions at P(goal) ≥ 0.9 | best action through the nearest edge |",
        "|---|---|---|---|---|---|",
        *rows,
    ]


def time_lines(results: dict[str, Any]) -> list[str]:
    """Where the runs' time goes, per part of studies 1–2 (``RunTrace``, since 0.15): loops between
    two experiences and how much of them follows the plan, episodes ended with the object lost, and
    the final approach from one experience radius of the goal."""
    s1, s2 = results.get("study1", {}), results.get("study2", {})
    parts = [("Study 1", s1.get("runs")), ("Study 2, pre-grounded", s2.get("pregrounded", {}).get("runs")),
             ("Study 2, fresh", s2.get("fresh", {}).get("runs"))]  # fmt: skip
    rows = []
    for name, runs in parts:
        if not runs or "loop_s" not in runs[0]:
            continue
        n = len(runs)
        loops, follow = sum(r["loop_s"] for r in runs), sum(r["loop_follow_s"] for r in runs)
        approach = [r["approach_s"] for r in runs if r["approach_s"] is not None]
        rows.append(
            f"| {name} | {_runs_mean(runs):.1f} | {loops / n:.1f} ({_share(follow / loops if loops else None)} following) "
            f"| {sum(r['lost_episodes'] for r in runs) / n:.1f}, {sum(r['lost_s'] for r in runs) / n:.1f} s "
            f"| {f'{sum(approach) / len(approach):.1f}' if approach else '–'} |"
        )
    if not rows:
        return []
    return [
        "",
        "## Where the time goes",
        "",
        "Per run, mean: loops between two experiences (A–B–A–B, at least two returns), episodes that",
        "ended with the object lost, and the final approach (from the blob first within one experience",
        "radius of the goal box to the goal; study 2 only).",
        "",
        "| part | time a run (s) | in loops (s) | lost episodes, their time | final approach (s) |",
        "|---|---|---|---|---|",
        *rows,
    ]


CLIP_CAPTIONS = (
    ("clip_study1.mp4", "study 1, the last (grounded) run"),
    ("clip_study2.mp4", "study 2, the first pre-grounded run"),
    ("clip_study3.mp4", "study 3, the first EN trial"),
)
LONGEST = 5


def _stories(folder: Path) -> dict[str, Any]:
    """The runs' stories ``expnet reproduce --record`` wrote beside the report (``recordings.json``)."""
    try:
        data = json.loads((folder / "recordings.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def story_lines(results: dict[str, Any], folder: Path) -> list[str]:
    """Clips, and the five longest runs of each study: their split, and with a recording, the
    experiences they spent their time in and where they are in it."""
    lines = ["", "## Watch the runs", ""]
    clips = [(name, caption) for name, caption in CLIP_CAPTIONS if (folder / name).exists()]
    if clips:
        lines += ["Clips (camera and blob | the floor from above | the network, P(goal) red to green, the "
                  "current experience ringed), at twice robot time, each at most its first 30 s: "
                  + ", ".join(f"[{caption}]({name})" for name, caption in clips) + "."]  # fmt: skip
    stories = _stories(folder)
    if not stories:
        lines += ["", "Run with `--record FILE.rrd` to record every frame (open it with `rerun FILE-study1.rrd`); "
                  "the table below then says which experiences each long run cycled through."]  # fmt: skip
    parts = [
        ("study1", "Study 1", [(f"study1 run {r['run']}", r) for r in results["study1"]["runs"]]),
        ("study2", "Study 2, pre-grounded",
         [(f"study2-pregrounded run {r['run']}", r) for r in results["study2"]["pregrounded"]["runs"]]),
        ("study2", "Study 2, fresh", [(f"study2-fresh run {r['run']}", r) for r in results["study2"]["fresh"]["runs"]]),
    ]  # fmt: skip
    lines += ["", "| part | run | time | exploring / following | in the recording |", "|---|---|---|---|---|"]
    for study, label, runs in parts:
        told = {s["name"]: s for s in stories.get(study, {}).get("runs", [])}
        file = stories.get(study, {}).get("file", "")
        for name, r in sorted(runs, key=lambda nr: -nr[1]["time_s"])[:LONGEST]:
            story = told.get(name)
            seen = "" if story is None else _told(story, file)
            split = f"{r['explore_s']:.1f} s / {r['follow_s']:.1f} s"
            lines.append(
                f"| {label} | {r['run']} | {r['time_s']:.1f} s{'' if r['reached'] else ' (cut off)'} | {split} | {seen} |"
            )
    told3 = {s["name"]: s for s in stories.get("study3", {}).get("runs", [])}
    file3 = stories.get("study3", {}).get("file", "")
    trials = [(f"study3-en-{k}", t) for k, t in enumerate(results["study3"]["en"]["trials"])]
    for name, t in sorted(trials, key=lambda nt: -nt[1]["time_in_view_s"])[:LONGEST]:
        story = told3.get(name)
        seen = "" if story is None else _told(story, file3)
        lines.append(f"| Study 3, EN | {int(name.rsplit('-', 1)[1]) + 1} | {t['time_in_view_s']:.1f} s in view | "
                     f"{t['steered_in_view_s']:.1f} s steered by the EN | {seen} |")  # fmt: skip
    return lines


def _told(story: dict[str, Any], file: str) -> str:
    frames = max(1, story["frames"])
    where = ", ".join(
        f"#{e['id']} "
        + (f"({e['x']:.0f}, {e['y']:.0f})" if e["detected"] else "(not detected)")
        + f" {e['frames'] / frames:.0%}"
        for e in story["experiences"]
    )
    return f"frames {story['first_frame']}–{story['last_frame']} of `{file}`; most time in {where}"
