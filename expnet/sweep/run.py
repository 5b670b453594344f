"""``expnet sweep``: ``reproduce`` (and the Q-learning baseline) for many seeds as independent tasks
on Dask distributed, then the statistics over seeds.

Each seed is one task: it writes ``DIR/seed-NNN/results.json`` (and ``baseline.json``) and returns
their content. By default the tasks run on a ``LocalCluster`` of worker processes with one thread
each (the simulation is single-threaded); given a scheduler address, on that cluster instead. A task
that fails is retried once; a seed that fails twice is reported in ``sweep.json`` and by the command,
never dropped silently. Seeds give the same results on Dask as serially: each task is a pure
function of its seed (``expnet.studies.reproduce``).
"""

from __future__ import annotations

import json
import re
import time
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from expnet import __version__
from expnet.core.errors import ExpnetError
from expnet.core.params import Params
from expnet.io.environment import environment
from expnet.io.files import write_atomic
from expnet.studies.setup import Budget
from expnet.sweep.stats import baseline_headlines, headlines, json_clean, per_run_bands, summarise_rows

SCHEMA = "expnet/sweep-v1"
BASELINE = "baseline.json"
Task = Callable[..., dict[str, Any]]


def parse_seeds(text: str) -> list[int]:
    """``"0-29"``, ``"1,4,9"`` or ``"0-4,10"`` → sorted distinct seeds."""
    seeds: set[int] = set()
    for part in text.split(","):
        m = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", part)
        if not m:
            raise ExpnetError(f"--seeds {text!r}: expected ranges like 0-29 or lists like 1,4,9")
        lo, hi = int(m[1]), int(m[2] or m[1])
        if hi < lo:
            raise ExpnetError(f"--seeds {text!r}: range {lo}-{hi} runs backwards")
        seeds.update(range(lo, hi + 1))
    return sorted(seeds)


