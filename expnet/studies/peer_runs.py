"""``expnet peers``' run on the engine (``expnet.studies.engine``): the bounds, then each learner's
parts in order, checkpointed after every part (``peers-checkpoint.json``), and ``peers.json``
(schema ``expnet/peers-v2``), validated field by field like ``results.json``; a ``peers-v1`` file
(0.7–0.8) is read as the v2 it amounts to (``upgrade``).

A part depends only on its inputs, so a run killed between parts ends with the same results as an
uninterrupted one (only the wall times differ); a part under way when the run was killed starts
again.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from expnet import __version__
from expnet.core.errors import ExpnetError
from expnet.core.params import Params, ParamsError
from expnet.core.state import StateError
from expnet.core.validate import Fields, shorten
from expnet.io.environment import check_environment, environment
from expnet.io.files import read_json, remove_partial_writes, write_atomic
from expnet.io.fingerprint import code_fingerprint
from expnet.studies.criterion import OUTCOMES, REACHED
from expnet.studies.engine import Call, Checkpoint, CheckpointError, Output, Part
from expnet.studies.learners import METHODS, learner, run_step
from expnet.studies.learners import steps as parts
from expnet.studies.peers import (
    ARENA,
    HELD_OUT,
    LEARN,
    PARTS,
    ZERO_SHOT,
    Advance,
    Context,
    PeerBudget,
    bounds_for,
)
from expnet.studies.results import check_trial

SCHEMA, OLD_SCHEMA = "expnet/peers-v2", "expnet/peers-v1"
COMMAND, FILE, CHECKPOINT = "expnet peers", "peers.json", "peers-checkpoint.json"
HEADER = ("seed", "methods", "params", "budget", "bounds")
# a v1 file's parts under their v2 names: the EN's held-out runs grounded as they went, the
# goal-conditioned DQN's were greedy
RENAMED = {("en", "held-out"): "held-out, learning", ("gcdqn", "held-out"): "held-out, frozen",
           ("gcdqn", "study 2, zero-shot"): "study 2, zero-shot, frozen"}  # fmt: skip
V1_PARTS = ("study 1", "study 2", "study 2, fresh", "held-out", "study 2, zero-shot", "study 3")  # v1's names


class PeersFileError(ExpnetError, ValueError):
    """A peers file or its checkpoint is missing, unreadable, invalid, or does not fit the run."""


F = Fields(PeersFileError)
Started = Callable[[str, str], None]  # told (learner, part) as each part starts


def parse_methods(text: str) -> list[str]:
    """``"dqn,gcdqn"`` → the learners, checked, in the order given, each once."""
    methods = [m.strip() for m in text.split(",") if m.strip()]
    for m in methods:
        if m not in METHODS:
            raise ExpnetError(f"--method: {m!r} is not a learner: one of {', '.join(METHODS)}")
    if not methods or len(set(methods)) != len(methods):
        raise ExpnetError(f"--method: give each learner once, e.g. dqn,gcdqn (got {text!r})")
    return methods


@dataclass(frozen=True)
class Peers:
    """``expnet peers``' study for the engine: the bounds, then each learner's parts (``peers.PARTS``)
    in order, each part named ``"<learner>: <part>"`` and needing the bounds and the part it starts
    from; a part's output is its section, its carry, its robot time and its wall time."""

    methods: tuple[str, ...]

    def parts(self) -> list[Part]:
        listed = [Part(BOUNDS, _bounds)]
        for method in self.methods:
            for part in parts(method):
                start = () if part.start is None else (part_name(method, part.start),)
                listed.append(
                    Part(part_name(method, part.name), partial(_part, method, part.name), (BOUNDS, *start))
                )
        return listed


BOUNDS = "bounds"


def part_name(method: str, part: str) -> str:
    return f"{method}: {part}"


def _bounds(call: Call) -> Output:
    def check(value: Any, where: str) -> Output:
        for study in ("study1", "study2"):
            F.number(F.get(value, study, where), f"{where}.{study}", 0.0)
        return dict(value)

    return call.once(lambda: bounds_for(call.seed, call.params), check)


