"""``expnet peers``: the EN and the learners people would use instead, through one protocol in
robot time (``expnet.studies.peers``), with a progress bar in robot hours."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from expnet.cli.app import app, console
from expnet.cli.options import (
    ParamsFile,
    Seed,
    given,
    load_params,
    log_line,
    out_dir,
    resumable,
    warn_unlocked,
)
from expnet.core.errors import ExpnetError

METHODS_HELP = "Learners, comma-separated: en, dqn, gcdqn (goal-conditioned DQN + HER), dyna, q."


_BudgetHours = Annotated[float | None, typer.Option(help="Robot hours study 1 may spend \\[default: 10].")]
_LaterHours = Annotated[
    float | None,
    typer.Option(
        help="Robot hours each later learning part (study 2's, study 3's training) may "
        "spend \\[default: 3, or --budget-hours if less]."
    ),
]
_Resume = Annotated[
    bool,
    typer.Option(
        "--resume", metavar="", help="Continue the run in --out with the settings of its checkpoint."
    ),
]
_Quick = Annotated[
    bool,
    typer.Option("--quick", metavar="", help="Two robot minutes a part, small evaluations: a smoke test."),
]


_Method = Annotated[str | None, typer.Option(help=METHODS_HELP + " \\[default: all five].")]
_Out = Annotated[Path, typer.Option(help="Folder for peers.json and its checkpoint.")]


@app.command()
def peers(
    method: _Method = None,
    seed: Seed = None,
    budget_hours: _BudgetHours = None,
    later_hours: _LaterHours = None,
    out: _Out = Path("peers"),
    params: ParamsFile = None,
    resume: _Resume = False,
    quick: _Quick = False,
) -> None:
    """Run each learner through studies 1–3 in robot time; write peers.json.

    Every learner meets the same placements, poses, actions and goals; study 1 runs until
    --budget-hours of robot time, each later learning part until --later-hours, or until its
    criterion (5 reached runs averaging within 1.5× the hand-written controller's time) has held
    for 20 runs. A checkpoint is saved after every part.
    """
    from expnet.studies.learners import METHODS, ceiling_s
    from expnet.studies.peer_runs import FILE, parse_methods, run_peers, settings
    from expnet.sweep.peers import NAMES, budget_words, summarise_peers

    options = {"--method": method, "--seed": seed, "--budget-hours": budget_hours, "--later-hours": later_hours,
             "--params": params, "--quick": quick or None}  # fmt: skip
    if resume:
        if named := given(options):
            raise ExpnetError(
                f"--resume takes the run's settings from its checkpoint; drop {', '.join(named)}"
            )
        seed, methods, p, budget = settings(out)
    else:
        if quick and (named := [n for n, v in options.items() if n.endswith("-hours") and v is not None]):
            raise ExpnetError(f"--quick sets its own budget; drop {', '.join(named)}")
        methods = parse_methods(method or ",".join(METHODS))
        seed = 0 if seed is None else seed
        budget, p = _budget(quick, budget_hours, later_hours), load_params(params)
    if {"dqn", "gcdqn"} & set(methods):
        import importlib.util

        if importlib.util.find_spec("skrl") is None:
            raise ExpnetError("dqn and gcdqn need the peers extra: pip install 'expnet[peers]'")
    out = out_dir(out, "expnet peers")
    warn_unlocked()
    resumable(f"expnet peers --resume --out {out}")
    ceiling_h = sum(ceiling_s(m, budget) for m in methods) / 3600.0
    bars = _robot_hours_bar()
    with bars:
        task = bars.add_task("bounds", total=ceiling_h)

        def started(learner: str, part: str) -> None:
            bars.update(task, description=f"{NAMES[learner]}: {part}")
            log_line(bars.console, f"{NAMES[learner]}: {part} ({bars.tasks[0].completed:.2f} robot h so far)")

        def advance(seconds: float) -> None:
            bars.advance(task, seconds / 3600.0)

        doc = run_peers(out, seed, methods, p, budget, resume=resume, advance=advance, started=started)
        bars.update(task, description="done", completed=ceiling_h)
    print_peers(summarise_peers([doc]), f"expnet peers (seed {seed}, {budget_words(budget.to_dict())})")
    console.print(f"wrote {out / FILE}")


def _budget(quick: bool, budget_hours: float | None, later_hours: float | None) -> Any:
    """The peers' budget of the options: quick or full, with the hours given."""
    from expnet.studies.peers import PeerBudget

    budget = PeerBudget.quick() if quick else PeerBudget()
    if budget_hours is not None:  # the later parts never get more than study 1, unless asked
        budget = dataclasses.replace(
            budget, hours=budget_hours, later_hours=min(budget.later_hours, budget_hours)
        )
    if later_hours is not None:
        budget = dataclasses.replace(budget, later_hours=later_hours)
    return budget


def print_peers(stats: dict[str, Any], title: str) -> None:
    """The peers' table on the console: one row per quantity, one column per learner."""
    from expnet.sweep.peers import peers_table

    header, _, *rows = (line.strip("|").split("|") for line in peers_table(stats))
    table = Table("", *(cell.strip() for cell in header[1:]), title=title)
    for row in rows:
        table.add_row(*(cell.strip() for cell in row))
    console.print(table)


def _robot_hours_bar() -> Any:
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    return Progress(
        TextColumn("{task.description:<40}"), BarColumn(),
        TextColumn("{task.completed:.2f} of at most {task.total:.2f} robot h"), TimeElapsedColumn(),
        console=Console(stderr=True),
    )  # fmt: skip
