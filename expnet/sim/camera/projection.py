"""Our renderer of the webcam: the scene's known geometry projected and rasterised with OpenCV.

``ProjectionRenderer`` projects the floor plane, boxes and cylinders (with the model's own colours)
through the pinhole model and fills them with OpenCV: flat Lambert shading, painter's order,
near-plane clipping, then sensor noise. It needs no OpenGL; a test holds it to MuJoCo's own renderer
(``expnet.sim.camera.mujoco``) within 3 px of blob centroid.
"""

from __future__ import annotations

import math

import cv2
import mujoco
import numpy as np
from numpy.typing import NDArray

from expnet.core.params import Params
from expnet.sim.camera.pinhole import HEIGHT, WIDTH, Pinhole, camera_frame
from expnet.sim.world import World

NEAR = 0.02  # m
_SHIFT = 4  # sub-pixel bits for cv2.fillConvexPoly
_CYLINDER_SIDES = 24


def _box_faces(size: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The 6 faces of a box (4 corners each, geom frame) and their outward normals."""
    sx, sy, sz = size
    faces, normals = [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            n = np.zeros(3)
            n[axis] = sign
            u, v = [a for a in range(3) if a != axis]
            quad = []
            for cu, cv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = np.zeros(3)
                p[axis] = sign
                p[u], p[v] = cu, cv
                quad.append(p * (sx, sy, sz))
            faces.append(quad)
            normals.append(n)
    return np.array(faces), np.array(normals)


def _cylinder_faces(radius: float, half: float) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Side quads and the two caps of a cylinder along z (geom frame), with outward normals."""
    a = np.linspace(0.0, 2.0 * math.pi, _CYLINDER_SIDES, endpoint=False)
    ring = np.stack([radius * np.cos(a), radius * np.sin(a)], axis=1)
    faces, normals = [], []
    for i in range(_CYLINDER_SIDES):
        j = (i + 1) % _CYLINDER_SIDES
        (x0, y0), (x1, y1) = ring[i], ring[j]
        faces.append(np.array([[x0, y0, -half], [x1, y1, -half], [x1, y1, half], [x0, y0, half]]))
        mid = a[i] + math.pi / _CYLINDER_SIDES
        normals.append([math.cos(mid), math.sin(mid), 0.0])
    caps = [np.column_stack([ring, np.full(_CYLINDER_SIDES, sign * half)]) for sign in (1.0, -1.0)]
    return [(np.array(faces), np.array(normals)), (np.array(caps), np.array([[0, 0, 1.0], [0, 0, -1.0]]))]


def _clip_near(poly: NDArray[np.float64]) -> NDArray[np.float64]:
    """Sutherland–Hodgman clip of a convex polygon (camera coordinates) to z ≥ NEAR."""
    out = []
    n = len(poly)
    for i in range(n):
        p, q = poly[i], poly[(i + 1) % n]
        p_in, q_in = p[2] >= NEAR, q[2] >= NEAR
        if p_in:
            out.append(p)
        if p_in != q_in:
            t = (NEAR - p[2]) / (q[2] - p[2])
            out.append(p + t * (q - p))
    return np.array(out) if out else np.empty((0, 3))


def _in_view(uv: NDArray[np.float64]) -> NDArray[np.bool_]:
    """For polygons (F, V, 2) in pixels: False where a polygon lies wholly beside the image."""
    u, v = uv[..., 0], uv[..., 1]
    outside = (u < -1).all(1) | (u > WIDTH).all(1) | (v < -1).all(1) | (v > HEIGHT).all(1)
    return np.logical_not(outside)


class _Visible:
    """One convex geom as the camera sees it: its front faces, projected, and what ordering needs."""

    def __init__(self, depth: float, plane: bool) -> None:
        self.depth = depth
        self.plane = plane
        self.vertices: list[NDArray[np.float64]] = []
        self.normals: list[NDArray[np.float64]] = []
        self.points: list[NDArray[np.float64]] = []
        self.polygons: list[NDArray[np.int32]] = []
        self.colours: list[list[float]] = []
        self.box = np.array([math.inf, math.inf, -math.inf, -math.inf])  # screen bounds

    def add(
        self,
        vertices: NDArray[np.float64],
        normals: NDArray[np.float64],
        points: NDArray[np.float64],
        polygons: list[NDArray[np.float64]],
        colours: list[NDArray[np.float64]],
    ) -> None:
        """Add front faces: all vertices (world), face normals and points, projected polygons (uv)."""
        self.vertices.append(vertices.reshape(-1, 3))
        self.normals.append(normals)
        self.points.append(points)
        for uv, colour in zip(polygons, colours, strict=True):
            self.box[:2] = np.minimum(self.box[:2], uv.min(axis=0))
            self.box[2:] = np.maximum(self.box[2:], uv.max(axis=0))
            self.polygons.append(np.round(uv * (1 << _SHIFT)).astype(np.int32))
            self.colours.append(colour.tolist())

    def overlaps(self, other: _Visible) -> bool:
        a, b = self.box, other.box
        return bool(a[0] <= b[2] and b[0] <= a[2] and a[1] <= b[3] and b[1] <= a[3])

    def in_front_of(self, other: _Visible) -> bool:
        """True when all of self lies on the camera's side of one of other's front-face planes."""
        if other.plane:
            return True
        mine = np.concatenate(self.vertices)
        for normals, points in zip(other.normals, other.points, strict=True):
            side = np.einsum("fvi,fi->fv", mine[None, :, :] - points[:, None, :], normals)
            if (side >= -1e-9).all(axis=1).any():
                return True
        return False


def _painter_order(geoms: list[_Visible]) -> list[_Visible]:
    """Far to near: by nearest-point depth, then corrected so that no geom is drawn after one that it
    occludes (Newell's plane test: a geom wholly on the camera's side of one of another's front faces
    is in front of it). Exact for convex geoms that do not interpenetrate; only geoms whose screen
    bounds overlap are compared."""
    order = sorted(geoms, key=lambda v: -v.depth)
    for _ in range(len(order) ** 2):
        moved = False
        for a in range(len(order)):
            for b in range(a + 1, len(order)):
                first, later = order[a], order[b]
                if first.plane or not first.overlaps(later):
                    continue
                if first.in_front_of(later) and not later.in_front_of(first):
                    order.insert(b, order.pop(a))
                    moved = True
                    break
            if moved:
                break
        if not moved:
            break
    return order


class ProjectionRenderer:
    """Rasterise a ``World`` as seen from its webcam, with OpenCV.

    Args:
        world: the scene; its planes, boxes and cylinders are drawn in the model's colours (other
            geom types are not drawn; the Pioneer's caster sphere is never in view).
        camera: the MuJoCo camera's name.
        noise: standard deviation of the per-pixel sensor noise, in 8-bit levels (0 for none).
        seed: seeds the fixed bank of noise images; each frame takes a random window of it.
    """

    def __init__(
        self, world: World, camera: str = "webcam", noise: float = Params.camera_noise, seed: int = 0
    ) -> None:
        m = world.model
        self.world = world
        self.cam_id = m.camera(camera).id
        self.pinhole = Pinhole.from_model(m, camera)
        self.light = np.array([-0.3, -0.2, 1.0]) / np.linalg.norm([-0.3, -0.2, 1.0])  # towards the sun
        # (geom id, faces (F, V, 3) in the geom's frame, outward normals (F, 3), RGB 0–255, half-extents
        # of its bounding box, or None for a plane)
        self._faces: list[
            tuple[
                int, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None
            ]
        ] = []
        self.floor_rgb = np.array([128.0] * 3)
        for g in range(m.ngeom):
            kind, size, rgb = m.geom_type[g], m.geom_size[g], m.geom_rgba[g, :3] * 255.0
            if kind == mujoco.mjtGeom.mjGEOM_PLANE:
                half = float(size[0]) or 50.0
                quad = np.array([[[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]]])
                self._faces.append((g, quad, np.array([[0.0, 0.0, 1.0]]), rgb, None))
                self.floor_rgb = rgb
            elif kind == mujoco.mjtGeom.mjGEOM_BOX:
                self._faces.append((g, *_box_faces(size), rgb, size.copy()))
            elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
                extent = np.array([size[0], size[0], size[1]])
                self._faces.extend((g, f, n, rgb, extent) for f, n in _cylinder_faces(*size[:2]))
        self._radius = np.linalg.norm(m.geom_size, axis=1)
        self._always = m.geom_type == mujoco.mjtGeom.mjGEOM_PLANE
        rng = np.random.default_rng(seed)
        pad = 16
        shape = (4, HEIGHT + pad, WIDTH + pad, 3)
        bank = rng.normal(0.0, noise, size=shape) if noise > 0 else np.zeros(shape)
        self._noise_up = np.clip(bank, 0, 255).astype(np.uint8)
        self._noise_down = np.clip(-bank, 0, 255).astype(np.uint8)
        self._pad = pad

    def render(self, rng: np.random.Generator | None = None) -> NDArray[np.uint8]:
        """The current camera image, 240×320×3 RGB uint8; ``rng`` picks the noise window."""
        d = self.world.data
        origin, R = camera_frame(d, self.cam_id)
        image = np.empty((HEIGHT, WIDTH, 3), dtype=np.uint8)
        image[:] = np.clip(self.floor_rgb * 0.55, 0, 255).astype(np.uint8)  # beyond the floor's edge
        geoms: dict[int, _Visible] = {}
        seen = self._in_frustum(origin, R)
        for g, faces, normals, rgb, extent in self._faces:
            if not seen[g]:
                continue
            xm = d.geom_xmat[g].reshape(3, 3)
            world_faces = faces @ xm.T + d.geom_xpos[g]
            world_normals = normals @ xm.T
            facing = np.einsum("fi,fi->f", world_normals, world_faces[:, 0] - origin) < 0.0
            if not facing.any():
                continue
            cam = (world_faces[facing] - origin) @ R.T
            keep = (cam[..., 2] >= NEAR).any(axis=1)
            if not keep.any():
                continue
            lambert = np.clip(world_normals[facing] @ self.light, 0.0, 1.0)
            colours = np.clip(rgb * (0.55 + 0.45 * lambert)[:, None], 0, 255)
            full = (cam[..., 2] >= NEAR).all(axis=1)
            uv = self.pinhole.project(cam[full])
            polygons = [p for p, c in zip(uv, _in_view(uv), strict=True) if c]
            shades = [c for c, inside in zip(colours[full], _in_view(uv), strict=True) if inside]
            for k in np.flatnonzero(keep & ~full):  # faces crossing the near plane
                poly = _clip_near(cam[k])
                if len(poly) >= 3:
                    clipped = np.clip(self.pinhole.project(poly), -1e6, 1e6)  # keep int32 valid
                    if _in_view(clipped[None])[0]:
                        polygons.append(clipped)
                        shades.append(colours[k])
            if not polygons:
                continue
            if g not in geoms:
                if extent is None:
                    depth = math.inf  # planes (the floor) are drawn first, under everything
                else:  # first guess of the painter's order: the geom's nearest point to the camera
                    local = (origin - d.geom_xpos[g]) @ xm
                    depth = float(np.linalg.norm(local - np.clip(local, -extent, extent)))
                geoms[g] = _Visible(depth, extent is None)
            geoms[g].add(world_faces, world_normals[facing], world_faces[facing][:, 0], polygons, shades)
        for visible in _painter_order(list(geoms.values())):
            # a convex geom's front faces never overlap each other: any order among them is right
            for pts, colour in zip(visible.polygons, visible.colours, strict=True):
                cv2.fillConvexPoly(image, pts, colour, lineType=cv2.LINE_8, shift=_SHIFT)
        return self._add_noise(image, rng)

    def _in_frustum(self, origin: NDArray[np.float64], R: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Per geom: may its bounding sphere be in view? (A cheap, conservative first cull.)"""
        centres = (self.world.data.geom_xpos - origin) @ R.T
        r = self._radius
        z = centres[:, 2]
        half_w, half_h = (WIDTH / 2 + 1) / self.pinhole.f, (HEIGHT / 2 + 1) / self.pinhole.f
        # distance from the centre to each side plane of the frustum (planes through the origin)
        side = [
            (np.abs(centres[:, 0]) - half_w * z) / math.hypot(1.0, half_w),
            (np.abs(centres[:, 1]) - half_h * z) / math.hypot(1.0, half_h),
        ]
        return self._always | ((z > NEAR - r) & (side[0] < r) & (side[1] < r))

    def _add_noise(self, image: NDArray[np.uint8], rng: np.random.Generator | None) -> NDArray[np.uint8]:
        if rng is None:
            k, dy, dx = 0, 0, 0
        else:
            k, dy, dx = int(rng.integers(4)), int(rng.integers(self._pad)), int(rng.integers(self._pad))
        window = np.s_[k, dy : dy + HEIGHT, dx : dx + WIDTH]
        cv2.add(image, self._noise_up[window], dst=image)
        cv2.subtract(image, self._noise_down[window], dst=image)
        return image

    def close(self) -> None:
        """Nothing to release (the renderer holds only arrays); here so that every renderer has it."""
