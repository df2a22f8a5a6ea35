"""Meshes from files: OBJ (with its MTL), glTF and GLB, PLY, read through trimesh and
checked, then made into the scene's `Mesh` with the model's own texture and normal map.

The model is centred on its bounding box and scaled to fit the unit sphere, so it takes the
place of a technique's own object. What a broken file gets (the README's "Meshes texlab
reads" table; `tests/test_meshfile.py` walks every row through every command with --mesh):

- one line and exit 2: no such file, a kind texlab does not read, a file over MAX_FILE_MB,
  one trimesh cannot parse, no triangles at all (empty, or points and lines only), NaN or
  infinite vertices, indices past the last vertex, more than WINDOW_TRIANGLES triangles;
- a warning and a fallback: degenerate triangles (zero area, or a repeated vertex) are
  dropped; no texture coordinates: box-projected ones are generated (each triangle takes
  the two axes its normal is furthest from); a texture the MTL or glTF names that is
  missing: the technique's own texture instead; quads and polygons: trimesh splits them
  into triangles (documented, no warning: that is what every loader does).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from app.core.memo import memo
from app.core.scene import ImageTexture, Mesh
from app.errors import UsageError, warn

SUFFIXES = (".obj", ".gltf", ".glb", ".ply")
MAX_FILE_MB = 512
WINDOW_TRIANGLES = 1_000_000  # what the window draws
REFERENCE_TRIANGLES = 100_000  # what the CPU reference (compare, probe) draws


@dataclass(frozen=True)
class ModelFile:
    """A checked model: its mesh (unit sphere, centred), base colour texture and normal map
    (None where the file has none), and what it brought along."""

    path: Path
    mesh: Mesh
    texture: ImageTexture | None
    normal_map: ImageTexture | None
    has_uv: bool
    has_colors: bool

    @property
    def triangles(self) -> int:
        return len(self.mesh.indices)


def load(path: Path) -> ModelFile:
    """The model in `path`, or a UsageError of one line saying what is wrong with it.
    Cached by path, size and modification time."""
    path = Path(path)
    if not path.is_file():
        raise UsageError(f"{path}: no such file")
    if path.suffix.lower() not in SUFFIXES:
        raise UsageError(f"{path}: texlab reads meshes from {', '.join(SUFFIXES)} files")
    stat = path.stat()
    if stat.st_size > MAX_FILE_MB << 20:
        raise UsageError(f"{path}: {stat.st_size >> 20} MB, more than the {MAX_FILE_MB} MB "
                         "texlab reads")
    return _load(path.resolve(), stat.st_mtime_ns, stat.st_size)


def check_reference(model: ModelFile | None, command: str) -> None:
    """The CPU reference draws at most REFERENCE_TRIANGLES: one line beyond."""
    refusal = reference_refusal(model, command)
    if refusal is not None:
        raise UsageError(refusal)


def reference_refusal(model: ModelFile | None, what: str) -> str | None:
    """The one line that says `what` (compare, probe, the window's reference view or
    inspector) does not run on `model`, over REFERENCE_TRIANGLES; None where it may."""
    if model is None or model.triangles <= REFERENCE_TRIANGLES:
        return None
    return (f"{what}: {model.path.name} has {model.triangles:,} triangles; the CPU reference "
            f"draws at most {REFERENCE_TRIANGLES:,} (the window draws up to "
            f"{WINDOW_TRIANGLES:,})")


@dataclass(frozen=True)
class _Parts:
    """What a file holds, flattened over a scene's nodes: arrays or None where absent."""

    positions: np.ndarray
    faces: np.ndarray
    uv: np.ndarray | None
    colors: np.ndarray | None
    normals: np.ndarray | None
    material: object


