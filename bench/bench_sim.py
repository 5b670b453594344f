"""Control steps per second of the simulated Pioneer: physics, render, perception, and all together.

Run: python bench/bench_sim.py [--steps 2000]

One process, one core (OpenCV limited to one thread), all in one run so the ratios are comparable.
The robot drives a fixed pattern past the marker so that the blob is in view for most frames.
MuJoCo's own OpenGL renderer is timed too when an OpenGL context can be made (``MUJOCO_GL=egl``).
"""

from __future__ import annotations

import argparse
import time

import cv2
import numpy as np

import expnet.sim  # noqa: F401  (chooses a headless GL backend before MuJoCo loads)
from expnet.robot.perception import BlobDetector
from expnet.sim.pioneer import SimPioneer


def per_step(fn, steps: int) -> float:
    start = time.perf_counter()
    for k in range(steps):
        fn(k)
    return (time.perf_counter() - start) / steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000)
    args = ap.parse_args()
    cv2.setNumThreads(1)
    robot = SimPioneer(rng=np.random.default_rng(0))
    detector = BlobDetector()
    pattern = [(100.0, 0.0), (0.0, 5.0), (-100.0, 0.0), (0.0, -5.0)]

    def drive(k: int) -> None:
        if k % 400 == 0:
            robot.reset(marker=(0.9, 0.1))
        robot.act(*pattern[(k // 25) % 4])

    image = robot.camera.render(robot.rng)
    rows = {
        "physics (10 Hz step, 20 substeps)": per_step(drive, args.steps),
        "projection render": per_step(lambda k: robot.camera.render(robot.rng), args.steps),
        "perception (segmentation)": per_step(lambda k: detector.detect(image), args.steps),
        "laser (668 rays)": per_step(lambda k: robot.laser.read(robot.rng), args.steps),
        "full step: act + sense + perception": per_step(
            lambda k: (drive(k), detector.detect(robot.sense().image)), args.steps
        ),
    }
    try:
        from expnet.sim.camera.mujoco import MujocoRenderer

        gl = MujocoRenderer(robot.world)
        n = max(20, args.steps // 50)
        rows["MuJoCo OpenGL render (for comparison)"] = per_step(lambda k: gl.render(), n)
        gl.close()
    except Exception as err:  # no OpenGL context on this machine
        print(f"(MuJoCo renderer unavailable: {err})")
    print(f"{'component':<40} {'ms/step':>9} {'steps/s':>9}")
    for name, seconds in rows.items():
        print(f"{name:<40} {seconds * 1e3:>9.3f} {1.0 / seconds:>9.0f}")


if __name__ == "__main__":
    main()
