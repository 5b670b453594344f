"""``expnet/Pioneer-v0``: the simulated Pioneer as a Gymnasium environment.

Observation: the camera image (240×320×3 uint8), the break-beam (0/1), the laser scan (m) and the
encoders' odometry (v mm/s, w deg/s). Action: (v mm/s, w deg/s). On the open floor the task is study
1's: reward 1 and the episode ends when the object breaks the gripper's beam; the experimenter places the
object in view at every reset. In the arena the object starts at the centre and the robot at a random
pose; reward −1 for every frame with the object in view (study 3's avoidance), never terminated.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from expnet.perception import BlobDetector
from expnet.sim.camera import HEIGHT, WIDTH
from expnet.sim.experimenter import Experimenter
from expnet.sim.pioneer import SimPioneer

MAX_V, MAX_W = 300.0, 30.0  # mm/s, deg/s


class PioneerEnv(gym.Env[dict[str, Any], np.ndarray]):
    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        render_mode: str | None = None,
        scene: str = "open_floor",
        renderer: str = "projection",
        laser_step_deg: float = 0.36,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.scene = scene
        self._robot = SimPioneer(scene, renderer=renderer, laser_step_deg=laser_step_deg)
        n = len(self._robot.laser.angles)
        self.observation_space = spaces.Dict(
            {
                "image": spaces.Box(0, 255, (HEIGHT, WIDTH, 3), dtype=np.uint8),
                "break_beam": spaces.Discrete(2),
                "scan": spaces.Box(
                    self._robot.laser.min_range, self._robot.laser.max_range, (n,), np.float64
                ),
                "odometry": spaces.Box(
                    np.array([-2000.0, -360.0]), np.array([2000.0, 360.0]), (2,), np.float64
                ),  # encoder limits: mm/s, deg/s
            }
        )
        self.action_space = spaces.Box(
            np.array([-MAX_V, -MAX_W], dtype=np.float32), np.array([MAX_V, MAX_W], dtype=np.float32)
        )
        self._detector = BlobDetector()
        self._image: np.ndarray | None = None

    def _observe(self) -> dict[str, Any]:
        frame = self._robot.sense()
        self._image = frame.image
        self._beam = frame.break_beam
        return {
            "image": frame.image,
            "break_beam": int(frame.break_beam),
            "scan": frame.scan.astype(np.float64),
            "odometry": np.clip(frame.odometry, [-2000.0, -360.0], [2000.0, 360.0]),
        }

    def _info(self) -> dict[str, Any]:
        x, y, yaw = self._robot.world.robot_pose()
        return {"robot_pose": (x, y, yaw), "time": self._robot.world.time}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        self._robot.rng = self.np_random
        if self.scene == "arena":
            x, y = self.np_random.uniform(-1.0, 1.0, size=2)
            while math.hypot(x, y) < 0.6:  # not on top of the object
                x, y = self.np_random.uniform(-1.0, 1.0, size=2)
            self._robot.reset(
                robot=(float(x), float(y), float(self.np_random.uniform(-math.pi, math.pi))),
                marker=(0.0, 0.0),
            )
        else:
            self._robot.reset()
            Experimenter(self._robot, self.np_random, self._detector).place()
        return self._observe(), self._info()

    def step(self, action: np.ndarray) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        v, w = np.clip(np.asarray(action, dtype=np.float64), self.action_space.low, self.action_space.high)
        self._robot.act(float(v), float(w))
        obs = self._observe()
        if self.scene == "arena":
            reward = -1.0 if self._detector.detect(obs["image"]).detected else 0.0
            terminated = False
        else:
            reward = 1.0 if self._beam else 0.0
            terminated = bool(self._beam)
        return obs, reward, terminated, False, self._info()

    def render(self) -> np.ndarray | None:
        if self.render_mode == "rgb_array":
            return None if self._image is None else self._image.copy()
        return None
