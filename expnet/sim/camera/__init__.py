"""The webcam: a pinhole model of the MuJoCo camera and two renderers.

``ProjectionRenderer`` (the default, ``projection.py``) projects the scene's known geometry through
the pinhole model and rasterises it with OpenCV. ``MujocoRenderer`` (``mujoco.py``) wraps MuJoCo's own
OpenGL renderer, imported only when asked for; a test holds both to the same blob centroid.
"""

from __future__ import annotations

from typing import Any

from expnet.core.errors import ExpnetError
from expnet.sim.camera.pinhole import HEIGHT, WIDTH, Pinhole, camera_frame
from expnet.sim.camera.projection import ProjectionRenderer
from expnet.sim.world import World

__all__ = ["HEIGHT", "WIDTH", "Pinhole", "ProjectionRenderer", "camera_frame", "make_renderer"]

RENDERERS = ("projection", "mujoco")


def make_renderer(world: World, kind: str = "projection", **options: Any) -> Any:
    """A renderer by name: ``"projection"`` (default, fast) or ``"mujoco"`` (OpenGL)."""
    if kind == "projection":
        return ProjectionRenderer(world, **options)
    if kind == "mujoco":
        from expnet.sim.camera.mujoco import MujocoRenderer

        return MujocoRenderer(world, **options)
    raise ExpnetError(f"unknown renderer {kind!r}; expected one of {', '.join(RENDERERS)}")
