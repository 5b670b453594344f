"""The commands that run the paper: ``demo``, ``reproduce``, ``sweep``, ``study``, ``show``."""

from __future__ import annotations

import dataclasses
import math
import shlex
import sys
import threading
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from expnet.cli.app import app, console
from expnet.cli.options import (
    TRIALS_HELP,
    PartBars,
    load_params,
    log_line,
    observers,
    out_dir,
    progress_bars,
    record_path,
    resumable,
    study_budget,
    study_watch,
    video_path,
    warn_unlocked,
)
from expnet.core.errors import ExpnetError

if TYPE_CHECKING:
    from expnet.core.params import Params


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
def reproduce(
    seed: Annotated[
        int | None, typer.Option(help="Seed of every random generator of the run \\[default: 0].")
    ] = None,
    quick: Annotated[
        bool, typer.Option("--quick", metavar="", help="Few, short runs: a smoke test of the pipeline.")
    ] = False,
    out: Annotated[
        Path | None,
        typer.Option(help="Folder for results.json, networks, figures and report.md \\[default: results]."),
    ] = None,
    params: Annotated[Path | None, typer.Option(help="TOML file of parameters (see expnet.Params).")] = None,
    resume: Annotated[
        Path | None,
        typer.Option(
            help="Continue the run saved in this folder's checkpoint.json (after a crash or a kill)."
        ),
    ] = None,
    record: Annotated[
        Path | None,
        typer.Option(help="Record every frame to Rerun: FILE-study1.rrd, FILE-study2.rrd, FILE-study3.rrd."),
    ] = None,
    clips: Annotated[
        bool,
        typer.Option(
            "--clips/--no-clips", metavar="", help="Write a short MP4 clip per study for report.md."
        ),
    ] = True,
    trials: Annotated[int | None, typer.Option(min=1, help=TRIALS_HELP)] = None,
    workers: Annotated[
        int | None,
        typer.Option(
            min=1,
            help="Processes that run the studies' parts side by side \\[default: the cores, at most 8].",
        ),
    ] = None,
) -> None:
    """Run the paper's studies 1–3 and controls; write results.json, the figures and report.md.

    The parts that do not wait for each other run side by side (--workers), with the same results
    for any number of workers. A checkpoint is saved after every run; --resume DIR continues a run
    that was stopped, with the seed, mode and parameters it was started with, and ends with the same
    results.
    """
    from expnet.studies.checkpoint import Checkpoints
    from expnet.studies.reproduce import reproduce as run
    from expnet.studies.workers import default_workers

    if resume is not None:
        given = [
            name for name, v in (("--seed", seed), ("--out", out), ("--params", params)) if v is not None
        ]
        if quick:
            given.append("--quick")
        if trials is not None:
            given.append("--trials")
        if given:
            raise ExpnetError(
                f"--resume takes the run's settings from its checkpoint; drop {', '.join(given)}"
            )
        if not resume.is_dir():
            raise ExpnetError(f"--resume {resume}: no such folder")
        out = resume
        ck = Checkpoints.load(out)
        seed, quick, budget = ck.seed, ck.quick, ck.budget
        p = ck.params
    else:
        out = out_dir(out or Path("results"), "expnet reproduce")
        seed = 0 if seed is None else seed
        p = load_params(params)
        budget = study_budget(quick, trials)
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
    from expnet.report.report import comparison_rows

    table = Table(
        "quantity", "paper", "ours", title=f"expnet reproduce (seed {seed}{', quick' if quick else ''})"
    )
    for row in comparison_rows(results):
        table.add_row(*row)
    console.print(table)
    console.print(f"wrote {out / 'results.json'}, {out / 'report.md'} and the figures")


