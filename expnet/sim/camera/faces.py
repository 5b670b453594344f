"""The scene's faces and the compiled per-face loop of ``ProjectionRenderer``
(``expnet.sim.camera.projection``).

``box_faces`` and ``cylinder_faces`` give a geom's faces in its own frame; ``project_faces`` (numba)
moves a frame's faces into camera coordinates, tests facing, shades and projects them, clipped at
the near plane; ``summarise_plain`` reads the frame's ``Plain`` from its outputs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from expnet.sim.camera.pinhole import HEIGHT, WIDTH

NEAR = 0.02  # m
SHIFT = 4  # sub-pixel bits for cv2.fillConvexPoly
CYLINDER_SIDES = 24


def box_faces(size: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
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


def cylinder_faces(radius: float, half: float) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Side quads and the two caps of a cylinder along z (geom frame), with outward normals."""
    a = np.linspace(0.0, 2.0 * math.pi, CYLINDER_SIDES, endpoint=False)
    ring = np.stack([radius * np.cos(a), radius * np.sin(a)], axis=1)
    faces, normals = [], []
    for i in range(CYLINDER_SIDES):
        j = (i + 1) % CYLINDER_SIDES
        (x0, y0), (x1, y1) = ring[i], ring[j]
        faces.append(np.array([[x0, y0, -half], [x1, y1, -half], [x1, y1, half], [x0, y0, half]]))
        mid = a[i] + math.pi / CYLINDER_SIDES
        normals.append([math.cos(mid), math.sin(mid), 0.0])
    caps = [np.column_stack([ring, np.full(CYLINDER_SIDES, sign * half)]) for sign in (1.0, -1.0)]
    return [(np.array(faces), np.array(normals)), (np.array(caps), np.array([[0, 0, 1.0], [0, 0, -1.0]]))]


HIDDEN, SHOWN = 0, 1  # a face's status in a frame: culled, or drawn


@njit(cache=True)
def project_faces(  # noqa: D417 (its arguments are described in groups)
    vertices: NDArray[np.float64],
    count: NDArray[np.intp],
    geom: NDArray[np.intp],
    normals: NDArray[np.float64],
    rgb: NDArray[np.float64],
    extent: NDArray[np.float64],
    seen: NDArray[np.bool_],
    to_camera: NDArray[np.float64],
    offset: NDArray[np.float64],
    light: NDArray[np.float64],
    f: float,
    cx: float,
    cy: float,
    status: NDArray[np.int8],
    cam: NDArray[np.float64],
    polygon: NDArray[np.int32],
    corners: NDArray[np.intp],
    shade: NDArray[np.float64],
    normal: NDArray[np.float64],
    box: NDArray[np.float64],
    depth: NDArray[np.float64],
) -> None:
    """Each face of a frame, moved into camera coordinates, culled, clipped, shaded and projected.

    Args:
        vertices: (F, W, 3) each face's ``count`` vertices in its geom's frame.
        geom, normals, rgb: each face's geom, outward normal (geom frame) and colour (0–255).
        extent: per geom, the half-extents of its bounding box (NaN for a plane).
        seen: per geom, whether it may be in view; to_camera, offset: per geom, the rotation and
            translation from its frame into the camera's; light: per geom, the light's direction in
            its frame.
        f, cx, cy: the pinhole's focal length and principal point, px.

    Writes, in place: ``status`` per face (``SHOWN`` when it faces the camera, is not wholly behind
    the near plane and not wholly beside the image; else ``HIDDEN``); for every face ``cam`` (its
    vertices in camera coordinates) and ``normal`` (camera coordinates); for shown faces ``shade``
    (Lambert: 0.55 + 0.45 · max(0, n · light) of its colour), ``polygon`` (clipped to the near
    plane by Sutherland–Hodgman, projected, in 1/16 px rounded half to even) and ``corners`` (its
    vertex count); per geom ``box`` (the u and v bounds of its shown faces, px) and ``depth`` (the
    distance from the camera to its bounding box: the painter's first guess; ∞ for planes).
    """
    for g in range(box.shape[0]):
        box[g, 0], box[g, 1], box[g, 2], box[g, 3] = np.inf, np.inf, -np.inf, -np.inf
        depth[g] = np.inf
        if seen[g] and not np.isnan(extent[g, 0]):  # the camera in the geom's frame: −Mᵀ t
            d2 = 0.0
            for a in range(3):
                c = -(to_camera[g, 0, a] * offset[g, 0] + to_camera[g, 1, a] * offset[g, 1]
                      + to_camera[g, 2, a] * offset[g, 2])  # fmt: skip
                outside = c - min(max(c, -extent[g, a]), extent[g, a])
                d2 += outside * outside
            depth[g] = np.sqrt(d2)
    clipped = np.empty((vertices.shape[1] + 1, 3))
    for j in range(geom.shape[0]):
        g = geom[j]
        status[j] = HIDDEN
        if not seen[g]:
            continue
        M = to_camera[g]
        for a in range(3):
            normal[j, a] = M[a, 0] * normals[j, 0] + M[a, 1] * normals[j, 1] + M[a, 2] * normals[j, 2]
        n = count[j]
        zmin, zmax = np.inf, -np.inf
        for v in range(n):
            for a in range(3):
                cam[j, v, a] = (
                    M[a, 0] * vertices[j, v, 0] + M[a, 1] * vertices[j, v, 1] + M[a, 2] * vertices[j, v, 2]
                ) + offset[g, a]
            zmin = min(zmin, cam[j, v, 2])
            zmax = max(zmax, cam[j, v, 2])
        towards = normal[j, 0] * cam[j, 0, 0] + normal[j, 1] * cam[j, 0, 1] + normal[j, 2] * cam[j, 0, 2]
        if towards >= 0.0 or zmax < NEAR:
            continue
        m = 0  # the polygon in front of the near plane
        for v in range(n):
            p, q = cam[j, v], cam[j, (v + 1) % n]
            if p[2] >= NEAR:
                clipped[m] = p
                m += 1
            if (p[2] >= NEAR) != (q[2] >= NEAR):
                t = (NEAR - p[2]) / (q[2] - p[2])
                for a in range(3):
                    clipped[m, a] = p[a] + t * (q[a] - p[a])
                m += 1
        if m < 3:
            continue
        umin, umax, vmin, vmax = np.inf, -np.inf, np.inf, -np.inf
        for v in range(m):
            u = min(max(f * clipped[v, 0] / clipped[v, 2] + cx, -1e6), 1e6)  # keep int32 valid
            w = min(max(f * clipped[v, 1] / clipped[v, 2] + cy, -1e6), 1e6)
            umin, umax, vmin, vmax = min(umin, u), max(umax, u), min(vmin, w), max(vmax, w)
            polygon[j, v, 0] = np.int32(np.rint(u * (1 << SHIFT)))
            polygon[j, v, 1] = np.int32(np.rint(w * (1 << SHIFT)))
        if umax < -1.0 or umin > WIDTH or vmax < -1.0 or vmin > HEIGHT:
            continue  # wholly beside the image
        lit = normals[j, 0] * light[g, 0] + normals[j, 1] * light[g, 1] + normals[j, 2] * light[g, 2]
        lit = min(max(lit, 0.0), 1.0)
        for a in range(3):
            shade[j, a] = min(max(rgb[j, a] * (0.55 + 0.45 * lit), 0.0), 255.0)
        corners[j] = m
        box[g, 0], box[g, 1] = min(box[g, 0], umin), min(box[g, 1], vmin)
        box[g, 2], box[g, 3] = max(box[g, 2], umax), max(box[g, 3], vmax)
        status[j] = SHOWN


