"""The engine every study runs on: a study is a list of parts, and one checkpoint holds them.

A **part** (``Part(name, run, needs)``) is one independent piece of a study: ``run(call)`` takes
the outputs of the parts it ``needs`` (``call.inputs``) and returns its output as JSON data (its
section of the results, and whatever later parts start from: a network, weights, a table). Every
part seeds its generators from the run's seed and its own names, so its output does not depend on
when, after what, or in which process it runs.

A part saves its **state** through ``call.save`` after each of its runs and is handed the last one
back (``call.state``) when a killed run resumes; resumed from it, the part continues bit for bit,
and a part that had finished rebuilds its output from its final state. A part that has nothing to
resume between (a trial, a part of the peers) runs through ``call.once``: computed, saved whole,
and on resume re-read through its check.

One **checkpoint** file (``Checkpoint``, schema ``expnet/checkpoint-v3``) serves every command: a
header (the command that wrote it, the code's fingerprint, the run's settings) and each part's
state by name, written atomically after every save. It refuses, in one line, a damaged file, one
written by other code (which could not continue it bit for bit), by another command, or for other
settings. ``expnet.studies.workers`` runs the parts, in order or side by side.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from expnet import __version__
from expnet.core.errors import ExpnetError
from expnet.core.state import FIELDS, StateError
from expnet.core.validate import Fields
from expnet.io.files import read_json, write_atomic
from expnet.io.fingerprint import code_fingerprint
from expnet.io.network_file import NetworkFileError
from expnet.robot.observer import Observer
from expnet.studies.results import ResultsFileError

Output = dict[str, Any]
Inputs = dict[str, Output]  # the outputs of the parts a part needs, by name
State = dict[str, Any]
SaveState = Callable[[State], None]
Progress = Callable[[float], None]  # told the steps done (runs, trials, robot seconds)
Check = Callable[[Any, str], Output]  # (value, where) → the value, validated, or a StateError

SCHEMA = "expnet/checkpoint-v3"
HEADER = {"schema", "version", "code", "command", "settings", "complete", "parts"}
STATE_ERRORS = (StateError, NetworkFileError, ResultsFileError)  # a saved state that does not fit


class CheckpointError(ExpnetError, ValueError):
    """A checkpoint is missing, unreadable, damaged, or does not fit the code or run resuming it."""


F = Fields(CheckpointError)


@dataclass(frozen=True)
class Call:
    """What a part is given when it runs: the run's seed, parameters and budget, its inputs, its
    saved state (``None`` at first) with the function that saves the next, a progress tick (once
    per run or trial) and the observer of its runs."""

    seed: int
    params: Any
    budget: Any
    inputs: Inputs = field(default_factory=dict)
    state: State | None = None
    save: SaveState | None = None
    progress: Progress | None = None
    observer: Observer | None = None

    def once(self, compute: Callable[[], Output], check: Check) -> Output:
        """A part with no runs to resume between: computed and saved whole, or, resumed, its saved
        output re-read through ``check``."""
        if self.state is not None:
            return check(FIELDS.get(self.state, "result", "state"), "result")
        result = compute()
        if self.save:
            self.save({"result": result})
        return result

    def tick(self, n: float = 1) -> None:
        if self.progress:
            self.progress(n)


def trusted(value: Any, where: str) -> Output:
    """The check of an output that only this code writes and that a damaged file cannot fool:
    it must be an object."""
    if not isinstance(value, dict):
        raise StateError(f"{where}: expected an object")
    return value


@dataclass(frozen=True)
class Part:
    """One independent piece of a study.

    Attributes:
        name: its name in the progress display and in the checkpoint.
        run: ``run(call)`` → its output (plain data: it may cross a process boundary).
        needs: the parts whose outputs it takes (``call.inputs``).
        steps: how many times it ticks its progress (its runs or trials).
        study: the study whose recording its runs join (``"study1"`` …), or ``None``.
        label: the name its runs go by (observers, clips).
        summary: one line on what it did, from its output.
    """

    name: str
    run: Callable[[Call], Output]
    needs: tuple[str, ...] = ()
    steps: int = 1
    study: str | None = None
    label: str = ""
    summary: Callable[[Output], str] | None = None


class Study(Protocol):
    """A study for the engine: its parts (``parts()``, in an order one process can run them). It
    may say in which order ready parts get a free worker (``priority()``, part names; by default
    the parts' own order). It is pickled to workers, which rebuild its parts from it."""

    def parts(self) -> list[Part]: ...


def by_name(parts: list[Part], given: AbstractSet[str] = frozenset()) -> dict[str, Part]:
    """The parts by name, refusing a study whose names repeat or whose needs come later (or are
    not ``given`` from outside the study)."""
    named: dict[str, Part] = {}
    for part in parts:
        if part.name in named or part.name in given:
            raise ExpnetError(f"part {part.name!r}: two parts have this name")
        if missing := [n for n in part.needs if n not in named and n not in given]:
            raise ExpnetError(f"part {part.name!r} needs {missing}, which do not come before it")
        named[part.name] = part
    return named


class Checkpoint:
    """One run's checkpoint file: ``start`` a new one, ``load`` one to resume, or ``open`` either;
    then each part runs through ``stage``."""

    def __init__(self, path: Path | None, command: str, settings: Mapping[str, Any]) -> None:
        """A checkpoint at ``path``; ``None``: one kept in memory only (a run nobody resumes)."""
        self.path, self.command, self.settings = path, command, dict(settings)
        self.parts: dict[str, State] = {}
        self.complete = False

    @classmethod
    def start(cls, path: Path, command: str, settings: Mapping[str, Any]) -> Checkpoint:
        """A new checkpoint at ``path``, refusing to overwrite an unfinished run's."""
        if path.exists() and not _finished(path):
            raise CheckpointError(
                f"{path.parent} holds an unfinished run ({path.name}): continue it with --resume, "
                "or choose another folder"
            )
        checkpoint = cls(path, command, settings)
        checkpoint.write()
        return checkpoint

    @classmethod
    def load(cls, path: Path, command: str, names: set[str] | None = None) -> Checkpoint:
        """The checkpoint at ``path``, validated (``names``: the parts it may hold); raises
        ``CheckpointError`` naming what is wrong. Its settings are the caller's to read."""
        data = read_json(path, CheckpointError, missing=f"{path.parent}: no {path.name} to resume from",
                         unreadable=f"{path}: not a readable checkpoint")  # fmt: skip
        where = str(path)
        if (schema := F.get(data, "schema", where)) != SCHEMA:
            raise CheckpointError(f"{where}: not an {SCHEMA} file (schema {schema!r})")
        F.keys(data, HEADER, where)
        if (wrote := F.string(data["command"], f"{where}: command")) != command:
            raise CheckpointError(f"{where}: a checkpoint of {wrote}, not of {command}")
        version, code = (
            F.string(data["version"], f"{where}: version"),
            F.string(data["code"], f"{where}: code"),
        )
        if code != code_fingerprint():  # a run resumes bit for bit only under the code that started it
            raise CheckpointError(
                f"{where}: written by other code (expnet {version}, code {code}; this is expnet "
                f"{__version__}, code {code_fingerprint()}), which cannot resume it bit for bit: "
                "start a new run in another folder, or resume with the code that wrote it"
            )
        if not isinstance(data["settings"], dict):
            raise CheckpointError(f"{where}: settings: expected an object")
        checkpoint = cls(path, command, data["settings"])
        checkpoint.complete = F.boolean(data["complete"], f"{where}: complete")
        if not isinstance(data["parts"], dict):
            raise CheckpointError(f"{where}: parts: expected an object")
        parts = (
            data["parts"]
            if names is None
            else F.keys(data["parts"], set(), f"{where}: parts", optional=names)
        )
        for name, state in parts.items():
            if not isinstance(state, dict):
                raise CheckpointError(f"{where}: parts.{name}: expected an object")
        checkpoint.parts = parts
        return checkpoint

    @classmethod
    def open(
        cls, path: Path, command: str, settings: Mapping[str, Any], names: set[str] | None = None
    ) -> Checkpoint:
        """Resume the run at ``path`` when it has these settings; else start one, refusing to
        replace an unfinished run of other settings (a finished one is replaced)."""
        if path.exists():
            try:
                found = cls.load(path, command, names)
            except CheckpointError:
                if _finished(path):
                    return cls.start(path, command, settings)
                raise
            if found.settings == json.loads(json.dumps(dict(settings))):
                return found
            if not found.complete:
                differ = sorted(
                    k for k in {*found.settings, *settings} if found.settings.get(k) != settings.get(k)
                )
                raise CheckpointError(
                    f"{path}: an unfinished run of other settings ({', '.join(differ)}): continue it "
                    "with its own settings, or choose another folder"
                )
        return cls.start(path, command, settings)

    def stage(self, name: str, run: Callable[[State | None, SaveState], Any]) -> Any:
        """Run (or resume, or rebuild) one part: ``run(state, save)`` gets the part's saved state
        (``None`` at first) and the function that saves the next."""
        try:
            return run(self.parts.get(name), lambda state: self.save(name, state))
        except STATE_ERRORS as err:
            raise self.refused(name, err) from None

    def save(self, name: str, state: State) -> None:
        """Checkpoint one part's state."""
        self.parts[name] = state
        self.write()

    def refused(self, name: str, err: Exception) -> CheckpointError:
        """The error of a part's saved state that does not fit (one of ``STATE_ERRORS``)."""
        return CheckpointError(f"{self.path}: parts.{name}: {err}")

    def remove(self) -> None:
        """Delete the file (a run whose results are written needs it no more)."""
        if self.path is not None:
            self.path.unlink(missing_ok=True)

    def finish(self) -> None:
        self.complete = True
        self.write()

    def write(self) -> None:
        if self.path is None:
            return
        document = {
            "schema": SCHEMA, "version": __version__, "code": code_fingerprint(), "command": self.command,
            "settings": self.settings, "complete": self.complete, "parts": self.parts,
        }  # fmt: skip
        write_atomic(self.path, json.dumps(document, allow_nan=False, separators=(",", ":")))


def _finished(path: Path) -> bool:
    try:
        return bool(json.loads(path.read_text(encoding="utf-8")).get("complete", False))
    except (OSError, UnicodeDecodeError, ValueError, AttributeError):
        return False
