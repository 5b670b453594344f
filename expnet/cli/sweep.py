"""``expnet sweep``: the paper's studies (or the two-object study) over many seeds on Dask, and the
statistics over seeds."""

from __future__ import annotations

import dataclasses
import shlex
import sys
import threading
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from expnet.cli.app import app, console
from expnet.cli.options import (
    ParamsFile,
    Set,
    Trials,
    load_params,
    log_line,
    out_dir,
    refuse,
    resumable,
    study_budget,
    warn_unlocked,
)
from expnet.core.errors import ExpnetError

_Scheduler = Annotated[
    str | None, typer.Option(help="Address of a running Dask scheduler (default: a local cluster).")
]
_Baseline = Annotated[
    bool | None,
    typer.Option(
        "--baseline/--no-baseline",
        metavar="",
        help="Also run the Q-learning baseline per seed \\[default: yes].",
    ),
]
_Peers = Annotated[
    str | None,
    typer.Option(
        help="Also run these learners per seed, as expnet peers does: e.g. dqn,gcdqn,dyna "
        "(with --two-objects: gcdqn)."
    ),
]
_PeerHours = Annotated[
    float | None,
    typer.Option(
        help="Robot hours every learning part of --peers may spend \\[default: 10 for study 1, "
        "3 for the later parts; --quick: 2 min]."
    ),
]
_Study = Annotated[
    str | None,
    typer.Option(
        help="Run a study of your own per seed instead of the paper's: FILE.py:NAME or MODULE:NAME "
        "(docs/tutorials/your-study.md).",
    ),
]
_TwoObjects = Annotated[
    bool,
    typer.Option(
        "--two-objects",
        metavar="",
        help="Run the two-object study per seed instead of the paper's (two-objects.json, .md, .png).",
    ),
]


_Seeds = Annotated[str, typer.Option(help="Seeds: a range like 0-29 or a list like 1,4,9.")]
_Quick = Annotated[bool, typer.Option("--quick", metavar="", help="Few, short runs per seed.")]
_Out = Annotated[Path, typer.Option(help="Folder for seed-NNN/ results, sweep.json and sweep.md.")]
_Workers = Annotated[int, typer.Option(min=1, help="Worker processes of the local cluster.")]


@app.command()
def sweep(
    seeds: _Seeds = "0-29",
    quick: _Quick = False,
    out: _Out = Path("sweep"),
    scheduler: _Scheduler = None,
    workers: _Workers = 2,
    params: ParamsFile = None,
    set_: Set = None,
    baseline: _Baseline = None,
    peers: _Peers = None,
    peer_hours: _PeerHours = None,
    trials: Trials = None,
    study: _Study = None,
    two_objects: _TwoObjects = False,
) -> None:
    """Reproduce every seed on Dask; write per-seed results and the statistics over seeds."""
    from expnet.sweep.run import parse_seeds

    chosen = parse_seeds(seeds)
    if study is not None:
        refuse({"--peers": peers, "--peer-hours": peer_hours, "--trials": trials, "--baseline": baseline,
                "--two-objects": two_objects or None}, "is not an option of --study")  # fmt: skip
        _sweep_study(
            chosen, out_dir(out, "expnet sweep"), study, quick, load_params(params, set_), scheduler, workers
        )
        return
    if two_objects:
        refuse({"--peer-hours": peer_hours, "--trials": trials, "--baseline/--no-baseline": baseline},
               "is not an option of --two-objects")  # fmt: skip
    elif peers is None and peer_hours is not None:
        raise ExpnetError("--peer-hours needs --peers")
    arm = two_object_peers(peers) if two_objects else None
    methods, peer_budget = _peers(None if two_objects else peers, peer_hours, quick)
    warn_unlocked()
    out = out_dir(out, "expnet sweep")
    p = load_params(params, set_)
    budget = None if trials is None else study_budget(quick, trials)
    resumable(
        f"the same command: expnet {' '.join(shlex.quote(a) for a in sys.argv[1:])} (finished seeds are kept)"
    )
    with SeedBars(len(chosen)) as bars:
        if two_objects:
            from expnet.sweep.two_objects import two_objects_sweep

            summary = two_objects_sweep(
                chosen, out, quick=quick, params=p, scheduler=scheduler, workers=workers, progress=bars.status,
                on_event=bars.event, peers=arm,
            )  # fmt: skip
        else:
            from expnet.sweep.run import sweep as run

            summary = run(
                chosen, out, quick=quick, params=p, budget=budget, baseline=baseline is not False, peers=methods,
                peer_budget=peer_budget, scheduler=scheduler, workers=workers, progress=bars.status,
            )  # fmt: skip
    if two_objects:
        _print_two_objects(summary, out)
    else:
        _print_sweep(summary, out)


