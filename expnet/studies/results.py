"""``results.json`` (schema ``expnet/results-v1``, or ``expnet/study-v1`` for one study on its own;
docs/design.md, "Files"): assemble, write atomically, read back.

``read_results`` validates the whole document field by field (``check_results``); the checkpoints
validate their finished runs with the same checks (``check_run``, ``check_trial``).
"""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path
from typing import Any

from expnet import __version__
from expnet.core.errors import ExpnetError
from expnet.core.params import ADDED, Params, ParamsError
from expnet.core.validate import Fields
from expnet.io.environment import check_environment, environment
from expnet.io.files import read_json, write_atomic

SCHEMA = "expnet/results-v1"
STUDY_SCHEMA = "expnet/study-v1"  # one study on its own (``expnet study N``)
RUN_KEYS = {"run", "time_s", "explore_s", "follow_s", "reached", "experiences", "links"}
RUN_TRACE = {"loops", "loop_s", "loop_follow_s", "lost_episodes", "lost_s", "approach_s"}
RANDOM_KEYS = {"time_s", "reached"}
TRIAL_KEYS = {
    "time_in_view_s", "carried_in_view_s", "carries", "steered_in_view_s", "collisions", "exits",
}  # fmt: skip


class ResultsFileError(ExpnetError, ValueError):
    """A results file is missing, unreadable or invalid."""


F = Fields(ResultsFileError)


TWO_OBJECTS = "two-objects"  # ``expnet study two-objects``: its section is ``two_objects``


def section_key(study: int | str) -> str:
    """The key of a study's section: ``study1`` … ``study3``, ``two_objects``."""
    return "two_objects" if study == TWO_OBJECTS else f"study{study}"


def assemble_study(
    seed: int, params: Params, number: int | str, section: dict[str, Any], quick: bool = False
) -> dict[str, Any]:
    """One study's results document (``expnet/study-v1``): the header, then the study's section
    (``section_key``)."""
    return {
        **assemble(seed, quick, params),
        "schema": STUDY_SCHEMA,
        "study": number,
        section_key(number): section,
    }


def assemble(seed: int, quick: bool, params: Params, **sections: dict[str, Any]) -> dict[str, Any]:
    """The results document: header first (schema, version, environment, seed, mode, parameters),
    then studies."""
    return {
        "schema": SCHEMA,
        "version": __version__,
        "environment": environment(),
        "seed": seed,
        "quick": quick,
        "params": params.to_dict(),
        **sections,
    }


def write_results(results: dict[str, Any], path: str | Path) -> None:
    write_atomic(path, json.dumps(results, indent=1, allow_nan=False))


def read_results(path: str | Path) -> dict[str, Any]:
    """Read a results file back, refusing anything that is not a valid results or study document."""
    path = Path(path)
    data = read_json(
        path,
        ResultsFileError,
        missing=f"{path}: no such results file",
        unreadable=f"{path}: not a readable results file",
    )
    return check_results(data, str(path))


def check_run(entry: Any, where: str) -> dict[str, Any]:
    """One RUN entry: run number, times (s, ≥ 0; explore + follow = time), reached, sizes, and
    (since 0.15) its loops, lost episodes and final approach."""
    F.keys(entry, RUN_KEYS, where, optional=RUN_TRACE)
    F.integer(entry["run"], f"{where}.run", 1)
    for key in ("time_s", "explore_s", "follow_s"):
        F.number(entry[key], f"{where}.{key}", 0.0)
    F.boolean(entry["reached"], f"{where}.reached")
    F.integer(entry["experiences"], f"{where}.experiences", 0)
    F.integer(entry["links"], f"{where}.links", 0)
    agrees(entry["explore_s"] + entry["follow_s"], entry["time_s"], f"{where}.time_s", "explore_s + follow_s")
    if RUN_TRACE & set(entry):  # since 0.15
        check_run_trace(entry, where)
    return entry