def _part(method: str, name: str, call: Call) -> Output:
    part = PARTS[name]
    bounds = call.inputs[BOUNDS]
    carry = {n.split(": ", 1)[1]: out["carry"] for n, out in call.inputs.items() if n != BOUNDS}

    def compute() -> Output:
        began = time.perf_counter()
        spent = [0.0]

        def counted(seconds: float) -> None:
            spent[0] += seconds
            call.tick(seconds)

        context = Context(call.seed, call.params, call.budget, bounds)
        section, kept = run_step(method, part, context, carry, counted)
        return {"section": section, "carry": kept, "robot_s": spent[0], "wall_s": time.perf_counter() - began}

    def check(value: Any, where: str) -> Output:
        F.keys(value, {"section", "carry", "robot_s", "wall_s"}, where)
        F.number(value["robot_s"], f"{where}.robot_s", 0.0)
        F.number(value["wall_s"], f"{where}.wall_s", 0.0)
        check_part(method, name, value["section"], f"{where}.section")
        call.tick(value["robot_s"])  # a finished part's robot time, at once
        return dict(value)

    return call.once(compute, check)


class _Told:
    """The engine's progress as ``run_peers``' callbacks: ``started(learner, part)`` for the parts
    not ``done`` already, and ``advance(robot seconds)``."""

    def __init__(self, started: Started | None, advance: Advance | None, done: set[str]) -> None:
        self._started, self._advance, self._done = started, advance, done

    def started(self, part: str, steps: int) -> None:
        if self._started and part != BOUNDS and part not in self._done:  # a finished part is only re-read
            self._started(*part.split(": ", 1))

    def advanced(self, part: str, n: float) -> None:
        if self._advance:
            self._advance(n)

    def ended(self, part: str, line: str) -> None:
        pass


def run_peers(
    out: Path,
    seed: int,
    methods: list[str],
    params: Params,
    budget: PeerBudget,
    *,
    resume: bool | None = False,
    advance: Advance | None = None,
    started: Started | None = None,
) -> dict[str, Any]:
    """Run ``methods`` on ``seed`` into ``out``: ``peers.json``, checkpointed after every part.
    ``resume``: continue the run in ``out`` (refused when its settings are not these); ``False``:
    start one (refused over an unfinished run); ``None``: whichever fits."""
    from expnet.studies.workers import run_parts

    out.mkdir(parents=True, exist_ok=True)
    study = Peers(tuple(methods))
    ck = _checkpoint(out / CHECKPOINT, _settings(seed, methods, params, budget), study, resume)
    remove_partial_writes(out)  # what a killed run was writing when it stopped
    outputs = run_parts(
        study, Call(seed, params, budget), ck, progress=_Told(started, advance, set(ck.parts))
    )
    done = {m: {p.name: outputs[part_name(m, p.name)] for p in parts(m)} for m in methods}
    document = {
        "schema": SCHEMA,
        "version": __version__,
        "code": code_fingerprint(),
        "environment": environment(),
        **_header(seed, methods, params, budget, outputs[BOUNDS]),
        "held_out": [list(b) for b in HELD_OUT],
        "learners": {
            m: {
                "learner": learner(m).describe(params),
                "settings": learner(m).settings(),
                "parts": {name: entry["section"] for name, entry in done[m].items()},
                "wall_s": {name: entry["wall_s"] for name, entry in done[m].items()},
            }
            for m in methods
        },
    }
    check_peers(document)
    write_atomic(out / FILE, json.dumps(document, indent=1, allow_nan=False))
    ck.finish()
    return document


def _checkpoint(path: Path, mine: dict[str, Any], study: Peers, resume: bool | None) -> Checkpoint:
    """The run's checkpoint: continued (``resume``; refused when its settings are not ``mine``),
    started (``False``; refused over an unfinished run) or whichever fits (``None``)."""
    names = {p.name for p in study.parts()}
    try:
        if resume is None:
            return Checkpoint.open(path, COMMAND, mine, names)
        if not resume:
            return Checkpoint.start(path, COMMAND, mine)
        ck = Checkpoint.load(path, COMMAND, names)
    except CheckpointError as err:
        raise PeersFileError(str(err).replace("an unfinished run", "an unfinished peers run")) from None
    for key in mine:
        if ck.settings.get(key) != mine[key]:
            raise PeersFileError(
                f"{path}: {key} is {ck.settings.get(key)!r}, but this run's is {mine[key]!r}"
            )
    return ck


