"""The robot commands: ``run`` (the EN live on a robot) and ``sim-robot`` (a simulated one to run it on)."""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer

from expnet.cli.app import app, console
from expnet.cli.options import load_params, observers, record_path, video_path
from expnet.core.errors import ExpnetError
from expnet.core.params import Params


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


def _robot_config(path: Path | None, endpoint: str | None, keys: str | None) -> Any:
    from expnet.ros2.config import RobotConfig

    config = RobotConfig.from_toml(path) if path is not None else RobotConfig()
    return config.with_endpoint(endpoint).with_keys(keys)


KEYS_HELP = "Zenoh keys: 'bridge' (zenoh-bridge-ros2dds) or 'rmw_zenoh' (rmw_zenoh_cpp) [default: the config's, else bridge]."


def _staged(scene: str, seed: int, p: Params) -> Any:
    from expnet.core.seeds import generators
    from expnet.sim.staged import SCENES, StagedPioneer

    if scene not in SCENES:
        raise ExpnetError(f"--scene {scene!r}: expected one of {', '.join(SCENES)}")
    return StagedPioneer(scene, generators(seed, "live", 4)[:3], p)


_Robot = Annotated[str, typer.Option(help="'sim' (in this process) or 'ros2' (topics over Zenoh).")]
_SaveNetwork = Annotated[Path | None, typer.Option(help="Save the network here every 30 s and at the end.")]
_RobotConfig = Annotated[
    Path | None, typer.Option(help="TOML robot config: topics, keys, Zenoh (docs/ros2.md).")
]
_Endpoint = Annotated[
    str | None, typer.Option(help="Zenoh endpoint to connect to (default tcp/127.0.0.1:7447).")
]
_ReadyTimeout = Annotated[
    float, typer.Option(min=0.1, help="--robot ros2: seconds to wait for the robot's topics.")
]


_Goal = Annotated[str, typer.Option(help="'haptic', 'undetected', or 'box:X,Y,HALF'.")]
_Network = Annotated[Path | None, typer.Option(help="Start from this saved network.")]
_Duration = Annotated[float, typer.Option(min=0.1, help="Seconds of robot time at most.")]
_Reaches = Annotated[int, typer.Option(min=1, help="Stop after reaching the goal this many times.")]
_Keys = Annotated[str | None, typer.Option(help=KEYS_HELP)]
_MaxSpeed = Annotated[str | None, typer.Option(help="Cap every command: V,W in mm/s and deg/s.")]
_Scene = Annotated[str, typer.Option(help="--robot sim: 'open_floor' or 'arena'.")]
_Seed = Annotated[int, typer.Option(help="Seed (the behaviour's; with --robot sim, the world's too).")]
_Params = Annotated[Path | None, typer.Option(help="TOML file of parameters.")]
_Record = Annotated[Path | None, typer.Option(help="Record every frame to this Rerun .rrd file.")]
_Video = Annotated[Path | None, typer.Option(help="Write the run as an MP4 video.")]
_Speed = Annotated[float, typer.Option(min=0.1, help="--video: playback speed (× robot time).")]