def _sweep_study(
    seeds: list[int], out: Path, ref: str, quick: bool, p: Any, scheduler: str | None, workers: int
) -> None:
    from expnet.sweep.studies import load_study, study_sweep, table_lines

    load_study(ref)  # a bad reference is refused before a cluster starts
    warn_unlocked()
    with SeedBars(len(seeds)) as bars:
        summary = study_sweep(seeds, out, ref, quick=quick, params=p, scheduler=scheduler, workers=workers,
                              progress=bars.status)  # fmt: skip
    for line in table_lines(summary):
        console.print(line, markup=False, highlight=False)
    console.print(f"wrote {out / 'study.json'} and {out / 'study.md'}")
    if summary["failed"]:
        raise ExpnetError(f"{len(summary['failed'])} seed(s) failed twice (see {out / 'study.json'})")


def _peers(peers: str | None, peer_hours: float | None, quick: bool) -> tuple[list[str] | None, Any]:
    """The learners of --peers and, with --peer-hours, their budget (else ``None``: the default)."""
    if peers is None:
        return None, None
    from expnet.studies.peer_runs import parse_methods
    from expnet.studies.peers import PeerBudget

    if peer_hours is None:
        return parse_methods(peers), None
    start = PeerBudget.quick() if quick else PeerBudget()
    return parse_methods(peers), dataclasses.replace(start, hours=peer_hours, later_hours=peer_hours)


class SeedBars:
    """The sweep's display: a bar for the seeds, one per running seed that tells its runs, and a
    line per seed that ends (timed, off a terminal)."""

    def __init__(self, seeds: int) -> None:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        self.err, self.seeds = Console(stderr=True), seeds
        self.bars = Progress(TextColumn("{task.description:<8}"), BarColumn(), MofNCompleteColumn(),
                             TimeElapsedColumn(), console=self.err)  # fmt: skip
        self.running: dict[int, Any] = {}  # a bar per running seed, for the tasks that tell their runs
        self.lock = threading.Lock()  # event runs on Dask's event thread

    def __enter__(self) -> SeedBars:
        self.bars.__enter__()
        self.task = self.bars.add_task("seeds", total=self.seeds)
        return self

    def __exit__(self, *exc: Any) -> None:
        self.bars.__exit__(*exc)

    def event(self, seed: int, fields: dict[str, Any]) -> None:
        with self.lock:
            if "advance" in fields:
                if seed not in self.running:
                    self.running[seed] = self.bars.add_task(f"seed {seed}", total=fields["total"])
                self.bars.advance(self.running[seed], fields["advance"])
            if "line" in fields:
                log_line(self.err, f"seed {seed}: {fields['line']}")

    def status(self, seed: int, status: str) -> None:
        with self.lock:  # a retry starts its bar again
            if seed in self.running:
                self.bars.remove_task(self.running.pop(seed))
        if status == "done":
            self.bars.advance(self.task)
            log_line(self.err, f"seed {seed}: done ({int(self.bars.tasks[0].completed)} of {self.seeds})")
        else:
            self.bars.console.print(f"seed {seed}: {status}")
            if status == "failed":
                self.bars.advance(self.task)


def _print_two_objects(summary: dict[str, Any], out: Path) -> None:
    from expnet.sweep.two_objects import table_lines

    for line in table_lines(summary):
        console.print(line, markup=False, highlight=False)
    console.print(f"wrote {out / 'two-objects.json'} and {out / 'two-objects.md'}")
    if summary["failed"]:
        raise ExpnetError(f"{len(summary['failed'])} seed(s) failed twice (see {out / 'two-objects.json'})")


def _print_sweep(summary: dict[str, Any], out: Path) -> None:
    from expnet.report.paper import HEADLINES
    from expnet.sweep.report import LABELS

    h = summary["headlines"]
    table = Table(
        "quantity", "paper", "mean", "95% CI", title=f"expnet sweep ({len(summary['seeds'])} seeds)"
    )
    rows = [(x.key, x.label, x.paper.text) for x in HEADLINES]
    rows += [
        (key, LABELS[key][0], "") for key in ("q_study1_last5_s", "q_study2_switched_s")
    ]  # the Q-learner
    for key, label, paper in rows:
        if key in h and h[key]["mean"] is not None:
            s = h[key]
            table.add_row(label, paper, f"{s['mean']:.3g}", f"[{s['ci_low']:.3g}, {s['ci_high']:.3g}]")
    console.print(table)
    if summary.get("peers"):
        from expnet.cli.peers import print_peers

        print_peers(summary["peers"], f"the peers ({len(summary['seeds'])} seeds)")
    console.print(f"wrote {out / 'sweep.json'} and {out / 'sweep.md'}")
    if summary["failed"]:
        seeds_failed = ", ".join(str(f["seed"]) for f in summary["failed"])
        raise ExpnetError(
            f"{len(summary['failed'])} seed(s) failed twice: {seeds_failed} (see {out / 'sweep.json'})"
        )


def two_object_peers(peers: str | None) -> Any:
    """The two-object study's peers: ``gcdqn`` (its default arm) or none."""
    if peers is None:
        return None
    if peers.strip() != "gcdqn":
        raise ExpnetError(f"--peers {peers!r}: the two-object study runs gcdqn only")
    from expnet.studies.two_objects import PeerArm

    return PeerArm()
