"""The simulated Pioneer 3-DX on MuJoCo: world, camera, sensors, experimenter and a Gymnasium env.

Importing this package registers the Gymnasium environment ``expnet/Pioneer-v0``. On a machine with
no display, MuJoCo's optional OpenGL renderer is pointed at headless EGL unless ``MUJOCO_GL`` says
otherwise (it must be chosen before MuJoCo is first imported).
"""

from __future__ import annotations

import os

if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

try:
    import cv2  # noqa: F401
    import mujoco  # noqa: F401
except ImportError as err:  # pragma: no cover - depends on the installation
    from expnet.core.errors import ExpnetError

    raise ExpnetError(f"expnet.sim needs MuJoCo and OpenCV ({err}): pip install 'expnet[sim]'") from None

from expnet.sim.pioneer import SimPioneer
from expnet.sim.world import World

__all__ = ["SimPioneer", "World"]


def _register() -> None:
    try:
        import gymnasium
    except ImportError:  # pragma: no cover - gymnasium is part of the 'sim' extra
        return
    if "expnet/Pioneer-v0" not in gymnasium.registry:
        gymnasium.register(
            id="expnet/Pioneer-v0", entry_point="expnet.sim.env:PioneerEnv", max_episode_steps=3000
        )


_register()
