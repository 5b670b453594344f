"""Running a study's parts (``expnet.studies.engine``): one after another in this process, or side
by side in a pool of worker processes, each as soon as the parts it needs have finished.

With a pool, the ready part that comes first in ``priority`` gets the next free worker, so the chain
that everything waits for never queues behind parts that could run later. Workers send their
progress and checkpoint states back over a queue; only this process writes ``checkpoint.json``. A
part that raises stops the others at their next run (their progress so far is checkpointed) and
ends the run with one line that names it. Workers end when the process that started them ends, however it ends.
"""

from __future__ import annotations

import contextlib
import importlib.util
import itertools
import multiprocessing
import os
import queue
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import AbstractContextManager
from dataclasses import replace
from functools import partial
from typing import Any, Protocol

from expnet.core.errors import ExpnetError
from expnet.robot.observer import Observer
from expnet.studies.engine import (
    STATE_ERRORS,
    Call,
    Checkpoint,
    CheckpointError,
    Inputs,
    Output,
    Part,
    Study,
    by_name,
)
from expnet.studies.setup import State


class PartError(ExpnetError, RuntimeError):
    """A part of a study failed; the message names it."""


class Progress(Protocol):
    """What a display is told: a part started (with its steps), advanced, ended (one line)."""

    def started(self, part: str, steps: int) -> None: ...

    def advanced(self, part: str, n: float) -> None: ...

    def ended(self, part: str, line: str) -> None: ...


class Watch(Protocol):
    """The observers of a run: ``watch(study)`` in this process (a whole study's runs),
    ``watch.part(study, label)`` in a worker (one part's runs; a clip, never a recording)."""

    def __call__(self, study: str) -> AbstractContextManager[Observer | None]: ...

    def part(self, study: str, label: str) -> AbstractContextManager[Observer | None]: ...


def default_workers() -> int:
    """The machine's cores available to this process, at most 8."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1
    return max(1, min(8, cores))


class Pool:
    """A process pool for parts and other calls, and the queue its workers report on."""

    def __init__(self, workers: int) -> None:
        method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
        context = multiprocessing.get_context(method)
        if method == "forkserver":  # each worker forks from a server that has imported the studies
            preload = ["expnet.studies.parts", "expnet.studies.workers", "expnet.studies.peers"]
            if importlib.util.find_spec("matplotlib") is not None:
                preload.append("expnet.report.figures")  # and the figures' matplotlib, once
            context.set_forkserver_preload(preload)
        self.workers = workers
        self.queue: Any = context.Queue()
        self.stop: Any = context.Event()
        # held open by this process alone: a worker that reads its end's EOF knows its parent is gone
        alive, self._alive = context.Pipe(duplex=False)
        self.executor = ProcessPoolExecutor(
            workers, mp_context=context, initializer=_start_worker, initargs=(self.queue, self.stop, alive)
        )

    def close(self, cancel: bool = False) -> None:
        if cancel:
            self.stop.set()
        self.executor.shutdown(wait=True, cancel_futures=cancel)
        self._alive.close()

    def messages(self) -> Iterator[tuple[str, str, Any]]:
        """The workers' messages received so far: (kind, part, value)."""
        while True:
            try:
                yield self.queue.get_nowait()
            except queue.Empty:
                return


@contextlib.contextmanager
def pool(workers: int) -> Iterator[Pool | None]:
    """A pool of ``workers`` processes, or ``None`` for one (everything runs in this process)."""
    if workers <= 1:
        yield None
        return
    p = Pool(workers)
    try:
        yield p
    except BaseException:
        p.close(cancel=True)
        raise
    p.close()


def run_parts(
    study: Study,
    call: Call,
    ck: Checkpoint,
    *,
    workers: Pool | None = None,
    progress: Progress | None = None,
    watch: Watch | None = None,
    given: Inputs | None = None,
) -> dict[str, Output]:
    """Every part's output, by name: run in ``workers``, or here, in order, when it is ``None``.
    ``call`` holds the run's seed, parameters and budget; ``given``, outputs the parts may need
    from outside the study (``expnet study 2``'s network, as ``"start"``)."""
    if workers is None:
        return _run_here(study, call, ck, progress, watch, dict(given or {}))
    return _run_pooled(workers, study, call, ck, progress, watch, dict(given or {}))


def _failed(part: Part, err: BaseException, ck: Checkpoint) -> ExpnetError:
    if isinstance(err, CheckpointError):  # it names the part already
        return err
    if isinstance(err, STATE_ERRORS):  # raised in a worker, from the part's saved state
        return ck.refused(part.name, err)
    if isinstance(err, ExpnetError):
        return PartError(f"{part.name}: {err}")
    return PartError(f"{part.name} failed: {type(err).__name__}: {err}")


def _line(part: Part, output: Output) -> str:
    return part.summary(output) if part.summary else "done"


