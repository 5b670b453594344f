"""The webcam's pinhole model: MuJoCo camera intrinsics, and the camera's pose in the world."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

WIDTH, HEIGHT = 320, 240


@dataclass(frozen=True)
class Pinhole:
    """Intrinsics of a MuJoCo camera: fx = fy = H / (2 tan(fovy/2)), principal point at the centre."""

    width: int
    height: int
    f: float

    @classmethod
    def from_model(
        cls, model: mujoco.MjModel, camera: str, width: int = WIDTH, height: int = HEIGHT
    ) -> Pinhole:
        fovy = math.radians(float(model.cam_fovy[model.camera(camera).id]))
        return cls(width, height, height / (2.0 * math.tan(fovy / 2.0)))

    def project(self, points_cam: NDArray[np.float64]) -> NDArray[np.float64]:
        """Camera coordinates (x right, y down, z forward) → pixel coordinates (column, row).

        Pixel (0, 0) is the centre of the top-left pixel, as in OpenCV and in MuJoCo's images.
        """
        z = points_cam[..., 2:3]
        uv = self.f * points_cam[..., :2] / z
        return uv + np.array([self.width / 2.0 - 0.5, self.height / 2.0 - 0.5])


def camera_frame(data: mujoco.MjData, cam_id: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(position, R) with R's rows the camera's right, down and forward axes in world coordinates."""
    xmat = data.cam_xmat[cam_id].reshape(3, 3)  # columns: camera x (right), y (up), z (backward)
    R = np.multiply(xmat.T, _FLIP, order="C")  # rows: right, down, forward
    return data.cam_xpos[cam_id].copy(), R


_FLIP = np.array([[1.0], [-1.0], [-1.0]])
