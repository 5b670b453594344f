"""What several commands share: progress bars, the output folder, the recording and video options,
the parameters file."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console

from expnet.cli.app import console
from expnet.core.errors import ExpnetError
from expnet.core.params import Params


def _bars(label_width: int) -> Any:
    """A rich progress display on stderr: label, bar, count done, time elapsed."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    return Progress(
        TextColumn(f"{{task.description:<{label_width}}}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
        console=Console(stderr=True), transient=False,
    )  # fmt: skip


def log_line(out: Console, text: str) -> None:
    """``text`` after the time of day, when ``out`` is a log file rather than a terminal: there a
    long run's live bar shows nothing until the end, so each step it reaches says so in a line."""
    if not out.is_terminal:
        import time

        out.print(f"{time.strftime('%H:%M:%S')} {text}")


def progress_bars(stages: list[tuple[str, int]]) -> tuple[Any, Callable[[str, int], None]]:
    """A rich progress display with one bar per stage, and the callback that advances them."""
    bars = _bars(16)
    tasks = {name: bars.add_task(name, total=total) for name, total in stages}
    return bars, lambda stage, n: bars.advance(tasks[stage], n)


TRIALS_HELP = "Study 3's pairs of trials (EN and wander alone) \\[default: 3, the paper's; --quick: 1]."
# the options several commands share, each defaulting to None so that "given" means given
Seed = Annotated[int | None, typer.Option(help="Seed of every random generator of the run \\[default: 0].")]
ParamsFile = Annotated[
    Path | None, typer.Option("--params", help="TOML file of parameters (see expnet.Params).")
]
Trials = Annotated[int | None, typer.Option(min=1, help=TRIALS_HELP)]
Set = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        metavar="KEY=VALUE",
        help="One parameter over --params, e.g. --set avoid_handover=steer (repeatable; see expnet.Params).",
    ),
]


def given(options: dict[str, Any]) -> list[str]:
    """The names of the ``options`` that were given (not ``None``: every option defaults to it)."""
    return [name for name, value in options.items() if value is not None]


def refuse(options: dict[str, Any], why: str) -> None:
    """One line naming the first of ``options`` that was given: ``"--x {why}"``."""
    if named := given(options):
        raise ExpnetError(f"{named[0]} {why}")


def study_budget(quick: bool, trials: int | None) -> Any:
    """The studies' budget: full or quick, with ``trials`` pairs of study-3 trials when given."""
    import dataclasses

    from expnet.studies.setup import Budget

    budget = Budget.quick() if quick else Budget()
    return budget if trials is None else dataclasses.replace(budget, trials=trials)


RESUME: list[str] = []  # the command that continues the run in progress, for the line after Ctrl-C


def resumable(command: str) -> None:
    """Say, if the run is interrupted (Ctrl-C), which command continues it."""
    RESUME[:] = [command]


def warn_unlocked() -> None:
    """One line on stderr when the numerical packages are not the lock's versions (not a refusal)."""
    from expnet.io.environment import lock_warning

    line = lock_warning()
    if line is not None:
        Console(stderr=True).print(line, style="yellow", highlight=False, markup=False)


class PartBars:
    """``expnet reproduce``'s display: a bar per running part, and a line per part as it ends."""

    def __init__(self) -> None:
        import time

        self.bars = _bars(22)
        self._tasks: dict[str, Any] = {}
        self._began: dict[str, float] = {}
        self._clock = time.perf_counter

    def __enter__(self) -> PartBars:
        self.bars.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.bars.__exit__(*exc)

    def started(self, part: str, steps: int) -> None:
        self._tasks[part] = self.bars.add_task(part, total=steps)
        self._began[part] = self._clock()

    def advanced(self, part: str, n: float) -> None:
        if part in self._tasks:
            self.bars.advance(self._tasks[part], n)

    def ended(self, part: str, line: str) -> None:
        self.bars.remove_task(self._tasks.pop(part))
        seconds = self._clock() - self._began.pop(part)
        self.bars.console.print(f"[green]done[/] {part:<22} {line} ({seconds:.1f} s)")


OWNED = {"results-v1": "expnet reproduce", "study-v1": "expnet study"}  # results.json's schema → writer
OTHERS = {"sweep.json": "expnet sweep", "peers.json": "expnet peers"}


def owner(out: Path) -> str | None:
    """Which command's results a folder holds (by its files), or ``None``."""
    import json

    for name, command in OTHERS.items():
        if (out / name).is_file():
            return command
    try:
        schema = json.loads((out / "results.json").read_text(encoding="utf-8")).get("schema", "")
    except (OSError, ValueError, AttributeError):
        return None
    return OWNED.get(str(schema).removeprefix("expnet/"))


def out_dir(out: Path, command: str | None = None) -> Path:
    """``--out``, made and checked writable; with ``command``, refused when it holds another
    command's results (a second command would overwrite some of its files and leave the rest)."""
    if command is not None and out.is_dir() and (held := owner(out)) not in (None, command):
        raise ExpnetError(
            f"--out {out} holds {held}'s results; {command} would overwrite part of them: "
            "choose another --out, or delete the folder first"
        )
    if out.exists() and not out.is_dir():
        raise ExpnetError(f"--out {out} exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ExpnetError(f"cannot create --out {out}: {err.strerror or err}") from None
    probe = out / ".expnet-write-test"
    try:
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise ExpnetError(f"cannot write in --out {out}: {err.strerror or err}") from None
    return out


def record_path(record: Path | None) -> Path | None:
    if record is None:
        return None
    if record.suffix != ".rrd":
        raise ExpnetError(f"--record {record}: must be a .rrd file")
    if not record.parent.is_dir():
        raise ExpnetError(f"--record {record}: folder {record.parent} does not exist")
    need_viz("--record", "rerun")
    return record


def need_viz(option: str, module: str) -> None:
    import importlib.util

    if importlib.util.find_spec(module) is None:
        raise ExpnetError(f"{option} needs the viz extra: pip install 'expnet[viz]'")


def video_path(video: Path | None) -> Path | None:
    if video is None:
        return None
    if video.suffix != ".mp4":
        raise ExpnetError(f"--video {video}: must be a .mp4 file")
    if not video.parent.is_dir():
        raise ExpnetError(f"--video {video}: folder {video.parent} does not exist")
    need_viz("--video", "imageio_ffmpeg")
    return video


def study_watch(out: Path, record: Path | None, clips: bool, last_run: int) -> Any:
    """``reproduce``'s observers: a recording per study (``record`` already checked by
    ``record_path``) and the clips (skipped, with a note, when the viz extra is not installed)."""
    import importlib.util

    if clips and importlib.util.find_spec("imageio_ffmpeg") is None:
        console.print("no clips: install the viz extra (pip install 'expnet[viz]') for report.md's clips")
        clips = False
    if record is None and not clips:
        return None
    from expnet.viz.watch import StudyWatch

    return StudyWatch(out, record, clips=clips, last_run=last_run)


def observers(record: Path | None, video: Path | None, speed: float, name: str) -> list[Any]:
    """The observers of ``--record`` and ``--video`` for one run or study."""
    observers: list[Any] = []
    if record is not None:
        from expnet.viz.record import RerunRecording

        observers.append(RerunRecording(record, recording_id=name))
    if video is not None:
        from expnet.viz.video import VideoClip

        observers.append(VideoClip(video, speed=speed))
    return observers


def load_params(path: Path | None, settings: list[str] | None = None) -> Params:
    """``--params``'s file (default: the defaults) with ``--set``'s settings over it."""
    params = Params() if path is None else Params.from_toml(path)
    return params.with_settings(settings) if settings else params