def check_run_trace(entry: Any, where: str) -> None:
    """A run's ``RunTrace`` fields: all of them; loops within the run's time, following within the
    loops; the approach null unless the run reached its goal."""
    missing = RUN_TRACE - set(entry)
    if missing:
        raise ResultsFileError(f"{where}: missing {', '.join(sorted(missing))}")
    F.integer(entry["loops"], f"{where}.loops")
    F.integer(entry["lost_episodes"], f"{where}.lost_episodes")
    for key in ("loop_s", "loop_follow_s", "lost_s"):
        F.number(entry[key], f"{where}.{key}", 0.0)
    if entry["loop_follow_s"] > entry["loop_s"] + 1e-9:
        raise ResultsFileError(f"{where}.loop_follow_s: more than the loops' time")
    if entry["approach_s"] is not None:
        if not entry["reached"]:
            raise ResultsFileError(f"{where}.approach_s: a run that did not reach its goal has none")
        if F.number(entry["approach_s"], f"{where}.approach_s", 0.0) > entry["time_s"] + 1e-9:
            raise ResultsFileError(f"{where}.approach_s: longer than the run")


def agrees(computed: float, stored: Any, where: str, what: str) -> None:
    """A derived number must be what the rest of the file says it is."""
    if abs(computed - stored) > 1e-6 * max(1.0, abs(computed)):
        raise ResultsFileError(f"{where}: is {stored!r}, but {what} gives {computed!r}")


def _mean(values: list[float]) -> float:
    return sum(values) / len(values)


def check_runs(value: Any, where: str) -> list[dict[str, Any]]:
    runs = [check_run(r, f"{where}[{k}]") for k, r in enumerate(F.list(value, where))]
    if not runs:
        raise ResultsFileError(f"{where}: no runs")
    for k, r in enumerate(runs):
        if r["run"] != k + 1:
            raise ResultsFileError(f"{where}[{k}].run: must be {k + 1} (runs are numbered in order)")
    return runs


def check_random_trial(entry: Any, where: str) -> dict[str, Any]:
    F.keys(entry, RANDOM_KEYS, where)
    F.number(entry["time_s"], f"{where}.time_s", 0.0)
    F.boolean(entry["reached"], f"{where}.reached")
    return entry


DIAGNOSTICS = {"short_link_share", "experience_changes", "returns_to_previous", "returns_share",
               "following_over_15s", "p_goal_at_decisions"}  # fmt: skip


def check_diagnostics(value: Any, where: str, edge: bool = False) -> dict[str, Any]:
    """A diagnostics block: shares in [0, 1] (or null), counts, the P(goal) histogram of 10 bins."""
    F.keys(value, DIAGNOSTICS | ({"nearest_edge_share"} if edge else set()), where)
    for key in ("experience_changes", "returns_to_previous", "following_over_15s"):
        F.integer(value[key], f"{where}.{key}")
    for k, v in enumerate(F.list(value["p_goal_at_decisions"], f"{where}.p_goal_at_decisions", 10)):
        F.integer(v, f"{where}.p_goal_at_decisions[{k}]")
    changes, returns = value["experience_changes"], value["returns_to_previous"]
    if returns > changes:
        raise ResultsFileError(f"{where}.returns_to_previous: more than the experience changes")
    shares = ["short_link_share", "returns_share"] + (["nearest_edge_share"] if edge else [])
    for key in shares:  # null only where undefined: no changes, no edge experience with an action
        if value[key] is None and key != "short_link_share" and (key != "returns_share" or not changes):
            continue
        if F.number(value[key], f"{where}.{key}", 0.0) > 1.0 + 1e-9:
            raise ResultsFileError(f"{where}.{key}: a share must lie in [0, 1], got {value[key]!r}")
    if changes:
        agrees(returns / changes, value["returns_share"], f"{where}.returns_share", "returns / changes")
    elif value["returns_share"] is not None:
        raise ResultsFileError(f"{where}.returns_share: must be null with no experience changes")
    return value