@app.command()
def sweep(
    seeds: Annotated[str, typer.Option(help="Seeds: a range like 0-29 or a list like 1,4,9.")] = "0-29",
    quick: Annotated[bool, typer.Option("--quick", metavar="", help="Few, short runs per seed.")] = False,
    out: Annotated[Path, typer.Option(help="Folder for seed-NNN/ results, sweep.json and sweep.md.")] = Path(
        "sweep"
    ),
    scheduler: Annotated[
        str | None, typer.Option(help="Address of a running Dask scheduler (default: a local cluster).")
    ] = None,
    workers: Annotated[int, typer.Option(min=1, help="Worker processes of the local cluster.")] = 2,
    params: Annotated[Path | None, typer.Option(help="TOML file of parameters (see expnet.Params).")] = None,
    baseline: Annotated[
        bool,
        typer.Option(
            "--baseline/--no-baseline", metavar="", help="Also run the Q-learning baseline per seed."
        ),
    ] = True,
    peers: Annotated[
        str | None,
        typer.Option(
            help="Also run these learners per seed, as expnet peers does: e.g. dqn,gcdqn,dyna "
            "(with --two-objects: gcdqn)."
        ),
    ] = None,
    peer_hours: Annotated[
        float | None,
        typer.Option(
            help="Robot hours every learning part of --peers may spend \\[default: 10 for study 1, "
            "3 for the later parts; --quick: 2 min]."
        ),
    ] = None,
    trials: Annotated[int | None, typer.Option(min=1, help=TRIALS_HELP)] = None,
    two_objects: Annotated[
        bool,
        typer.Option(
            "--two-objects",
            metavar="",
            help="Run the two-object study per seed instead of the paper's (two-objects.json, .md, .png).",
        ),
    ] = False,
) -> None:
    """Reproduce every seed on Dask; write per-seed results and the statistics over seeds."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from expnet.sweep.run import parse_seeds
    from expnet.sweep.run import sweep as run

    chosen = parse_seeds(seeds)
    arm = None
    if two_objects:
        for option, given in (("--peer-hours", peer_hours), ("--trials", trials)):
            if given is not None:
                raise ExpnetError(f"{option} is not an option of --two-objects")
        arm = two_object_peers(peers)
    warn_unlocked()
    methods, peer_budget = None, None
    if peers is not None:
        from expnet.studies.peer_runs import parse_methods
        from expnet.studies.peers import PeerBudget

        methods = parse_methods(peers)
        if peer_hours is not None:
            start = PeerBudget.quick() if quick else PeerBudget()
            peer_budget = dataclasses.replace(start, hours=peer_hours, later_hours=peer_hours)
    elif peer_hours is not None:
        raise ExpnetError("--peer-hours needs --peers")
    out = out_dir(out, "expnet sweep")
    p = load_params(params)
    budget = None if trials is None else study_budget(quick, trials)
    resumable(
        "the same command: expnet "
        + " ".join(shlex.quote(a) for a in sys.argv[1:])
        + " (finished seeds are kept)"
    )
    err = Console(stderr=True)
    bars = Progress(
        TextColumn("{task.description:<8}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=err,
    )
    with bars:
        task = bars.add_task("seeds", total=len(chosen))
        running: dict[int, Any] = {}  # a bar per running seed, for the tasks that tell their runs
        lock = threading.Lock()  # on_event runs on Dask's event thread

        def on_event(seed: int, fields: dict[str, Any]) -> None:
            with lock:
                if "advance" in fields:
                    if seed not in running:
                        running[seed] = bars.add_task(f"seed {seed}", total=fields["total"])
                    bars.advance(running[seed], fields["advance"])
                if "line" in fields:
                    log_line(err, f"seed {seed}: {fields['line']}")

        def progress(seed: int, status: str) -> None:
            with lock:  # a retry starts its bar again
                if seed in running:
                    bars.remove_task(running.pop(seed))
            if status == "done":
                bars.advance(task)
                log_line(err, f"seed {seed}: done ({int(bars.tasks[0].completed)} of {len(chosen)})")
            else:
                bars.console.print(f"seed {seed}: {status}")
                if status == "failed":
                    bars.advance(task)

        if two_objects:
            from expnet.sweep.two_objects import two_objects_sweep

            summary = two_objects_sweep(
                chosen, out, quick=quick, params=p, scheduler=scheduler, workers=workers, progress=progress,
                on_event=on_event, peers=arm,
            )  # fmt: skip
        else:
            summary = run(
                chosen, out, quick=quick, params=p, budget=budget, baseline=baseline, peers=methods,
                peer_budget=peer_budget, scheduler=scheduler, workers=workers, progress=progress,
            )  # fmt: skip
    if two_objects:
        from expnet.sweep.two_objects import table_lines

        for line in table_lines(summary):
            console.print(line, markup=False, highlight=False)
        console.print(f"wrote {out / 'two-objects.json'} and {out / 'two-objects.md'}")
        if summary["failed"]:
            raise ExpnetError(
                f"{len(summary['failed'])} seed(s) failed twice (see {out / 'two-objects.json'})"
            )
        return
    h = summary["headlines"]
    table = Table("quantity", "mean", "95% CI", title=f"expnet sweep ({len(summary['seeds'])} seeds)")
    for key in ("study1_random_s", "study1_grounded_s", "study2_pregrounded_s", "study2_fresh_first10_s",
                "study3_in_view_ratio", "q_study1_last5_s", "q_study2_switched_s"):  # fmt: skip
        if key in h and h[key]["mean"] is not None:
            table.add_row(key, f"{h[key]['mean']:.3g}", f"[{h[key]['ci_low']:.3g}, {h[key]['ci_high']:.3g}]")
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


@app.command()
def study(
    number: Annotated[str, typer.Argument(help="Which study: 1, 2 or 3, or two-objects (beyond the paper).")],
    network: Annotated[
        Path | None, typer.Option(help="Start from this saved network (needed by studies 2 and 3).")
    ] = None,
    save_network: Annotated[Path | None, typer.Option(help="Save the network after the study here.")] = None,
    runs: Annotated[
        int, typer.Option(min=1, help="Runs to the goal (studies 1 and 2; each part of two-objects).")
    ] = 20,
    trials: Annotated[
        int, typer.Option(min=1, help="Trials per condition (study 1's random control, study 3).")
    ] = 3,
    duration: Annotated[float, typer.Option(min=1.0, help="Seconds per study-3 trial.")] = 300.0,
    time_limit: Annotated[
        float, typer.Option(min=1.0, help="Seconds of robot time before a run gives up.")
    ] = 600.0,
    seed: Annotated[int, typer.Option(help="Seed.")] = 0,
    out: Annotated[Path, typer.Option(help="Folder for the study's results.json and figures.")] = Path(
        "results"
    ),
    goal: Annotated[
        str, typer.Option(help="Study 2's goal, as in run and show: box:X,Y,HALF in pixels.")
    ] = "box:50,80,15",
    params: Annotated[Path | None, typer.Option(help="TOML file of parameters.")] = None,
    record: Annotated[
        Path | None,
        typer.Option(help="Record the study's runs (in study 3 the wander's too) to this Rerun .rrd file."),
    ] = None,
    video: Annotated[
        Path | None,
        typer.Option(help="Write the study's runs (in study 3 the wander's too) as an MP4 video."),
    ] = None,
    speed: Annotated[float, typer.Option(min=0.1, help="--video: playback speed (× robot time).")] = 1.0,
    peers: Annotated[
        str | None,
        typer.Option(help="two-objects: also run the goal-conditioned DQN on its goals (gcdqn)."),
    ] = None,
) -> None:
    """Run one study on its own."""
    from expnet.core.goals import parse_box

    if number == "two-objects":
        fixed = {"--network": network is not None, "--goal": goal != "box:50,80,15",
                 "--trials": trials != 3, "--duration": duration != 300.0,
                 "--record": record is not None, "--video": video is not None}  # fmt: skip
        for option, given in fixed.items():
            if given:
                raise ExpnetError(f"{option} is not an option of the two-object study")
        study_two_objects(
            seed, load_params(params), runs, time_limit, out, save_network, two_object_peers(peers)
        )
        return
    if peers is not None:
        raise ExpnetError("--peers is an option of the two-object study only")
    if number not in ("1", "2", "3"):
        raise ExpnetError(f"unknown study {number}; expected 1, 2, 3 or two-objects")
    which = int(number)
    from expnet.core.network import ExperienceNetwork
    from expnet.io.network_file import load, save
    from expnet.report import figures
    from expnet.studies.results import assemble_study, write_results
    from expnet.studies.setup import Budget

    if which != 2 and goal != "box:50,80,15":
        raise ExpnetError(
            f"--goal is study 2's; study {which}'s goal is fixed ({'haptic' if which == 1 else 'undetected'})"
        )
    goal_box = parse_box(goal)
    record, video = record_path(record), video_path(video)
    p = load_params(params)
    start = load(network, p) if network is not None else None
    grounded = start if start is not None else ExperienceNetwork.pioneer(p)
    if which in (2, 3) and start is None:
        raise ExpnetError(
            f"study {which} starts from a grounded network: give --network FILE (e.g. from study 1)"
        )
    out = out_dir(out, "expnet study")
    budget = Budget(
        runs=runs, random_trials=trials, trials=trials, duration_s=duration, run_limit_s=time_limit
    )
    total = {1: runs + trials, 2: 2 * runs, 3: 2 * trials}[which]
    bars, advance = progress_bars([(f"study {which}", total)])
    tick = lambda n: advance(f"study {which}", n)  # noqa: E731
    warn_unlocked()
    from expnet.viz.watch import watching

    with bars, watching(observers(record, video, speed, f"study{which}")) as observer:
        if which == 1:
            from expnet.studies.controls import run_random_control
            from expnet.studies.study1 import run_study1

            section, net, _ = run_study1(seed, p, budget, network=start, progress=tick, observer=observer)
            section["random"] = run_random_control(seed, p, budget, progress=tick)
            figures.time_per_run(section["runs"], "Study 1: goal haptic", out / "fig6_study1.png")
        elif which == 2:
            from expnet.studies.study2 import run_study2

            section, net = run_study2(
                seed, p, budget, grounded, box=goal_box, progress=tick, observer=observer
            )
            figures.time_per_run(
                section["pregrounded"]["runs"],
                "Study 2, pre-grounded EN",
                out / "fig7_study2_pregrounded.png",
            )
            figures.time_per_run(section["fresh"]["runs"], "Study 2, fresh EN", out / "fig8_study2_fresh.png")
        else:
            from expnet.studies.study3 import run_study3

            section = run_study3(seed, p, budget, grounded, progress=tick, observer=observer)
            net = grounded
    write_results(assemble_study(seed, p, which, section), out / "results.json")
    if save_network is not None and net is not None:
        save(net, save_network)
    console.print(f"wrote {out / 'results.json'}")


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


def two_object_peers(peers: str | None) -> Any:
    """The two-object study's peers: ``gcdqn`` (its default arm) or none."""
    if peers is None:
        return None
    if peers.strip() != "gcdqn":
        raise ExpnetError(f"--peers {peers!r}: the two-object study runs gcdqn only")
    from expnet.studies.two_objects import PeerArm

    return PeerArm()


