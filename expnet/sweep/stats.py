"""Statistics over seeds: each seed's headline numbers, and their mean, median and 95% bootstrap
interval.

The interval is the percentile bootstrap of the mean: resample the seeds with replacement
``resamples`` times, take each resample's mean, and report the 2.5th and 97.5th percentiles. Seeds
where a headline is undefined (NaN, e.g. a ratio over zero) are left out of that headline only.
"""

from __future__ import annotations

import math
from statistics import mean
from typing import Any

import numpy as np

from expnet.core.validate import json_number
from expnet.report.pairs import PAPER_TRIALS, study3_ratio


def _mean_time(runs: list[dict[str, Any]]) -> float:
    return mean(r["time_s"] for r in runs)


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 else math.nan


def _following(runs: list[dict[str, Any]]) -> float:
    """The share of the runs' time spent following (NaN for no time)."""
    return _ratio(sum(r["follow_s"] for r in runs), sum(r["time_s"] for r in runs))


def headlines(results: dict[str, Any]) -> dict[str, float]:
    """One seed's headline numbers from its ``results.json`` (the rows of the report)."""
    s1, s2, s3 = results["study1"], results["study2"], results["study3"]
    random, grounded = s1["random"]["mean_time_s"], s1["grounded_time_s"]
    pre, fresh = s2["pregrounded"]["runs"], s2["fresh"]["runs"]
    en, wander = s3["en"]["trials"][:PAPER_TRIALS], s3["wander"]["trials"][:PAPER_TRIALS]
    return {
        "study1_random_s": random,
        "study1_grounded_s": grounded,
        "study1_speedup": _ratio(random, grounded),
        "study1_experiences": float(s1["runs"][-1]["experiences"]),
        "study1_links": float(s1["runs"][-1]["links"]),
        "study2_pregrounded_s": _mean_time(pre),
        "study2_fresh_first10_s": _mean_time(fresh[:10]),
        "study2_pregrounded_reached": mean(r["reached"] for r in pre),
        "study2_fresh_reached": mean(r["reached"] for r in fresh),
        "study3_en_in_view_s": mean(t["time_in_view_s"] for t in en),
        "study3_wander_in_view_s": mean(t["time_in_view_s"] for t in wander),
        "study3_en_carried_s": mean(t.get("carried_in_view_s", math.nan) for t in en),
        "study3_wander_carried_s": mean(t.get("carried_in_view_s", math.nan) for t in wander),
        "study3_en_carries": float(sum(t.get("carries", math.nan) for t in en)),
        "study3_wander_carries": float(sum(t.get("carries", math.nan) for t in wander)),
        "study3_en_collisions": float(sum(t["collisions"] for t in en)),
        "study3_wander_collisions": float(sum(t["collisions"] for t in wander)),
        **where_time_goes(pre, "study2_pregrounded"),
        **exit_shares(en),
        **attributed(en, "en"),
        **attributed(wander, "wander"),
        **paired(results),
    }


def where_time_goes(runs: list[dict[str, Any]], part: str) -> dict[str, float]:
    """A part's runs' ``RunTrace``, per run: the time in loops and the share of it following, lost
    episodes, and the final approach over the runs that reached (NaN for files from before 0.15)."""
    if not runs or "loop_s" not in runs[0]:
        return dict.fromkeys(
            (f"{part}_loop_s", f"{part}_loop_follow_share", f"{part}_lost_episodes", f"{part}_approach_s"),
            math.nan,
        )
    approach = [r["approach_s"] for r in runs if r["approach_s"] is not None]
    return {
        f"{part}_loop_s": mean(r["loop_s"] for r in runs),
        f"{part}_loop_follow_share": _ratio(
            sum(r["loop_follow_s"] for r in runs), sum(r["loop_s"] for r in runs)
        ),
        f"{part}_lost_episodes": mean(r["lost_episodes"] for r in runs),
        f"{part}_approach_s": mean(approach) if approach else math.nan,
    }