def run_seed(
    seed: int,
    out: str,
    quick: bool,
    params: dict[str, Any],
    budget: dict[str, Any] | None,
    baseline: bool,
    peers: list[str] | None = None,
    peer_budget: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """One seed's task: reproduce (no figures), with ``baseline`` the Q-learner, and with ``peers``
    those learners through ``expnet peers``' protocol (``seed-NNN/peers/peers.json``), under ``out``.

    A seed folder left by an earlier sweep with the same settings is resumed from its checkpoints
    (a finished one only re-read), and a finished ``baseline.json`` of the same settings is kept, so
    a killed sweep continues where it stopped. An unfinished run of other settings is refused, not
    overwritten, the learners' as ``reproduce``'s.
    """
    from expnet.studies.reproduce import FILE, load_checkpoint, reproduce

    folder = Path(out) / f"seed-{seed:03d}"
    p = Params.from_dict(params)
    b = Budget(**budget) if budget else (Budget.quick() if quick else Budget())
    resume = False
    if (folder / FILE).exists():
        _, *found = load_checkpoint(folder)
        resume = tuple(found) == (seed, quick, p, b)
    results = reproduce(folder, seed=seed, quick=quick, params=p, budget=b, figures=False, resume=resume)
    q = None
    if baseline:
        from expnet.studies.baseline import read_baseline, run_baseline

        q = read_baseline(folder / BASELINE, seed, p, b)  # a finished one, from the same settings
        if q is None:
            ck = folder / "baseline-checkpoint.json"
            q = run_baseline(seed, p, b, checkpoint=ck)  # resumed from its finished parts
            write_atomic(folder / BASELINE, json.dumps(q, indent=1, allow_nan=False))
            ck.unlink()
    doc = None
    if peers:
        from expnet.studies.peer_runs import run_peers
        from expnet.studies.peers import PeerBudget

        where = folder / "peers"
        pb = PeerBudget(**peer_budget) if peer_budget else (PeerBudget.quick() if quick else PeerBudget())
        doc = run_peers(where, seed, peers, p, pb, resume=None)  # resumed when it is this run's
    return {"seed": seed, "results": results, "baseline": q, "peers": doc}


def sweep(
    seeds: list[int],
    out: Path,
    *,
    quick: bool = False,
    params: Params | None = None,
    budget: Budget | None = None,
    baseline: bool = True,
    peers: list[str] | None = None,
    peer_budget: Any = None,
    scheduler: str | None = None,
    workers: int = 2,
    progress: Callable[[int, str], None] | None = None,
    task: Task = run_seed,
    client: Any = None,
) -> dict[str, Any]:
    """Run every seed on Dask and write ``out/sweep.json``, ``out/sweep.md`` and its figures;
    returns the summary.

    ``peers`` (``expnet peers``' learners) run per seed in the same task, within ``peer_budget``
    (a ``PeerBudget``; default the quick one with ``quick``, else one robot hour a part).
    ``progress(seed, status)`` is called as each task ends ("done", "retrying", "failed").
    ``client`` uses an existing ``distributed.Client`` (tests); otherwise one is made for
    ``scheduler`` or a new ``LocalCluster(n_workers=workers, threads_per_worker=1)``.
    """
    from expnet.sweep.report import write_sweep_report

    if not seeds:
        raise ExpnetError("no seeds to run")
    start = time.perf_counter()
    if workers < 1:
        raise ExpnetError(f"--workers must be >= 1, got {workers}")
    params = params or Params()
    out.mkdir(parents=True, exist_ok=True)
    args = (
        str(out), quick, params.to_dict(), None if budget is None else budget.to_dict(), baseline, peers,
        None if peer_budget is None else peer_budget.to_dict(),
    )  # fmt: skip
    done, failed, tries = run_tasks(
        task, seeds, args, scheduler=scheduler, workers=workers, progress=progress, client=client
    )
    summary = aggregate([done[s] for s in sorted(done)], quick, params)
    summary["failed"] = [{"seed": s, "error": failed[s]} for s in sorted(failed)]
    summary["retried"] = sorted(s for s, n in tries.items() if n > 1)
    write_atomic(out / "sweep.json", json.dumps(summary, indent=1, allow_nan=False))
    if done:
        peer_docs = [done[s]["peers"] for s in sorted(done) if done[s].get("peers")]
        write_sweep_report(summary, out, elapsed_s=time.perf_counter() - start, peers=peer_docs)
    return summary


PROGRESS_TOPIC = "expnet-progress"  # the Dask event topic a task's ``tell`` writes to


def tell(**fields: Any) -> None:
    """From inside a task of ``run_tasks``: pass ``fields`` to its ``on_event`` while the task runs
    (a Dask event of the running task's key). Outside a Dask worker, nothing."""
    try:
        from distributed import get_worker

        worker = get_worker()
    except (ImportError, ValueError):  # not on a worker
        return
    worker.log_event(PROGRESS_TOPIC, {"key": worker.get_current_task(), **fields})


def run_tasks(
    task: Callable[..., dict[str, Any]],
    seeds: list[int],
    args: tuple[Any, ...],
    *,
    scheduler: str | None = None,
    workers: int = 2,
    progress: Callable[[int, str], None] | None = None,
    on_event: Callable[[int, dict[str, Any]], None] | None = None,
    client: Any = None,
) -> tuple[dict[int, dict[str, Any]], dict[int, str], dict[int, int]]:
    """``task(seed, *args)`` for every seed on Dask, each retried once if it fails; returns (the
    results by seed, the failures' one-line errors by seed, the tries by seed). ``client``,
    ``scheduler``, ``workers`` and ``progress``: as in ``sweep``. ``on_event(seed, fields)`` is
    called, on the client's event thread, for each ``tell(**fields)`` of a running task; a worker
    sends its events before its task's end, so a seed's events come before its "done"."""
    from distributed import Client, LocalCluster, as_completed

    own: list[Any] = []
    if client is None:
        if scheduler:
            client = Client(scheduler)
        else:
            cluster = LocalCluster(  # no dashboard; the scheduler's other HTTP routes (health, metrics)
                # on a free loopback port, not 8787, which a second sweep would find taken
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
            )  # fmt: skip
            own.append(cluster)
            client = Client(cluster)
        own.insert(0, client)
    token = uuid.uuid4().hex[:8]  # task keys unique to this sweep, even on a shared scheduler
    done: dict[int, dict[str, Any]] = {}
    failed: dict[int, str] = {}
    tries = dict.fromkeys(seeds, 1)

    def key(seed: int, attempt: int) -> str:
        return f"expnet-{token}-seed-{seed}-try{attempt}"

    keys = {key(seed, n): seed for seed in seeds for n in (1, 2)}

    def forward(event: tuple[float, dict[str, Any]]) -> None:
        fields = dict(event[1])
        seed = keys.get(fields.pop("key", None))
        if seed is not None and on_event is not None:
            on_event(seed, fields)

    if on_event is not None:
        client.subscribe_topic(PROGRESS_TOPIC, forward)
    try:
        futures = {client.submit(task, seed, *args, pure=False, key=key(seed, 1)): seed for seed in seeds}
        pending = as_completed(list(futures))
        for future in pending:
            seed = futures[future]
            if future.status == "finished":
                done[seed] = future.result()
                status = "done"
            elif tries[seed] == 1:
                tries[seed] = 2
                retry = client.submit(task, seed, *args, pure=False, key=key(seed, 2))
                futures[retry] = seed
                pending.add(retry)
                status = "retrying"
            else:
                failed[seed] = _one_line(future.exception())
                status = "failed"
            if progress:
                progress(seed, status)
    finally:
        if on_event is not None:
            client.unsubscribe_topic(PROGRESS_TOPIC)
        for thing in own:
            thing.close()
    return done, failed, tries


def _one_line(err: BaseException | None) -> str:
    text = f"{type(err).__name__}: {err}" if err is not None else "unknown error"
    return " ".join(text.split())[:300]


def aggregate(per_seed: list[dict[str, Any]], quick: bool, params: Params) -> dict[str, Any]:
    """The statistics over seeds: every headline's n, mean, median and 95% bootstrap interval, and
    per-run bands of the time-per-run curves (Figures 6–8 over seeds)."""
    rng = np.random.default_rng(0)  # the bootstrap's resampling: fixed, so the summary is reproducible
    rows = [headlines(s["results"]) for s in per_seed]
    q_rows = [baseline_headlines(s["baseline"]) for s in per_seed if s.get("baseline")]
    stats = summarise_rows(rows, rng)
    stats.update(summarise_rows(q_rows, rng))

    def curves(get: Callable[[dict[str, Any]], list[dict[str, Any]]]) -> dict[str, list[float]] | None:
        lists = [[r["time_s"] for r in get(s)] for s in per_seed]
        return per_run_bands(lists, rng) if lists and len({len(c) for c in lists}) == 1 else None

    bands = {
        "en_study1": curves(lambda s: s["results"]["study1"]["runs"]),
        "en_study2_pregrounded": curves(lambda s: s["results"]["study2"]["pregrounded"]["runs"]),
        "en_study2_fresh": curves(lambda s: s["results"]["study2"]["fresh"]["runs"]),
    }
    if q_rows and len(q_rows) == len(per_seed):
        bands["q_study1"] = curves(lambda s: s["baseline"]["study1"]["runs"])
        bands["q_study2_switched"] = curves(lambda s: s["baseline"]["study2"]["switched"]["runs"])
        bands["q_study2_fresh"] = curves(lambda s: s["baseline"]["study2"]["fresh"]["runs"])
    docs = [s["peers"] for s in per_seed if s.get("peers")]
    peers = None
    if docs:
        from expnet.sweep.peers import summarise_peers

        peers = summarise_peers(docs)
    return json_clean(
        {
            "schema": SCHEMA,
            "version": __version__,
            "environment": environment(),
            "quick": quick,
            "params": params.to_dict(),
            "seeds": [s["seed"] for s in per_seed],
            "headlines": stats,
            "per_seed": [{"seed": s["seed"], **h} for s, h in zip(per_seed, rows, strict=True)],
            "bands": bands,
            **({"peers": peers} if peers else {}),
        }
    )
