"""Meshes the techniques draw, and the per-vertex frames (normals, tangents) derived once on
the CPU so that both renderers read the very same vertex data."""

from __future__ import annotations

from functools import cache

import numpy as np

from app.scene import Mesh


def face_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Vertex normals as the area-weighted sum of the normals of the faces that share them
    (a vertex used by one face only, as on a cube with split corners, gets that face's)."""
    p = positions.astype(np.float64)
    a, b, c = (p[indices[:, k]] for k in range(3))
    weighted = np.cross(b - a, c - a)  # length = twice the area: larger faces weigh more
    normals = np.zeros_like(p)
    for k in range(3):
        np.add.at(normals, indices[:, k], weighted)
    return _normalised(normals, fallback=(0.0, 0.0, 1.0))


def tangents_from_uv(positions, normals, uv, indices) -> np.ndarray:
    """Per-vertex tangent frames: the direction in which u grows on the surface (T), made
    orthogonal to N (Gram-Schmidt), and in w the handedness: +1 when N x T points where v
    grows, -1 on mirrored UVs. Per triangle, dP = T du + B dv solved for T and B."""
    p = positions.astype(np.float64)
    t = uv.astype(np.float64)
    n = normals.astype(np.float64)
    e1 = p[indices[:, 1]] - p[indices[:, 0]]
    e2 = p[indices[:, 2]] - p[indices[:, 0]]
    d1 = t[indices[:, 1]] - t[indices[:, 0]]
    d2 = t[indices[:, 2]] - t[indices[:, 0]]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    inv = np.where(np.abs(det) > 1e-20, 1.0 / np.where(det == 0, 1.0, det), 0.0)[:, None]
    face_t = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inv
    face_b = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inv
    tangent = np.zeros_like(p)
    bitangent = np.zeros_like(p)
    for k in range(3):
        np.add.at(tangent, indices[:, k], face_t)
        np.add.at(bitangent, indices[:, k], face_b)
    tangent -= n * np.sum(n * tangent, axis=1, keepdims=True)
    fallback = np.cross(n, [0.0, 0.0, 1.0])
    fallback = np.where(np.linalg.norm(fallback, axis=1, keepdims=True) < 1e-6,
                        np.cross(n, [0.0, 1.0, 0.0]), fallback)
    degenerate = np.linalg.norm(tangent, axis=1) < 1e-12
    tangent[degenerate] = fallback[degenerate]
    tangent = _normalised(tangent, fallback=(1.0, 0.0, 0.0))
    handedness = np.where(np.sum(np.cross(n, tangent) * bitangent, axis=1) < 0.0, -1.0, 1.0)
    return np.concatenate([tangent, handedness[:, None]], axis=1)


def _normalised(vectors: np.ndarray, fallback) -> np.ndarray:
    length = np.linalg.norm(vectors, axis=1, keepdims=True)
    return np.where(length > 1e-12, vectors / np.where(length == 0, 1.0, length), fallback)


def quad(key: str, corners, uv=((0, 0), (1, 0), (1, 1), (0, 1)), colors=None) -> Mesh:
    """Two counter-clockwise triangles over four corners given bottom-left, bottom-right,
    top-right, top-left (the order of the lecture's glTexCoord/glVertex example)."""
    return Mesh.build(key, corners, [(0, 1, 2), (0, 2, 3)], uv, colors=colors)


@cache
def unit_quad(key: str = "quad", colors: tuple | None = None) -> Mesh:
    corners = ((-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0))
    return quad(key, corners, colors=None if colors is None else np.array(colors))


# Cube faces as (normal axis, sign); each face gets the whole texture, u along its right.
_CUBE_FACES = ((2, 1), (0, 1), (2, -1), (0, -1), (1, 1), (1, -1))


@cache
def cube(key: str = "cube") -> Mesh:
    """A unit cube (-1..1) with split corners: 24 vertices so each face has its own normal and
    its own (u, v) from (0, 0) to (1, 1), and a colour per corner to modulate."""
    positions, uvs, colors, indices = [], [], [], []
    for axis, sign in _CUBE_FACES:
        normal = np.zeros(3)
        normal[axis] = sign
        up = np.array([0.0, 0.0, -sign]) if axis == 1 else np.array([0.0, 1.0, 0.0])
        right = np.cross(up, normal)
        base = len(positions)
        for u, v in ((0, 0), (1, 0), (1, 1), (0, 1)):
            corner = normal + right * (2 * u - 1) + up * (2 * v - 1)
            positions.append(corner)
            uvs.append((u, v))
            colors.append((*(0.55 + 0.45 * (corner * 0.5 + 0.5)), 1.0))
        indices += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    return Mesh.build(key, positions, indices, uvs, colors=colors)


def strokes(key: str, segments, width: float, color, z: float = 0.0) -> Mesh:
    """Line segments ((x0, y0), (x1, y1)) drawn as quads `width` wide in the plane z: lines as
    triangles, so both renderers rasterise them by the same triangle rules."""
    positions, indices = [], []
    for (x0, y0), (x1, y1) in segments:
        direction = np.array([x1 - x0, y1 - y0], dtype=np.float64)
        length = np.hypot(*direction)
        if length == 0:
            continue
        side = np.array([-direction[1], direction[0]]) / length * (width / 2)
        base = len(positions)
        for point in ((x0, y0) - side, (x1, y1) - side, (x1, y1) + side, (x0, y0) + side):
            positions.append((point[0], point[1], z))
        indices += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    colors = np.tile(np.asarray(color, dtype=np.float32), (len(positions), 1))
    uv = np.zeros((len(positions), 2))
    return Mesh.build(key, positions, indices, uv, colors=colors)


def rectangle(key: str, left: float, bottom: float, right: float, top: float,
              z: float = 0.0, uv=((0, 0), (1, 0), (1, 1), (0, 1))) -> Mesh:
    """An axis-aligned quad, e.g. a label placed on whole pixels of an orthographic view."""
    corners = ((left, bottom, z), (right, bottom, z), (right, top, z), (left, top, z))
    return quad(key, corners, uv=uv)
