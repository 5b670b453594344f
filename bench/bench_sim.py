"""Frames per second of the simulated Pioneer: each part of a frame, the full step, the Gymnasium
environment, and the closed loop with the EN (and, with rerun-sdk installed, the same loop
recording every frame); and the floor: what the same frame costs in its
OpenCV and MuJoCo calls alone, without the Python around them.

Run: python bench/bench_sim.py [--steps 3000]

One process, one core (OpenCV limited to one thread), all in one run so the ratios are comparable.
The robot drives a fixed pattern past the marker so that the blob is in view for most frames.
MuJoCo's own OpenGL renderer is timed too when an OpenGL context can be made (``MUJOCO_GL=egl``).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2
import numpy as np

import expnet.sim  # noqa: F401  (registers the environment; a headless GL backend before MuJoCo loads)
from expnet import ExperienceNetwork, Params, goal
from expnet.robot.control import EnController
from expnet.robot.perception import BlobDetector
from expnet.sim.pioneer import SimPioneer
from expnet.studies.protocol import run_to_goal
from expnet.studies.setup import Setup

PATTERN = [(100.0, 0.0), (0.0, 5.0), (-100.0, 0.0), (0.0, -5.0)]


def per_call(fn: Callable[[int], Any], steps: int) -> float:
    start = time.perf_counter()
    for k in range(steps):
        fn(k)
    return (time.perf_counter() - start) / steps


def parts(steps: int) -> dict[str, float]:
    """Each part of a frame, and the full step (act + sense + perception)."""
    robot = SimPioneer(rng=np.random.default_rng(0))
    detector = BlobDetector()

    def drive(k: int) -> None:
        if k % 400 == 0:
            robot.reset(marker=(0.9, 0.1))
        robot.act(*PATTERN[(k // 25) % 4])

    robot.camera.render(robot.rng)  # compiles the renderer's kernel
    images = []
    for k in range(200):
        drive(k)
        images.append(robot.camera.render(robot.rng))
    arena = SimPioneer("arena", rng=np.random.default_rng(0))
    arena.reset(robot=(0.5, 0.3, 1.0), marker=(0.0, 0.0))

    def look(frame: Any) -> Any:
        """The blob, inside the frame's plain box where the camera gives one (from 0.11)."""
        plain = getattr(frame, "plain", None)
        return detector.detect(frame.image) if plain is None else detector.detect(frame.image, plain=plain)

    return {
        "physics (10 Hz step: 20 substeps of 5 ms)": per_call(drive, steps),
        "projection render (ours)": per_call(lambda k: robot.camera.render(robot.rng), steps),
        "perception (hue blob)": per_call(lambda k: detector.detect(images[k % len(images)]), steps),
        "laser, open floor (no walls: no rays)": per_call(lambda k: robot.laser.read(robot.rng), steps),
        "laser, arena (668 rays)": per_call(lambda k: arena.laser.read(arena.rng), steps),
        "full step: act + sense + perception": per_call(lambda k: (drive(k), look(robot.sense())), steps),
    }


def floor(steps: int) -> dict[str, float]:
    """The same kinds of frame in their OpenCV and MuJoCo calls alone, replayed from recordings."""
    import mujoco  # after expnet.sim, which chooses MuJoCo's GL backend

    robot = SimPioneer(rng=np.random.default_rng(0))
    robot.reset(marker=(0.9, 0.1))
    robot.act(100.0, 0.0)
    m, d = robot.world.model, robot.world.data
    fills: list[tuple[Any, ...]] = []
    real = cv2.fillConvexPoly
    cv2.fillConvexPoly = lambda *a, **kw: (fills.append((a, kw)), real(*a, **kw))[1]
    try:
        image = robot.camera.render(None)
    finally:
        cv2.fillConvexPoly = real
    cam = robot.camera
    up, down = cam._noise_up[0, :240, :320], cam._noise_down[0, :240, :320]

    def render_calls(k: int) -> None:
        canvas = cam._background.copy()
        for args, kw in fills:
            real(canvas, *args[1:], **kw)
        cv2.add(canvas, up, dst=canvas)
        cv2.subtract(canvas, down, dst=canvas)

    def perception_calls(k: int) -> None:
        hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV)
        mask = cv2.inRange(hsv, (99, 90, 40), (115, 255, 255))
        cv2.findContours(mask, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)

    arena = SimPioneer("arena", rng=np.random.default_rng(0))
    laser = arena.laser
    site = arena.world.data.site_xpos[laser._site]
    dirs = (laser._local @ arena.world.data.site_xmat[laser._site].reshape(3, 3).T).ravel()
    n = len(laser.angles)

    def laser_calls(k: int) -> None:
        mujoco.mj_multiRay(
            arena.world.model, arena.world.data, site, dirs, laser._mask, 1, -1, laser._geoms, laser._dist,
            None, n, laser.max_range,
        )  # fmt: skip

    def physics_calls(k: int) -> None:
        mujoco.mj_step(m, d, 20)
        mujoco.mj_forward(m, d)

    return {
        "physics: mj_step(20) + mj_forward": per_call(physics_calls, steps),
        f"render: {len(fills)} fillConvexPoly + noise add/subtract": per_call(render_calls, steps),
        "perception: cvtColor + inRange + findContours": per_call(perception_calls, steps),
        "laser, arena: mj_multiRay (668 rays)": per_call(laser_calls, steps),
    }


