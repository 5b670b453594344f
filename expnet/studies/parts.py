"""The parts of ``expnet reproduce``: what each needs, and how each runs, wherever it runs.

::

    study 1 ──> study 2, pre-grounded ──> study 3, EN 1 ──> … ──> study 3, EN n   (n = trials)
    random control   bounds, study 1   bounds, study 2   study 2, fresh   study 3, wander k

Every part seeds its generators from the run's seed and its own name, and takes its inputs as
data (networks as their file dictionaries), so its output does not depend on when, after what or
in which process it runs. A part's checkpoint state is handed to ``checkpoint`` after each of its
runs; resumed from it, the part continues bit for bit, and a part that had finished rebuilds its
output without running. ``expnet.studies.workers`` runs them, in order or side by side.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.state import FIELDS
from expnet.io.network_file import network_from_dict, network_to_dict
from expnet.robot.observer import Observer
from expnet.studies import study2, study3
from expnet.studies.bounds import bound
from expnet.studies.controls import run_random_control
from expnet.studies.results import check_bound, check_trial
from expnet.studies.setup import Budget, Progress, SaveState, State
from expnet.studies.study1 import run_study1

Output = dict[str, Any]
Inputs = dict[str, Output]  # the outputs of the parts a part needs, by name


@dataclass(frozen=True)
class Part:
    """One independent piece of a reproduce run.

    Attributes:
        name: its name in the progress display and in ``checkpoint.json``.
        run: ``run(seed, params, budget, inputs, progress=, state=, checkpoint=, observer=)`` →
            its output (plain data: it may cross a process boundary).
        needs: the parts whose outputs it takes.
        study: the study whose recording its runs join (``"study1"`` …), or ``None``.
        label: the name its runs go by (observers, clips); for all but study 3's trials, also the
            name that seeds its generators.
        steps: how many times it reports progress (its runs or trials).
    """

    name: str
    run: Callable[..., Output]
    needs: tuple[str, ...] = ()
    study: str | None = None
    label: str = ""
    steps: int = 1


def _study1(seed: int, params: Params, budget: Budget, inputs: Inputs, **kw: Any) -> Output:
    section, net, snapshots = run_study1(seed, params, budget, **kw)
    return {"section": section, "network": network_to_dict(net), "snapshots": snapshots}


def _random(seed: int, params: Params, budget: Budget, inputs: Inputs, **kw: Any) -> Output:
    return run_random_control(seed, params, budget, **kw)


def _once(
    compute: Callable[[], Output],
    check: Callable[[Any, str], Output],
    state: State | None,
    checkpoint: SaveState | None,
) -> Output:
    """A part with no runs to resume between: computed once and checkpointed, then re-read."""
    if state is not None:
        return check(FIELDS.get(state, "result", "state"), "result")
    result = compute()
    if checkpoint:
        checkpoint({"result": result})
    return result


def _bound(
    study: str,
    seed: int,
    params: Params,
    budget: Budget,
    inputs: Inputs,
    *,
    progress: Progress | None,
    state: State | None,
    checkpoint: SaveState | None,
    observer: Observer | None = None,
) -> Output:
    return _once(
        lambda: bound(seed, study, params, budget, progress=progress), check_bound, state, checkpoint
    )


def _study2(
    label: str,
    seed: int,
    params: Params,
    budget: Budget,
    inputs: Inputs,
    *,
    progress: Progress | None,
    state: State | None,
    checkpoint: SaveState | None,
    observer: Observer | None = None,
) -> Output:
    if STUDY1 in inputs:  # the pre-grounded part starts from study 1's network
        net = network_from_dict(inputs[STUDY1]["network"])
    else:
        net = ExperienceNetwork.pioneer(params)
    before = [net.n_experiences, net.n_links]
    runs, net, health = study2.run_part(
        seed, label, net, params, budget, study2.GOAL_BOX, progress, state, checkpoint, observer
    )
    return {"runs": runs, "diagnostics": health, "network": network_to_dict(net), "before": before}


def _trial(
    side: str,
    trial: int,
    seed: int,
    params: Params,
    budget: Budget,
    inputs: Inputs,
    *,
    progress: Progress | None,
    state: State | None,
    checkpoint: SaveState | None,
    observer: Observer | None = None,
) -> Output:
    """A study-3 trial; an EN trial's output also carries the network it ended with (the next EN
    trial's start): ``{"trial": ..., "network": ...}``."""
    name = study3.trial_name(trial)

    def compute() -> Output:
        if side == "wander":
            return study3.run_trial(seed, name, params, budget.duration_s, None, observer)
        before = inputs[PRE if trial == 0 else en_part(trial - 1)]["network"]
        net = network_from_dict(before)
        result = study3.run_trial(seed, name, params, budget.duration_s, net, observer)
        return {"trial": result, "network": network_to_dict(net)}

    check = partial(check_trial, steered=False) if side == "wander" else _check_en_trial
    result = _once(compute, check, state, checkpoint)
    if progress:
        progress(1)
    return result


