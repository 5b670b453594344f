"""``expnet reproduce``: the paper's three studies and their controls, the figures and report.md."""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.table import Table

from expnet.cli.app import app, console
from expnet.cli.options import (
    ParamsFile,
    PartBars,
    Seed,
    Set,
    Trials,
    given,
    load_params,
    out_dir,
    record_path,
    resumable,
    study_budget,
    study_watch,
    warn_unlocked,
)
from expnet.core.errors import ExpnetError

if TYPE_CHECKING:
    from expnet.core.params import Params


_Quick = Annotated[
    bool, typer.Option("--quick", metavar="", help="Few, short runs: a smoke test of the pipeline.")
]
_Out = Annotated[
    Path | None,
    typer.Option(help="Folder for results.json, networks, figures and report.md \\[default: results]."),
]
_Resume = Annotated[
    Path | None,
    typer.Option(help="Continue the run saved in this folder's checkpoint.json (after a crash or a kill)."),
]
_Record = Annotated[
    Path | None,
    typer.Option(help="Record every frame to Rerun: FILE-study1.rrd, FILE-study2.rrd, FILE-study3.rrd."),
]
_Clips = Annotated[
    bool,
    typer.Option("--clips/--no-clips", metavar="", help="Write a short MP4 clip per study for report.md."),
]
_Workers = Annotated[
    int | None,
    typer.Option(
        min=1,
        help="Processes that run the studies' parts side by side \\[default: the cores, at most 8].",
    ),
]


@app.command()
def reproduce(
    seed: Seed = None,
    quick: _Quick = False,
    out: _Out = None,
    params: ParamsFile = None,
    set_: Set = None,
    resume: _Resume = None,
    record: _Record = None,
    clips: _Clips = True,
    trials: Trials = None,
    workers: _Workers = None,
) -> None:
    """Run the paper's studies 1–3 and controls; write results.json, the figures and report.md.

    The parts that do not wait for each other run side by side (--workers), with the same results
    for any number of workers. A checkpoint is saved after every run; --resume DIR continues a run
    that was stopped, with the seed, mode and parameters it was started with, and ends with the same
    results.
    """
    from expnet.studies.reproduce import reproduce as run
    from expnet.studies.workers import default_workers

    options = {"--seed": seed, "--out": out, "--params": params, "--set": set_, "--quick": quick or None,
               "--trials": trials}  # fmt: skip
    out, seed, quick, p, budget = _settings(resume, options)
    record = record_path(record)  # refused before anything is touched
    warn_unlocked()
    if resume is None:
        from expnet.viz.watch import clear

        clear(out)  # an earlier run's clips and stories are not this run's
    watch = study_watch(out, record, clips, budget.runs)
    n = default_workers() if workers is None else workers
    if record is not None and n > 1:
        console.print("--record: one worker (each study's runs go to one recording)")
        n = 1
    resumable(f"expnet reproduce --resume {out}")
    with PartBars() as bars:
        results = run(
            out, seed=seed, quick=quick, params=p, budget=budget, progress=bars, resume=resume is not None,
            watch=watch, workers=n,
        )  # fmt: skip
    _print_comparison(results, f"expnet reproduce (seed {seed}{', quick' if quick else ''})")
    console.print(f"wrote {out / 'results.json'}, {out / 'report.md'} and the figures")


def _print_comparison(results: dict[str, Any], title: str) -> None:
    """The comparison table of report.md, for a terminal: a section a study, its name said once;
    below 100 columns without the labels' longer explanations in brackets (report.md keeps them)."""
    from expnet.report.report import comparison_rows

    narrow = console.width < 100
    table = Table("quantity", "paper", "ours", title=title, expand=narrow)
    table.columns[0].ratio, table.columns[1].ratio, table.columns[2].ratio = 5, 3, 4
    study = None
    for label, paper, ours in comparison_rows(results):
        name, _, quantity = label.partition(": ")
        if not quantity:
            name, quantity = "", label
        if name != study:
            if study is not None:
                table.add_section()
            table.add_row(f"[bold]{name}[/bold]" if name else "", "", "")
            study = name
        if narrow:
            quantity = re.sub(r" \([^()]{25,}\)", "", quantity)
        table.add_row(quantity, paper, ours)
    console.print(table)


def _settings(resume: Path | None, options: dict[str, Any]) -> tuple[Path, int, bool, Params, Any]:
    """The run's folder, seed, mode, parameters and budget: a resumed run's from its checkpoint
    (refusing options that would set them), a new run's from the options."""
    from expnet.studies.reproduce import load_checkpoint

    if resume is not None:
        if named := given(options):
            raise ExpnetError(
                f"--resume takes the run's settings from its checkpoint; drop {', '.join(named)}"
            )
        if not resume.is_dir():
            raise ExpnetError(f"--resume {resume}: no such folder")
        _, seed, quick, p, budget = load_checkpoint(resume)
        return resume, seed, quick, p, budget
    out = out_dir(options["--out"] or Path("results"), "expnet reproduce")
    quick = bool(options["--quick"])
    seed = 0 if options["--seed"] is None else options["--seed"]
    p = load_params(options["--params"], options["--set"])
    return out, seed, quick, p, study_budget(quick, options["--trials"])
