"""What one frame's command does to the simulated Pioneer: the axle's travel against the wheels'.

Run: python -m analyses.mechanics [--frames 6]

From standing still (20 frames at rest after a reset), two patterns: forward at 100 mm/s held, and
a frame forward then a frame standing, in turn. Each row is a frame: the command, how far the axle
moved (mm), how far the wheels' rims rolled (mm, from the encoders' hinge angles), the chassis'
pitch (degrees, nose down positive) and the contacts. Rolling without slip, the axle moves what the
rims roll (plus the radius times the change of pitch).
"""

from __future__ import annotations

import argparse
import math

from expnet.sim.world import WHEEL_RADIUS, World


def pitch_deg(world: World) -> float:
    qw, qx, qy, qz = world.data.qpos[world._robot_qpos + 3 : world._robot_qpos + 7]
    return math.degrees(math.asin(max(-1.0, min(1.0, 2.0 * (qw * qy - qz * qx)))))


def trace(pattern: list[tuple[float, float]], frames: int) -> None:
    world = World()
    world.reset(marker=(-3.0, 0.0))
    for _ in range(20):
        world.command(0.0, 0.0)
        world.step()
    print(f"{'frame':>5} {'command':>12} {'axle mm':>8} {'rims mm':>8} {'pitch °':>8} {'contacts':>8}")
    for k in range(frames):
        v, w = pattern[k % len(pattern)]
        x = world.robot_pose()[0]
        world.command(v, w)
        world.step()
        axle = (world.robot_pose()[0] - x) * 1000.0
        rims = float(world.wheel_travel.mean()) * WHEEL_RADIUS * 1000.0
        print(
            f"{k:>5} {f'({v:g}, {w:g})':>12} {axle:>8.2f} {rims:>8.2f} {pitch_deg(world):>8.3f} {world.data.ncon:>8}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=6)
    args = ap.parse_args()
    print("forward, held")
    trace([(100.0, 0.0)], args.frames)
    print("a frame forward, a frame standing")
    trace([(100.0, 0.0), (0.0, 0.0)], args.frames)


if __name__ == "__main__":
    main()