def _settings(seed: int, methods: list[str], params: Params, budget: PeerBudget) -> dict[str, Any]:
    return {"seed": seed, "methods": list(methods), "params": params.to_dict(), "budget": budget.to_dict()}


def _header(seed: int, methods: list[str], params: Params, budget: PeerBudget,
            bounds: Mapping[str, float]) -> dict[str, Any]:  # fmt: skip
    return {**_settings(seed, methods, params, budget), "bounds": dict(bounds)}


def settings(out: Path) -> tuple[int, list[str], Params, PeerBudget]:
    """The seed, learners, parameters and budget of the run whose checkpoint is in ``out``."""
    path = out / CHECKPOINT
    try:
        ck = Checkpoint.load(path, COMMAND)
    except CheckpointError as err:
        raise PeersFileError(str(err)) from None
    where = f"{path}: settings"
    data = F.keys(ck.settings, {"seed", "methods", "params", "budget"}, where)
    try:
        methods = parse_methods(
            ",".join(F.string(m, f"{where}.methods") for m in F.list(data["methods"], where))
        )
        return (
            F.integer(data["seed"], f"{where}.seed"),
            methods,
            Params.from_dict(data["params"], where=f"{where}.params"),
            PeerBudget.from_dict(data["budget"], where=f"{where}.budget"),
        )
    except (ParamsError, StateError, ExpnetError) as err:
        if isinstance(err, PeersFileError):
            raise
        raise PeersFileError(f"{where}: {err}") from None


def check_part(method: str, name: str, section: Any, where: str) -> dict[str, Any]:
    """One part's section of ``peers.json``, field by field."""
    part = PARTS.get(name)
    if part is None or name not in {p.name for p in parts(method)}:
        raise PeersFileError(f"{where}: no part {name!r} in {method}")
    if part.kind == LEARN:
        optional = {"experiences", "links"} if method == "en" else set()
        F.keys(section, {"runs", "criterion_robot_s", "robot_s", "bound_s"}, where, optional=optional)
        spent = 0.0
        for k, run in enumerate(F.list(section["runs"], f"{where}.runs")):
            at = f"{where}.runs[{k}]"
            F.keys(run, {"time_s", "reached", "robot_s"}, at, optional={"outcome"})  # since 0.8
            spent += F.number(run["time_s"], f"{at}.time_s", 0.0)
            reached = F.boolean(run["reached"], f"{at}.reached")
            if "outcome" in run and (
                run["outcome"] not in OUTCOMES or (run["outcome"] == REACHED) != reached
            ):
                raise PeersFileError(
                    f"{at}.outcome: {shorten(run['outcome'])} does not fit reached={reached}"
                )
            if abs(F.number(run["robot_s"], f"{at}.robot_s", 0.0) - spent) > 1e-6 * max(1.0, spent):
                raise PeersFileError(f"{at}.robot_s: {run['robot_s']} is not the runs' sum so far ({spent})")
        if abs(F.number(section["robot_s"], f"{where}.robot_s", 0.0) - spent) > 1e-6 * max(1.0, spent):
            raise PeersFileError(f"{where}.robot_s: not the sum of its runs' times")
        if section["criterion_robot_s"] is not None:
            F.number(section["criterion_robot_s"], f"{where}.criterion_robot_s", 0.0)
        F.number(section["bound_s"], f"{where}.bound_s", 0.0)
    elif part.kind == ZERO_SHOT:
        held_out = part.goal == "held-out"
        boxes = section["boxes"] if held_out else [section]
        if held_out:
            F.keys(section, {"boxes"}, where)
            F.list(boxes, f"{where}.boxes", len(HELD_OUT))
        for k, box in enumerate(boxes):
            at = f"{where}.boxes[{k}]" if held_out else where
            F.keys(box, {"box", "runs", "reached"}, at)
            F.numbers(box["box"], f"{at}.box", 3)
            runs = F.list(box["runs"], f"{at}.runs")
            for j, run in enumerate(runs):
                F.keys(run, {"time_s", "reached"}, f"{at}.runs[{j}]")
                F.number(run["time_s"], f"{at}.runs[{j}].time_s", 0.0)
                F.boolean(run["reached"], f"{at}.runs[{j}].reached")
            if F.integer(box["reached"], f"{at}.reached") != sum(r["reached"] for r in runs):
                raise PeersFileError(f"{at}.reached: not the runs that reached")
    elif part.kind == ARENA:
        F.keys(section, {"trials", "wander", "ratio"}, where, optional={"training"})
        if "training" in section:
            F.keys(section["training"], {"robot_s", "trials"}, f"{where}.training")
            F.number(section["training"]["robot_s"], f"{where}.training.robot_s", 0.0)
            F.integer(section["training"]["trials"], f"{where}.training.trials")
        for side in ("trials", "wander"):
            for k, trial in enumerate(F.list(section[side], f"{where}.{side}")):
                check_trial(trial, f"{where}.{side}[{k}]", steered=None)
        if section["ratio"] is not None:
            F.number(section["ratio"], f"{where}.ratio", 0.0)
    return dict(section)


