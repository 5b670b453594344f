"""``expnet sweep --two-objects``: the two-object study on every seed, and its statistics over seeds.

Each seed's task writes ``seed-NNN/two-objects/results.json`` (and its report); a finished one of
the same seed, parameters and budget is re-read, not run again. The summary, ``two-objects.json``,
holds each headline's mean, median and 95% bootstrap interval over the seeds; ``two-objects.md``
its table and ``two-objects.png`` its figure.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable
from pathlib import Path
from statistics import mean
from typing import Any

import numpy as np

from expnet import __version__
from expnet.core.errors import ExpnetError
from expnet.core.params import Params
from expnet.io.environment import environment
from expnet.io.files import write_atomic
from expnet.studies.setup import Budget
from expnet.sweep.stats import summarise

SCHEMA = "expnet/two-objects-sweep-v1"
FOLDER = "two-objects"
GOALS = ("red-touched", "blue-alone", "blue-middle-red-left")


def run_two_objects_seed(
    seed: int,
    out: str,
    quick: bool,
    params: dict[str, Any],
    budget: dict[str, Any] | None,
    peers: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """One seed's task: the two-object study under ``out/seed-NNN/two-objects``; its results. With
    ``peers`` (a ``PeerArm``'s fields) the goal-conditioned DQN too: added to a finished seed of the
    same settings that lacks it, without running the EN's part again.

    The study checkpoints after each of its parts (``checkpoint.json`` beside ``results.json``); a
    killed task resumes from the parts done under the same seed, parameters and budget. On Dask it
    ``tell``s the sweep each run (``advance``, of ``total``) and each part that ends (``line``)."""
    from expnet.report.two_objects import write_report
    from expnet.studies import two_objects
    from expnet.studies.results import (
        TWO_OBJECTS,
        ResultsFileError,
        assemble_study,
        check_results,
        read_results,
        write_results,
    )
    from expnet.studies.two_objects_dqn import run_gcdqn

    p = Params.from_dict(params)
    b = Budget(**budget) if budget else (Budget.quick() if quick else Budget())
    arm = None if peers is None else two_objects.PeerArm(**peers)
    folder = Path(out) / f"seed-{seed:03d}" / FOLDER
    path = folder / "results.json"
    old = None
    if path.exists():
        try:
            old = read_results(path)
        except ResultsFileError:
            old = None
        runs = len(old["two_objects"]["learning"]["runs"]) if old else None
        if not old or (old["seed"], old["params"], runs) != (seed, p.to_dict(), b.runs):
            old = None
    study = two_objects.TwoObjects(b, arm)
    told = Told(study.steps(), len(study.parts()))
    if old is not None:
        have = old["two_objects"].get("gcdqn", {}).get("budget")
        if arm is None or have == dataclasses.asdict(arm):
            return {"seed": seed, "results": old}
        told.advanced("", two_objects.TwoObjects(b).steps())  # the EN's parts: done
        section = {
            **old["two_objects"],
            "gcdqn": run_gcdqn(seed, p, arm, progress=lambda n: told.advanced("", n)),
        }
    else:
        section, _ = two_objects.run_two_objects(folder, seed, p, b, peers=arm, progress=told)
    results = check_results(assemble_study(seed, p, TWO_OBJECTS, section, quick=quick))
    folder.mkdir(parents=True, exist_ok=True)
    write_results(results, path)
    write_report(results, folder)
    return {"seed": seed, "results": results}


class Told:
    """The engine's progress told to the sweep from a Dask task: each run (``advance``, of
    ``total``) and each part that ends (``line``)."""

    def __init__(self, total: int, parts: int) -> None:
        self.total, self.parts, self.done = total, parts, 0

    def started(self, part: str, steps: int) -> None:
        if not self.done:
            self.advanced(part, 0)

    def advanced(self, part: str, n: float) -> None:
        from expnet.sweep.run import tell

        tell(advance=n, total=self.total)

    def ended(self, part: str, line: str) -> None:
        from expnet.sweep.run import tell

        self.done += 1
        tell(line=f"{part} done ({self.done} of {self.parts} parts)")


def _reached(runs: list[dict[str, Any]]) -> float:
    return mean(float(r["reached"]) for r in runs)


def _first10(runs: list[dict[str, Any]]) -> float:
    return mean(r["time_s"] for r in runs[:10])


def _views(separation: dict[str, Any]) -> dict[str, float]:
    """The share of the two-object network's experiences that see both blobs, and how many see
    the marker (blue) alone, from its flag combinations (``studies.two_objects.separation``)."""
    sets = [(set(flags.split(",")), n) for flags, n in separation["flag_sets"].items()]
    both = sum(n for flags, n in sets if {"blue_detected", "red_detected"} <= flags)
    alone = sum(n for flags, n in sets if "blue_detected" in flags and "red_detected" not in flags)
    return {
        "joint_view_share": both / max(1, separation["experiences"]),
        "marker_alone_experiences": float(alone),
    }


def headlines(results: dict[str, Any]) -> dict[str, float]:
    """One seed's headline numbers of the two-object study."""
    s = results["two_objects"]
    learning, one = s["learning"], s["one_object"]
    two_sep, one_sep = learning["separation"], one["separation"]
    h = {
        "learn_reached": _reached(learning["runs"]),
        "learn_last5_s": mean(r["time_s"] for r in learning["runs"][-5:]),
        "one_last5_s": mean(r["time_s"] for r in one["runs"][-5:]),
        "learn_robot_min": sum(r["time_s"] for r in learning["runs"]) / 60.0,
        "one_robot_min": sum(r["time_s"] for r in one["runs"]) / 60.0,
        "experiences_two": float(two_sep["experiences"]),
        "experiences_one": float(one_sep["experiences"]),
        "links_two": float(two_sep["links"]),
        "links_one": float(one_sep["links"]),
        "close_share_two": two_sep["close_pairs"] / max(1, two_sep["experiences"]),
        "close_share_one": one_sep["close_pairs"] / max(1, one_sep["experiences"]),
        **_views(two_sep),
    }
    for name, part in s["transfer"].items():
        pre, fresh = part["pregrounded"]["runs"], part["fresh"]["runs"]
        a, b = _first10(pre), _first10(fresh)
        h[f"{name}_pre_first10_s"], h[f"{name}_fresh_first10_s"] = a, b
        h[f"{name}_pre_reached"] = _reached(pre)
        h[f"{name}_fresh_reached"] = _reached(fresh)
        h[f"{name}_fresh_over_pre"] = b / a if a > 0 else math.nan
    if "gcdqn" in s:
        h.update(peer_headlines(s))
    return h