@memo(size=4)  # the file's path, modification time and size: read again once it changes
def _load(path: Path, mtime_ns: int, size: int) -> ModelFile:
    for name in _missing_textures(path):
        warn(f"{path}: the texture {name} it names is missing; drawn with the technique's "
             "own texture")
    parts = read_parts(path)
    positions, faces = parts.positions, parts.faces
    if len(faces) == 0:
        raise UsageError(f"{path}: has no triangles")
    if faces.min() < 0 or faces.max() >= len(positions):
        raise UsageError(f"{path}: triangle indices point past its {len(positions)} vertices")
    bad = ~np.isfinite(positions).all(axis=1)
    if bad.any():
        raise UsageError(f"{path}: {int(bad.sum())} vertices are NaN or infinite")
    if len(faces) > WINDOW_TRIANGLES:
        raise UsageError(f"{path}: {len(faces):,} triangles, more than the "
                         f"{WINDOW_TRIANGLES:,} texlab draws")
    faces, cross = _drop_degenerate(path, positions, faces)
    normals = _normals(parts.normals, positions, faces, cross)
    del cross
    positions, uv, colors = _fit_unit_sphere(positions), parts.uv, parts.colors
    if uv is None:
        warn(f"{path}: no texture coordinates; box-projected ones generated")
        positions, faces, uv, normals, colors = _box_uv(positions, faces, normals, colors)
    mesh = Mesh.build(positions, faces, np.where(np.isfinite(uv), uv, 0.0),
                      normals=normals, colors=colors, label=path.name)
    stored = gltf_tangents(path, len(mesh.positions)) if parts.uv is not None else None
    if stored is not None:  # the file's own directions (its normal map was baked on them);
        # the handedness from the UVs as read, v up: trimesh turns glTF's v-down around
        stored[:, 3] = mesh.tangents[:, 3]
        stored.setflags(write=False)
        mesh = replace(mesh, given_tangents=stored)
    material = parts.material
    texture = _texture(f"{path.name}:base", _first(material, "baseColorTexture", "image"))
    normal_map = _texture(f"{path.name}:normal", _first(material, "normalTexture"))
    return ModelFile(path, mesh, texture, normal_map, parts.uv is not None, colors is not None)


GLTF_COMPONENTS = {5126: np.float32}  # accessor componentType: FLOAT (TANGENT's only type)


def gltf_tangents(path: Path, count: int) -> np.ndarray | None:
    """A glTF's own TANGENT attribute (xyz, w = handedness), when the file has one mesh of
    one primitive, so its vertices are trimesh's in order; None otherwise (then tangents
    are generated). trimesh itself does not keep TANGENT. Its xyz are used as they are; its
    w belongs to glTF's v-down texture space, so the loader takes w from the UVs instead."""
    suffix = path.suffix.lower()
    if suffix not in (".gltf", ".glb"):
        return None
    try:
        document, binary = _gltf_document(path)
        primitives = [p for mesh in document.get("meshes", []) for p in mesh["primitives"]]
        if len(primitives) != 1 or "TANGENT" not in primitives[0]["attributes"]:
            return None
        accessor = document["accessors"][primitives[0]["attributes"]["TANGENT"]]
        view = document["bufferViews"][accessor["bufferView"]]
        data = binary if "uri" not in document["buffers"][view["buffer"]] else \
            _buffer(path, document["buffers"][view["buffer"]]["uri"])
        start = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
        stride = view.get("byteStride", 16)
        dtype = GLTF_COMPONENTS[accessor["componentType"]]
        raw = np.frombuffer(data, np.uint8, count=stride * (accessor["count"] - 1) + 16,
                            offset=start)
        rows = np.lib.stride_tricks.as_strided(raw, (accessor["count"], 16), (stride, 1))
        tangents = rows.copy().view(dtype).reshape(-1, 4).astype(np.float32)
    except (KeyError, IndexError, ValueError, TypeError, OSError):
        return None
    usable = (len(tangents) == count and np.isfinite(tangents).all()
              and np.all(np.abs(np.abs(tangents[:, 3]) - 1) < 1e-3))
    if not usable:
        return None
    tangents[:, 3] = np.sign(tangents[:, 3])
    return tangents


def _gltf_document(path: Path) -> tuple[dict, bytes]:
    """The JSON of a .gltf, or of a .glb with its binary chunk."""
    data = path.read_bytes()
    if path.suffix.lower() == ".gltf":
        return json.loads(data), b""
    length = int.from_bytes(data[12:16], "little")
    document = json.loads(data[20:20 + length])
    binary_start = 20 + length + 8
    return document, data[binary_start:]


def _buffer(path: Path, uri: str) -> bytes:
    if uri.startswith("data:"):
        import base64

        return base64.b64decode(uri.split(",", 1)[1])
    return (path.parent / uri).read_bytes()


