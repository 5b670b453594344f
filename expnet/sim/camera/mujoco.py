"""MuJoCo's own OpenGL renderer of the webcam, for comparison with ours (needs an OpenGL context)."""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from expnet.sim.camera.pinhole import HEIGHT, WIDTH, Pinhole
from expnet.sim.world import World


class MujocoRenderer:
    """MuJoCo's own OpenGL renderer of the webcam (needs an OpenGL context, e.g. ``MUJOCO_GL=egl``)."""

    def __init__(self, world: World, camera: str = "webcam") -> None:
        self.world = world
        self.camera = camera
        self.pinhole = Pinhole.from_model(world.model, camera)
        self._renderer = mujoco.Renderer(world.model, HEIGHT, WIDTH)
        self._option = mujoco.MjvOption()
        self._option.geomgroup[:4] = 1  # the floor is in group 3
        self._option.sitegroup[:] = 0
        self.plain = None  # OpenGL's image: nothing known of where it is plain

    def render(self, rng: np.random.Generator | None = None) -> NDArray[np.uint8]:
        self._renderer.update_scene(self.world.data, self.camera, scene_option=self._option)
        return self._renderer.render().copy()

    def close(self) -> None:
        self._renderer.close()