def check_trial(entry: Any, where: str, steered: bool | None = None) -> dict[str, Any]:
    """One study-3 trial: time with the object in view (s) and front-on collisions; an EN trial
    (``steered``) has its diagnostics, a wander-only one none (``None``: either)."""
    extra = {"diagnostics"}
    F.keys(
        entry, TRIAL_KEYS | (extra if steered else set()), where,
        optional=(extra if steered is None else set()) | {"attribution", "collisions_counted"},  # 0.14, 0.15
    )  # fmt: skip
    if entry.get("collisions_counted", COUNTED[0]) not in COUNTED:
        raise ResultsFileError(f"{where}.collisions_counted: one of {', '.join(COUNTED)}")
    if "collisions_counted" in entry and "attribution" not in entry:  # written together, since 0.15
        raise ResultsFileError(f"{where}: missing field 'attribution' (its collisions_counted needs it)")
    if "diagnostics" in entry:
        check_diagnostics(entry["diagnostics"], f"{where}.diagnostics")
    in_view = F.number(entry["time_in_view_s"], f"{where}.time_in_view_s", 0.0)
    if F.number(entry["steered_in_view_s"], f"{where}.steered_in_view_s", 0.0) > in_view + 1e-6:
        raise ResultsFileError(f"{where}.steered_in_view_s: longer than the time in view")
    if F.number(entry["carried_in_view_s"], f"{where}.carried_in_view_s", 0.0) > in_view + 1e-6:
        raise ResultsFileError(f"{where}.carried_in_view_s: longer than the time in view")
    F.integer(entry["carries"], f"{where}.carries", 0)
    F.keys(entry["exits"], {"backward", "forward", "turn"}, f"{where}.exits")
    for kind, counts in entry["exits"].items():
        made, kept = (
            F.integer(c, f"{where}.exits.{kind}", 0) for c in F.list(counts, f"{where}.exits.{kind}", 2)
        )
        if kept > made:
            raise ResultsFileError(f"{where}.exits.{kind}: more lasting exits than exits")
    F.integer(entry["collisions"], f"{where}.collisions", 0)
    if "attribution" in entry:  # after the counts it must add up to are checked
        check_attribution(entry["attribution"], entry, f"{where}.attribution")
    return entry


DRIVERS = ("follow", "explore", "avoid", "hold", "wander")  # protocol.DRIVERS
COUNTED = ("front", "head-on")  # Params.collision_count: what a trial's "collisions" counts


def check_attribution(value: Any, trial: dict[str, Any], where: str) -> dict[str, Any]:
    """A trial's attribution (``protocol.attribution``): it must add up to the trial's own counts."""
    F.keys(
        value,
        {"in_view_s", "collisions", "head_on_collisions", "side_collisions", "contact_in_view_s"},
        where,
    )
    seen = F.keys(value["in_view_s"], set(DRIVERS), f"{where}.in_view_s")
    by = F.keys(value["collisions"], set(DRIVERS), f"{where}.collisions")
    total = sum(F.number(seen[d], f"{where}.in_view_s.{d}", 0.0) for d in DRIVERS)
    if abs(total - trial["time_in_view_s"]) > 1e-6 * max(1.0, total):
        raise ResultsFileError(f"{where}.in_view_s: adds up to {total}, not the time in view")
    counts = [F.integer(by[d], f"{where}.collisions.{d}", 0) for d in DRIVERS]
    head = F.integer(value["head_on_collisions"], f"{where}.head_on_collisions", 0)
    side = F.integer(value["side_collisions"], f"{where}.side_collisions", 0)
    counted = trial.get("collisions_counted", "front")  # before 0.15 every front contact
    if sum(counts) != head + side or (head if counted == "head-on" else head + side) != trial["collisions"]:
        raise ResultsFileError(f"{where}: its collisions do not add up to the trial's {trial['collisions']}")
    if (
        F.number(value["contact_in_view_s"], f"{where}.contact_in_view_s", 0.0)
        > trial["time_in_view_s"] + 1e-6
    ):
        raise ResultsFileError(f"{where}.contact_in_view_s: longer than the time in view")
    return dict(value)


def _items(value: Any, where: str, check: Any) -> list[dict[str, Any]]:
    items = [check(t, f"{where}[{k}]") for k, t in enumerate(F.list(value, where))]
    if not items:
        raise ResultsFileError(f"{where}: no trials")
    return items


