"""Perception with and without the frame's ``Plain`` (the box outside which a simulated frame can
hold no feature's colour), on random frames of each scene: time per frame, the box's share of the
image, and how many frames gave the same blobs both ways (all of them, or it is a bug).

Run: OPENBLAS_NUM_THREADS=1 python bench/bench_plain.py [--frames 600]

One process; the robot drives at random among random placements. Each frame is looked at both
ways, alternately, so the two figures share the machine's load.
"""

from __future__ import annotations

import argparse
import time

import cv2
import numpy as np

from expnet.core.params import Params
from expnet.robot.perception import BlobDetector, Vision
from expnet.sim.camera import HEIGHT, WIDTH
from expnet.sim.pioneer import SimPioneer
from expnet.studies import two_objects


def scene(name: str, frames: int) -> tuple[float, float, float, int]:
    """(ms whole, ms in the box, the box's mean share of the image, frames with the same blobs)."""
    rng = np.random.default_rng(5)
    robot = SimPioneer(name, rng=np.random.default_rng(1))
    vision = two_objects.vision(Params()) if name == "two_objects" else Vision.of(BlobDetector())
    whole = boxed = share = 0.0
    same = 0
    for k in range(frames):
        if k % 50 == 0:
            pose = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-3.0, 3.0))
            robot.reset(robot=pose, marker=(rng.uniform(-0.2, 1.2), rng.uniform(-0.6, 0.6)))
        robot.act(float(rng.choice([100.0, 0.0, -100.0])), float(rng.choice([0.0, 5.0, -5.0])))
        frame = robot.sense()
        assert frame.image is not None and frame.plain is not None
        start = time.perf_counter()
        a = vision.look(frame.image)
        middle = time.perf_counter()
        b = vision.look(frame.image, plain=frame.plain)
        boxed += time.perf_counter() - middle
        whole += middle - start
        share += frame.plain.box[2] * frame.plain.box[3] / (WIDTH * HEIGHT)
        same += all(x == y or not (x.detected or y.detected) for x, y in zip(a, b, strict=True))
    return 1e3 * whole / frames, 1e3 * boxed / frames, share / frames, same


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=600)
    args = ap.parse_args()
    cv2.setNumThreads(1)
    print(
        f"{'scene':<12} {'whole ms':>9} {'box ms':>9} {'box/whole':>10} {'box share':>10} {'same blobs':>11}"
    )
    for name in ("open_floor", "arena", "two_objects"):
        whole, boxed, share, same = scene(name, args.frames)
        print(
            f"{name:<12} {whole:9.3f} {boxed:9.3f} {boxed / whole:10.2f} {share:10.0%} {same:>5}/{args.frames}"
        )


if __name__ == "__main__":
    main()