@njit(cache=True)
def summarise_plain(
    status: NDArray[np.int8],
    geom: NDArray[np.intp],
    box: NDArray[np.float64],
    polygon: NDArray[np.int32],
    corners: NDArray[np.intp],
    boxable: NDArray[np.bool_],
    plain: NDArray[np.bool_],
    plane: NDArray[np.bool_],
    pending: NDArray[np.bool_],
    bound: NDArray[np.int64],
    width: int,
    height: int,
) -> tuple[float, float, float, float, int, bool, bool]:
    """A frame's ``Plain``, from ``project_faces``'s outputs: the bounds (u0, v0, u1, v1, px) of the
    geoms of the shown ``boxable`` faces, the highest ``bound`` of the shown ``plain`` faces (−1 if
    none), whether a shown ``plane`` face's polygon holds the image's corners 2 px outside it, and
    whether a ``pending`` face (its bound not yet known) is shown."""
    u0, v0, u1, v1 = np.inf, np.inf, -np.inf, -np.inf
    saturation, covered, waiting = -1, False, False
    test = ((-2.0, -2.0), (width + 1.0, -2.0), (width + 1.0, height + 1.0), (-2.0, height + 1.0))
    scale = float(1 << SHIFT)
    for j in range(status.shape[0]):
        if status[j] != SHOWN:
            continue
        waiting |= pending[j]
        if boxable[j]:
            g = geom[j]
            u0, v0 = min(u0, box[g, 0]), min(v0, box[g, 1])
            u1, v1 = max(u1, box[g, 2]), max(v1, box[g, 3])
        if plain[j]:
            saturation = max(saturation, bound[j])
        if plane[j] and not covered:
            n = corners[j]
            inside = True
            for px, py in test:  # inside a convex polygon: on the same side of every edge
                sign = 0.0
                for v in range(n):
                    ax, ay = polygon[j, v, 0] / scale, polygon[j, v, 1] / scale
                    bx, by = polygon[j, (v + 1) % n, 0] / scale, polygon[j, (v + 1) % n, 1] / scale
                    cross = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
                    if cross * sign < 0.0:
                        inside = False
                        break
                    if cross != 0.0:
                        sign = cross
                if not inside:
                    break
            covered = inside
    return u0, v0, u1, v1, saturation, covered, waiting
