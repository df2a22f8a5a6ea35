"""Per-vertex frames (normals, tangents) derived once on the CPU, so that both renderers
read the very same vertex data: Mesh.build calls these for the meshes that do not bring
their own, and meshes from files get theirs here too.

A million-triangle model goes through these in chunks of CHUNK faces (or vertices): the
arithmetic per element is the same as in one pass, but the temporaries stay a few MB and
are reused from one chunk to the next instead of being fresh memory each time (touching
fresh memory is most of what a big array costs here: measured 3.6 ms per MB on the
project's VMs, against 0.3 ms per MB reused). Sums over faces are still one np.bincount
over every face, in the same order, so the results do not depend on the chunk size."""

from __future__ import annotations

import numpy as np

CHUNK = 1 << 16  # faces or vertices per step


def _chunks(count: int):
    for start in range(0, count, CHUNK):
        yield slice(start, min(start + CHUNK, count))


def face_cross(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Per face (T x 3, float64), (b - a) x (c - a): the face's normal, its length twice the
    face's area."""
    p = positions if positions.dtype == np.float64 else positions.astype(np.float64)
    cross = np.empty((len(indices), 3))
    for part in _chunks(len(indices)):
        faces = indices[part]
        a = p[faces[:, 0]]
        cross[part] = np.cross(p[faces[:, 1]] - a, p[faces[:, 2]] - a)
    return cross


def face_normals(positions: np.ndarray, indices: np.ndarray,
                 cross: np.ndarray | None = None) -> np.ndarray:
    """Vertex normals as the area-weighted sum of the normals of the faces that share them
    (a vertex used by one face only, as on a cube with split corners, gets that face's).
    `cross`: face_cross(positions, indices) where the caller has it already."""
    weighted = face_cross(positions, indices) if cross is None else cross
    normals = _sum_at(len(positions), indices, weighted)  # larger faces weigh more
    return _normalised(normals, fallback=(0.0, 0.0, 1.0))


def _sum_at(count: int, indices: np.ndarray, per_face: np.ndarray) -> np.ndarray:
    """Per vertex (count x 3), the sum of `per_face` over the faces using it: np.add.at in
    the same order (corner 0 of every face, then 1, then 2), through np.bincount, which a
    million-triangle model needs (measured 10x faster)."""
    targets = indices.T.ravel()
    if targets.dtype != np.intp:
        targets = targets.astype(np.intp)
    weights = np.empty(len(targets))
    total = np.empty((count, per_face.shape[1]))
    faces = len(indices)
    for c in range(per_face.shape[1]):
        for corner in range(3):
            weights[corner * faces:(corner + 1) * faces] = per_face[:, c]
        total[:, c] = np.bincount(targets, weights, minlength=count)
    return total


def tangents_from_uv(positions, normals, uv, indices) -> np.ndarray:
    """Per-vertex tangent frames: the direction in which u grows on the surface (T), made
    orthogonal to N (Gram-Schmidt), and in w the handedness: +1 when N x T points where v
    grows, -1 on mirrored UVs. Per triangle, dP = T du + B dv solved for T and B."""
    p = positions.astype(np.float64)
    t = uv.astype(np.float64)
    face_t, face_b = np.empty((len(indices), 3)), np.empty((len(indices), 3))
    for part in _chunks(len(indices)):
        faces = indices[part]
        e1 = p[faces[:, 1]] - p[faces[:, 0]]
        e2 = p[faces[:, 2]] - p[faces[:, 0]]
        d1 = t[faces[:, 1]] - t[faces[:, 0]]
        d2 = t[faces[:, 2]] - t[faces[:, 0]]
        det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
        inv = np.where(np.abs(det) > 1e-20, 1.0 / np.where(det == 0, 1.0, det), 0.0)[:, None]
        face_t[part] = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inv
        face_b[part] = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inv
    del p, t
    tangents = _sum_at(len(positions), indices, face_t)
    del face_t
    bitangents = _sum_at(len(positions), indices, face_b)
    del face_b
    frames = np.empty((len(positions), 4))
    for part in _chunks(len(positions)):
        frames[part] = _frame(normals[part].astype(np.float64), tangents[part],
                              bitangents[part])
    return frames


def _frame(n, tangent, bitangent) -> np.ndarray:
    """Tangent (made orthogonal to n, unit) and handedness, for a run of vertices."""
    tangent = tangent - n * np.sum(n * tangent, axis=1, keepdims=True)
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