def study_two_objects(
    seed: int,
    p: Params,
    runs: int,
    time_limit: float,
    out: Path,
    save_network: Path | None,
    peers: Any = None,
) -> None:
    """``expnet study two-objects``: the study, its results.json, figures and report.md."""
    from expnet.io.network_file import save
    from expnet.report.two_objects import write_report
    from expnet.studies import two_objects
    from expnet.studies.results import TWO_OBJECTS, assemble_study, write_results
    from expnet.studies.setup import Budget

    out = out_dir(out, "expnet study")
    budget = Budget(runs=runs, run_limit_s=time_limit)
    bars, advance = progress_bars([("two objects", two_objects.steps(budget, peers))])
    warn_unlocked()
    parts = two_objects.PartFile(out, seed, p, budget)
    state = parts.state()
    if state:
        console.print(f"resuming: {', '.join(state['parts'])} done, from {parts.path}")
    err, total = Console(stderr=True), len(two_objects.part_names(p, peers))

    def saved(state: dict[str, Any]) -> None:
        parts.save(state)
        done = list(state["parts"])
        log_line(err, f"{done[-1]}: done ({len(done)} of {total} parts)")

    with bars:
        section, net = two_objects.run_two_objects(
            seed, p, budget, progress=lambda n: advance("two objects", n), peers=peers, state=state,
            checkpoint=saved,
        )  # fmt: skip
    results = assemble_study(seed, p, TWO_OBJECTS, section)
    write_results(results, out / "results.json")
    write_report(results, out)
    parts.remove()
    if save_network is not None:
        save(net, save_network)
    console.print(f"wrote {out / 'results.json'} and {out / 'report.md'}")
