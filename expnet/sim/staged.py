"""``StagedPioneer``: the simulated Pioneer with its experimenter, as a robot that runs on its own.

On the open floor the experimenter works as in study 1: whenever the object has left the view or
sits in the gripper, it is put back somewhere in view before the next command, and that command is
spent standing still while it is moved. In the arena (study 3) nobody moves it. This is the robot
``expnet run --robot sim`` drives and ``expnet sim-robot`` serves over ROS 2 topics, so both see
the same world for the same seed. The agent is not told of a placement, as it would not be on a
real robot: the world simply changes under it.
"""

from __future__ import annotations

import numpy as np

from expnet.core.params import Params
from expnet.robot.perception import BlobDetector
from expnet.robot.protocol import Frame
from expnet.sim.experimenter import Experimenter, arena_start
from expnet.sim.pioneer import SimPioneer
from expnet.sim.sensors import Laser
from expnet.sim.world import World

SCENES = ("open_floor", "arena")


class StagedPioneer:
    """A ``SimPioneer`` in ``scene``, seeded by three generators (sensors, experimenter, start)."""

    def __init__(self, scene: str, rngs: list[np.random.Generator], params: Params) -> None:
        if scene not in SCENES:
            raise ValueError(f"unknown scene {scene!r}; expected one of {', '.join(SCENES)}")
        sensors, experimenter, start = rngs
        self.scene = scene
        self.robot = SimPioneer(scene, rng=sensors, params=params)
        self.detector = BlobDetector.from_params(params)
        self.experimenter: Experimenter | None = None
        self.placements = 0
        self._replace = False
        if scene == "arena":
            self.robot.reset(robot=arena_start(start, params), marker=(0.0, 0.0))
        else:
            distance = (params.place_min_m, params.place_max_m)
            self.experimenter = Experimenter(self.robot, experimenter, self.detector, distance=distance)
            self.experimenter.place()

    def sense(self) -> Frame:
        frame = self.robot.sense()
        if self.experimenter is not None and frame.image is not None:
            self._replace = (
                frame.break_beam or not self.detector.detect(frame.image, plain=frame.plain).detected
            )
        return frame

    def act(self, v: float, w: float) -> None:
        if self._replace and self.experimenter is not None:
            self.experimenter.place()
            self.placements += 1
            self._replace = False
        else:
            self.robot.act(v, w)

    def pause(self) -> None:
        self.robot.pause()

    @property
    def world(self) -> World:
        return self.robot.world

    @property
    def laser(self) -> Laser:
        return self.robot.laser

    def pose(self) -> tuple[float, float, float]:
        return self.robot.world.robot_pose()

    def close(self) -> None:
        self.robot.close()