def _run_here(
    study: Study, call: Call, ck: Checkpoint, progress: Progress | None, watch: Watch | None, given: Inputs
) -> dict[str, Output]:
    outputs: dict[str, Output] = dict(given)
    parts = list(by_name(study.parts(), set(given)).values())
    for group_study, group in itertools.groupby(parts, key=lambda p: p.study):
        observing = (
            watch(group_study) if watch is not None and group_study is not None else contextlib.nullcontext()
        )
        with observing as observer:
            for part in group:
                if progress:
                    progress.started(part.name, part.steps)
                inputs = {name: outputs[name] for name in part.needs}
                try:
                    outputs[part.name] = ck.stage(part.name, partial(_run_one, part, call, inputs, progress,
                                                                     observer))  # fmt: skip
                except Exception as err:
                    raise _failed(part, err, ck) from err
                if progress:
                    progress.ended(part.name, _line(part, outputs[part.name]))
    return {name: out for name, out in outputs.items() if name not in given}


def _run_one(
    part: Part,
    call: Call,
    inputs: Inputs,
    progress: Progress | None,
    observer: Observer | None,
    state: State | None,
    save: Callable[[State], None],
) -> Output:
    tick = (lambda n: progress.advanced(part.name, n)) if progress else None
    return part.run(replace(call, inputs=inputs, state=state, save=save, progress=tick, observer=observer))


def _run_pooled(
    workers: Pool,
    study: Study,
    call: Call,
    ck: Checkpoint,
    progress: Progress | None,
    watch: Watch | None,
    given: Inputs,
) -> dict[str, Output]:
    named = by_name(study.parts(), set(given))
    first = study.priority() if hasattr(study, "priority") else []  # the chain first, when it says
    waiting = [named[name] for name in first]
    waiting += [p for p in named.values() if p not in waiting]
    running: dict[Future[tuple[Output, State | None]], Part] = {}
    outputs: dict[str, Output] = dict(given)
    failure: ExpnetError | None = None

    def receive() -> None:
        for kind, name, value in workers.messages():
            if name in outputs:  # a finished part's last state came with its output
                continue
            if kind == "state":
                ck.save(name, value)
            elif progress:
                progress.advanced(name, value)

    while running or (waiting and failure is None):
        while failure is None and len(running) < workers.workers:
            ready = next((p for p in waiting if all(n in outputs for n in p.needs)), None)
            if ready is None:
                break
            waiting.remove(ready)
            if progress:
                progress.started(ready.name, ready.steps)
            inputs = {name: outputs[name] for name in ready.needs}
            base = replace(call, inputs=inputs, state=ck.parts.get(ready.name))
            future = workers.executor.submit(_work, study, ready.name, base, watch)
            running[future] = ready
        finished, _ = wait(running, timeout=0.1, return_when=FIRST_COMPLETED)
        receive()
        for future in finished:
            part = running.pop(future)
            try:
                output, last = future.result()
            except BaseException as err:  # the first failure is reported; the others stop
                if failure is None:
                    failure = _failed(part, err, ck)
                    failure.__cause__ = err
                    workers.stop.set()
                continue
            if last is not None:
                ck.save(part.name, last)
            outputs[part.name] = output
            if progress:
                progress.ended(part.name, _line(part, output))
    receive()
    if failure is not None:
        raise failure
    return {name: out for name, out in outputs.items() if name not in given}


class _Stopped(Exception):
    """Another part failed: this one stops at its next run (its progress is checkpointed)."""


_QUEUE: Any = None
_STOP: Any = None


def _start_worker(messages: Any, stop: Any, alive: Any) -> None:
    global _QUEUE, _STOP
    _QUEUE, _STOP = messages, stop
    threading.Thread(target=_exit_with_parent, args=(alive,), daemon=True).start()


def _exit_with_parent(alive: Any) -> None:
    """End this worker when the process that started it has gone, whatever ended it (even SIGKILL):
    nothing is ever sent on ``alive``, so ``recv`` returns only with its end of file."""
    with contextlib.suppress(EOFError, OSError):
        alive.recv()
    os._exit(1)


def _work(study: Study, name: str, call: Call, watch: Watch | None) -> tuple[Output, State | None]:
    """Run one part in a worker (rebuilt from its study): its output and the last state it saved
    (``None``: none)."""
    part = next(p for p in study.parts() if p.name == name)
    last: list[State | None] = [None]

    def tick(n: float) -> None:
        _QUEUE.put(("advance", name, n))
        if _STOP.is_set():
            raise _Stopped

    def save(s: State) -> None:
        last[0] = s
        _QUEUE.put(("state", name, s))
        if _STOP.is_set():
            raise _Stopped

    observing = (
        watch.part(part.study, part.label) if watch is not None and part.study else contextlib.nullcontext()
    )
    with observing as observer:
        output = part.run(replace(call, save=save, progress=tick, observer=observer))
    return output, last[0]


def map_calls(workers: Pool | None, calls: list[tuple[Callable[..., Any], tuple[Any, ...]]]) -> list[Any]:
    """``fn(*args)`` for each call, in ``workers`` or here; results in order."""
    if workers is None:
        return [fn(*args) for fn, args in calls]
    futures = [workers.executor.submit(fn, *args) for fn, args in calls]
    return [f.result() for f in futures]
