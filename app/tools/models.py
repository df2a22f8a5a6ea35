"""The shipped models in assets/models/, made here (CC0, like every asset texlab makes):
`python -m app.tools.models` writes them again (`make assets` runs it).

- crate.obj (+ crate.mtl, crate.png): a box unwrapped as a cross, six faces on one 256 x 192
  atlas, each face its own colour with a numbered border: its UV seams run along eleven
  of its twelve edges' partners, and two faces are mirrored (their u runs backwards), so
  the bump-mapping tangents must flip there.
- pebble.glb: a lumpy sphere, 64 x 32 segments (3,968 triangles), latitude-longitude UVs
  (one seam from pole to pole), the shipped pebbles texture as base colour, a normal map
  of its heights, and vertex colours from cool at the bottom to warm at the top.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from app.imaging.io import asset_image
from app.tools.normalmap import Recipe, encode, height_from_image, normals

FOLDER = Path(__file__).resolve().parents[2] / "assets" / "models"
CELL = 64  # atlas pixels per crate face
# The cross: face -> atlas cell (column, row from the top), whether u runs backwards.
CROSS = {"+z": (1, 1, False), "-z": (3, 1, True), "+x": (2, 1, False), "-x": (0, 1, False),
         "+y": (1, 0, False), "-y": (1, 2, True)}
FACE_COLORS = {"+z": (200, 80, 60), "-z": (60, 120, 200), "+x": (80, 170, 90),
               "-x": (210, 180, 60), "+y": (170, 90, 190), "-y": (90, 180, 190)}


def crate_atlas() -> np.ndarray:
    """256 x 192 RGBA: each face a colour, a dark border and a number (1..6) of dots."""
    atlas = np.full((3 * CELL, 4 * CELL, 4), (40, 40, 48, 255), np.uint8)
    y, x = np.mgrid[0:CELL, 0:CELL]
    border = (np.minimum(np.minimum(x, y), np.minimum(CELL - 1 - x, CELL - 1 - y)) < 4)
    for number, (face, (column, row, _)) in enumerate(CROSS.items(), start=1):
        cell = np.empty((CELL, CELL, 4), np.uint8)
        cell[...] = (*FACE_COLORS[face], 255)
        cell[border] = (30, 24, 20, 255)
        for k in range(number):  # dots in a row: which face is which
            cx, cy = 12 + k * 8, 12
            cell[(x - cx) ** 2 + (y - cy) ** 2 <= 6] = (250, 250, 240, 255)
        atlas[row * CELL:(row + 1) * CELL, column * CELL:(column + 1) * CELL] = cell
    return atlas


def crate_obj() -> tuple[str, str]:
    """The OBJ and MTL text of the crate: 24 vertices (each face its own four, its own
    UVs), 12 triangles, counter-clockwise from outside."""
    width, height = 4 * CELL, 3 * CELL
    lines = ["# texlab crate: a box unwrapped as a cross (CC0, app/imaging/models.py)",
             "mtllib crate.mtl", "usemtl crate"]
    uv_lines, faces = [], []
    for face, (column, row, mirrored) in CROSS.items():
        axis, sign = "xyz".index(face[1]), 1.0 if face[0] == "+" else -1.0
        normal = np.zeros(3)
        normal[axis] = sign
        up = np.array([0.0, 1.0, 0.0]) if axis != 1 else np.array([0.0, 0.0, -sign])
        right = np.cross(up, normal)
        base = len(uv_lines)
        for s, t in ((0, 0), (1, 0), (1, 1), (0, 1)):
            corner = normal + (2 * s - 1) * right + (2 * t - 1) * up
            lines.append(f"v {corner[0]:g} {corner[1]:g} {corner[2]:g}")
            u_cell = 1 - s if mirrored else s
            u = (column * CELL + 0.5 + u_cell * (CELL - 1)) / width
            v = 1.0 - (row * CELL + 0.5 + (1 - t) * (CELL - 1)) / height
            uv_lines.append(f"vt {u:.6f} {v:.6f}")
        a, b, c, d = (base + k + 1 for k in range(4))
        faces += [f"f {a}/{a} {b}/{b} {c}/{c}", f"f {a}/{a} {c}/{c} {d}/{d}"]
    obj = "\n".join(lines + uv_lines + faces) + "\n"
    mtl = "newmtl crate\nKd 1 1 1\nmap_Kd crate.png\n"
    return obj, mtl


def pebble_mesh(segments: int = 64, rings: int = 32):
    """A lumpy sphere with latitude-longitude UVs: positions, faces, uv, colours (RGBA8).
    The seam column (u = 0 and u = 1) has its vertices twice."""
    u = np.linspace(0.0, 1.0, segments + 1)
    v = np.linspace(0.0, 1.0, rings + 1)
    uu, vv = np.meshgrid(u, v)
    theta, phi = 2 * np.pi * uu, np.pi * vv  # phi from the south pole up
    lumps = 1.0 + 0.08 * np.sin(3 * theta) * np.sin(2 * phi) + 0.05 * np.cos(5 * phi)
    positions = np.stack([np.sin(phi) * np.cos(theta) * lumps * 1.2,
                          -np.cos(phi) * lumps * 0.8,
                          -np.sin(phi) * np.sin(theta) * lumps], axis=-1).reshape(-1, 3)
    uv = np.stack([uu, vv], axis=-1).reshape(-1, 2)
    row = segments + 1
    faces = []
    for j in range(rings):
        for i in range(segments):
            a, b, c, d = j * row + i, j * row + i + 1, (j + 1) * row + i + 1, (j + 1) * row + i
            if j > 0:
                faces.append((a, b, c))
            if j < rings - 1:
                faces.append((a, c, d))
    warm, cool = np.array([255, 190, 140]), np.array([140, 170, 255])
    mix = vv.reshape(-1, 1)
    colors = np.concatenate([(cool + (warm - cool) * mix).round(), np.full((len(mix), 1), 255)],
                            axis=1).astype(np.uint8)
    return positions, np.array(faces), uv, colors


def write(folder: Path = FOLDER) -> list[Path]:
    import trimesh
    from PIL import Image

    folder.mkdir(parents=True, exist_ok=True)
    obj, mtl = crate_obj()
    (folder / "crate.obj").write_text(obj)
    (folder / "crate.mtl").write_text(mtl)
    Image.fromarray(crate_atlas()).save(folder / "crate.png")
    positions, faces, uv, colors = pebble_mesh()
    pebbles = asset_image("pebbles")
    heights = height_from_image(asset_image("pebble-heights"))
    normal_map = encode(normals(heights, Recipe().intensity))
    material = trimesh.visual.material.PBRMaterial(
        baseColorTexture=Image.fromarray(pebbles), normalTexture=Image.fromarray(normal_map),
        metallicFactor=0.0, roughnessFactor=1.0)
    visual = trimesh.visual.TextureVisuals(uv=uv, material=material)
    mesh = trimesh.Trimesh(positions, faces, visual=visual, process=False)
    mesh.visual.vertex_attributes["color"] = colors
    (folder / "pebble.glb").write_bytes(mesh.export(file_type="glb"))
    return [folder / name for name in ("crate.obj", "crate.mtl", "crate.png", "pebble.glb")]


def main() -> int:
    for path in write():
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())


def wavy_sheet(triangles: int):
    """A bench model: a rippled square sheet of about `triangles` triangles with UVs
    (positions, faces, uv), for timing big meshes (`texlab bench --only meshload`)."""
    side = max(1, int(np.sqrt(triangles / 2)))
    u = np.linspace(0.0, 1.0, side + 1)
    uu, vv = np.meshgrid(u, u)
    positions = np.stack([uu * 2 - 1, vv * 2 - 1, 0.1 * np.sin(10 * uu) * np.cos(7 * vv)],
                         axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(side), np.arange(side))
    a = (j * (side + 1) + i).ravel()
    faces = np.concatenate([np.stack([a, a + 1, a + side + 2], 1),
                            np.stack([a, a + side + 2, a + side + 1], 1)])
    return positions, faces, np.stack([uu, vv], axis=-1).reshape(-1, 2)


def write_glb(path: Path, positions, faces, uv) -> Path:
    import trimesh

    visual = trimesh.visual.TextureVisuals(uv=uv)
    mesh = trimesh.Trimesh(positions, faces, visual=visual, process=False)
    path.write_bytes(mesh.export(file_type="glb"))
    return path


FLOOR_CHECKER = ((40, 40, 45), (235, 230, 220))  # sRGB bytes, taken as stored: 0.16, 0.91


def floor_checker():
    """lit_room's floor texture: 4 x 5 squares (1 m each on the 4 x 5 m floor), 32 texels a
    square, dark in the corner u = v = 0 (row 0 is the top, v = 1)."""
    from PIL import Image

    squares = (np.add.outer(np.arange(5)[::-1], np.arange(4)) % 2).astype(int)  # rows: v down
    pixels = np.asarray(FLOOR_CHECKER, np.uint8)[np.kron(squares, np.ones((32, 32), int))]
    return Image.fromarray(pixels)


def lit_room(subdivisions: int = 1, ball: int = 2, checker_floor: bool = False):
    """A scene for the scene baker (a trimesh.Scene): a closed room 4 x 3 x 5 m facing in
    (a red wall left, a green one right, grey elsewhere), a 1 m square emissive panel under
    the ceiling facing down, two closed boxes on the floor facing out and a ball (an
    icosphere of 20 * 4^ball triangles, smooth: xatlas cuts it into charts, so its seams need
    stitching); the walls and boxes cut into 4^subdivisions times their triangles, the
    panel kept at two (subdivisions 5 and ball 5: 57,346 triangles, the bench's scene).
    `checker_floor`: the floor a part of its own, white (base colour factor 1) times a
    texture of 1 m squares, dark and light (FLOOR_CHECKER), on uv = (x / 4, z / 5): the
    scene whose bounced light depends on the albedo per texel."""
    import trimesh
    from trimesh.visual.material import PBRMaterial

    def part(mesh, colour, emissive=(0.0, 0.0, 0.0), cuts=subdivisions, texture=None):
        for _ in range(cuts):
            mesh = mesh.subdivide()
        material = PBRMaterial(baseColorFactor=[*colour, 1.0], emissiveFactor=list(emissive),
                               metallicFactor=0.0, roughnessFactor=1.0,
                               baseColorTexture=texture)
        uv = None if texture is None else np.asarray(mesh.vertices)[:, [0, 2]] / (4.0, 5.0)
        mesh.visual = trimesh.visual.TextureVisuals(uv=uv, material=material)
        return mesh

    def box(low, high, inward=False):
        mesh = trimesh.creation.box(bounds=[low, high])
        if inward:
            mesh = trimesh.Trimesh(mesh.vertices, mesh.faces[:, ::-1], process=False)
        return mesh

    room = box((0, 0, 0), (4, 3, 5), inward=True)
    normals = room.face_normals
    walls = {"red": normals[:, 0] > 0.5, "green": normals[:, 0] < -0.5}
    walls["grey"] = ~(walls["red"] | walls["green"])
    if checker_floor:
        walls["floor"] = normals[:, 1] > 0.5
        walls["grey"] &= ~walls["floor"]
    colours = {"red": (0.8, 0.2, 0.15), "green": (0.2, 0.65, 0.25), "grey": (0.75, 0.75, 0.72)}
    scene = trimesh.Scene()
    for name, chosen in walls.items():
        wall = trimesh.Trimesh(room.vertices, room.faces[chosen], process=False)
        if name == "floor":
            scene.add_geometry(part(wall, (1.0, 1.0, 1.0), texture=floor_checker()),
                               geom_name="floor")
        else:
            scene.add_geometry(part(wall, colours[name]), geom_name=f"wall-{name}")
    panel = trimesh.Trimesh([(1.5, 2.98, 2), (2.5, 2.98, 2), (2.5, 2.98, 3), (1.5, 2.98, 3)],
                            [(0, 1, 2), (0, 2, 3)], process=False)  # facing down
    scene.add_geometry(part(panel, (0.0, 0.0, 0.0), (1.0, 0.94, 0.84), cuts=0),
                       geom_name="lamp")
    scene.add_geometry(part(box((0.5, 0, 1), (1.5, 1.5, 2)), (0.7, 0.55, 0.45)),
                       geom_name="tall-box")
    scene.add_geometry(part(box((2.5, 0, 2.5), (3.5, 1, 3.5)), (0.6, 0.6, 0.65)),
                       geom_name="short-box")
    ball = trimesh.creation.icosphere(subdivisions=ball, radius=0.45)
    ball.apply_translation((3.0, 1.45, 3.0))  # resting on the short box
    scene.add_geometry(part(ball, (0.85, 0.8, 0.6), cuts=0), geom_name="ball")
    return scene
