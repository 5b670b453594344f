"""Fault injection for any ``Robot``: dropped camera frames and encoder spikes, drawn from a seed.

Wrap a robot to check that an agent survives the faults a real one has: ``FaultyRobot(robot, rng)``
behaves like ``robot`` except that each frame's image is dropped (``None``) with probability
``drop_rate`` and its odometry replaced by a spike (a huge or non-finite reading) with probability
``spike_rate``. See ``expnet.robot.agent.Agent.perceive`` for how the agent handles them.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from expnet.robot.protocol import Frame, Robot

SPIKES = ((1.0e4, 0.0), (-3.0e4, 2.0e3), (float("nan"), 0.0), (0.0, float("inf")))


class FaultyRobot:
    """``robot`` with random dropped camera frames and encoder spikes (see the module docstring).

    Attributes:
        dropped, spiked: how many frames had each fault so far.
    """

    def __init__(
        self, robot: Robot, rng: np.random.Generator, *, drop_rate: float = 0.05, spike_rate: float = 0.05
    ) -> None:
        for name, rate in (("drop_rate", drop_rate), ("spike_rate", spike_rate)):
            if not 0.0 <= rate <= 1.0:
                raise ValueError(f"{name} must lie in [0, 1], got {rate!r}")
        self.robot, self.rng = robot, rng
        self.drop_rate, self.spike_rate = drop_rate, spike_rate
        self.dropped = self.spiked = 0

    def sense(self) -> Frame:
        frame = self.robot.sense()
        drop, spike = self.rng.random(2) < (self.drop_rate, self.spike_rate)
        self.dropped += int(drop)
        self.spiked += int(spike)
        odometry = SPIKES[int(self.rng.integers(len(SPIKES)))] if spike else frame.odometry
        return dataclasses.replace(
            frame, image=None if drop else frame.image, plain=None if drop else frame.plain, odometry=odometry
        )

    def act(self, v: float, w: float) -> None:
        self.robot.act(v, w)

    def pause(self) -> None:
        self.robot.pause()
