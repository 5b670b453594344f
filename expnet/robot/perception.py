"""Colour-blob perception (§3.2.1, Table 4): the largest patch of the feature hue → (detected, x, y).

The image is converted to HSV, pixels within ``hue_tolerance`` of the feature hue and above minimum
saturation and value are kept, and the largest 8-connected component of at least ``min_area`` pixels
gives the blob; its centroid is (x, y) in pixels (origin top-left, x right, y down). The same function
works on a real webcam frame (RGB, uint8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import cv2
import numpy as np
from numpy.typing import NDArray

from expnet.core.params import Params
from expnet.robot.protocol import Plain, check_image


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
class _Region:
    """The part of a frame that perception looks at, in RGB and in OpenCV's HSV (converted once for
    every hue), with its top-left pixel's place in the frame."""

    image: NDArray[np.uint8]
    hsv: NDArray[np.uint8]
    left: int
    top: int

    @classmethod
    def of(cls, image: NDArray[np.uint8], plain: Plain | None, min_saturation: int) -> _Region:
        """The whole ``image``, or only ``plain``'s box where no pixel outside it reaches
        ``min_saturation`` (so none outside can be of a feature's colour)."""
        left = top = 0
        if plain is not None and plain.saturation < min_saturation:
            left, top, width, height = plain.box
            image = image[top : top + height, left : left + width]
        hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV) if image.size else image
        return cls(image, np.asarray(hsv, dtype=np.uint8), left, top)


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

    def _near(self, hsv: NDArray[np.uint8]) -> NDArray[np.uint8]:
        """255 where OpenCV's hue, saturation and value may be the feature's (a superset of the mask)."""
        parts = [
            cv2.inRange(hsv, (a, self.min_saturation, self.min_value), (b, 255, 255))
            for a, b in self._windows[0]
        ]
        out = parts[0]
        for part in parts[1:]:  # a window across hue 0 is two spans
            out = cv2.bitwise_or(out, part)
        return np.asarray(out, dtype=np.uint8)

    def _exact(self, near: NDArray[np.uint8], image: NDArray[np.uint8], hsv: NDArray[np.uint8]) -> None:
        """Clear, in place, the pixels of ``near`` in the window's edge units whose exact hue lies
        outside it; the three arrays cover the same region.

        OpenCV's hue decides every pixel whose 2° step lies wholly inside or outside the window;
        only pixels in the steps at its two edges have their hue computed (``hue_degrees``)."""
        edges = cv2.LUT(np.ascontiguousarray(hsv[..., 0]), self._windows[1])
        on_edge = cv2.findNonZero(cv2.bitwise_and(edges, near))
        if on_edge is None:
            return
        cols, rows = on_edge.reshape(-1, 2).T
        far = hue_distance(hue_degrees(image[rows, cols]), self.hue) > self.hue_tolerance
        near[rows[far], cols[far]] = 0

    @cached_property
    def _windows(self) -> tuple[list[tuple[int, int]], NDArray[np.uint8]]:
        """OpenCV's hue units (2° each, 0–179) that may hold a feature pixel, as inclusive spans, and
        a lookup table marking the units at the window's edges (255), whose pixels are checked
        exactly. Unit u holds hues within 1° of 2u (a little more for OpenCV's float error)."""
        low, high, slack = self.hue - self.hue_tolerance, self.hue + self.hue_tolerance, 1.05
        first, last = math.ceil((low - slack) / 2), math.floor((high + slack) / 2)
        inner = range(math.ceil((low + slack) / 2), math.floor((high - slack) / 2) + 1)
        units = range(first, last + 1) if last - first < 179 else range(180)
        table = np.zeros(256, dtype=np.uint8)
        for u in units:
            if u not in inner:
                table[u % 180] = 255
        wanted = sorted({u % 180 for u in units})
        spans: list[tuple[int, int]] = []
        for u in wanted:  # runs of consecutive units (two when the window wraps round red)
            if spans and spans[-1][1] == u - 1:
                spans[-1] = (spans[-1][0], u)
            else:
                spans.append((u, u))
        return spans, table

    def detect(self, image: NDArray[np.uint8], *, checked: bool = False, plain: Plain | None = None) -> Blob:
        """The largest 8-connected blob of the feature's colour, or ``NO_BLOB`` if none reaches
        ``min_area``. Ties go to the blob met first in raster order.

        A pixel has the feature's colour when its hue lies within ``hue_tolerance`` degrees of
        ``hue`` (the hue computed from its RGB, not OpenCV's 8-bit hue, which is rounded to 2°
        steps), its saturation is at least ``min_saturation`` and its value at least ``min_value``
        (OpenCV's 8-bit HSV).

        Notes:
            Exact, and cheaper than the mask of the whole image: OpenCV's hue finds the components
            that may hold feature pixels (``_near``, a superset of the mask). Each blob lies within
            one of them, inside its bounding box, so only components whose box could hold
            ``min_area`` pixels are looked at, and the exact hue is computed within their boxes.
            ``checked``: the caller has refused bad images already (``check_image``).

            ``plain``: what a simulated camera knows of ``image`` (``expnet.robot.protocol.Plain``):
            where no pixel outside its box can reach ``min_saturation``, only the box is looked at,
            and the blob is the same, since every pixel of the feature's colour lies inside it.
        """
        if not checked:
            check_image(image)
        return self._find(_Region.of(image, plain, self.min_saturation))

    def _find(self, region: _Region) -> Blob:
        """``detect`` in ``region``, the blob's centroid in the frame's pixels."""
        if region.image.size == 0:
            return NO_BLOB
        near = self._near(region.hsv)
        best, rank = NO_BLOB, (0, 0, 0)
        for left, top, width, height in self._boxes(near):
            box = np.s_[top : top + height, left : left + width]
            mask = near[box].copy()
            self._exact(mask, region.image[box], region.hsv[box])
            blob, found = self._largest(mask, left + region.left, top + region.top)
            if found > rank:
                best, rank = blob, found
        return best

    def _boxes(self, mask: NDArray[np.uint8]) -> list[tuple[int, int, int, int]]:
        """The bounding boxes (left, top, width, height) of the mask's 8-connected components that
        could hold ``min_area`` pixels: each component's outer border is a top-level contour
        (``RETR_CCOMP``)."""
        contours, hierarchy = cv2.findContours(mask, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)
        boxes = []
        for contour, h in zip(contours, hierarchy[0] if contours else (), strict=True):
            if h[3] < 0:
                left, top, width, height = cv2.boundingRect(contour)
                if width * height >= self.min_area:
                    boxes.append((left, top, width, height))
        return boxes

    def _largest(self, mask: NDArray[np.uint8], left: int, top: int) -> tuple[Blob, tuple[int, int, int]]:
        """The largest component of ``mask`` (a region whose top-left pixel is at (left, top) in
        the image) of at least ``min_area`` pixels, with its rank: (area, −row, −column of its first
        pixel in raster order); ``NO_BLOB`` and (0, 0, 0) if none."""
        contours, hierarchy = cv2.findContours(mask, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)
        outer = [c for c, h in zip(contours, hierarchy[0] if contours else (), strict=True) if h[3] < 0]
        best, rank = NO_BLOB, (0, 0, 0)
        for contour in outer:
            x0, y0, width, height = cv2.boundingRect(contour)
            if width * height < self.min_area:
                continue
            box = mask[y0 : y0 + height, x0 : x0 + width]
            if len(outer) > 1:  # keep only this component's pixels
                _, labels = cv2.connectedComponents(box, connectivity=8)
                start = contour[0, 0]  # a pixel of this component: its border's first point
                box = (labels == labels[start[1] - y0, start[0] - x0]).astype(np.uint8)
            m = cv2.moments(box, binaryImage=True)  # sums of pixel coordinates: exact integers
            area = round(m["m00"])
            if area < self.min_area:
                continue
            x0, y0 = x0 + left, y0 + top  # in the image
            # the centroid as sums over the image's own coordinates, as cv2.moments of the image has it
            x, y = (m["m10"] + x0 * m["m00"]) / m["m00"], (m["m01"] + y0 * m["m00"]) / m["m00"]
            found = (area, -int(contour[0, 0, 1]) - top, -int(contour[0, 0, 0]) - left)
            if found > rank:
                best, rank = Blob(True, x, y, area, (x0, y0, width, height)), found
        return best, rank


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


