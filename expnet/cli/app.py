"""The ``expnet`` Typer app and its console, which every command module registers on."""

from __future__ import annotations

import typer
from rich.console import Console

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Experience Networks (Glover et al., ACRA 2010): grow, plan, reproduce the paper.",
)
console = Console()


@app.callback()
def root() -> None:
    """Experience Networks (Glover et al., ACRA 2010): grow, plan, reproduce the paper."""