def peer_headlines(s: dict[str, Any]) -> dict[str, float]:
    """The goal-conditioned DQN's numbers beside the EN's on the same terms
    (``report.two_objects.within_limit``), and its learning runs."""
    from expnet.report.two_objects import within_limit

    g = s["gcdqn"]
    h = {
        "gcdqn_learn_reached": _reached(g["learning"]["runs"]),
        "gcdqn_learn_runs": float(len(g["learning"]["runs"])),
        **{f"gcdqn_{k}": float(v) for k, v in g["budget"].items()},  # learn_hours, runs, limit_s
    }
    for name, shares in within_limit(s).items():
        h.update({f"{name}_{k}_within": v for k, v in shares.items()})
    return h


def summarise_two_objects(per_seed: list[dict[str, Any]], quick: bool, params: Params) -> dict[str, Any]:
    """The statistics over seeds (fixed bootstrap generator: the summary is reproducible)."""
    rng = np.random.default_rng(0)
    rows = [headlines(s["results"]) for s in per_seed]
    keys = list(dict.fromkeys(k for r in rows for k in r))  # a seed without the DQN lacks its keys
    rows = [{k: r.get(k, math.nan) for k in keys} for r in rows]
    return {
        "schema": SCHEMA,
        "version": __version__,
        "environment": environment(),
        "quick": quick,
        "params": params.to_dict(),
        "seeds": [s["seed"] for s in per_seed],
        "headlines": {k: summarise([r[k] for r in rows], rng) for k in keys},
        "per_seed": [{"seed": s["seed"], **r} for s, r in zip(per_seed, rows, strict=True)],
    }


