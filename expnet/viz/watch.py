"""What ``--record`` and the report's clips attach to a command: observers, opened and closed safely.

``Tee`` hands every call to several observers. ``watching`` is a context manager around a study or
a run: it yields the observer (or ``None`` when nothing is wanted), puts every file in place when
the study ends normally, and deletes the unfinished ones when it does not, so a killed or failed run
leaves the recordings of the studies that finished and no broken file. ``StudyWatch`` is what
``expnet reproduce`` gets: one recording per study (``FILE-study1.rrd`` …), a short clip per study,
and the runs' stories in ``recordings.json`` for ``report.md``.
"""

from __future__ import annotations

import contextlib
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from expnet.io.files import write_atomic
from expnet.robot.agent import Agent, Perceived
from expnet.robot.control import Command

CLIP_FRAMES = 300  # at most 30 s of robot time per clip
STORIES = "recordings.json"


class Tee:
    """Several observers as one."""

    def __init__(self, observers: list[Any]) -> None:
        self.observers = observers

    def start(self, name: str, agent: Agent, world: Any | None) -> None:
        for o in self.observers:
            o.start(name, agent, world)

    def frame(self, seen: Perceived, command: Command) -> None:
        for o in self.observers:
            o.frame(seen, command)

    def end(self) -> None:
        for o in self.observers:
            o.end()


@contextlib.contextmanager
def watching(observers: list[Any]) -> Iterator[Tee | None]:
    """Yield the observers as one (``None`` if there are none); close them all on success, abandon
    them (no file left) on any exception."""
    if not observers:
        yield None
        return
    try:
        yield Tee(observers)
    except BaseException:
        for o in observers:
            o.abandon()
        raise
    for o in observers:
        o.close()


def recording_path(record: Path, study: str) -> Path:
    """``runs.rrd`` and ``study1`` → ``runs-study1.rrd``."""
    return record.with_name(f"{record.stem}-{study}{record.suffix or '.rrd'}")


CLIPS = {  # study → (file, which run, at most how many frames)
    "study1": ("clip_study1.mp4", "last", CLIP_FRAMES),
    "study2": ("clip_study2.mp4", "study2-pregrounded run 1", CLIP_FRAMES),
    "study3": ("clip_study3.mp4", "study3-en-0", CLIP_FRAMES),
}


class StudyWatch:
    """``expnet reproduce``'s observers: ``record`` (one ``.rrd`` per study) and clips in ``out``.

    Args:
        out: the reproduce folder (clips and ``recordings.json`` go there).
        record: the ``--record`` file name, or ``None``.
        clips: write one short clip per study (a grounded study-1 run, a pre-grounded study-2 run,
            a study-3 EN trial), each at most 30 s of robot time.
        last_run: study 1's last run (its clip).
        speed: the clips' playback speed.
    """

    def __init__(
        self, out: Path, record: Path | None, *, clips: bool, last_run: int, speed: float = 2.0
    ) -> None:
        self.out, self.record, self.clips, self.last_run, self.speed = out, record, clips, last_run, speed
        self.stories: dict[str, Any] = {}
        with contextlib.suppress(OSError, ValueError):  # a resumed run keeps the stories told so far
            told = json.loads((out / STORIES).read_text(encoding="utf-8"))
            self.stories = told if isinstance(told, dict) else {}

    def __call__(self, study: str) -> contextlib.AbstractContextManager[Tee | None]:
        return self._watch(study)

    @contextlib.contextmanager
    def part(self, study: str, label: str) -> Iterator[Tee | None]:
        """One part of a study run in a worker process (``label``: the name its runs start with):
        the study's clip, if the clip's run is this part's. No recording (one file per study)."""
        if self.record is not None:
            raise ValueError("a study's recording cannot be split between processes: use one worker")
        with watching(self._clip(study, label)) as observer:
            yield observer

    def _clip(self, study: str, label: str = "") -> list[Any]:
        """The study's clip (as a list of observers: none when clips are off), if its run's name
        starts with ``label``."""
        if not self.clips or study not in CLIPS:
            return []
        from expnet.viz.video import VideoClip

        name, run, frames = CLIPS[study]
        wanted_run = f"study1 run {self.last_run}" if run == "last" else run
        if label and not (wanted_run == label or wanted_run.startswith(label + " ")):
            return []
        return [
            VideoClip(self.out / name, speed=self.speed, wanted=lambda n: n == wanted_run, max_frames=frames)
        ]

    @contextlib.contextmanager
    def _watch(self, study: str) -> Iterator[Tee | None]:
        observers: list[Any] = []
        recording = None
        if self.record is not None:
            from expnet.viz.record import RerunRecording

            path = recording_path(self.record, study)
            recording = RerunRecording(path, recording_id=f"{self.out.name}-{study}")
            observers.append(recording)
        observers.extend(self._clip(study))
        with watching(observers) as observer:
            yield observer
        if recording is not None and recording.frames > 0:
            self.stories[study] = {"file": recording.path.name, "runs": recording.stories}
            write_atomic(self.out / STORIES, json.dumps(self.stories, indent=1))


def clear(out: Path) -> None:
    """Remove an earlier run's clips and stories from ``out`` (a fresh reproduce there)."""
    for name in [STORIES, *(clip for clip, _, _ in CLIPS.values())]:
        with contextlib.suppress(FileNotFoundError):
            (out / name).unlink()