def check_study1(value: Any, at: str) -> list[dict[str, Any]]:
    """Study 1's section (with its random control); returns its runs."""
    s1 = F.keys(value, {"runs", "grounded_time_s", "random", "diagnostics"}, at)
    check_diagnostics(s1["diagnostics"], f"{at}.diagnostics")
    runs = check_runs(s1["runs"], f"{at}.runs")
    grounded = F.number(s1["grounded_time_s"], f"{at}.grounded_time_s", 0.0)
    agrees(_mean([r["time_s"] for r in runs[-5:]]), grounded, f"{at}.grounded_time_s", "the last 5 runs")
    random = F.keys(s1["random"], {"trials", "mean_time_s"}, f"{at}.random")
    trials = _items(random["trials"], f"{at}.random.trials", check_random_trial)
    mean = F.number(random["mean_time_s"], f"{at}.random.mean_time_s", 0.0)
    agrees(_mean([t["time_s"] for t in trials]), mean, f"{at}.random.mean_time_s", "the trials")
    return runs


def check_bounds(value: Any, at: str) -> dict[str, Any]:
    """The bounds' section (``expnet.studies.bounds``): each study's runs and their mean."""
    for study in F.keys(value, {"study1", "study2"}, at):
        check_bound(value[study], f"{at}.{study}")
    return dict(value)


def check_bound(value: Any, at: str) -> dict[str, Any]:
    """One study's bound: its runs and their mean."""
    part = F.keys(value, {"runs", "mean_time_s"}, at)
    runs = F.list(part["runs"], f"{at}.runs")
    if not runs:
        raise ResultsFileError(f"{at}.runs: no runs")
    for k, r in enumerate(runs):
        where = f"{at}.runs[{k}]"
        F.keys(r, {"run", "time_s", "reached"}, where)
        F.integer(r["run"], f"{where}.run", k + 1, k + 2)
        F.number(r["time_s"], f"{where}.time_s", 0.0)
        F.boolean(r["reached"], f"{where}.reached")
    mean = F.number(part["mean_time_s"], f"{at}.mean_time_s", 0.0)
    agrees(_mean([r["time_s"] for r in runs]), mean, f"{at}.mean_time_s", "the runs")
    return dict(value)


def check_study2(value: Any, at: str) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Study 2's section; returns the pre-grounded runs and the pre-grounded part."""
    s2 = F.keys(value, {"goal_box", "pregrounded", "fresh"}, at)
    F.numbers(s2["goal_box"], f"{at}.goal_box", 3)
    keys = {"runs", "experiences_before", "experiences_after", "links_before", "links_after", "diagnostics"}
    pre = F.keys(s2["pregrounded"], keys, f"{at}.pregrounded")
    runs = check_runs(pre["runs"], f"{at}.pregrounded.runs")
    check_diagnostics(pre["diagnostics"], f"{at}.pregrounded.diagnostics")
    for key in sorted(keys - {"runs", "diagnostics"}):
        F.integer(pre[key], f"{at}.pregrounded.{key}")
    for key in ("experiences", "links"):
        agrees(runs[-1][key], pre[f"{key}_after"], f"{at}.pregrounded.{key}_after", "its last run")
    fresh_part = F.keys(s2["fresh"], {"runs", "diagnostics"}, f"{at}.fresh")
    fresh = check_runs(fresh_part["runs"], f"{at}.fresh.runs")
    check_diagnostics(fresh_part["diagnostics"], f"{at}.fresh.diagnostics")
    if len(fresh) != len(runs):
        raise ResultsFileError(f"{at}: {len(runs)} pre-grounded runs but {len(fresh)} fresh runs")
    return runs, pre


def check_study3(value: Any, at: str) -> None:
    """Study 3's section: as many EN as wander trials, none longer than the trial."""
    s3 = F.keys(value, {"duration_s", "en", "wander"}, at)
    duration = F.number(s3["duration_s"], f"{at}.duration_s", 0.0)
    sides = {}
    for side in ("en", "wander"):
        part = F.keys(s3[side], {"trials"} | ({"diagnostics"} if side == "en" else set()), f"{at}.{side}")
        check = partial(check_trial, steered=side == "en")
        sides[side] = _items(part["trials"], f"{at}.{side}.trials", check)
        if side == "en":
            check_diagnostics(part["diagnostics"], f"{at}.en.diagnostics", edge=True)
        for k, t in enumerate(sides[side]):
            if t["time_in_view_s"] > duration + 1e-6:
                raise ResultsFileError(f"{at}.{side}.trials[{k}].time_in_view_s: longer than the trial")
    if len(sides["en"]) != len(sides["wander"]):
        raise ResultsFileError(f"{at}: {len(sides['en'])} EN trials but {len(sides['wander'])} wander trials")


