"""``checkpoint.json`` (schema ``expnet/checkpoint-v2``): ``expnet reproduce``'s progress, written
atomically after every run of every part, so that ``expnet reproduce --resume DIR`` continues a
killed run and ends with the same ``results.json`` as an uninterrupted one.

It holds the header of the run (seed, mode, parameters, budget) and each part's checkpoint state
(``expnet.studies.parts``), by the part's name; a part whose runs are all done holds its final
state, from which its output is rebuilt without running anything again.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from expnet import __version__
from expnet.core.errors import ExpnetError
from expnet.core.params import Params, ParamsError
from expnet.core.state import StateError
from expnet.core.validate import Fields
from expnet.io.files import read_json, write_atomic
from expnet.io.fingerprint import code_fingerprint
from expnet.io.network_file import NetworkFileError
from expnet.studies.results import ResultsFileError
from expnet.studies.setup import Budget, SaveState, State

SCHEMA = "expnet/checkpoint-v2"
FILE = "checkpoint.json"
STATE_ERRORS = (StateError, NetworkFileError, ResultsFileError)  # a saved state that does not fit
HEADER = {"schema", "version", "code", "seed", "quick", "params", "budget", "complete", "stages"}

T = TypeVar("T")


class CheckpointError(ExpnetError, ValueError):
    """A checkpoint is missing, unreadable, damaged, or does not fit the code resuming it."""


F = Fields(CheckpointError)


class Checkpoints:
    """One run's checkpoint file: ``start`` a new one or ``load`` one to resume, then run each stage
    through ``stage``."""

    def __init__(self, path: Path, seed: int, quick: bool, params: Params, budget: Budget) -> None:
        self.path = path
        self.seed, self.quick, self.params, self.budget = seed, quick, params, budget
        self.stages: dict[str, State] = {}
        self.complete = False

    @classmethod
    def start(cls, out: Path, seed: int, quick: bool, params: Params, budget: Budget) -> Checkpoints:
        """A new checkpoint in ``out``, refusing to overwrite an unfinished run's."""
        path = out / FILE
        if path.exists():
            try:
                unfinished = not json.loads(path.read_text(encoding="utf-8")).get("complete", False)
            except (OSError, UnicodeDecodeError, ValueError, AttributeError):
                unfinished = True
            if unfinished:
                raise CheckpointError(
                    f"{out} holds an unfinished run ({FILE}): continue it with --resume {out}, "
                    "or choose another folder"
                )
        checkpoints = cls(path, seed, quick, params, budget)
        checkpoints.write()
        return checkpoints

    @classmethod
    def load(cls, out: Path) -> Checkpoints:
        """The checkpoint in ``out``, validated; raises ``CheckpointError`` naming the field at fault."""
        path = out / FILE
        data = read_json(
            path,
            CheckpointError,
            missing=f"{out}: no {FILE} to resume from",
            unreadable=f"{path}: not a readable checkpoint",
        )
        where = str(path)
        schema = F.get(data, "schema", where)
        if schema != SCHEMA:
            raise CheckpointError(f"{where}: not an {SCHEMA} file (schema {schema!r})")
        F.keys(data, HEADER, where)
        version = F.string(data["version"], f"{where}: version")
        code = F.string(data["code"], f"{where}: code")
        if code != code_fingerprint():  # a run resumes bit for bit only under the code that started it
            raise CheckpointError(
                f"{where}: written by other code (expnet {version}, code {code}; this is expnet "
                f"{__version__}, code {code_fingerprint()}), which cannot resume it bit for bit: "
                "start a new run in another folder, or resume with the code that wrote it"
            )
        try:
            params = Params.from_dict(data["params"], where=f"{where}: params")
            budget = Budget.from_dict(data["budget"], where=f"{where}: budget")
        except (ParamsError, ExpnetError) as err:
            raise CheckpointError(str(err)) from None
        seed = F.integer(data["seed"], f"{where}: seed")
        checkpoints = cls(path, seed, F.boolean(data["quick"], f"{where}: quick"), params, budget)
        checkpoints.complete = F.boolean(data["complete"], f"{where}: complete")
        from expnet.studies.parts import parts

        names = {part.name for part in parts(budget)}
        stages = F.keys(data["stages"], set(), f"{where}: stages", optional=names)
        for name, state in stages.items():
            if not isinstance(state, dict):
                raise CheckpointError(f"{where}: stages.{name}: expected an object")
        checkpoints.stages = stages
        return checkpoints

    def stage(self, name: str, run: Callable[[State | None, SaveState], T]) -> T:
        """Run (or resume, or rebuild) one part: ``run(state, save)`` gets the part's saved state
        (``None`` at first) and the function that checkpoints it."""
        try:
            return run(self.stages.get(name), lambda state: self.save(name, state))
        except STATE_ERRORS as err:
            raise self.refused(name, err) from None

    def save(self, name: str, state: State) -> None:
        """Checkpoint one part's state."""
        self.stages[name] = state
        self.write()

    def refused(self, name: str, err: Exception) -> CheckpointError:
        """The error of a part's saved state that does not fit (one of ``STATE_ERRORS``)."""
        return CheckpointError(f"{self.path}: stages.{name}: {err}")

    def finish(self) -> None:
        self.complete = True
        self.write()

    def write(self) -> None:
        document = {
            "schema": SCHEMA,
            "version": __version__,
            "code": code_fingerprint(),
            "seed": self.seed,
            "quick": self.quick,
            "params": self.params.to_dict(),
            "budget": self.budget.to_dict(),
            "complete": self.complete,
            "stages": self.stages,
        }
        write_atomic(self.path, json.dumps(document, allow_nan=False, separators=(",", ":")))
