"""Colour-blob perception (§3.2.1, Table 4): the largest patch of the feature hue → (detected, x, y).

The image is converted to HSV, pixels within ``hue_tolerance`` of the feature hue and above minimum
saturation and value are kept, and the largest 8-connected component of at least ``min_area`` pixels
gives the blob; its centroid is (x, y) in pixels (origin top-left, x right, y down). The same function
works on a real webcam frame (RGB, uint8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from expnet.core.params import Params
from expnet.robot.protocol import check_image


@dataclass(frozen=True)
class Blob:
    """The detected feature: whether there is one, its centroid (pixels) and its area (pixels)."""

    detected: bool
    x: float
    y: float
    area: int
    bbox: tuple[int, int, int, int] = (0, 0, 0, 0)  # left, top, width, height


NO_BLOB = Blob(False, float("nan"), float("nan"), 0)


@dataclass(frozen=True)
class BlobDetector:
    """Hue segmentation with Table 4's parameters (defaults: ``Params``'s).

    Attributes:
        hue: feature hue in degrees on a 0–360 wheel (Table 4: 214°; OpenCV's scale is half that).
        hue_tolerance: accepted distance from ``hue``, degrees.
        min_saturation: minimum saturation, 0–255, so that grey floor pixels never count.
        min_value: minimum value (brightness), 0–255.
        min_area: Table 4's minimum feature size F_min, pixels.
    """

    hue: float = Params.feature_hue
    hue_tolerance: float = Params.hue_tolerance
    min_saturation: int = Params.min_saturation
    min_value: int = Params.min_value
    min_area: int = Params.min_feature_size

    @classmethod
    def from_params(cls, params: Params) -> BlobDetector:
        return cls(
            hue=params.feature_hue,
            hue_tolerance=params.hue_tolerance,
            min_saturation=params.min_saturation,
            min_value=params.min_value,
            min_area=params.min_feature_size,
        )

    def mask(self, image: NDArray[np.uint8]) -> NDArray[np.uint8]:
        """255 where a pixel has the feature's colour, else 0.

        Exactly: hue within ``hue_tolerance`` degrees of ``hue`` (the hue computed from the pixel's
        RGB, not OpenCV's 8-bit hue, which is rounded to 2° steps), saturation ≥ ``min_saturation``
        and value ≥ ``min_value`` (OpenCV's 8-bit HSV). OpenCV's hue decides every pixel whose 2° step
        lies wholly inside or outside the window; only pixels in the steps at its two edges have
        their hue computed (``hue_degrees``).
        """
        check_image(image)
        hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV)
        # OpenCV's hue u (0–179) stands for hues within 1° of 2u (plus a little for its float error)
        low, high = self.hue - self.hue_tolerance, self.hue + self.hue_tolerance
        slack = 1.05
        inside = self._hue_units(hsv, math.ceil((low + slack) / 2), math.floor((high - slack) / 2))
        near = self._hue_units(hsv, math.ceil((low - slack) / 2), math.floor((high + slack) / 2))
        edge = cv2.findNonZero(cv2.subtract(near, inside))
        if edge is not None:
            cols, rows = edge.reshape(-1, 2).T
            distance = hue_distance(hue_degrees(image[rows, cols]), self.hue)
            keep = distance <= self.hue_tolerance
            inside[rows[keep], cols[keep]] = 255
        return inside

    def _hue_units(self, hsv: NDArray[np.uint8], first: int, last: int) -> NDArray[np.uint8]:
        """255 where OpenCV's hue lies in first..last (units of 2°, taken round the circle of 180)
        and saturation and value reach their minimums."""
        out = np.zeros(hsv.shape[:2], dtype=np.uint8)
        if last < first:
            return out
        if last - first >= 179:
            first, last = 0, 179
        lo, hi = first % 180, last % 180
        spans = [(lo, hi)] if lo <= hi else [(lo, 179), (0, hi)]
        for a, b in spans:
            part = cv2.inRange(hsv, (a, self.min_saturation, self.min_value), (b, 255, 255))
            out = np.asarray(cv2.bitwise_or(out, part), dtype=np.uint8)
        return out

    def detect(self, image: NDArray[np.uint8]) -> Blob:
        """The largest blob of the feature hue, or ``NO_BLOB`` if none reaches ``min_area``."""
        mask = self.mask(image)
        # Fast path, exact: with one 8-connected component, the mask's own moments are the blob's.
        # (RETR_CCOMP puts every component's outer border at the top level, even inside a hole.)
        contours, hierarchy = cv2.findContours(mask, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)
        if not contours:
            return NO_BLOB
        if int((hierarchy[0, :, 3] < 0).sum()) == 1:
            m = cv2.moments(mask, binaryImage=True)
            area = round(m["m00"])
            if area < self.min_area:
                return NO_BLOB
            outer = int(np.flatnonzero(hierarchy[0, :, 3] < 0)[0])
            left, top, width, height = cv2.boundingRect(contours[outer])
            return Blob(True, m["m10"] / m["m00"], m["m01"] / m["m00"], area, (left, top, width, height))
        n, _, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
        if n <= 1:
            return NO_BLOB
        areas = stats[1:, cv2.CC_STAT_AREA]
        best = int(np.argmax(areas)) + 1
        area = int(stats[best, cv2.CC_STAT_AREA])
        if area < self.min_area:
            return NO_BLOB
        x, y = centroids[best]
        left, top, width, height = (int(v) for v in stats[best, :4])
        return Blob(True, float(x), float(y), area, (left, top, width, height))

    def sensation(self, image: NDArray[np.uint8], haptic: bool) -> dict[str, bool | float]:
        """The Pioneer's experience elements (Table 1) from a camera frame and the break-beam."""
        blob = self.detect(image)
        return {"detected": blob.detected, "x": blob.x, "y": blob.y, "haptic": bool(haptic)}


def hue_degrees(rgb: NDArray[np.uint8]) -> NDArray[np.float64]:
    """The HSV hue of RGB pixels (…, 3), degrees in [0, 360); 0 for greys (as OpenCV has it).

    h = 60 · ((g − b)/c mod 6) where r is the largest channel, 60 · ((b − r)/c + 2) where g is,
    60 · ((r − g)/c + 4) where b is, with c = max − min (OpenCV's order on ties).
    """
    r, g, b = (rgb[..., k].astype(np.float64) for k in range(3))
    top = np.maximum(np.maximum(r, g), b)
    c = top - np.minimum(np.minimum(r, g), b)
    with np.errstate(divide="ignore", invalid="ignore"):
        sector = np.where(
            top == r, ((g - b) / c) % 6.0, np.where(top == g, (b - r) / c + 2.0, (r - g) / c + 4.0)
        )
    return np.where(c > 0, 60.0 * sector, 0.0) % 360.0


def hue_distance(hues: NDArray[np.float64], hue: float) -> NDArray[np.float64]:
    """The distance round the colour wheel from each of ``hues`` to ``hue``, degrees in [0, 180]."""
    d = np.abs(np.asarray(hues, dtype=np.float64) - hue) % 360.0
    return np.minimum(d, 360.0 - d)