def read_parts(path: Path) -> _Parts:
    """Everything in the file as one set of arrays (a scene's nodes placed by their
    transforms; the first material's textures)."""
    import logging

    import trimesh

    logging.getLogger("trimesh").setLevel(logging.CRITICAL)  # its warnings are ours to say
    try:
        loaded = trimesh.load(path, process=False, maintain_order=True)
    except Exception as error:  # trimesh raises many kinds; any means: not readable
        detail = str(error).splitlines()[0][:120] if str(error) else type(error).__name__
        if isinstance(error, IndexError):
            raise UsageError(f"{path}: triangle indices point past its vertices ({detail})") \
                from None
        raise UsageError(f"{path}: not a readable {path.suffix[1:].upper()} file "
                         f"({detail})") from None
    if isinstance(loaded, trimesh.Scene):
        placed = []
        for node in loaded.graph.nodes_geometry:
            transform, name = loaded.graph[node]
            geometry = loaded.geometry.get(name)
            if isinstance(geometry, trimesh.Trimesh):
                placed.append((geometry, np.asarray(transform, dtype=np.float64)))
    elif isinstance(loaded, trimesh.Trimesh):
        placed = [(loaded, np.eye(4))]
    else:
        placed = []
    if not placed:
        raise UsageError(f"{path}: has no triangles")
    return _concatenate(placed)


def _concatenate(placed) -> _Parts:
    """One set of arrays for the placed geometries; a single untransformed one's arrays are
    used as trimesh holds them (no copies: a million triangles' worth is 60 MB)."""
    positions, faces, uvs, colors, normals, offset = [], [], [], [], [], 0
    for geometry, transform in placed:
        vertices = np.asarray(geometry.vertices, dtype=np.float64)
        moved = not np.array_equal(transform, np.eye(4))
        if moved:
            with np.errstate(invalid="ignore", over="ignore"):  # NaN vertices: refused later
                vertices = vertices @ transform[:3, :3].T + transform[:3, 3]
        positions.append(vertices)
        triangles = np.asarray(geometry.faces, dtype=np.int64).reshape(-1, 3)
        faces.append(triangles + offset if offset else triangles)
        offset += len(vertices)
        visual = geometry.visual
        uv = getattr(visual, "uv", None)
        uvs.append(np.asarray(uv, dtype=np.float64) if uv is not None
                   and len(uv) == len(vertices) else None)
        colors.append(_vertex_colors(visual, len(vertices)))
        # trimesh keeps a file's own normals in its cache; read without its check, which
        # hashes every array (a quarter of a second for a million triangles)
        stored = geometry._cache.cache.get("vertex_normals")
        if stored is not None and len(stored) == len(vertices):
            stored = np.asarray(stored, dtype=np.float64)
            normals.append(stored @ np.linalg.inv(transform[:3, :3]) if moved else stored)
        else:
            normals.append(None)
    return _Parts(_joined(positions), _joined(faces), _all_or_none(uvs),
                  _all_or_none(colors), _all_or_none(normals),
                  getattr(placed[0][0].visual, "material", None))


def _joined(arrays):
    return arrays[0] if len(arrays) == 1 else np.concatenate(arrays)


def _all_or_none(arrays):
    return None if any(a is None for a in arrays) else _joined(arrays)


def _missing_textures(path: Path) -> list[str]:
    """Image files the model names that are not there: an OBJ's MTL map_Kd / map_Bump /
    norm lines, a glTF's images[].uri (files, not data: URIs)."""
    folder, names = path.parent, []
    if path.suffix.lower() == ".obj":
        for library in re.findall(r"^\s*mtllib\s+(.+?)\s*$", _text(path), re.M):
            mtl = folder / library
            if not mtl.is_file():
                names.append(library)
                continue
            names += re.findall(r"^\s*(?:map_Kd|map_Bump|bump|norm)\s+(?:-\S+\s+\S+\s+)*(.+?)\s*$",
                                _text(mtl), re.M | re.I)
    elif path.suffix.lower() == ".gltf":
        try:
            images = json.loads(_text(path)).get("images", [])
        except (ValueError, AttributeError):
            return []
        names = [image["uri"] for image in images
                 if isinstance(image, dict) and "uri" in image
                 and not str(image["uri"]).startswith("data:")]
    return [name for name in names if not (folder / name).is_file()]


def _text(path: Path) -> str:
    return path.read_text(encoding="utf-8", errors="replace")