def upgrade(data: Any) -> tuple[Any, bool]:
    """A ``peers-v1`` document as v2 (its parts renamed, ``RENAMED``; its budget's ``later_hours``
    its ``hours``), and whether it was one; anything else unchanged."""
    if not isinstance(data, dict) or data.get("schema") != OLD_SCHEMA:
        return data, False
    learners = data.get("learners")
    if isinstance(learners, dict):
        learners = {
            method: {**entry, **{key: {RENAMED.get((method, n), n): v for n, v in entry[key].items()}
                                 for key in ("parts", "wall_s") if isinstance(entry.get(key), dict)}}
            if isinstance(entry, dict) else entry
            for method, entry in learners.items()
        }  # fmt: skip
    budget = data.get("budget")
    if isinstance(budget, dict) and "hours" in budget:
        budget = {**budget, "later_hours": budget.get("later_hours", budget["hours"])}
    return {**data, "schema": SCHEMA, "learners": learners, "budget": budget}, True


def check_peers(data: Any, where: str = "peers") -> dict[str, Any]:
    """A ``peers.json`` document, field by field; returns it when valid (a v1 one upgraded: a
    part a v1 run did not have is not asked of it)."""
    data, old = upgrade(data)
    if F.get(data, "schema", where) != SCHEMA:
        raise PeersFileError(f"{where}: not an {SCHEMA} file (schema {data.get('schema')!r})")
    F.keys(
        data, {"schema", "version", "code", "held_out", "learners", *HEADER}, where, optional={"environment"}
    )
    if "environment" in data:  # recorded since 0.8
        check_environment(data["environment"], f"{where}: environment", F)
    F.integer(data["seed"], f"{where}: seed")
    try:
        Params.from_dict(data["params"], where=f"{where}: params")
        PeerBudget.from_dict(data["budget"], where=f"{where}: budget")
    except (ParamsError, StateError) as err:
        raise PeersFileError(str(err)) from None
    methods = F.list(data["methods"], f"{where}: methods")
    learners = F.keys(data["learners"], set(methods), f"{where}: learners")
    for method in methods:
        if method not in METHODS:
            raise PeersFileError(f"{where}: methods: {method!r} is not a learner")
        at = f"{where}: learners.{method}"
        F.keys(learners[method], {"learner", "parts"}, at, optional={"wall_s", "settings"})
        F.string(learners[method]["learner"], f"{at}.learner")
        if "settings" in learners[method]:  # every hyperparameter, as data (not in 0.14's and before)
            F.mapping(learners[method]["settings"], f"{at}.settings")
        names = {part.name for part in parts(method)}
        if old:
            names &= {RENAMED.get((method, n), n) for n in V1_PARTS}
        if "wall_s" in learners[method]:  # the computer's time each part took (not in 0.7's first runs)
            for name, seconds in F.keys(learners[method]["wall_s"], names, f"{at}.wall_s").items():
                F.number(seconds, f"{at}.wall_s.{name}", 0.0)
        for name, section in F.keys(learners[method]["parts"], names, f"{at}.parts").items():
            check_part(method, name, section, f"{at}.parts.{name}")
    return dict(data)


def read_peers(path: Path) -> dict[str, Any]:
    """Read a ``peers.json`` back, refusing anything that is not a valid one."""
    data = read_json(path, PeersFileError, missing=f"{path}: no such peers file",
                     unreadable=f"{path}: not a readable peers file")  # fmt: skip
    return check_peers(data, str(path))