def gym_env(steps: int) -> float:
    """``gymnasium.make("expnet/Pioneer-v0")`` with random actions, as a new user would."""
    import gymnasium

    env = gymnasium.make("expnet/Pioneer-v0")
    env.reset(seed=0)
    env.action_space.seed(0)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    seconds = (time.perf_counter() - start) / steps
    env.close()
    return seconds


def closed_loop(frames: int, record: Path | None = None) -> tuple[float, int, dict[str, float]]:
    """Study 1's loop with the EN (perceive, observe, decide, act) for about ``frames`` active
    frames: seconds per frame, runs, and the EN's own share (``observe``, the behaviour's step).
    With ``record``, every frame is also recorded to that Rerun file (the same frames: recording
    changes nothing)."""
    params = Params()
    setup = Setup(0, "bench", params)
    net = ExperienceNetwork.pioneer(params)
    target = goal(haptic=True)
    agent = setup.agent(net, target)
    en = EnController(agent, target)
    place = setup.placer(target)
    spent = {"observe": 0.0, "behaviour": 0.0}

    def timed(name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            start = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[name] += time.perf_counter() - start

        return wrapper

    net.observe = timed("observe", net.observe)  # type: ignore[method-assign]
    agent.behaviour.step = timed("behaviour", agent.behaviour.step)  # type: ignore[method-assign]
    observer = None
    if record is not None:
        from expnet.viz.record import RerunRecording

        observer = RerunRecording(record, "bench")
    done, runs = 0, 0
    start = time.perf_counter()
    while done < frames:
        if observer is not None:
            observer.start(f"run {runs}", agent, setup.robot.world)
        done += run_to_goal(agent, en, place, 6000, observer).frames
        if observer is not None:
            observer.end()
        runs += 1
    if observer is not None:
        observer.close()
    seconds = time.perf_counter() - start
    return seconds / done, runs, {k: v / done for k, v in spent.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000)
    args = ap.parse_args()
    cv2.setNumThreads(1)
    rows = parts(args.steps)
    full = rows["full step: act + sense + perception"]
    env = gym_env(args.steps)
    loop, runs, en = closed_loop(args.steps)
    low = floor(args.steps)
    print(f"{'component':<58} {'ms/frame':>9} {'frames/s':>9}")
    for name, seconds in rows.items():
        print(f"{name:<58} {seconds * 1e3:>9.3f} {1.0 / seconds:>9.0f}")
    print(f"{'gymnasium.make(expnet/Pioneer-v0), random actions':<58} {env * 1e3:>9.3f} {1.0 / env:>9.0f}")
    label = f"closed loop with the EN (study 1, {runs} runs, placements included)"
    print(f"{label:<58} {loop * 1e3:>9.3f} {1.0 / loop:>9.0f}")
    for name, seconds in en.items():
        print(f"{'  of which the EN: ' + name:<58} {seconds * 1e3:>9.3f} {seconds / loop:>8.0%}")
    try:
        import rerun  # noqa: F401
    except ImportError:
        print("(no rerun-sdk: the recording's cost is not measured)")
    else:
        with tempfile.TemporaryDirectory() as tmp:
            recorded, _, _ = closed_loop(args.steps, Path(tmp) / "bench.rrd")
        print(
            f"{'the same loop, recording every frame to Rerun':<58} {recorded * 1e3:>9.3f} {1.0 / recorded:>9.0f}"
        )
        print(f"{'  recording on / off':<58} {recorded / loop:>9.2f}")
    print("\nthe floor: the same frame in OpenCV and MuJoCo calls alone")
    for name, seconds in low.items():
        print(f"{name:<58} {seconds * 1e3:>9.3f}")
    total = sum(v for k, v in low.items() if not k.startswith("laser"))
    print(
        f"{'floor of a full step on the open floor (no laser rays)':<58} {total * 1e3:>9.3f} {1.0 / total:>9.0f}"
    )
    print(f"{'full step / its floor':<58} {full / total:>9.2f}")
    try:
        from expnet.sim.camera.mujoco import MujocoRenderer

        robot = SimPioneer(rng=np.random.default_rng(0))
        gl = MujocoRenderer(robot.world)
        n = max(20, args.steps // 50)
        seconds = per_call(lambda k: gl.render(), n)
        gl.close()
        print(f"\n{'MuJoCo OpenGL render (for comparison)':<58} {seconds * 1e3:>9.3f} {1.0 / seconds:>9.0f}")
    except Exception as err:  # no OpenGL context on this machine
        print(f"(MuJoCo renderer unavailable: {err})")


if __name__ == "__main__":
    main()