@dataclass(frozen=True)
class Vision:
    """What the camera gives a sensation: for each hue, its largest blob's (detected, x, y).

    The paper's robot sees one hue, whose elements are ``detected``, ``x`` and ``y``
    (``Vision.of(detector)``); a robot that tells several objects apart by their hues names each, and
    hue ``name``'s elements are ``name_detected``, ``name_x`` and ``name_y``.

    Examples:
        >>> Vision.of(BlobDetector()).elements
        ('detected', 'x', 'y')
        >>> Vision((("blue", BlobDetector()), ("red", BlobDetector(hue=2.0)))).elements
        ('blue_detected', 'blue_x', 'blue_y', 'red_detected', 'red_x', 'red_y')
    """

    hues: tuple[tuple[str, BlobDetector], ...]

    @classmethod
    def of(cls, detector: BlobDetector) -> Vision:
        """The paper's vision: one unnamed hue."""
        return cls((("", detector),))

    @cached_property
    def elements(self) -> tuple[str, ...]:
        """The sensation's visual element names, three per hue, in order."""
        return tuple(
            f"{name}_{key}" if name else key for name, _ in self.hues for key in ("detected", "x", "y")
        )

    def look(
        self, image: NDArray[np.uint8], *, checked: bool = False, plain: Plain | None = None
    ) -> tuple[Blob, ...]:
        """Each hue's blob in ``image`` (``BlobDetector.detect``; the image converted to HSV once)."""
        if not checked:
            check_image(image)
        region = _Region.of(image, plain, min(detector.min_saturation for _, detector in self.hues))
        return tuple(detector._find(region) for _, detector in self.hues)

    def sensation(self, blobs: tuple[Blob, ...], haptic: bool = False) -> dict[str, bool | float]:
        """The sensation of one blob per hue and a break-beam reading.

        >>> Vision.of(BlobDetector()).sensation((Blob(True, 1.0, 2.0, 600),))
        {'detected': True, 'x': 1.0, 'y': 2.0, 'haptic': False}
        """
        values = (v for b in blobs for v in (b.detected, b.x, b.y))
        sensation: dict[str, bool | float] = dict(zip(self.elements, values, strict=True))
        sensation["haptic"] = haptic
        return sensation

    def detector(self, name: str) -> BlobDetector:
        """The detector of hue ``name``."""
        for hue, detector in self.hues:
            if hue == name:
                return detector
        raise KeyError(name)
