"""The ``expnet`` command line.

Every command turns an ``ExpnetError`` (a bad file, argument or frame) into one line on stderr and
exit status 2; it never shows a traceback for bad input.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from expnet.core.errors import ExpnetError
from expnet.core.params import Params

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


def _progress(stages: list[tuple[str, int]]) -> tuple[Any, Callable[[str, int], None]]:
    """A rich progress display with one bar per stage, and the callback that advances them."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    bars = Progress(
        TextColumn("{task.description:<16}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
        console=Console(stderr=True), transient=False,
    )  # fmt: skip
    tasks = {name: bars.add_task(name, total=total) for name, total in stages}
    return bars, lambda stage, n: bars.advance(tasks[stage], n)


def _out_dir(out: Path) -> Path:
    if out.exists() and not out.is_dir():
        raise ExpnetError(f"--out {out} exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ExpnetError(f"cannot create --out {out}: {err.strerror or err}") from None
    probe = out / ".expnet-write-test"
    try:
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise ExpnetError(f"cannot write in --out {out}: {err.strerror or err}") from None
    return out


def _record_path(record: Path | None) -> Path | None:
    if record is None:
        return None
    if record.suffix != ".rrd":
        raise ExpnetError(f"--record {record}: must be a .rrd file")
    if not record.parent.is_dir():
        raise ExpnetError(f"--record {record}: folder {record.parent} does not exist")
    _need_viz("--record", "rerun")
    return record


def _need_viz(option: str, module: str) -> None:
    import importlib.util

    if importlib.util.find_spec(module) is None:
        raise ExpnetError(f"{option} needs the viz extra: pip install 'expnet[viz]'")


def _video_path(video: Path | None) -> Path | None:
    if video is None:
        return None
    if video.suffix != ".mp4":
        raise ExpnetError(f"--video {video}: must be a .mp4 file")
    if not video.parent.is_dir():
        raise ExpnetError(f"--video {video}: folder {video.parent} does not exist")
    _need_viz("--video", "imageio_ffmpeg")
    return video


def _study_watch(out: Path, record: Path | None, clips: bool, last_run: int) -> Any:
    """``reproduce``'s observers: a recording per study (``record`` already checked by
    ``_record_path``) and the clips (skipped, with a note, when the viz extra is not installed)."""
    import importlib.util

    if clips and importlib.util.find_spec("imageio_ffmpeg") is None:
        console.print("no clips: install the viz extra (pip install 'expnet[viz]') for report.md's clips")
        clips = False
    if record is None and not clips:
        return None
    from expnet.viz.watch import StudyWatch

    return StudyWatch(out, record, clips=clips, last_run=last_run)


def _observers(record: Path | None, video: Path | None, speed: float, name: str) -> list[Any]:
    """The observers of ``--record`` and ``--video`` for one run or study."""
    observers: list[Any] = []
    if record is not None:
        from expnet.viz.record import RerunRecording

        observers.append(RerunRecording(record, recording_id=name))
    if video is not None:
        from expnet.viz.video import VideoClip

        observers.append(VideoClip(video, speed=speed))
    return observers


def _params(path: Path | None) -> Params:

    return Params() if path is None else Params.from_toml(path)


@app.command()
def reproduce(
    seed: Annotated[
        int | None, typer.Option(help="Seed of every random generator of the run \\[default: 0].")
    ] = None,
    quick: Annotated[
        bool, typer.Option("--quick", help="Few, short runs: a smoke test of the pipeline.")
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
        bool, typer.Option("--clips/--no-clips", help="Write a short MP4 clip per study for report.md.")
    ] = True,
) -> None:
    """Run the paper's studies 1–3 and controls; write results.json, the figures and report.md.

    A checkpoint is saved after every run; --resume DIR continues a run that was stopped, with the
    seed, mode and parameters it was started with, and ends with the same results.
    """
    from expnet.studies.checkpoint import Checkpoints
    from expnet.studies.reproduce import reproduce as run
    from expnet.studies.reproduce import stages
    from expnet.studies.setup import Budget

    if resume is not None:
        given = [
            name for name, v in (("--seed", seed), ("--out", out), ("--params", params)) if v is not None
        ]
        if quick:
            given.append("--quick")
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
        out = _out_dir(out or Path("results"))
        seed = 0 if seed is None else seed
        p = _params(params)
        budget = Budget.quick() if quick else Budget()
    record = _record_path(record)  # refused before anything is touched
    if resume is None:
        from expnet.viz.watch import clear

        clear(out)  # an earlier run's clips and stories are not this run's
    watch = _study_watch(out, record, clips, budget.runs)
    bars, advance = _progress(stages(budget))
    with bars:
        results = run(
            out, seed=seed, quick=quick, params=p, progress=advance, resume=resume is not None, watch=watch
        )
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
    quick: Annotated[bool, typer.Option("--quick", help="Few, short runs per seed.")] = False,
    out: Annotated[Path, typer.Option(help="Folder for seed-NNN/ results, sweep.json and sweep.md.")] = Path(
        "sweep"
    ),
    scheduler: Annotated[
        str | None, typer.Option(help="Address of a running Dask scheduler (default: a local cluster).")
    ] = None,
    workers: Annotated[int, typer.Option(min=1, help="Worker processes of the local cluster.")] = 2,
    params: Annotated[Path | None, typer.Option(help="TOML file of parameters (see expnet.Params).")] = None,
    baseline: Annotated[
        bool, typer.Option("--baseline/--no-baseline", help="Also run the Q-learning baseline per seed.")
    ] = True,
) -> None:
    """Reproduce every seed on Dask; write per-seed results and the statistics over seeds."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from expnet.sweep.run import parse_seeds
    from expnet.sweep.run import sweep as run

    chosen = parse_seeds(seeds)
    out = _out_dir(out)
    p = _params(params)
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

        def progress(seed: int, status: str) -> None:
            if status == "done":
                bars.advance(task)
            else:
                bars.console.print(f"seed {seed}: {status}")
                if status == "failed":
                    bars.advance(task)

        summary = run(
            chosen, out, quick=quick, params=p, baseline=baseline, scheduler=scheduler, workers=workers,
            progress=progress,
        )  # fmt: skip
    h = summary["headlines"]
    table = Table("quantity", "mean", "95% CI", title=f"expnet sweep ({len(summary['seeds'])} seeds)")
    for key in ("study1_random_s", "study1_grounded_s", "study2_pregrounded_s", "study2_fresh_first10_s",
                "study3_in_view_ratio", "q_study1_last5_s", "q_study2_switched_s"):  # fmt: skip
        if key in h and h[key]["mean"] is not None:
            table.add_row(key, f"{h[key]['mean']:.3g}", f"[{h[key]['ci_low']:.3g}, {h[key]['ci_high']:.3g}]")
    console.print(table)
    console.print(f"wrote {out / 'sweep.json'} and {out / 'sweep.md'}")
    if summary["failed"]:
        seeds_failed = ", ".join(str(f["seed"]) for f in summary["failed"])
        raise ExpnetError(
            f"{len(summary['failed'])} seed(s) failed twice: {seeds_failed} (see {out / 'sweep.json'})"
        )


@app.command()
def study(
    number: Annotated[int, typer.Argument(help="Which study: 1, 2 or 3.")],
    network: Annotated[
        Path | None, typer.Option(help="Start from this saved network (needed by studies 2 and 3).")
    ] = None,
    save_network: Annotated[Path | None, typer.Option(help="Save the network after the study here.")] = None,
    runs: Annotated[int, typer.Option(min=1, help="Runs to the goal (studies 1 and 2).")] = 20,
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
) -> None:
    """Run one study on its own."""
    from expnet.core.goals import parse_box

    if number not in (1, 2, 3):
        raise ExpnetError(f"unknown study {number}; expected 1, 2 or 3")
    from expnet.core.network import ExperienceNetwork
    from expnet.io.network_file import load, save
    from expnet.report import figures
    from expnet.studies.results import assemble_study, write_results
    from expnet.studies.setup import Budget

    if number != 2 and goal != "box:50,80,15":
        raise ExpnetError(
            f"--goal is study 2's; study {number}'s goal is fixed ({'haptic' if number == 1 else 'undetected'})"
        )
    goal_box = parse_box(goal)
    record, video = _record_path(record), _video_path(video)
    p = _params(params)
    start = load(network, p) if network is not None else None
    grounded = start if start is not None else ExperienceNetwork.pioneer(p)
    if number in (2, 3) and start is None:
        raise ExpnetError(
            f"study {number} starts from a grounded network: give --network FILE (e.g. from study 1)"
        )
    out = _out_dir(out)
    budget = Budget(
        runs=runs, random_trials=trials, trials=trials, duration_s=duration, run_limit_s=time_limit
    )
    total = {1: runs + trials, 2: 2 * runs, 3: 2 * trials}[number]
    bars, advance = _progress([(f"study {number}", total)])
    tick = lambda n: advance(f"study {number}", n)  # noqa: E731
    from expnet.viz.watch import watching

    with bars, watching(_observers(record, video, speed, f"study{number}")) as observer:
        if number == 1:
            from expnet.studies.controls import run_random_control
            from expnet.studies.study1 import run_study1

            section, net, _ = run_study1(seed, p, budget, network=start, progress=tick, observer=observer)
            section["random"] = run_random_control(seed, p, budget, progress=tick)
            figures.time_per_run(section["runs"], "Study 1: goal haptic", out / "fig6_study1.png")
        elif number == 2:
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
    write_results(assemble_study(seed, p, number, section), out / "results.json")
    if save_network is not None and net is not None:
        save(net, save_network)
    console.print(f"wrote {out / 'results.json'}")


def _speed_pair(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        v, w = (float(x) for x in text.split(","))
    except ValueError:
        raise ExpnetError(f"--max-speed {text!r}: expected V,W (mm/s, deg/s), e.g. 200,20") from None
    if not (v > 0 and w > 0 and math.isfinite(v) and math.isfinite(w)):
        raise ExpnetError(f"--max-speed {text!r}: both speeds must be finite and > 0")
    return v, w


def _robot_config(path: Path | None, endpoint: str | None) -> Any:
    from expnet.ros2.config import RobotConfig

    config = RobotConfig.from_toml(path) if path is not None else RobotConfig()
    return config.with_endpoint(endpoint)


def _staged(scene: str, seed: int, p: Params) -> Any:
    from expnet.core.seeds import generators
    from expnet.sim.staged import SCENES, StagedPioneer

    if scene not in SCENES:
        raise ExpnetError(f"--scene {scene!r}: expected one of {', '.join(SCENES)}")
    return StagedPioneer(scene, generators(seed, "live", 4)[:3], p)


@app.command()
def run(
    robot: Annotated[
        str, typer.Option(help="'sim' (in this process) or 'ros2' (topics over Zenoh).")
    ] = "sim",
    goal: Annotated[str, typer.Option(help="'haptic', 'undetected', or 'box:X,Y,HALF'.")] = "haptic",
    network: Annotated[Path | None, typer.Option(help="Start from this saved network.")] = None,
    save_network: Annotated[
        Path | None, typer.Option(help="Save the network here every 30 s and at the end.")
    ] = None,
    duration: Annotated[float, typer.Option(min=0.1, help="Seconds of robot time at most.")] = 300.0,
    reaches: Annotated[int, typer.Option(min=1, help="Stop after reaching the goal this many times.")] = 1,
    robot_config: Annotated[
        Path | None, typer.Option(help="TOML robot config: topics, keys, Zenoh (docs/ros2.md).")
    ] = None,
    endpoint: Annotated[
        str | None, typer.Option(help="Zenoh endpoint to connect to (default tcp/127.0.0.1:7447).")
    ] = None,
    max_speed: Annotated[str | None, typer.Option(help="Cap every command: V,W in mm/s and deg/s.")] = None,
    scene: Annotated[str, typer.Option(help="--robot sim: 'open_floor' or 'arena'.")] = "open_floor",
    seed: Annotated[int, typer.Option(help="Seed (the behaviour's; with --robot sim, the world's too).")] = 0,
    params: Annotated[Path | None, typer.Option(help="TOML file of parameters.")] = None,
    ready_timeout: Annotated[
        float, typer.Option(min=0.1, help="--robot ros2: seconds to wait for the robot's topics.")
    ] = 10.0,
    record: Annotated[Path | None, typer.Option(help="Record every frame to this Rerun .rrd file.")] = None,
    video: Annotated[Path | None, typer.Option(help="Write the run as an MP4 video.")] = None,
    speed: Annotated[float, typer.Option(min=0.1, help="--video: playback speed (× robot time).")] = 1.0,
) -> None:
    """Run the EN live on a robot towards a goal, grounding as it goes."""
    from expnet.core.behaviour import Behaviour
    from expnet.core.goals import parse_goal
    from expnet.core.network import ExperienceNetwork
    from expnet.core.seeds import generators
    from expnet.io.network_file import load
    from expnet.live import run_live
    from expnet.robot.agent import Agent
    from expnet.robot.perception import BlobDetector

    target = parse_goal(goal)
    cap = _speed_pair(max_speed)
    record, video = _record_path(record), _video_path(video)
    if robot not in ("sim", "ros2"):
        raise ExpnetError(f"--robot {robot!r}: expected 'sim' or 'ros2'")
    if save_network is not None and not save_network.parent.is_dir():
        raise ExpnetError(f"--save-network {save_network}: folder {save_network.parent} does not exist")
    p = _params(params)
    net = load(network, p) if network is not None else ExperienceNetwork.pioneer(p)
    if robot == "sim":
        body: Any = _staged(scene, seed, p)
    else:
        from expnet.ros2.robot import Ros2Robot

        body = Ros2Robot(_robot_config(robot_config, endpoint), max_speed=cap)
    try:
        if robot == "ros2":
            body.wait_ready(ready_timeout)
        elif cap is not None:
            body = _Capped(body, cap)
        behaviour = Behaviour(net, target, generators(seed, "live", 4)[3], p)
        agent = Agent(body, net, behaviour, BlobDetector.from_params(p))
        show = _status_line() if sys.stderr.isatty() else None
        from expnet.viz.watch import watching

        world = getattr(body, "world", None)  # the simulator's, for the top-down view
        with watching(_observers(record, video, speed, "run")) as observer:
            outcome = run_live(
                agent, target, max_frames=max(1, round(duration * p.frame_rate_hz)), reaches=reaches,
                save_to=None if save_network is None else str(save_network), status=show,
                observer=observer, world=world,
            )  # fmt: skip
    finally:
        body.close()
    if sys.stderr.isatty():
        print(file=sys.stderr)
    seconds = outcome.frames / p.frame_rate_hz
    console.print(
        f"reached {goal} {outcome.reaches} time(s) in {outcome.frames} frames ({seconds:.1f} s); "
        f"network: {net.n_experiences} experiences, {net.n_links} links"
        + (f", saved to {save_network}" if save_network is not None else "")
    )


class _Capped:
    """A robot whose commands are capped (``--max-speed`` for the simulator)."""

    def __init__(self, robot: Any, cap: tuple[float, float]) -> None:
        self.robot, self.cap = robot, cap

    def __getattr__(self, name: str) -> Any:  # placements, world, laser: the robot's own
        return getattr(self.robot, name)

    def sense(self) -> Any:
        return self.robot.sense()

    def act(self, v: float, w: float) -> None:
        (vm, wm) = self.cap
        self.robot.act(max(-vm, min(vm, v)), max(-wm, min(wm, w)))

    def pause(self) -> None:
        self.robot.pause()

    def close(self) -> None:
        self.robot.close()


def _status_line() -> Callable[[Any], None]:
    import time

    last = [0.0]

    def show(status: Any) -> None:
        now = time.monotonic()
        if now - last[0] >= 0.2:
            last[0] = now
            print("\r" + status.line(), end="", file=sys.stderr, flush=True)

    return show


@app.command("sim-robot")
def sim_robot(
    scene: Annotated[
        str, typer.Option(help="'open_floor' (the experimenter re-places) or 'arena'.")
    ] = "open_floor",
    seed: Annotated[int, typer.Option(help="Seed of the world, sensors and experimenter.")] = 0,
    lockstep: Annotated[bool, typer.Option(help="One 10 Hz frame per cmd_vel (deterministic).")] = False,
    listen: Annotated[str, typer.Option(help="Zenoh endpoint to listen on.")] = "tcp/127.0.0.1:7447",
    robot_config: Annotated[Path | None, typer.Option(help="TOML robot config: topics and keys.")] = None,
    duration: Annotated[float, typer.Option(min=0.1, help="Wall clock: seconds to serve.")] = 3600.0,
    idle_timeout: Annotated[
        float, typer.Option(min=0.5, help="Lockstep: stop after this many seconds without a command.")
    ] = 30.0,
    params: Annotated[Path | None, typer.Option(help="TOML file of parameters.")] = None,
) -> None:
    """Serve the simulated Pioneer as a ROS 2 robot over Zenoh (p2os2's topics)."""
    from expnet.ros2.config import open_session
    from expnet.ros2.server import SimRobotServer

    p = _params(params)
    config = _robot_config(robot_config, listen)
    staged = _staged(scene, seed, p)
    session = open_session(config, listen=True)
    server = SimRobotServer(staged, config, session)
    console.print(f"sim-robot: {scene}, seed {seed}, {'lockstep' if lockstep else 'wall clock'}, on {listen}")
    try:
        frames = server.serve_lockstep(idle_timeout) if lockstep else server.serve_clock(duration)
    finally:
        server.close()
        session.close()
        staged.close()
    console.print(f"sim-robot: served {frames} frames")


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


def main() -> None:
    """Entry point: run the app; a bad argument, file or frame is one line on stderr and exit status 2.

    Click's own usage errors (an unknown option, a value of the wrong type) are turned into one line
    too, instead of its usage box.
    """
    try:
        code = app(standalone_mode=False)
    except (ExpnetError, OSError) as err:
        _fail(str(err))
    except typer.Abort:
        _fail("aborted")
    except typer.TyperException as err:  # click's usage errors: a bad option, value or command
        message = err.format_message() if hasattr(err, "format_message") else str(err)
        if not message.strip():  # no command given: the help was printed
            sys.exit(2)
        ctx = getattr(err, "ctx", None)
        where = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
        _fail(message + where)
    sys.exit(code if isinstance(code, int) else 0)


def _fail(message: str) -> None:
    print(f"expnet: error: {' '.join(message.split())}", file=sys.stderr)
    sys.exit(2)


if __name__ == "__main__":
    main()
