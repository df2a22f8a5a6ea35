"""Meshes the techniques draw: quads, cubes, spheres, tori, tiled ground and tunnels, strokes.
Mesh.build derives their normals and tangents (app.core.meshmath)."""

from __future__ import annotations

import numpy as np

from app.core.memo import memo
from app.core.scene import Mesh


def quad(corners, uv=((0, 0), (1, 0), (1, 1), (0, 1)), colors=None, label="quad") -> Mesh:
    """Two counter-clockwise triangles over four corners given bottom-left, bottom-right,
    top-right, top-left (the order of the lecture's glTexCoord/glVertex example)."""
    return Mesh.build(corners, [(0, 1, 2), (0, 2, 3)], uv, colors=colors, label=label)


@memo(size=8)
def unit_quad(colors: tuple | None = None) -> Mesh:
    corners = ((-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0))
    return quad(corners, colors=None if colors is None else np.array(colors))


# Cube faces as (normal axis, sign); each face gets the whole texture, u along its right.
_CUBE_FACES = ((2, 1), (0, 1), (2, -1), (0, -1), (1, 1), (1, -1))


@memo(size=1)
def cube() -> Mesh:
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
    return Mesh.build(positions, indices, uvs, colors=colors, label="cube")


def strokes(segments, width: float, color, z: float = 0.0) -> Mesh:
    """Line segments ((x0, y0), (x1, y1)) drawn as quads `width` wide in the plane z: lines as
    triangles, so both renderers rasterise them by the same triangle rules. `segments` may be
    an S x 2 x 2 array (a model's UV layout: tens of thousands, no Python per segment)."""
    ends = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 2)
    start, end = ends[:, 0], ends[:, 1]
    direction = end - start
    length = np.hypot(direction[:, 0], direction[:, 1])
    keep = length != 0
    start, end, direction, length = start[keep], end[keep], direction[keep], length[keep]
    side = np.stack([-direction[:, 1], direction[:, 0]], axis=1) / length[:, None] * (width / 2)
    corners = np.stack([start - side, end - side, end + side, start + side], axis=1)
    positions = np.concatenate([corners.reshape(-1, 2), np.full((len(corners) * 4, 1), z)],
                               axis=1)
    base = np.arange(len(corners))[:, None] * 4
    indices = (base[:, None, :] + np.array([[0, 1, 2], [0, 2, 3]])[None]).reshape(-1, 3)
    colors = np.tile(np.asarray(color, dtype=np.float32), (len(positions), 1))
    uv = np.zeros((len(positions), 2))
    return Mesh.build(positions, indices, uv, colors=colors, label="strokes")


@memo(size=1024)
def rectangle(left: float, bottom: float, right: float, top: float,
              z: float = 0.0, uv=((0, 0), (1, 0), (1, 1), (0, 1))) -> Mesh:
    """An axis-aligned quad, e.g. a label placed on whole pixels of an orthographic view.
    Diagrams ask for the same ones every frame: built once per place."""
    corners = ((left, bottom, z), (right, bottom, z), (right, top, z), (left, top, z))
    return quad(corners, uv=uv, label="rectangle")


def _tiles(label: str, corners_of, uvs_of, count_u: int, count_v: int) -> Mesh:
    """A grid of separate quads. Each tile's texture coordinates start near zero (shifted by
    whole repeats): under REPEAT the picture is the same, and the float32 coordinates the
    GPU interpolates stay small, so they keep their precision however far the tile is."""
    positions, uvs, indices = [], [], []
    for row in range(count_v):
        for column in range(count_u):
            base = len(positions)
            corners = corners_of(column, row)
            uv = np.asarray(uvs_of(column, row), dtype=np.float64)
            uv -= np.floor(uv.min(axis=0))
            positions += list(corners)
            uvs += list(uv)
            indices += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    return Mesh.build(positions, indices, uvs, label=label)


def _receding(near: float, far: float, count: int) -> np.ndarray:
    """Distances from near to far in geometric steps: far tiles are as big on screen as near
    ones, so the grid has no needlessly thin triangles."""
    return near * (far / near) ** (np.arange(count + 1) / count)


@memo(size=4)
def ground(half_width: float = 40.0, near: float = 0.6,
           far: float = 300.0, repeat: float = 0.5, columns: int = 4, rows: int = 14) -> Mesh:
    """The plane y = 0 from z = -near to z = -far (the camera looks down -z), `repeat`
    texture repeats per unit, as tiles (see _tiles)."""
    xs = np.linspace(-half_width, half_width, columns + 1)
    zs = -_receding(near, far, rows)

    def corners(column, row):
        x0, x1, z0, z1 = xs[column], xs[column + 1], zs[row], zs[row + 1]
        return ((x0, 0, z0), (x1, 0, z0), (x1, 0, z1), (x0, 0, z1))

    def uvs(column, row):
        x0, x1, z0, z1 = xs[column], xs[column + 1], -zs[row], -zs[row + 1]
        return np.array(((x0, z0), (x1, z0), (x1, z1), (x0, z1))) * repeat

    return _tiles("ground", corners, uvs, columns, rows)


@memo(size=4)
def tunnel(radius: float = 1.0, near: float = 0.4, far: float = 120.0,
           around: int = 12, rings: int = 16, repeats_around: int = 4,
           repeat_along: float = 1.0) -> Mesh:
    """The inside of a cylinder along -z, seen from its axis: u runs around it
    (`repeats_around` times), v along it (`repeat_along` per unit), in tiles."""
    angles = np.linspace(0.0, 2.0 * np.pi, around + 1)
    zs = -_receding(near, far, rings)

    def point(index, z):
        return (radius * np.cos(angles[index]), radius * np.sin(angles[index]), z)

    def corners(column, row):  # counter-clockwise as seen from inside
        z0, z1 = zs[row], zs[row + 1]
        return (point(column + 1, z0), point(column, z0), point(column, z1), point(column + 1, z1))

    def uvs(column, row):
        u0 = column / around * repeats_around
        u1 = (column + 1) / around * repeats_around
        v0, v1 = -zs[row] * repeat_along, -zs[row + 1] * repeat_along
        return ((u1, v0), (u0, v0), (u0, v1), (u1, v1))

    return _tiles("tunnel", corners, uvs, around, rings)


