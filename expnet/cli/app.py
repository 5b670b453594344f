"""The ``expnet`` Typer app and its console, which every command module registers on."""

from __future__ import annotations

from typing import Annotated

import typer
from rich.console import Console

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Experience Networks (Glover et al., ACRA 2010): grow, plan, reproduce the paper.",
)
console = Console()


def _version(shown: bool) -> None:
    if shown:
        from expnet import __version__

        console.print(f"expnet {__version__}")
        raise typer.Exit()


@app.callback()
def root(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version, metavar="", is_eager=True, help="Print expnet's version and exit."
        ),
    ] = False,
) -> None:
    """Experience Networks (Glover et al., ACRA 2010): grow, plan, reproduce the paper."""
