"""``expnet demo`` (an EN grown on a synthetic stream) and ``expnet show`` (Figure 5 of a saved
network): the commands that look at a network."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from expnet.cli.app import app, console
from expnet.core.errors import ExpnetError


@app.command()
def demo(
    seed: Annotated[int, typer.Option(help="Seed of the run's random generator.")] = 0,
    goals: Annotated[int, typer.Option(min=1, help="Reach the goal this many times.")] = 10,
    save: Annotated[Path | None, typer.Option(help="Save the grown network to this JSON file.")] = None,
) -> None:
    """Grow an EN on a synthetic stream (numpy only) and print the network and its plan."""
    from expnet.io.network_file import save as save_network
    from expnet.synthetic.demo import run_demo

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


@app.command()
def show(
    network: Annotated[Path, typer.Argument(help="A saved network (expnet/network-v1 JSON).")],
    out: Annotated[Path, typer.Option(help="PNG file to write.")],
    goal: Annotated[str, typer.Option(help="'haptic', 'undetected', or 'box:X,Y,HALF'.")] = "haptic",
) -> None:
    """Draw Figure 5 for any saved network."""
    from expnet.core.goals import parse_goal
    from expnet.io.network_file import load
    from expnet.report.figures import figure5

    net = load(network)
    target = parse_goal(goal)
    if out.suffix.lower() != ".png":
        raise ExpnetError(f"--out {out}: must be a .png file")
    if not out.parent.is_dir():
        raise ExpnetError(f"--out {out}: folder {out.parent} does not exist")
    figure5([(network.name, net)], target, out)
    console.print(f"wrote {out}")