def _cell(stat: dict[str, float], scale: float = 1.0, digits: int = 1) -> str:
    if not stat["n"] or math.isnan(stat["mean"]):
        return "–"
    m, lo, hi = (stat[k] * scale for k in ("mean", "ci_low", "ci_high"))
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def table_lines(summary: dict[str, Any]) -> list[str]:
    """The markdown tables of a summary: learning with one object against two, and transfer."""
    h = summary["headlines"]
    lines = [
        f"Over {len(summary['seeds'])} seeds; mean [95% bootstrap interval].",
        "",
        "| learning the gripper goal | one object (study 1) | two objects |",
        "|---|---:|---:|",
        f"| mean of the last 5 runs (s) | {_cell(h['one_last5_s'])} | {_cell(h['learn_last5_s'])} |",
        f"| robot time learning (min) | {_cell(h['one_robot_min'])} | {_cell(h['learn_robot_min'])} |",
        f"| experiences | {_cell(h['experiences_one'], digits=0)} | {_cell(h['experiences_two'], digits=0)} |",
        f"| links | {_cell(h['links_one'], digits=0)} | {_cell(h['links_two'], digits=0)} |",
        f"| close pairs per experience | {_cell(h['close_share_one'], digits=2)} | "
        f"{_cell(h['close_share_two'], digits=2)} |",
        "",
        "| goal never trained on | reached, pre-grounded (%) | reached, fresh (%) | first 10 runs, "
        "pre-grounded (s) | first 10, fresh (s) | fresh ÷ pre-grounded |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for name in GOALS:
        if f"{name}_pre_reached" not in h:
            continue
        lines.append(
            f"| {name} | {_cell(h[f'{name}_pre_reached'], 100.0, 0)} | {_cell(h[f'{name}_fresh_reached'], 100.0, 0)} | "
            f"{_cell(h[f'{name}_pre_first10_s'])} | {_cell(h[f'{name}_fresh_first10_s'])} | "
            f"{_cell(h[f'{name}_fresh_over_pre'], digits=2)} |"
        )
    if "gcdqn_learn_reached" in h and h["gcdqn_learn_reached"]["n"]:
        n = h["gcdqn_learn_reached"]["n"]
        hours, runs, limit = (h[f"gcdqn_{k}"]["mean"] for k in ("learn_hours", "runs", "limit_s"))
        lines += [
            "",
            f"Against the goal-conditioned DQN with hindsight ({n} seeds; `expnet.peers.masked`): {hours:g} robot "
            f"hour{'' if hours == 1 else 's'} learning the gripper goal (it reached it in {_cell(h['gcdqn_learn_reached'], 100.0, 0)}% of "
            f"its {_cell(h['gcdqn_learn_runs'], digits=0)} runs), then {runs:g} runs of at most {limit:g} s per "
            f"goal. The share of the first {runs:g} runs that reached the goal within {limit:g} s:",
            "",
            "| goal | EN, pre-grounded (%) | EN, fresh (%) | DQN, zero-shot (%) | DQN, fine-tuned (%) |",
            "|---|---:|---:|---:|---:|",
        ]
        for name in GOALS:
            cells = [
                _cell(h[f"{name}_{k}_within"], 100.0, 0)
                for k in ("en_pre", "en_fresh", "gcdqn_zero", "gcdqn_tuned")
            ]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines


def seed_lines(summary: dict[str, Any]) -> list[str]:
    """The markdown tables of each seed's numbers, the figures an account of the study quotes:
    the network's growth, transfer, and (where it ran) the goal-conditioned DQN."""
    rows = summary["per_seed"]

    def f(v: float, digits: int = 0, scale: float = 1.0) -> str:
        return "–" if v is None or math.isnan(v) else f"{v * scale:.{digits}f}"

    def pair(r: dict[str, float], one: str, two: str, digits: int = 0) -> str:
        return f"{f(r[one], digits)} → {f(r[two], digits)} ({f(r[two] / r[one], 1)}×)"

    lines = [
        "Each seed, one object (study 1 on the same seed and budget) → two objects (×: the ratio):",
        "",
        "| seed | experiences | links | robot time learning (min) | last 5 runs (s) | both blobs in view (%) "
        "| marker alone | close pairs per experience, one / two |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['seed']} | {pair(r, 'experiences_one', 'experiences_two')} | {pair(r, 'links_one', 'links_two')} | "
            f"{pair(r, 'one_robot_min', 'learn_robot_min', 1)} | {pair(r, 'one_last5_s', 'learn_last5_s', 1)} | "
            f"{f(r['joint_view_share'], 0, 100.0)} | {f(r['marker_alone_experiences'])} | "
            f"{f(r['close_share_one'], 2)} / {f(r['close_share_two'], 2)} |"
        )
    goals = [g for g in GOALS if f"{g}_pre_reached" in rows[0]]
    lines += [
        "",
        "Each seed's transfer: the share of its 20 runs that reached the goal, pre-grounded / fresh (%), "
        "and the mean of the fresh network's first 10 runs over the pre-grounded one's:",
        "",
        "| seed | " + " | ".join(f"{g}: reached (%) | {g}: fresh ÷ pre" for g in goals) + " |",
        "|---:|" + "---:|---:|" * len(goals),
    ]
    for r in rows:
        cells = [
            f"{f(r[f'{g}_pre_reached'], 0, 100.0)} / {f(r[f'{g}_fresh_reached'], 0, 100.0)} | "
            f"{f(r[f'{g}_fresh_over_pre'], 2)}"
            for g in goals
        ]
        lines.append(f"| {r['seed']} | " + " | ".join(cells) + " |")
    dqn = [r for r in rows if not math.isnan(r.get("gcdqn_learn_runs", math.nan))]
    if dqn:
        n = int(dqn[0]["gcdqn_runs"])
        lines += [
            "",
            f"Each seed against the goal-conditioned DQN: its learning runs that reached the gripper goal, "
            f"and per goal how many of the first {n} runs reached it within "
            f"{dqn[0]['gcdqn_limit_s']:g} s: EN pre-grounded / DQN zero-shot / DQN fine-tuned:",
            "",
            "| seed | DQN learning, reached | " + " | ".join(goals) + " |",
            "|---:|---:|" + "---:|" * len(goals),
        ]
        for r in dqn:
            runs = r["gcdqn_learn_runs"]
            cells = [
                " / ".join(
                    f(r[f"{g}_{k}_within"], 0, r["gcdqn_runs"])
                    for k in ("en_pre", "gcdqn_zero", "gcdqn_tuned")
                )
                for g in goals
            ]
            lines.append(
                f"| {r['seed']} | {f(r['gcdqn_learn_reached'], 0, runs)} of {f(runs)} | "
                + " | ".join(cells)
                + " |"
            )
    return lines


def figure(summary: dict[str, Any], path: str | Path) -> Path:
    """Each goal's mean time of the first 10 runs, pre-grounded against fresh, with 95% intervals;
    and the network's size with one object against two."""
    from expnet.report.figures import plt, save_figure
    from expnet.report.two_objects import FRESH, ONE, PRE

    h = summary["headlines"]
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.3), gridspec_kw={"width_ratios": [3, 2]})
    goals = [g for g in GOALS if f"{g}_pre_first10_s" in h]
    for k, (side, colour, label) in enumerate((("pre", PRE, "pre-grounded"), ("fresh", FRESH, "fresh"))):
        stats = [h[f"{g}_{side}_first10_s"] for g in goals]
        x = np.arange(len(goals)) + (k - 0.5) * 0.38
        m = np.array([s["mean"] for s in stats])
        err = np.array([[s["mean"] - s["ci_low"] for s in stats], [s["ci_high"] - s["mean"] for s in stats]])
        left.bar(x, m, width=0.38, color=colour, label=label, yerr=err, capsize=3)
    left.set_xticks(np.arange(len(goals)), goals, fontsize=8)
    left.set_ylabel("mean of the first 10 runs (s)")
    left.legend(frameon=False, fontsize=8)
    left.set_title("Goals never trained on", fontsize=10)
    for k, (key, colour, label) in enumerate((("one", ONE, "one object"), ("two", PRE, "two objects"))):
        stats = [h[f"experiences_{key}"], h[f"links_{key}"]]
        x = np.arange(2) + (k - 0.5) * 0.38
        m = np.array([s["mean"] for s in stats])
        err = np.array([[s["mean"] - s["ci_low"] for s in stats], [s["ci_high"] - s["mean"] for s in stats]])
        right.bar(x, m, width=0.38, color=colour, label=label, yerr=err, capsize=3)
    right.set_xticks([0, 1], ["experiences", "links"])
    right.legend(frameon=False, fontsize=8)
    right.set_title("The network after learning", fontsize=10)
    fig.suptitle(
        f"Two objects, one network: {len(summary['seeds'])} seeds, 95% intervals", fontsize=10, y=1.04
    )
    return save_figure(fig, path)


