"""Our renderer of the webcam: the scene's known geometry projected and rasterised with OpenCV.

``ProjectionRenderer`` projects the floor plane, boxes and cylinders (with the model's own colours)
through the pinhole model and fills them with OpenCV: flat Lambert shading, painter's order,
near-plane clipping, then sensor noise. It needs no OpenGL; a test holds it to MuJoCo's own renderer
(``expnet.sim.camera.mujoco``) within 3 px of blob centroid.

The per-face geometry of a frame (about a hundred faces: move into camera coordinates, test facing,
shade, project) is one compiled loop (``project_faces``, numba); Python orders the few visible geoms
and calls ``cv2.fillConvexPoly`` once per visible face.
"""

from __future__ import annotations

import math

import cv2
import mujoco
import numpy as np
from numpy.typing import NDArray

from expnet.core.params import Params
from expnet.robot.protocol import Plain
from expnet.sim.camera.faces import (
    NEAR,
    SHIFT,
    SHOWN,
    box_faces,
    cylinder_faces,
    project_faces,
    summarise_plain,
)
from expnet.sim.camera.pinhole import HEIGHT, WIDTH, Pinhole, camera_frame
from expnet.sim.world import World


class _Visible:
    """One convex geom as the camera sees it: its shown faces, and what the painter's order needs.

    The plane test reads the frame's buffers of ``ProjectionRenderer`` (camera coordinates), and
    computes the geom's corners only when two geoms' screen boxes overlap.
    """

    def __init__(self, renderer: ProjectionRenderer, g: int, faces: list[int]) -> None:
        self.renderer, self.geom, self.faces = renderer, g, faces
        self.depth = float(renderer._depth[g])
        self.plane = renderer._plane[g]
        self.box = renderer._box[g].tolist()  # screen bounds, px
        self._corners: NDArray[np.float64] | None = None

    def overlaps(self, other: _Visible) -> bool:
        a, b = self.box, other.box
        return bool(a[0] <= b[2] and b[0] <= a[2] and a[1] <= b[3] and b[1] <= a[3])

    def corners(self) -> NDArray[np.float64]:
        """All of the geom's vertices in camera coordinates."""
        if self._corners is None:
            r, g = self.renderer, self.geom
            self._corners = r._corners[g] @ r._to_camera[g].T + r._offset[g]
        return self._corners

    def in_front_of(self, other: _Visible) -> bool:
        """True when all of self lies on the camera's side of one of other's shown faces' planes."""
        if other.plane:
            return True
        r = self.renderer
        normals, points = r._normal[other.faces], r._cam[other.faces, 0]
        side = np.einsum("fvi,fi->fv", self.corners()[None, :, :] - points[:, None, :], normals)
        return bool((side >= -1e-9).all(axis=1).any())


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
        plain_below: a fixed solid (a wall) whose noisy pixels stay below this saturation is plain.

    After each ``render``, ``plain`` says where the image is plain (``expnet.robot.protocol.Plain``):
    the box round every solid drawn that is not plain (2 px wider each way than their projected
    faces: whatever moves, and fixed solids of saturated colours), and the most saturated pixel that
    the plain colours outside it can give under any window of the noise bank: the floor's, the fixed
    plain solids' and, when the floor does not fill the image, the background's beyond it, each
    worked out once per colour by OpenCV itself. Nothing here decides what perception finds: a
    detector looks inside the box alone only when no pixel outside it can reach its least saturation.
    """

    def __init__(
        self,
        world: World,
        camera: str = "webcam",
        noise: float = Params.camera_noise,
        seed: int = 0,
        plain_below: int = Params.min_saturation,
    ) -> None:
        m = world.model
        self.world = world
        self.cam_id = m.camera(camera).id
        self.pinhole = Pinhole.from_model(m, camera)
        self.light = np.array([-0.3, -0.2, 1.0]) / np.linalg.norm([-0.3, -0.2, 1.0])  # towards the sun
        faces: list[tuple[int, NDArray[np.float64], NDArray[np.float64]]] = []  # geom, vertices, normal
        extent = np.full((m.ngeom, 3), np.nan)  # half-extents of each drawn geom; NaN: a plane
        self.floor_rgb = np.array([128.0] * 3)
        for g in range(m.ngeom):
            kind, size = m.geom_type[g], m.geom_size[g]
            if kind == mujoco.mjtGeom.mjGEOM_PLANE:
                half = float(size[0]) or 50.0
                quad = np.array([[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]])
                faces.append((g, quad, np.array([0.0, 0.0, 1.0])))
                self.floor_rgb = m.geom_rgba[g, :3] * 255.0
            elif kind == mujoco.mjtGeom.mjGEOM_BOX:
                faces.extend((g, q, n) for q, n in zip(*box_faces(size), strict=True))
                extent[g] = size
            elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
                for quads, normals in cylinder_faces(*size[:2]):
                    faces.extend((g, q, n) for q, n in zip(quads, normals, strict=True))
                extent[g] = (size[0], size[0], size[1])
        width = max(len(v) for _, v, _ in faces)  # a cylinder's cap; other faces repeat a vertex
        self._extent = extent
        self._plane = (m.geom_type == mujoco.mjtGeom.mjGEOM_PLANE).tolist()
        self._geom = np.array([g for g, _, _ in faces], dtype=np.intp)
        self._face_geom = self._geom.tolist()
        self._count = np.array([len(v) for _, v, _ in faces], dtype=np.intp)
        self._vertices = np.array(
            [np.concatenate([v, v[-1:].repeat(width - len(v), 0)]) for _, v, _ in faces]
        )
        self._normals = np.array([n for _, _, n in faces])
        self._rgb = m.geom_rgba[self._geom, :3] * 255.0
        self._corners = {g: np.concatenate([v for h, v, _ in faces if h == g]) for g in set(self._face_geom)}
        F = len(faces)  # the kernel's outputs, reused every frame
        self._status = np.zeros(F, dtype=np.int8)
        self._cam = np.zeros((F, width, 3))
        self._polygon = np.zeros((F, width + 1, 2), dtype=np.int32)
        self._npoly = np.zeros(F, dtype=np.intp)
        self._shade = np.zeros((F, 3))
        self._normal = np.zeros((F, 3))
        self._box = np.zeros((m.ngeom, 4))
        self._depth = np.zeros(m.ngeom)
        self._to_camera = np.zeros((m.ngeom, 3, 3))
        self._offset = np.zeros((m.ngeom, 3))
        self._radius = np.linalg.norm(m.geom_size, axis=1)
        self._always = m.geom_type == mujoco.mjtGeom.mjGEOM_PLANE
        half_w, half_h = (WIDTH / 2 + 1) / self.pinhole.f, (HEIGHT / 2 + 1) / self.pinhole.f
        self._frustum = ((half_w, math.hypot(1.0, half_w)), (half_h, math.hypot(1.0, half_h)))
        self._background = np.full((HEIGHT, WIDTH, 3), np.clip(self.floor_rgb * 0.55, 0, 255), dtype=np.uint8)
        rng = np.random.default_rng(seed)
        pad = 16
        shape = (4, HEIGHT + pad, WIDTH + pad, 3)
        bank = rng.normal(0.0, noise, size=shape) if noise > 0 else np.zeros(shape)
        self._noise_up = np.clip(bank, 0, 255).astype(np.uint8)
        self._noise_down = np.clip(-bank, 0, 255).astype(np.uint8)
        self._pad = pad
        self._saturation: dict[tuple[int, ...], int] = {}  # a plain colour's most saturated noisy pixel
        self._plain_below = plain_below
        fixed = m.body_weldid[m.geom_bodyid] == 0  # welded to the world: never moves, nor its shading
        self._face_plane = m.geom_type[self._geom] == mujoco.mjtGeom.mjGEOM_PLANE
        self._face_fixed = fixed[self._geom]
        self._face_bound = np.full(len(faces), -1)  # a fixed face's plain bound, once it was shown
        self._unbounded = self._face_fixed.copy()  # fixed faces not shown yet: their bound unknown
        self._face_plain = np.zeros(len(faces), dtype=bool)  # fixed faces known to be plain
        self._boxable = ~self._face_plane  # solid faces not known to be plain
        self.plain: Plain | None = None
        """Where the last image is plain (see the class's docstring)."""

    def render(self, rng: np.random.Generator | None = None) -> NDArray[np.uint8]:
        """The current camera image, 240×320×3 RGB uint8; ``rng`` picks the noise window."""
        d = self.world.data
        origin, R = camera_frame(d, self.cam_id)
        image = self._background.copy()  # beyond the floor's edge
        xmat = d.geom_xmat.reshape(-1, 3, 3)
        np.matmul(R, xmat, out=self._to_camera)  # each geom's frame → camera axes
        np.matmul(d.geom_xpos - origin, R.T, out=self._offset)  # each geom's origin, camera coordinates
        light = np.einsum("gji,j->gi", xmat, self.light)  # the light in each geom's frame
        p = self.pinhole
        project_faces(
            self._vertices, self._count, self._geom, self._normals, self._rgb, self._extent,
            self._in_frustum(origin, R), self._to_camera, self._offset, light,
            p.f, p.width / 2.0 - 0.5, p.height / 2.0 - 0.5, self._status, self._cam, self._polygon,
            self._npoly, self._shade, self._normal, self._box, self._depth,
        )  # fmt: skip
        by_geom: dict[int, list[int]] = {}
        for j in np.flatnonzero(self._status).tolist():
            by_geom.setdefault(self._face_geom[j], []).append(j)
        colours, npoly, polygon = self._shade.tolist(), self._npoly, self._polygon
        for visible in _painter_order([_Visible(self, g, faces) for g, faces in by_geom.items()]):
            # a convex geom's front faces never overlap each other: any order among them is right
            for j in visible.faces:
                cv2.fillConvexPoly(
                    image, polygon[j, : npoly[j]], colours[j], lineType=cv2.LINE_8, shift=SHIFT
                )
        self.plain = self._plain()
        return self._add_noise(image, rng)

    def _plain(self) -> Plain:
        """The frame's ``Plain``: the box round the solids drawn that are not plain, and the plain
        colours' bound (``summarise_plain``; a fixed face's bound is worked out when first shown)."""
        args = (self._status, self._geom, self._box, self._polygon, self._npoly)
        masks = (self._boxable, self._face_plain, self._face_plane, self._unbounded, self._face_bound)
        u0, v0, u1, v1, saturation, covered, pending = summarise_plain(*args, *masks, WIDTH, HEIGHT)
        if pending:  # fixed faces shown for the first time: their colours' bounds, once
            new = (self._status == SHOWN) & self._unbounded
            for j in np.flatnonzero(new).tolist():
                self._face_bound[j] = self._plain_saturation(self._shade[j])
                self._face_plain[j] = self._face_plane[j] or self._face_bound[j] < self._plain_below
            self._unbounded &= ~new
            self._boxable[:] = ~self._face_plane & ~self._face_plain
            return self._plain()
        box = (0, 0, 0, 0)
        if u1 >= u0:  # a solid to box (else the bounds are still ±∞)
            left, top = max(0, math.floor(u0) - 2), max(0, math.floor(v0) - 2)
            right, bottom = min(WIDTH, math.ceil(u1) + 3), min(HEIGHT, math.ceil(v1) + 3)
            if right > left and bottom > top:
                box = (left, top, right - left, bottom - top)
        if not covered:  # the background shows beyond the floor
            saturation = max(saturation, self._plain_saturation(self._background[0, 0]))
        return Plain(box, max(saturation, 0))

    def _plain_saturation(self, colour: NDArray[np.float64] | NDArray[np.uint8]) -> int:
        """The highest OpenCV saturation of a pixel painted ``colour`` under any noise of the bank:
        the colour as ``fillConvexPoly`` rounds it, plus every pixel of the bank, through
        ``cv2.cvtColor`` (once per colour)."""
        dot = np.zeros((1, 1, 3), dtype=np.uint8)
        cv2.rectangle(dot, (0, 0), (0, 0), [float(c) for c in colour], thickness=-1)
        key = tuple(dot[0, 0].tolist())
        if key not in self._saturation:
            pixels = np.empty((self._noise_up[..., 0].size, 1, 3), dtype=np.uint8)
            pixels[:] = dot
            cv2.add(pixels, self._noise_up.reshape(-1, 1, 3), dst=pixels)
            cv2.subtract(pixels, self._noise_down.reshape(-1, 1, 3), dst=pixels)
            self._saturation[key] = int(cv2.cvtColor(pixels, cv2.COLOR_RGB2HSV)[..., 1].max())
        return self._saturation[key]

    def _in_frustum(self, origin: NDArray[np.float64], R: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Per geom, whether its bounding sphere may be in view: a cheap, conservative first cull."""
        centres = (self.world.data.geom_xpos - origin) @ R.T
        r = self._radius
        z = centres[:, 2]
        (half_w, norm_w), (half_h, norm_h) = self._frustum
        # distance from the centre to each side plane of the frustum (planes through the origin)
        side = [
            (np.abs(centres[:, 0]) - half_w * z) / norm_w,
            (np.abs(centres[:, 1]) - half_h * z) / norm_h,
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