def squares(centres, half: float, color, z: float = 0.0) -> Mesh:
    """Small axis-aligned squares (dots, markers) in the plane z, one colour."""
    positions, indices = [], []
    for x, y in centres:
        base = len(positions)
        positions += [(x - half, y - half, z), (x + half, y - half, z),
                      (x + half, y + half, z), (x - half, y + half, z)]
        indices += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    colors = np.tile(np.asarray(color, dtype=np.float32), (len(positions), 1))
    return Mesh.build(positions, indices, np.zeros((len(positions), 2)), colors=colors,
                      label="squares")


@memo(size=8)
def sphere(around: int = 16, rings: int = 8,
           shared_seam: bool = False) -> Mesh:
    """A unit sphere: u runs once around it, v from the south pole (0) to the north (1).
    Its seam at u = 0 / 1 has its own vertices, so uv is continuous on every triangle. With
    `shared_seam` the last strip reuses the first column's vertices (u = 0), the mistake of
    welding the seam: that strip interpolates u from (around - 1) / around back down to 0,
    the whole texture squeezed in backwards."""
    positions, uvs, indices = [], [], []
    for ring in range(rings + 1):
        theta = np.pi * ring / rings  # from the south pole
        for step in range(around + 1):
            phi = 2 * np.pi * step / around
            positions.append((np.sin(theta) * np.cos(phi), -np.cos(theta),
                              -np.sin(theta) * np.sin(phi)))
            uvs.append((step / around, ring / rings))
    row = around + 1
    for ring in range(rings):
        for step in range(around):
            a = ring * row + step
            b = ring * row + (0 if shared_seam and step == around - 1 else step + 1)
            c, d = a + row, b + row
            if ring > 0:
                indices.append((a, b, d))
            if ring < rings - 1:
                indices.append((a, d, c))
    positions = np.array(positions)
    return Mesh.build(positions, indices, uvs, normals=positions, label="sphere")


@memo(size=4)
def torus(major: float = 0.7, minor: float = 0.3, around: int = 24,
          tube: int = 10, repeats: int = 3) -> Mesh:
    """A torus in the xy plane, its texture mirrored: the second half of the ring reads u
    backwards (as models mirror one half's texture onto the other), so its tangent frames
    are left-handed (w = -1). The halves have their own vertices: tangents of the two sides
    of the mirror line must not be averaged into nothing."""
    positions, uvs, indices = [], [], []
    half = around // 2
    for side in (0, 1):
        base = len(positions)
        for step in range(half + 1):
            phi = np.pi * (side + step / half)
            for ring in range(tube + 1):
                theta = 2 * np.pi * ring / tube
                radius = major + minor * np.cos(theta)
                positions.append((radius * np.cos(phi), radius * np.sin(phi),
                                  minor * np.sin(theta)))
                u = repeats * step / half
                uvs.append((u if side == 0 else repeats - u, ring / tube))
        row = tube + 1
        for step in range(half):
            for ring in range(tube):
                a = base + step * row + ring
                b, c, d = a + row, a + row + 1, a + 1
                indices += [(a, b, c), (a, c, d)]
    positions = np.array(positions)
    centre = np.stack([np.cos(np.arctan2(positions[:, 1], positions[:, 0])) * major,
                       np.sin(np.arctan2(positions[:, 1], positions[:, 0])) * major,
                       np.zeros(len(positions))], axis=1)
    normals = positions - centre
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return Mesh.build(positions, indices, uvs, normals=normals, label="torus")


def facing_strips(starts, ends, width: float, colour, eye) -> Mesh:
    """Segments in 3D as quads turned towards the eye (so they have width on screen): the
    tangent frames of bump-mapping, a model's UV seams."""
    def unit(vectors):
        return vectors / np.maximum(np.linalg.norm(vectors, axis=1, keepdims=True), 1e-12)

    direction = unit(ends - starts)
    side = unit(np.cross(direction, unit(eye - (starts + ends) / 2))) * (width / 2)
    corners = np.stack([starts - side, ends - side, ends + side, starts + side], axis=1)
    count = len(starts)
    indices = np.arange(count)[:, None] * 4 + np.array([[0, 1, 2], [0, 2, 3]]).reshape(1, -1)
    colours = np.tile(colour, (count * 4, 1))
    return Mesh.build(corners.reshape(-1, 3), indices.reshape(-1, 3),
                      np.zeros((count * 4, 2)), colors=colours, label="strips")


@memo(size=2)  # the model being orbited
def sampled(mesh: Mesh, triangles: int) -> Mesh:
    """Every k-th triangle of `mesh`, at most `triangles` of them, over the same vertex
    arrays (the window draws this while an orbit drag of a big model is under way)."""
    from dataclasses import replace

    step = -(-len(mesh.indices) // triangles)
    indices = np.ascontiguousarray(mesh.indices[::step])
    indices.setflags(write=False)
    # the whole mesh's tangents where they were derived already (its first frame did, when
    # its program reads them): the sample's own would be derived from fewer triangles
    tangents = mesh.__dict__.get("tangents", mesh.given_tangents)
    return replace(mesh, indices=indices, given_tangents=tangents,
                   label=f"{mesh.label} (1 in {step})")
