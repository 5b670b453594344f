"""The two-object study's section of ``results.json`` (``two_objects``), field by field, and its
goal-conditioned DQN's (``gcdqn``); ``expnet.studies.results.check_study`` calls it."""

from __future__ import annotations

from typing import Any

from expnet.studies.results import F, ResultsFileError, agrees, check_diagnostics, check_runs


def check_separation(value: Any, at: str) -> dict[str, Any]:
    """A network's size and Eq. 1's separation (``two_objects.separation``)."""
    F.keys(value, {"experiences", "links", "close_pairs", "flag_sets"}, at)
    n = F.integer(value["experiences"], f"{at}.experiences", 0)
    F.integer(value["links"], f"{at}.links", 0)
    F.integer(value["close_pairs"], f"{at}.close_pairs", 0, n * (n - 1) // 2 + 1)
    counts = [
        F.integer(c, f"{at}.flag_sets.{k}", 1)
        for k, c in F.mapping(value["flag_sets"], f"{at}.flag_sets").items()
    ]
    if sum(counts) != n:
        raise ResultsFileError(f"{at}.flag_sets: {sum(counts)} experiences, but experiences is {n}")
    return dict(value)


def _grows(runs: list[dict[str, Any]], separation: dict[str, Any], at: str) -> None:
    """A network's separation is of the network after its last run."""
    for key in ("experiences", "links"):
        agrees(runs[-1][key], separation[key], f"{at}.separation.{key}", "the last run")


def check_two_objects(value: Any, at: str) -> dict[str, Any]:
    """The two-object study's section (``expnet.studies.two_objects``)."""
    F.keys(value, {"objects", "touch_y", "learning", "one_object", "transfer"}, at, optional={"gcdqn"})
    F.number(value["touch_y"], f"{at}.touch_y", 0.0)
    learning = F.keys(value["learning"], {"goal", "runs", "diagnostics", "separation"}, f"{at}.learning")
    F.string(learning["goal"], f"{at}.learning.goal")
    runs = check_runs(learning["runs"], f"{at}.learning.runs")
    check_diagnostics(learning["diagnostics"], f"{at}.learning.diagnostics")
    _grows(runs, check_separation(learning["separation"], f"{at}.learning.separation"), f"{at}.learning")
    one = F.keys(value["one_object"], {"runs", "separation"}, f"{at}.one_object")
    one_runs = check_runs(one["runs"], f"{at}.one_object.runs")
    _grows(one_runs, check_separation(one["separation"], f"{at}.one_object.separation"), f"{at}.one_object")
    transfer = F.mapping(value["transfer"], f"{at}.transfer")
    if not transfer:
        raise ResultsFileError(f"{at}.transfer: no goals")
    for name, part in transfer.items():
        where = f"{at}.transfer.{name}"
        F.keys(part, {"goal", "pregrounded", "fresh"}, where)
        F.string(part["goal"], f"{where}.goal")
        for side in ("pregrounded", "fresh"):
            F.keys(part[side], {"runs", "diagnostics"}, f"{where}.{side}")
            side_runs = check_runs(part[side]["runs"], f"{where}.{side}.runs")
            check_diagnostics(part[side]["diagnostics"], f"{where}.{side}.diagnostics")
            if len(side_runs) != len(runs):
                raise ResultsFileError(
                    f"{where}.{side}.runs: {len(side_runs)} runs, but learning has {len(runs)}"
                )
    if "gcdqn" in value:
        check_gcdqn(value["gcdqn"], set(transfer), f"{at}.gcdqn")
    return dict(value)


def _peer_runs(value: Any, where: str, limit: float | None = None) -> list[dict[str, Any]]:
    """A peer's runs: time, reached, and the robot time spent when each ended (their running sum)."""
    runs = F.list(value, where)
    spent = 0.0
    for k, r in enumerate(runs):
        at = f"{where}[{k}]"
        F.keys(r, {"time_s", "reached", "robot_s"}, at)
        t = F.number(r["time_s"], f"{at}.time_s", 0.0)
        F.boolean(r["reached"], f"{at}.reached")
        spent += t
        agrees(spent, F.number(r["robot_s"], f"{at}.robot_s", 0.0), f"{at}.robot_s", "the runs' times")
        if limit is not None and t > limit + 1e-6:
            raise ResultsFileError(f"{at}.time_s: {t} s, beyond the limit of {limit} s")
    return runs


def check_gcdqn(value: Any, goals: set[str], at: str) -> dict[str, Any]:
    """The goal-conditioned DQN's part of the two-object study (``two_objects.run_gcdqn``)."""
    F.keys(value, {"budget", "learning", "zero_shot", "fine_tuned"}, at)
    budget = F.keys(value["budget"], {"learn_hours", "runs", "limit_s"}, f"{at}.budget")
    F.number(budget["learn_hours"], f"{at}.budget.learn_hours", 0.0)
    n = F.integer(budget["runs"], f"{at}.budget.runs", 1)
    limit = F.number(budget["limit_s"], f"{at}.budget.limit_s", 0.0)
    learning = F.keys(value["learning"], {"runs", "reached"}, f"{at}.learning")
    runs = _peer_runs(learning["runs"], f"{at}.learning.runs")
    agrees(sum(r["reached"] for r in runs), learning["reached"], f"{at}.learning.reached", "the runs")
    for kind in ("zero_shot", "fine_tuned"):
        F.keys(value[kind], goals, f"{at}.{kind}")
        for name in sorted(goals):
            where = f"{at}.{kind}.{name}"
            if len(_peer_runs(value[kind][name], where, limit)) != n:
                raise ResultsFileError(f"{where}: must have {n} runs (the budget's)")
    return dict(value)