def _drop_degenerate(path: Path, positions: np.ndarray, faces: np.ndarray):
    """(faces, their face_cross) without the degenerate ones: no area (relative to the
    model's size) or a repeated vertex; a warning where any go."""
    from app.core.meshmath import face_cross

    cross = face_cross(positions, faces)
    scale = max(float(np.ptp(positions, axis=0).max()), 1e-30)
    limit = (1e-12 * scale * scale) ** 2
    degenerate = np.empty(len(faces), bool)
    for start in range(0, len(faces), 1 << 16):
        part = slice(start, start + (1 << 16))
        f, c = faces[part], cross[part]
        degenerate[part] = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | \
            (f[:, 0] == f[:, 2]) | (c[:, 0] ** 2 + c[:, 1] ** 2 + c[:, 2] ** 2 <= limit)
    if not degenerate.any():
        return faces, cross
    if degenerate.all():
        raise UsageError(f"{path}: has no triangles (all {len(faces)} are degenerate)")
    warn(f"{path}: {int(degenerate.sum())} degenerate triangles (no area) dropped")
    return faces[~degenerate], cross[~degenerate]


def _normals(stored, positions: np.ndarray, faces: np.ndarray, cross=None) -> np.ndarray:
    """The file's vertex normals where it has them; where it has none, or one is not a
    usable direction, the area-weighted normal of the faces around (`cross`: the faces'
    face_cross, where the caller has it)."""
    from app.core.meshmath import face_normals

    if stored is None:
        return face_normals(positions, faces, cross)
    lengths = np.linalg.norm(stored, axis=1)
    usable = np.isfinite(lengths) & (lengths > 1e-6)
    if usable.all():
        return stored / lengths[:, None]
    averaged = face_normals(positions, faces, cross)
    return np.where(usable[:, None], stored / np.where(usable, lengths, 1.0)[:, None], averaged)


def _vertex_colors(visual, count: int) -> np.ndarray | None:
    """RGBA 0..1 per vertex: a PLY's or OBJ's colours, or a glTF's COLOR_0 beside its UVs."""
    if getattr(visual, "kind", None) == "vertex":
        colors = np.asarray(visual.vertex_colors)
    else:
        colors = getattr(visual, "vertex_attributes", {}).get("color")
        if colors is None:
            return None
        colors = np.asarray(colors)
    if colors.ndim != 2 or len(colors) != count or colors.shape[1] not in (3, 4):
        return None
    if colors.shape[1] == 3:
        colors = np.concatenate([colors, np.full((count, 1), 255, colors.dtype)], axis=1)
    scale = 255.0 if colors.dtype == np.uint8 else 1.0
    return np.clip(colors.astype(np.float64) / scale, 0.0, 1.0)


def _fit_unit_sphere(positions: np.ndarray) -> np.ndarray:
    low, high = positions.min(axis=0), positions.max(axis=0)
    centred = positions - (low + high) / 2
    radius = float(np.linalg.norm(centred, axis=1).max())
    return centred / radius if radius > 0 else centred


def _box_uv(positions, faces, normals, colors):
    """Box projection: every triangle gets its own three vertices, with (u, v) the two
    coordinates its face normal is furthest from, over the unit sphere's [-1, 1]."""
    corners = positions[faces]  # T x 3 x 3
    face_normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    axis = np.abs(face_normal).argmax(axis=1)
    plane = np.array([[1, 2], [0, 2], [0, 1]])[axis]  # T x 2
    flat = corners.reshape(-1, 3)
    uv = np.take_along_axis(flat, np.repeat(plane, 3, axis=0), axis=1) * 0.5 + 0.5
    split = faces.ravel()
    new_faces = np.arange(len(split)).reshape(-1, 3)
    return (flat, new_faces, uv, normals[split],
            None if colors is None else colors[split])


def _first(material, *names):
    for name in names:
        image = getattr(material, name, None)
        if image is not None:
            return image
    return None


def _texture(label: str, image) -> ImageTexture | None:
    """A PIL image as an RGBA8 texture (row 0 on top, as the scene's textures)."""
    if image is None or not hasattr(image, "convert"):
        return None
    pixels = np.asarray(image.convert("RGBA"), dtype=np.uint8)
    return ImageTexture(pixels, label=label)
