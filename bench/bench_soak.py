"""Soak: one hour of simulated robot time (36,000 frames at 10 Hz) of study 1's protocol on one network.

Run: python bench/bench_soak.py [--frames 36000] [--faults]

Every block of about 3,600 frames (6 simulated minutes) prints the frames per second of that block,
the process's resident memory, the network's size and the bytes its arrays hold, and whether any
NaN or inf reached the network. ``--faults`` wraps the robot in ``FaultyRobot`` (5% dropped camera
frames, 5% encoder spikes) with measured motors, so that both fault paths run all hour.
"""

from __future__ import annotations

import argparse
import time

import cv2
import numpy as np

from expnet import ExperienceNetwork, Params
from expnet.core.behaviour import Behaviour
from expnet.robot.agent import Agent
from expnet.robot.control import EnController
from expnet.robot.faults import FaultyRobot
from expnet.studies.protocol import frames_for, run_to_goal
from expnet.studies.setup import Setup, generators
from expnet.studies.study1 import GOAL


def rss_mib() -> float:
    """Resident memory of this process now (not the peak), MiB."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def network_bytes(net: ExperienceNetwork) -> int:
    return sum(a.nbytes for a in net.arrays().values())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=36_000)
    ap.add_argument("--block", type=int, default=3_600)
    ap.add_argument("--faults", action="store_true")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    cv2.setNumThreads(1)
    params = Params(motor_source="measured") if args.faults else Params()
    setup = Setup(args.seed, "soak", params)
    robot = setup.robot
    if args.faults:
        robot = FaultyRobot(robot, generators(args.seed, "soak-faults", 1)[0])
    net = ExperienceNetwork.pioneer(params)
    agent = Agent(robot, net, Behaviour(net, GOAL, setup.behaviour_rng, params), setup.vision)
    controller = EnController(agent, GOAL)
    place = setup.placer(GOAL)
    limit = frames_for(params.failure_time, params)
    print(f"soak: {args.frames} frames, seed {args.seed}, faults {'on' if args.faults else 'off'}")
    print(
        f"{'frames':>7} {'runs':>5} {'fps':>6} {'RSS MiB':>8} {'exp':>5} {'links':>6} {'net KiB':>8} finite"
    )
    done = runs = block_frames = 0
    block_start = time.perf_counter()
    start_rss = rss_mib()
    fps_list = []
    while done < args.frames:
        record = run_to_goal(agent, controller, place, min(limit, args.frames - done))
        done += record.frames
        block_frames += record.frames
        runs += 1
        if block_frames >= args.block or done >= args.frames:
            fps = block_frames / (time.perf_counter() - block_start)
            fps_list.append(fps)
            a = net.arrays()  # x, y are NaN exactly where nothing was detected (gated off)
            seen = a["flags"][:, 0]
            finite = bool(np.isfinite(a["values"][seen]).all() and np.isnan(a["values"][~seen]).all())
            finite &= all(np.isfinite(a[k]).all() for k in ("motor", "time"))
            print(
                f"{done:>7} {runs:>5} {fps:>6.0f} {rss_mib():>8.1f} {net.n_experiences:>5} {net.n_links:>6} "
                f"{network_bytes(net) / 1024:>8.1f} {finite}"
            )
            block_frames, block_start = 0, time.perf_counter()
    print(
        f"RSS {start_rss:.1f} → {rss_mib():.1f} MiB; fps per block min {min(fps_list):.0f}, "
        f"max {max(fps_list):.0f}; runs {runs}"
        + (f"; dropped {agent.dropped_frames}, spikes held {agent.encoder_glitches}" if args.faults else "")
    )


if __name__ == "__main__":
    main()