def attributed(trials: list[dict[str, Any]], side: str) -> dict[str, float]:
    """A side's attribution over its trials (``protocol.attribution``): per trial, the time in view
    while the wall avoidance and the hold drove, and touching the front; and in all, the head-on
    and side collisions (NaN for files from before 0.14)."""
    found = [t["attribution"] for t in trials if "attribution" in t]
    n = len(found) or math.nan
    return {
        f"study3_{side}_in_view_avoid_s": sum(a["in_view_s"]["avoid"] for a in found) / n,
        f"study3_{side}_in_view_hold_s": sum(a["in_view_s"]["hold"] for a in found) / n,
        f"study3_{side}_contact_in_view_s": sum(a["contact_in_view_s"] for a in found) / n,
        f"study3_{side}_head_on_collisions": float(sum(a["head_on_collisions"] for a in found))
        if found
        else math.nan,
        f"study3_{side}_side_collisions": float(sum(a["side_collisions"] for a in found))
        if found
        else math.nan,
    }


def exit_shares(trials: list[dict[str, Any]]) -> dict[str, float]:
    """The EN's exits by kind of action: how many per trial, and the share that lasted 2 s (NaN for
    files from before exits were counted)."""
    counted = [t["exits"] for t in trials if "exits" in t]
    found = {}
    for kind in ("backward", "forward", "turn"):
        made, kept = sum(e[kind][0] for e in counted), sum(e[kind][1] for e in counted)
        found[f"study3_{kind}_exits"] = made / len(counted) if counted else math.nan
        found[f"study3_{kind}_exits_lasting"] = _ratio(kept, made)
    return found


GROUNDED_AFTER = 5  # study 1's runs after this many count as grounded
LONG_FOLLOW_S = 120.0


def paired(results: dict[str, Any]) -> dict[str, float]:
    """Per seed, the comparisons the paper's claims rest on, and the networks' health.

    The study-2 ratio is pre-grounded time per run over that seed's study-1 grounded time; the
    bound ratios divide study 1's grounded time and study 2's pre-grounded time by the hand-written
    controllers' on the same set-up (``expnet.studies.bounds``; NaN for files before 0.5); the
    differences pair a seed's two conditions; a long follow is a grounded run (study 1 after run 5,
    study 2 pre-grounded) that followed for over 120 s. The shares come from the diagnostics of
    results.json (NaN where an older file has none).
    """
    s1, s2, s3 = results["study1"], results["study2"], results["study3"]
    pre = _mean_time(s2["pregrounded"]["runs"])
    grounded_runs = s1["runs"][GROUNDED_AFTER:] + s2["pregrounded"]["runs"]
    d1, d3 = s1.get("diagnostics") or {}, s3["en"].get("diagnostics") or {}
    bounds = results.get("bounds") or {}  # since 0.5
    edge = d3.get("nearest_edge_share")
    en, wander = s3["en"]["trials"], s3["wander"]["trials"]
    first = slice(0, PAPER_TRIALS)
    return {
        "study3_in_view_ratio": study3_ratio(s3),
        "study3_not_carried_ratio": study3_ratio(s3, "not carried"),
        "study3_later_in_view_ratio": study3_ratio(s3, trials=slice(PAPER_TRIALS, None)),
        "study2_pre_over_study1": _ratio(pre, s1["grounded_time_s"]),
        "study2_fresh_minus_pre_s": _mean_time(s2["fresh"]["runs"][:10]) - pre,
        "study3_collisions_en_minus_wander": float(
            sum(a["collisions"] - b["collisions"] for a, b in zip(en[first], wander[first], strict=True))
        ),
        "grounded_runs_following_over_120s": float(sum(r["follow_s"] > LONG_FOLLOW_S for r in grounded_runs)),
        "study1_short_link_share": float(d1.get("short_link_share", math.nan)),
        "study1_following_last5": _following(s1["runs"][-5:]),
        "study2_pregrounded_following": _following(s2["pregrounded"]["runs"]),
        "study1_over_bound": _ratio(
            s1["grounded_time_s"], bounds.get("study1", {}).get("mean_time_s", math.nan)
        ),
        "study2_over_bound": _ratio(pre, bounds.get("study2", {}).get("mean_time_s", math.nan)),
        "study3_nearest_edge_share": math.nan if edge is None else float(edge),
    }


