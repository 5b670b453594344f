"""The paper's studies as parts for the engine (``expnet.studies.engine``)::

    study 1 ──> study 2, pre-grounded ──> study 3, EN 1 ──> … ──> study 3, EN n   (n = trials)
    random control   bounds, study 1   bounds, study 2   study 2, fresh   study 3, wander k

``expnet reproduce`` runs them all (``Paper(budget)``); ``expnet study N`` runs study N's
(``Paper(budget, only=N)``), its first part starting from a given network where study N needs one.
Each part takes its inputs as data (networks as their file dictionaries).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Any

from expnet.core.errors import ExpnetError
from expnet.core.network import ExperienceNetwork
from expnet.io.network_file import network_from_dict, network_to_dict
from expnet.studies import study2, study3
from expnet.studies.bounds import bound
from expnet.studies.controls import run_random_control
from expnet.studies.engine import Call, Output, Part
from expnet.studies.results import check_bound, check_trial
from expnet.studies.setup import Budget
from expnet.studies.study1 import run_study1

Box = tuple[float, float, float]
STUDY1, RANDOM, PRE, FRESH = "study 1", "random control", "study 2, pre-grounded", "study 2, fresh"
BOUNDS1, BOUNDS2 = "bounds, study 1", "bounds, study 2"


def _study1(call: Call) -> Output:
    given = call.inputs.get("start")  # expnet study 1 --network FILE
    start = None if given is None else network_from_dict(given["network"])
    section, net, snapshots = run_study1(call, start)
    return {"section": section, "network": network_to_dict(net), "snapshots": snapshots}


def _random(call: Call) -> Output:
    return run_random_control(call)


def _bound(study: str, call: Call) -> Output:
    return call.once(
        lambda: bound(call.seed, study, call.params, call.budget, progress=call.progress), check_bound
    )


def _study2(label: str, box: Box, call: Call) -> Output:
    if call.inputs:  # the pre-grounded part: from study 1's network (or the one given as "start")
        (start,) = call.inputs.values()
        net = network_from_dict(start["network"])
    else:
        net = ExperienceNetwork.pioneer(call.params)
    before = [net.n_experiences, net.n_links]
    runs, net, health = study2.run_part(call, label, net, box)
    return {"runs": runs, "diagnostics": health, "network": network_to_dict(net), "before": before}


def _trial(side: str, trial: int, call: Call) -> Output:
    """A study-3 trial; an EN trial's output also carries the network it ended with (the next EN
    trial's start): ``{"trial": ..., "network": ...}``."""
    name = study3.trial_name(trial)
    duration = call.budget.duration_s

    def compute() -> Output:
        if side == "wander":
            return study3.run_trial(call.seed, name, call.params, duration, None, call.observer)
        (before,) = call.inputs.values()
        net = network_from_dict(before["network"])
        result = study3.run_trial(call.seed, name, call.params, duration, net, call.observer)
        return {"trial": result, "network": network_to_dict(net)}

    check = partial(check_trial, steered=False) if side == "wander" else _check_en_trial
    result = call.once(compute, check)
    call.tick()
    return result


def _check_en_trial(value: Any, where: str) -> Output:
    from expnet.core.state import FIELDS

    FIELDS.keys(value, {"trial", "network"}, where)
    network_from_dict(value["network"])  # refused in one line if damaged
    return {"trial": check_trial(value["trial"], f"{where}.trial", steered=True), "network": value["network"]}


def en_part(trial: int) -> str:
    return f"study 3, EN {trial + 1}"


def wander_part(trial: int) -> str:
    return f"study 3, wander {trial + 1}"


def _runs_line(output: Output) -> str:
    runs: list[Output] = (
        output["section"]["runs"] if "section" in output else output.get("trials") or output["runs"]
    )
    return f"{len(runs)} runs, {sum(r['time_s'] for r in runs):,.0f} s of robot time"


def _trial_line(output: Output) -> str:
    trial = output.get("trial", output)
    return f"object in view {trial['time_in_view_s']:.0f} s, {trial['collisions']} collisions"