def _check_en_trial(value: Any, where: str) -> Output:
    FIELDS.keys(value, {"trial", "network"}, where)
    network_from_dict(value["network"])  # refused in one line if damaged
    return {"trial": check_trial(value["trial"], f"{where}.trial", steered=True), "network": value["network"]}


STUDY1, PRE, FRESH = "study 1", "study 2, pre-grounded", "study 2, fresh"


def en_part(trial: int) -> str:
    return f"study 3, EN {trial + 1}"


def wander_part(trial: int) -> str:
    return f"study 3, wander {trial + 1}"


def parts(budget: Budget) -> list[Part]:
    """The parts of a run with this budget, in the order one process runs them."""
    listed = [
        Part(STUDY1, _study1, study="study1", label="study1", steps=budget.runs),
        Part("random control", _random, label="random", steps=budget.random_trials),
        Part("bounds, study 1", partial(_bound, "study1"), label="study1", steps=budget.runs),
        Part("bounds, study 2", partial(_bound, "study2"), label="study2-pregrounded", steps=budget.runs),
        Part(
            PRE,
            partial(_study2, "study2-pregrounded"),
            (STUDY1,),
            "study2",
            "study2-pregrounded",
            budget.runs,
        ),
        Part(FRESH, partial(_study2, "study2-fresh"), (), "study2", "study2-fresh", budget.runs),
    ]
    for k in range(budget.trials):
        for side, name in (("en", en_part(k)), ("wander", wander_part(k))):
            needs = ((PRE,) if k == 0 else (en_part(k - 1),)) if side == "en" else ()
            label = study3.run_label(side, study3.trial_name(k))
            listed.append(Part(name, partial(_trial, side, k), needs, "study3", label))
    return listed


def priority(budget: Budget) -> list[str]:
    """The order in which ready parts get a free worker: the chain that everything waits for first
    (study 1, study 2 pre-grounded, the EN trials), then the others, longest first."""
    chain = [STUDY1, PRE, *(en_part(k) for k in range(budget.trials))]
    rest = ["random control", FRESH, "bounds, study 1", "bounds, study 2"]
    return chain + rest + [wander_part(k) for k in range(budget.trials)]


def assemble_sections(budget: Budget, outputs: dict[str, Output]) -> dict[str, Any]:
    """results.json's study sections from every part's output; and ``snapshots``, ``network1``,
    ``network2`` (the networks the figures and files need)."""
    s1 = dict(outputs[STUDY1]["section"])
    s1["random"] = outputs["random control"]
    pre, fresh = outputs[PRE], outputs[FRESH]
    net2 = network_from_dict(pre["network"])
    s2 = study2.section(study2.GOAL_BOX, tuple(pre["before"]), (net2.n_experiences, net2.n_links), pre, fresh)
    en = [outputs[en_part(k)]["trial"] for k in range(budget.trials)]
    wander = [outputs[wander_part(k)] for k in range(budget.trials)]
    return {
        "study1": s1,
        "study2": s2,
        "study3": study3.section(budget.duration_s, en, wander, net2),
        "bounds": {"study1": outputs["bounds, study 1"], "study2": outputs["bounds, study 2"]},
    }


def summary(part: Part, output: Output) -> str:
    """One line on what a finished part did, in robot time."""
    trial = output.get("trial", output)
    if "time_in_view_s" in trial:  # a study-3 trial
        return f"object in view {trial['time_in_view_s']:.0f} s, {trial['collisions']} collisions"
    if part.name == STUDY1:
        runs = output["section"]["runs"]
    else:
        runs = output["trials"] if "trials" in output else output["runs"]
    robot = sum(r["time_s"] for r in runs)
    return f"{len(runs)} runs, {robot:,.0f} s of robot time"
