"""The ``expnet`` command line.

Every command turns an ``ExpnetError`` (a bad file, argument or frame) into one line on stderr and
exit status 2; it never shows a traceback for bad input.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from expnet.errors import ExpnetError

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


@app.command()
def demo(
    seed: Annotated[int, typer.Option(help="Seed of the run's random generator.")] = 0,
    goals: Annotated[int, typer.Option(min=1, help="Reach the goal this many times.")] = 10,
    save: Annotated[Path | None, typer.Option(help="Save the grown network to this JSON file.")] = None,
) -> None:
    """Grow an EN on a synthetic stream (numpy only) and print the network and its plan."""
    from expnet.demo import run_demo
    from expnet.persist import save as save_network

    result = run_demo(seed=seed, goals=goals)
    net, plan = result.network, result.plan
    console.print(
        f"[bold]{net}[/bold] after {goals} runs to goal haptic=True "
        f"(frames per run: {', '.join(map(str, result.run_frames))})"
    )
    table = Table("id", "count", "detected", "x", "y", "haptic", "T (s)", "P(goal)", "a* (v, w)")
    hz = net.params.frame_rate_hz
    for e in net.experiences:
        f = e.features
        t = plan.time_to_goal(e.id)
        action = plan.best_action(e.id)
        table.add_row(
            str(e.id),
            str(e.count),
            str(f["detected"]),
            "" if math.isnan(f["x"]) else f"{f['x']:.0f}",
            "" if math.isnan(f["y"]) else f"{f['y']:.0f}",
            str(f["haptic"]),
            "∞" if math.isinf(t) else f"{t / hz:.1f}",
            f"{plan.p_goal(e.id):.2f}",
            "" if action is None else f"({action[0]:.0f}, {action[1]:.1f})",
        )
    console.print(table)
    if save is not None:
        save_network(net, save)
        console.print(f"saved {save}")


def main() -> None:
    """Entry point: run the app, turning expnet's own errors into one line and exit status 2."""
    try:
        app()
    except ExpnetError as err:
        print(f"expnet: error: {err}", file=sys.stderr)
        sys.exit(2)
    except OSError as err:
        print(f"expnet: error: {err}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