def write_two_objects_report(summary: dict[str, Any], out: Path) -> None:
    """``two-objects.json``, ``two-objects.md`` and ``two-objects.png`` in ``out``."""
    write_atomic(out / "two-objects.json", json.dumps(summary, indent=1, allow_nan=False))
    figure(summary, out / "two-objects.png")
    text = [
        "# Two objects, one network: the sweep",
        "",
        *table_lines(summary),
        "",
        "![sweep](two-objects.png)",
    ]
    write_atomic(out / "two-objects.md", "\n".join(text) + "\n")


def two_objects_sweep(
    seeds: list[int],
    out: Path,
    *,
    quick: bool = False,
    params: Params | None = None,
    budget: Budget | None = None,
    scheduler: str | None = None,
    workers: int = 2,
    progress: Callable[[int, str], None] | None = None,
    on_event: Callable[[int, dict[str, Any]], None] | None = None,
    client: Any = None,
    peers: Any = None,
) -> dict[str, Any]:
    """The two-object study on every seed on Dask (as ``sweep`` runs its seeds), with ``peers`` (a
    ``PeerArm``) the goal-conditioned DQN too; writes and returns the summary. ``on_event(seed,
    fields)`` hears each seed's runs and parts as they end (``run_two_objects_seed``)."""
    from expnet.sweep.run import run_tasks
    from expnet.sweep.stats import json_clean

    if not seeds:
        raise ExpnetError("no seeds to run")
    params = params or Params()
    out.mkdir(parents=True, exist_ok=True)
    args = (
        str(out), quick, params.to_dict(), None if budget is None else budget.to_dict(),
        None if peers is None else dataclasses.asdict(peers),
    )  # fmt: skip
    done, failed, _ = run_tasks(
        run_two_objects_seed,
        seeds,
        args,
        scheduler=scheduler,
        workers=workers,
        progress=progress,
        on_event=on_event,
        client=client,
    )
    summary = json_clean(summarise_two_objects([done[s] for s in sorted(done)], quick, params))
    summary["failed"] = [{"seed": s, "error": failed[s]} for s in sorted(failed)]
    if done:
        write_two_objects_report(summary, out)
    return summary