def _header(data: Any, where: str, sections: set[str], optional: set[str] | None = None) -> None:
    F.keys(
        data,
        {"schema", "version", "seed", "quick", "params"} | sections,
        where,
        optional={"environment"} | (optional or set()),  # recorded since 0.8
    )
    F.string(data["version"], f"{where}: version")
    if "environment" in data:
        check_environment(data["environment"], f"{where}: environment", F)
    F.integer(data["seed"], f"{where}: seed")
    F.boolean(data["quick"], f"{where}: quick")
    try:
        Params.from_dict(data["params"], where=f"{where}: params")
    except ParamsError as err:
        raise ResultsFileError(str(err)) from None
    # every one, as written (a file from before a parameter was added: without it)
    F.keys(data["params"], set(Params().to_dict()) - set(ADDED), f"{where}: params", optional=set(ADDED))


def check_results(data: Any, where: str = "results") -> dict[str, Any]:
    """A results document (``expnet/results-v1`` or ``expnet/study-v1``), field by field; returns it
    unchanged when valid."""
    schema = F.get(data, "schema", where)
    if schema == STUDY_SCHEMA:
        return check_study(data, where)
    if schema != SCHEMA:
        raise ResultsFileError(f"{where}: not an {SCHEMA} or {STUDY_SCHEMA} file (schema {schema!r})")
    _header(data, where, {"study1", "study2", "study3"}, optional={"bounds"})
    runs1 = check_study1(data["study1"], f"{where}: study1")
    at = f"{where}: study2"
    runs2, pre = check_study2(data["study2"], at)
    for key in ("experiences", "links"):  # study 2 starts from study 1's last network
        agrees(runs1[-1][key], pre[f"{key}_before"], f"{at}.pregrounded.{key}_before", "study 1's last run")
    if len(runs1) != len(runs2):
        raise ResultsFileError(
            f"{at}: {len(runs2)} pre-grounded and fresh runs, but study 1 has {len(runs1)}"
        )
    check_study3(data["study3"], f"{where}: study3")
    if "bounds" in data:  # since 0.5
        check_bounds(data["bounds"], f"{where}: bounds")
    return data


def check_study(data: Any, where: str = "results") -> dict[str, Any]:
    """One study's results document (``expnet/study-v1``, what ``expnet study N`` writes)."""
    study = F.get(data, "study", where)
    if study != TWO_OBJECTS:
        study = F.integer(study, f"{where}: study", 1, 4)
    key = section_key(study)
    _header(data, where, {"study", key})
    from expnet.studies.two_objects_results import check_two_objects  # the study's own section

    check = {1: check_study1, 2: check_study2, 3: check_study3, TWO_OBJECTS: check_two_objects}[study]
    check(data[key], f"{where}: {key}")
    return data


UNCOMPARED = ("version", "environment")  # what may differ between two runs of the same numbers


def differences(a: Any, b: Any, where: str = "", ignore: tuple[str, ...] = UNCOMPARED) -> list[str]:
    """Where two results documents differ, field by field, as paths (``study1.runs[3].time_s: 12.1 !=
    12.2``); top-level fields in ``ignore`` are skipped. Numbers compare exactly: a seed's results
    are the same bit for bit under the same code and versions.

    >>> differences({"seed": 0, "r": [1.0, 2.0]}, {"seed": 0, "r": [1.0, 2.5]})
    ['r[1]: 2.0 != 2.5']
    """
    if isinstance(a, dict) and isinstance(b, dict):
        found = []
        for key in sorted(set(a) | set(b)):
            if not where and key in ignore:
                continue
            at = f"{where}.{key}" if where else key
            if key not in a or key not in b:
                found.append(f"{at}: only in the {'second' if key in b else 'first'}")
            else:
                found += differences(a[key], b[key], at, ignore)
        return found
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{where}: {len(a)} items != {len(b)}"]
        return [
            d for k, (x, y) in enumerate(zip(a, b, strict=True)) for d in differences(x, y, f"{where}[{k}]")
        ]
    return [] if a == b and type(a) is type(b) else [f"{where}: {a!r} != {b!r}"]