def baseline_headlines(q: dict[str, Any]) -> dict[str, float]:
    """One seed's Q-learning numbers, beside the EN's."""

    def mean_time(runs: list[dict[str, Any]]) -> float:
        return float(np.mean([r["time_s"] for r in runs]))

    runs1 = q["study1"]["runs"]
    trials = q["study3"]["trials"]
    return {
        "q_study1_last5_s": mean_time(runs1[-5:]),
        "q_study1_reached": float(np.mean([r["reached"] for r in runs1])),
        "q_study2_switched_s": mean_time(q["study2"]["switched"]["runs"]),
        "q_study2_fresh_first10_s": mean_time(q["study2"]["fresh"]["runs"][:10]),
        "q_study2_switched_reached": float(np.mean([r["reached"] for r in q["study2"]["switched"]["runs"]])),
        "q_study3_in_view_s": float(np.mean([t["time_in_view_s"] for t in trials])),
        "q_study3_collisions": float(sum(t["collisions"] for t in trials)),
    }


def bootstrap_ci(
    values: Any, rng: np.random.Generator, *, level: float = 0.95, resamples: int = 10_000
) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of ``values`` (NaNs dropped)."""
    x = np.asarray(values, dtype=np.float64)
    x = x[~np.isnan(x)]
    if x.size == 0:
        return math.nan, math.nan
    means = x[rng.integers(0, x.size, size=(resamples, x.size))].mean(axis=1)
    tail = (1.0 - level) / 2.0
    low, high = np.quantile(means, [tail, 1.0 - tail])
    return float(low), float(high)


def summarise(values: Any, rng: np.random.Generator, *, resamples: int = 10_000) -> dict[str, float]:
    """n, mean, median and the 95% bootstrap interval of the mean (NaNs dropped)."""
    x = np.asarray(values, dtype=np.float64)
    x = x[~np.isnan(x)]
    if x.size == 0:
        return {"n": 0, "mean": math.nan, "median": math.nan, "ci_low": math.nan, "ci_high": math.nan}
    low, high = bootstrap_ci(x, rng, resamples=resamples)
    return {
        "n": int(x.size),
        "mean": float(x.mean()),
        "median": float(np.median(x)),
        "ci_low": low,
        "ci_high": high,
    }


def summarise_rows(rows: list[dict[str, float]], rng: np.random.Generator) -> dict[str, dict[str, float]]:
    """Each key of the rows (one per seed) summarised over them, in the first row's order, with one
    generator resampling the keys in turn (so a summary depends on the keys before it)."""
    return {k: summarise([r[k] for r in rows], rng) for k in (rows[0] if rows else {})}


def per_run_bands(
    curves: list[list[float]], rng: np.random.Generator, *, resamples: int = 2_000
) -> dict[str, list[float]]:
    """For curves of equal length (time per run, one curve per seed): per run, the mean over seeds
    and its 95% bootstrap interval (for Fig. 6 with bands)."""
    arr = np.asarray(curves, dtype=np.float64)
    lows, highs = zip(
        *(bootstrap_ci(arr[:, k], rng, resamples=resamples) for k in range(arr.shape[1])), strict=True
    )
    return {"mean": arr.mean(axis=0).tolist(), "ci_low": list(lows), "ci_high": list(highs)}


def json_clean(value: Any) -> Any:
    """NaN (an undefined statistic) as null, everywhere in ``value``, for strict JSON."""
    if isinstance(value, float):
        return json_number(value)
    if isinstance(value, dict):
        return {k: json_clean(v) for k, v in value.items()}
    if isinstance(value, list):
        return [json_clean(v) for v in value]
    return value