@dataclass(frozen=True)
class Paper:
    """The paper's studies (``only``: one of them, 1–3), under ``budget``, study 2 to ``box``;
    ``start``: study ``only`` starts from a network given as the input ``"start"`` (needed by
    studies 2 and 3, optional for study 1)."""

    budget: Budget
    only: int | None = None
    box: Box = study2.GOAL_BOX
    start: bool = False

    def parts(self) -> list[Part]:
        """The parts, in the order one process runs them."""
        b, line = self.budget, _runs_line
        first = ("start",) if self.start else ()  # expnet study N --network FILE
        one = [
            Part(STUDY1, _study1, first if self.only == 1 else (), b.runs, "study1", "study1", line),
            Part(RANDOM, _random, (), b.random_trials, None, "random", line),
        ]
        bounds = [
            Part(BOUNDS1, partial(_bound, "study1"), (), b.runs, None, "study1", line),
            Part(BOUNDS2, partial(_bound, "study2"), (), b.runs, None, "study2-pregrounded", line),
        ]
        pre = partial(_study2, "study2-pregrounded", self.box)
        if self.only == 2 and not self.start:
            raise ExpnetError("study 2 starts from a grounded network: give it as the input 'start'")
        two = [
            Part(
                PRE, pre, first if self.only == 2 else (STUDY1,), b.runs, "study2", "study2-pregrounded", line
            ),
            Part(
                FRESH, partial(_study2, "study2-fresh", self.box), (), b.runs, "study2", "study2-fresh", line
            ),
        ]
        three = []
        for k in range(b.trials):
            chain = (first if self.only == 3 else (PRE,)) if k == 0 else (en_part(k - 1),)
            if not chain:
                raise ExpnetError("study 3 starts from a grounded network: give it as the input 'start'")
            for side, name, needs in (("en", en_part(k), chain), ("wander", wander_part(k), ())):
                label = study3.run_label(side, study3.trial_name(k))
                three.append(Part(name, partial(_trial, side, k), needs, 1, "study3", label, _trial_line))
        chosen = {1: one, 2: two, 3: three}
        if self.only is not None:
            return chosen[self.only]
        return [*one, *bounds, *two, *three]

    def priority(self) -> list[str]:
        """The order in which ready parts get a free worker: the chain that everything waits for first
        (study 1, study 2 pre-grounded, the EN trials), then the others, longest first."""
        chain = [STUDY1, PRE, *(en_part(k) for k in range(self.budget.trials))]
        rest = [RANDOM, FRESH, BOUNDS1, BOUNDS2, *(wander_part(k) for k in range(self.budget.trials))]
        names = {p.name for p in self.parts()}
        return [name for name in chain + rest if name in names]

    def sections(self, outputs: dict[str, Output], start: ExperienceNetwork | None = None) -> dict[str, Any]:
        """results.json's study sections from the parts' outputs (``start``: study 3's network
        when it was given, not study 2's)."""
        b, out = self.budget, {}
        if STUDY1 in outputs:
            out["study1"] = {**outputs[STUDY1]["section"], "random": outputs[RANDOM]}
        if PRE in outputs:
            pre, fresh = outputs[PRE], outputs[FRESH]
            after = network_from_dict(pre["network"])
            out["study2"] = study2.section(self.box, tuple(pre["before"]), (after.n_experiences, after.n_links),
                                           pre, fresh)  # fmt: skip
        if en_part(0) in outputs:
            net = start if start is not None else network_from_dict(outputs[PRE]["network"])
            en = [outputs[en_part(k)]["trial"] for k in range(b.trials)]
            wander = [outputs[wander_part(k)] for k in range(b.trials)]
            out["study3"] = study3.section(b.duration_s, en, wander, net)
        if BOUNDS1 in outputs:
            out["bounds"] = {"study1": outputs[BOUNDS1], "study2": outputs[BOUNDS2]}
        return out
