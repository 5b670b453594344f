"""Running reproduce's parts (``expnet.studies.parts``): one after another in this process, or side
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
from functools import partial
from typing import Any, Protocol

from expnet.core.errors import ExpnetError
from expnet.core.params import Params
from expnet.robot.observer import Observer
from expnet.studies.checkpoint import STATE_ERRORS, CheckpointError, Checkpoints
from expnet.studies.parts import Output, Part, parts, priority, summary
from expnet.studies.setup import Budget, State


class PartError(ExpnetError, RuntimeError):
    """A part of a reproduce run failed; the message names it."""


class Progress(Protocol):
    """What a display is told: a part started (with its steps), advanced, ended (one line)."""

    def started(self, part: str, steps: int) -> None: ...

    def advanced(self, part: str, n: int) -> None: ...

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
            preload = ["expnet.studies.parts", "expnet.studies.workers"]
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
    seed: int,
    params: Params,
    budget: Budget,
    ck: Checkpoints,
    *,
    workers: Pool | None = None,
    progress: Progress | None = None,
    watch: Watch | None = None,
) -> dict[str, Output]:
    """Every part's output, by name: run in ``workers``, or here, in order, when it is ``None``."""
    if workers is None:
        return _run_here(seed, params, budget, ck, progress, watch)
    return _run_pooled(workers, seed, params, budget, ck, progress, watch)


def _failed(part: Part, err: BaseException, ck: Checkpoints) -> ExpnetError:
    if isinstance(err, CheckpointError):  # it names the part already
        return err
    if isinstance(err, STATE_ERRORS):  # raised in a worker, from the part's saved state
        return ck.refused(part.name, err)
    if isinstance(err, ExpnetError):
        return PartError(f"{part.name}: {err}")
    return PartError(f"{part.name} failed: {type(err).__name__}: {err}")


def _run_here(
    seed: int, params: Params, budget: Budget, ck: Checkpoints, progress: Progress | None, watch: Watch | None
) -> dict[str, Output]:
    outputs: dict[str, Output] = {}
    for study, group in itertools.groupby(parts(budget), key=lambda p: p.study):
        observing = watch(study) if watch is not None and study is not None else contextlib.nullcontext()
        with observing as observer:
            for part in group:
                if progress:
                    progress.started(part.name, part.steps)
                inputs = {name: outputs[name] for name in part.needs}
                try:
                    outputs[part.name] = ck.stage(part.name, partial(_run_one, part, seed, params, budget, inputs,
                                                                     progress, observer))  # fmt: skip
                except Exception as err:
                    raise _failed(part, err, ck) from err
                if progress:
                    progress.ended(part.name, summary(part, outputs[part.name]))
    return outputs


def _run_one(
    part: Part,
    seed: int,
    params: Params,
    budget: Budget,
    inputs: dict[str, Output],
    progress: Progress | None,
    observer: Observer | None,
    state: State | None,
    save: Callable[[State], None],
) -> Output:
    tick = (lambda n: progress.advanced(part.name, n)) if progress else None
    return part.run(
        seed, params, budget, inputs, progress=tick, state=state, checkpoint=save, observer=observer
    )


def _run_pooled(
    workers: Pool,
    seed: int,
    params: Params,
    budget: Budget,
    ck: Checkpoints,
    progress: Progress | None,
    watch: Watch | None,
) -> dict[str, Output]:
    by_name = {p.name: p for p in parts(budget)}
    waiting = [by_name[name] for name in priority(budget)]
    running: dict[Future[tuple[Output, State | None]], Part] = {}
    outputs: dict[str, Output] = {}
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
            future = workers.executor.submit(
                _work, ready.name, seed, params, budget, inputs, ck.stages.get(ready.name), watch
            )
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
                progress.ended(part.name, summary(part, output))
    receive()
    if failure is not None:
        raise failure
    return outputs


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


def _work(
    name: str,
    seed: int,
    params: Params,
    budget: Budget,
    inputs: dict[str, Output],
    state: State | None,
    watch: Watch | None,
) -> tuple[Output, State | None]:
    """Run one part in a worker: its output and the last state it checkpointed (``None``: none)."""
    part = next(p for p in parts(budget) if p.name == name)
    last: list[State | None] = [None]

    def tick(n: int) -> None:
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
        output = part.run(
            seed, params, budget, inputs, progress=tick, state=state, checkpoint=save, observer=observer
        )
    return output, last[0]


def map_calls(workers: Pool | None, calls: list[tuple[Callable[..., Any], tuple[Any, ...]]]) -> list[Any]:
    """``fn(*args)`` for each call, in ``workers`` or here; results in order."""
    if workers is None:
        return [fn(*args) for fn, args in calls]
    futures = [workers.executor.submit(fn, *args) for fn, args in calls]
    return [f.result() for f in futures]
