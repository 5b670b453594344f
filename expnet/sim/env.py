"""``expnet/Pioneer-v0``: the simulated Pioneer as a Gymnasium environment (see ``PioneerEnv``)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from expnet.core.params import Params
from expnet.robot.perception import BlobDetector
from expnet.sim.camera import HEIGHT, WIDTH
from expnet.sim.experimenter import Experimenter, arena_start
from expnet.sim.pioneer import SimPioneer

MAX_V, MAX_W = 300.0, 30.0  # mm/s, deg/s
LIMITS = np.array([MAX_V, MAX_W])


class PioneerEnv(gym.Env[dict[str, Any], np.ndarray]):
    """The simulated Pioneer 3-DX of the paper's studies, one 10 Hz frame per step.

    ## Description

    A Pioneer 3-DX with a webcam, a gripper break-beam, a laser range finder and wheel encoders, on
    MuJoCo, with a blue cylinder it can push (``expnet.sim.SimPioneer``). On the open floor the task is
    study 1's (bring the object into the gripper), in the arena study 3's (keep it out of view).

    ## Action Space

    ``Box([-300, -30], [300, 30], float32)``: (v mm/s forward, w deg/s to the left), clipped to the
    box, held for one frame (0.1 s) of the robot's velocity controller.

    ## Observation Space

    ``Dict``: ``image`` — the camera, ``Box(0, 255, (240, 320, 3), uint8)`` RGB; ``break_beam`` —
    ``Discrete(2)``; ``scan`` — 668 laser ranges right to left over 240°, ``Box(0.02, 4.0)`` m;
    ``odometry`` — the encoders' (v mm/s, w deg/s) over the last frame, ``Box([-2000, -360],
    [2000, 360])``.

    ## Rewards

    Open floor: 1 on the frame the object breaks the beam, else 0. Arena: −1 on every frame with the
    object in view (the colour blob detected, as the EN perceives it), else 0.

    ## Starting State

    Open floor: the robot at the origin and the object placed by the experimenter at a random point
    in view (0.4–1.6 m ahead, clear of the image's edges and the gripper). Arena: the object at the
    centre, the robot at a random pose at least 0.6 m from it (``arena_start``, as in study 3).

    ## Episode End

    Open floor: terminated when the object breaks the beam. Arena: never terminated. Both are
    truncated after 3,000 steps (5 minutes of robot time) by the registered ``TimeLimit``.

    ## Arguments

    ``gymnasium.make("expnet/Pioneer-v0", scene="open_floor" | "arena", renderer="projection" |
    "mujoco", laser_step_deg=0.36, render_mode=None | "rgb_array", params=expnet.Params())``.
    ``params`` sets the sensors' noise, the detector and the start poses. ``close()`` releases the
    renderer (MuJoCo's OpenGL context with ``renderer="mujoco"``).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}  # noqa: RUF012 (Gymnasium's contract)

    def __init__(
        self,
        render_mode: str | None = None,
        scene: str = "open_floor",
        renderer: str = "projection",
        laser_step_deg: float = 0.36,
        params: Params | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.scene = scene
        self.params = params or Params()
        self._robot = SimPioneer(scene, renderer=renderer, laser_step_deg=laser_step_deg, params=self.params)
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
        self._detector = BlobDetector.from_params(self.params)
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
            self._robot.reset(robot=arena_start(self.np_random, self.params), marker=(0.0, 0.0))
        else:
            self._robot.reset()
            p = self.params
            Experimenter(
                self._robot, self.np_random, self._detector, distance=(p.place_min_m, p.place_max_m)
            ).place()
        return self._observe(), self._info()

    def step(self, action: np.ndarray) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        v, w = np.clip(np.asarray(action, dtype=np.float64), -LIMITS, LIMITS)
        self._robot.act(float(v), float(w))
        obs = self._observe()
        if self.scene == "arena":
            seen = self._detector.detect(obs["image"], plain=self._robot.camera.plain).detected
            reward = -1.0 if seen else 0.0
            terminated = False
        else:
            reward = 1.0 if self._beam else 0.0
            terminated = bool(self._beam)
        return obs, reward, terminated, False, self._info()

    def render(self) -> np.ndarray | None:
        if self.render_mode == "rgb_array":
            return None if self._image is None else self._image.copy()
        return None

    def close(self) -> None:
        """Release the renderer; the environment cannot be stepped afterwards."""
        self._robot.close()
        super().close()