@app.command()
def run(
    robot: _Robot = "sim",
    goal: _Goal = "haptic",
    network: _Network = None,
    save_network: _SaveNetwork = None,
    duration: _Duration = 300.0,
    reaches: _Reaches = 1,
    robot_config: _RobotConfig = None,
    endpoint: _Endpoint = None,
    keys: _Keys = None,
    max_speed: _MaxSpeed = None,
    scene: _Scene = "open_floor",
    seed: _Seed = 0,
    params: _Params = None,
    ready_timeout: _ReadyTimeout = 10.0,
    record: _Record = None,
    video: _Video = None,
    speed: _Speed = 1.0,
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
    record, video = record_path(record), video_path(video)
    if robot not in ("sim", "ros2"):
        raise ExpnetError(f"--robot {robot!r}: expected 'sim' or 'ros2'")
    if save_network is not None and not save_network.parent.is_dir():
        raise ExpnetError(f"--save-network {save_network}: folder {save_network.parent} does not exist")
    p = load_params(params)
    net = load(network, p) if network is not None else ExperienceNetwork.pioneer(p)
    body = _body(robot, scene, seed, p, _robot_config(robot_config, endpoint, keys) if robot == "ros2" else None,
                 cap, ready_timeout)  # fmt: skip
    try:
        behaviour = Behaviour(net, target, generators(seed, "live", 4)[3], p)
        agent = Agent(body, net, behaviour, BlobDetector.from_params(p))
        show = _status_line() if sys.stderr.isatty() else None
        from expnet.viz.watch import watching

        world = getattr(body, "world", None)  # the simulator's, for the top-down view
        with watching(observers(record, video, speed, "run")) as observer:
            outcome = run_live(
                agent, target, max_frames=max(1, round(duration * p.frame_rate_hz)), reaches=reaches,
                save_to=None if save_network is None else str(save_network), status=show,
                observer=observer, world=world,
            )  # fmt: skip
    finally:
        body.close()
    _said(outcome, goal, net, p, save_network)
    if robot == "ros2":
        console.print(f"dropped frames {agent.dropped_frames}, sequence gaps {body.sequence_gaps}, "
                      f"damaged attachments {body.bad_attachments}")  # fmt: skip


def _said(outcome: Any, goal: str, net: Any, p: Params, save_network: Path | None) -> None:
    """What a live run did, in one line after its status line."""
    if sys.stderr.isatty():
        print(file=sys.stderr)
    seconds = outcome.frames / p.frame_rate_hz
    console.print(
        f"reached {goal} {outcome.reaches} time(s) in {outcome.frames} frames ({seconds:.1f} s); "
        f"network: {net.n_experiences} experiences, {net.n_links} links"
        + (f", saved to {save_network}" if save_network is not None else "")
    )


def _body(
    robot: str,
    scene: str,
    seed: int,
    p: Params,
    config: Any,
    cap: tuple[float, float] | None,
    ready_timeout: float,
) -> Any:
    """The robot to run on: the staged simulator (its commands capped at ``cap``), or a ROS 2 robot
    of ``config``, ready (closed again if it never is)."""
    if robot == "sim":
        body = _staged(scene, seed, p)
        return body if cap is None else _Capped(body, cap)
    from expnet.ros2.robot import Ros2Robot

    ros = Ros2Robot(config, max_speed=cap)
    try:
        ros.wait_ready(ready_timeout)
    except BaseException:
        ros.close()
        raise
    return ros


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
    lockstep: Annotated[
        bool, typer.Option(metavar="", help="One 10 Hz frame per cmd_vel (deterministic).")
    ] = False,
    listen: Annotated[str, typer.Option(help="Zenoh endpoint to listen on.")] = "tcp/127.0.0.1:7447",
    robot_config: Annotated[Path | None, typer.Option(help="TOML robot config: topics and keys.")] = None,
    keys: Annotated[str | None, typer.Option(help=KEYS_HELP)] = None,
    duration: Annotated[float, typer.Option(min=0.1, help="Wall clock: seconds to serve.")] = 3600.0,
    idle_timeout: Annotated[
        float, typer.Option(min=0.5, help="Lockstep: stop after this many seconds without a command.")
    ] = 30.0,
    params: Annotated[Path | None, typer.Option(help="TOML file of parameters.")] = None,
) -> None:
    """Serve the simulated Pioneer as a ROS 2 robot over Zenoh (p2os2's topics)."""
    from expnet.ros2.config import open_session
    from expnet.ros2.server import SimRobotServer

    p = load_params(params)
    config = _robot_config(robot_config, listen, keys)
    staged = _staged(scene, seed, p)
    session = open_session(config, listen=True)
    server = SimRobotServer(staged, config, session)
    console.print(
        f"sim-robot: {scene}, seed {seed}, {'lockstep' if lockstep else 'wall clock'}, on {listen}, {config.keys} keys"
    )
    try:
        frames = server.serve_lockstep(idle_timeout) if lockstep else server.serve_clock(duration)
    finally:
        server.close()
        session.close()
        staged.close()
    console.print(
        f"sim-robot: served {frames} frames (commands refused {server.refused}, damaged attachments {server.damaged})"
    )
