"""``SimPioneer``: the simulated Pioneer 3-DX behind the ``Robot`` protocol."""

from __future__ import annotations

from typing import Any

import numpy as np

from expnet.core.params import Params
from expnet.core.state import FIELDS, rng_state, set_rng_state
from expnet.robot.protocol import Frame
from expnet.sim.camera import make_renderer
from expnet.sim.sensors import BreakBeam, Encoders, Laser
from expnet.sim.world import World


class SimPioneer:
    """A Pioneer 3-DX in a MuJoCo scene: webcam, break-beam, laser and encoders, driven at 10 Hz.

    Args:
        scene: ``"open_floor"`` (studies 1–2) or ``"arena"`` (study 3).
        rng: the source of all sensor noise (camera, laser, encoders; the camera's noise bank is
            seeded by a child spawned from it).
        renderer: ``"projection"`` (default, fast) or ``"mujoco"`` (OpenGL).
        laser_step_deg: the laser's angular step; 0.36° is the URG-04LX's own, larger values down-sample.
        params: the sensors' noise (``camera_noise``, ``laser_noise_m``, ``encoder_noise_*``).
    """

    def __init__(
        self,
        scene: str = "open_floor",
        rng: np.random.Generator | None = None,
        *,
        renderer: str = "projection",
        laser_step_deg: float = 0.36,
        params: Params | None = None,
    ) -> None:
        p = self.params = params or Params()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.world = World(scene, control_hz=p.frame_rate_hz)
        options: dict[str, Any] = {}
        if renderer == "projection":
            # the camera's bank of noise images, seeded from the robot's generator without drawing
            # from it (a spawned child), so each run's camera noise is its own
            bank = self.rng.spawn(1)[0]
            seed = int(bank.integers(2**63))
            options = {"noise": p.camera_noise, "seed": seed, "plain_below": p.min_saturation}
        self.camera = make_renderer(self.world, renderer, **options)
        self.break_beam = BreakBeam(self.world)
        self.laser = Laser(self.world, step_deg=laser_step_deg, noise=p.laser_noise_m)
        self.encoders = Encoders(self.world, noise_v=p.encoder_noise_v, noise_w=p.encoder_noise_w)
        self._odometry = (0.0, 0.0)

    def reset(
        self, robot: tuple[float, float, float] = (0.0, 0.0, 0.0), marker: tuple[float, float] = (0.8, 0.0)
    ) -> None:
        """Put the robot at (x, y, yaw) and the marker at (x, y), both at rest."""
        self.world.reset(robot, marker)
        self._odometry = (0.0, 0.0)

    def get_state(self) -> dict[str, Any]:
        """The world, the sensors' noise generator and the last odometry (see ``expnet.core.state``)."""
        return {"world": self.world.get_state(), "rng": rng_state(self.rng), "odometry": list(self._odometry)}

    def set_state(self, state: Any, where: str = "robot") -> None:
        FIELDS.keys(state, {"world", "rng", "odometry"}, where)
        odometry = FIELDS.numbers(state["odometry"], f"{where}.odometry", 2)
        self.world.set_state(state["world"], f"{where}.world")
        set_rng_state(self.rng, state["rng"], f"{where}.rng")
        self._odometry = (odometry[0], odometry[1])

    def sense(self) -> Frame:
        return Frame(
            image=self.camera.render(self.rng),
            break_beam=self.break_beam.read(),
            scan=self.laser.read(self.rng),
            odometry=self._odometry,
            time=self.world.time,
            plain=self.camera.plain,
        )

    def act(self, v: float, w: float) -> None:
        self.world.command(v, w)
        self.world.step()
        self._odometry = self.encoders.read(self.rng)

    def pause(self) -> None:
        self.world.stop()
        self._odometry = (0.0, 0.0)

    def close(self) -> None:
        """Release the renderer (MuJoCo's OpenGL context, when ``renderer="mujoco"``)."""
        self.camera.close()
