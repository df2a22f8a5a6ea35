"""Per-vertex frames (normals, tangents) derived once on the CPU, so that both renderers
read the very same vertex data: Mesh.build calls these for the meshes that do not bring
their own, and meshes from files get theirs here too."""

from __future__ import annotations

import numpy as np


def face_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Vertex normals as the area-weighted sum of the normals of the faces that share them
    (a vertex used by one face only, as on a cube with split corners, gets that face's)."""
    p = positions.astype(np.float64)
    a, b, c = (p[indices[:, k]] for k in range(3))
    weighted = np.cross(b - a, c - a)  # length = twice the area: larger faces weigh more
    normals = _sum_at(len(p), indices, weighted)
    return _normalised(normals, fallback=(0.0, 0.0, 1.0))


def _sum_at(count: int, indices: np.ndarray, per_face: np.ndarray) -> np.ndarray:
    """Per vertex (count x 3), the sum of `per_face` over the faces using it: np.add.at in
    the same order (corner 0 of every face, then 1, then 2), through np.bincount, which a
    million-triangle model needs (measured 10x faster)."""
    targets = indices.T.ravel()
    return np.stack([np.bincount(targets, np.concatenate([per_face[:, c]] * 3),
                                 minlength=count) for c in range(per_face.shape[1])], axis=1)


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
    tangent = _sum_at(len(p), indices, face_t)
    bitangent = _sum_at(len(p), indices, face_b)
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
