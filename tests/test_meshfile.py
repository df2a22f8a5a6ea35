"""Meshes from files (`--mesh FILE`): the shipped models load with their own textures, a
model drawn by the GPU matches the CPU reference, and every broken mesh of the README's
table gets its one line (exit 2) or its documented fallback (a warning), through every
command that takes --mesh. The test meshes are written here."""

import json

import numpy as np
import pytest
from PIL import Image

from app import meshfile
from app.cli import main

from conftest import ROOT

MODELS = ROOT / "assets" / "models"
TRIANGLE = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"


def _write(folder, name, text):
    path = folder / name
    path.write_text(text)
    return path


def _ply(folder, name, vertices, faces, vertex_count=None):
    """An ASCII PLY; faces are lists (so quads and out-of-range indices can be written)."""
    header = ["ply", "format ascii 1.0", f"element vertex {vertex_count or len(vertices)}",
              "property float x", "property float y", "property float z",
              f"element face {len(faces)}", "property list uchar int vertex_indices",
              "end_header"]
    body = [" ".join(map(str, v)) for v in vertices]
    body += [" ".join(map(str, [len(f), *f])) for f in faces]
    return _write(folder, name, "\n".join(header + body) + "\n")


def _uv_obj(folder, name, extra=""):
    return _write(folder, name, extra + TRIANGLE + "vt 0 0\nvt 1 0\nvt 0 1\n"
                  "f 1/1 2/2 3/3\n")


# name -> (writes the file into a folder, exit code, what the one stderr line says)
BAD_MESHES = {
    "empty": (lambda d: _write(d, "empty.obj", ""), 2, "has no triangles"),
    "points only": (lambda d: _write(d, "points.obj", TRIANGLE), 2, "has no triangles"),
    "NaN vertex": (lambda d: _write(d, "nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
                   2, "1 vertices are NaN or infinite"),
    "infinite vertex": (lambda d: _ply(d, "inf.ply", [(0, 0, 0), (1, 0, 0), ("inf", 1, 0)],
                                       [(0, 1, 2)]), 2, "NaN or infinite"),
    "index out of range (OBJ)": (lambda d: _write(d, "oor.obj", TRIANGLE + "f 1 2 9\n"), 2,
                                 "triangle indices point past its vertices"),
    "index out of range (PLY)": (lambda d: _ply(d, "oor.ply", [(0, 0, 0), (1, 0, 0), (0, 1, 0)],
                                                [(0, 1, 7)]), 2, "point past its 3 vertices"),
    "all degenerate": (lambda d: _write(d, "flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"),
                       2, "all 1 are degenerate"),
    "not a mesh": (lambda d: _write(d, "junk.glb", "this is not glTF"), 2,
                   "not a readable GLB file"),
    "unknown kind": (lambda d: _write(d, "model.stl3", "solid"), 2, "texlab reads meshes from"),
    "no such file": (lambda d: d / "nowhere.obj", 2, "no such file"),
}
FALLBACKS = {
    "no UVs": (lambda d: _write(d, "bare.obj", TRIANGLE + "f 1 2 3\n"),
               "no texture coordinates; box-projected ones generated"),
    "degenerate triangles": (lambda d: _write(d, "some.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                              "v 2 0 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
                                              "f 1/1 2/2 3/3\nf 1/1 2/2 4/4\n"),
                             "1 degenerate triangles (no area) dropped"),
    "missing texture (MTL)": (lambda d: (_write(d, "m.mtl", "newmtl a\nmap_Kd gone.png\n"),
                                         _uv_obj(d, "lost.obj", "mtllib m.mtl\nusemtl a\n"))[1],
                              "the texture gone.png it names is missing"),
    "missing texture (glTF)": (lambda d: _gltf_missing_image(d),
                               "the texture gone.png it names is missing"),
}
COMMANDS = {
    "shot": lambda path, out: ["shot", "--technique", "texture-mapping", "--mesh", str(path),
                               "--size", "64x40", "-o", str(out / "shot.png")],
    "compare": lambda path, out: ["compare", "--technique", "texture-mapping", "--mesh",
                                  str(path), "--size", "64x40", *ONE_STATE],
    "run": lambda path, out: ["run", "--technique", "texture-mapping", "--mesh", str(path)],
}
ONE_STATE = ["--set", "texture=checker", "--set", "filter=NEAREST", "--set", "wrap=REPEAT",
             "--set", "scale=1", "--set", "env=MODULATE", "--set", "interpolation=perspective",
             "--set", "view=scene"]


def _gltf_triangle(folder, name, tangents=None, image_uri=None):
    """A one-triangle glTF in the z = 0 plane (buffers inline), with TEXCOORD_0, and
    TANGENT (3 x 4) and a base colour image where given."""
    import base64

    arrays = [np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32),
              np.array([[0, 0], [1, 0], [0, 1]], np.float32)]
    attributes = {"POSITION": 0, "TEXCOORD_0": 1}
    if tangents is not None:
        arrays.append(np.asarray(tangents, np.float32))
        attributes["TANGENT"] = 2
    blob = b"".join(a.tobytes() for a in arrays)
    offsets = np.cumsum([0] + [a.nbytes for a in arrays])
    kinds = {3: "VEC3", 2: "VEC2", 4: "VEC4"}
    primitive = {"attributes": attributes, "material": 0}  # (trimesh reads UVs with one)
    gltf = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "scene": 0,
            "nodes": [{"mesh": 0}], "meshes": [{"primitives": [primitive]}],
            "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;"
                         f"base64,{base64.b64encode(blob).decode()}"}],
            "bufferViews": [{"buffer": 0, "byteOffset": int(offsets[k]),
                             "byteLength": int(a.nbytes)} for k, a in enumerate(arrays)],
            "accessors": [{"bufferView": k, "componentType": 5126, "count": 3,
                           "type": kinds[a.shape[1]]} for k, a in enumerate(arrays)]}
    gltf["accessors"][0].update({"min": [0, 0, 0], "max": [1, 1, 0]})
    gltf["materials"] = [{"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1]}}]
    if image_uri:
        gltf["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
        gltf.update({"textures": [{"source": 0}], "images": [{"uri": image_uri}]})
    return _write(folder, name, json.dumps(gltf))


def _gltf_missing_image(folder):
    """A one-triangle glTF whose texture is a file that is not there."""
    return _gltf_triangle(folder, "lost.gltf", image_uri="gone.png")


def _lines(capsys):
    return capsys.readouterr().err.strip().splitlines()


@pytest.mark.parametrize("command", sorted(COMMANDS))
@pytest.mark.parametrize("case", sorted(BAD_MESHES))
def test_a_broken_mesh_gets_one_line_and_exit_2(tmp_path, capsys, command, case):
    write, code, message = BAD_MESHES[case]
    path = write(tmp_path)
    assert main(COMMANDS[command](path, tmp_path)) == code
    lines = _lines(capsys)
    assert len(lines) == 1 and lines[0].startswith("texlab: ") and message in lines[0], lines
    assert not (tmp_path / "shot.png").exists()


@pytest.mark.parametrize("command", ["shot", "compare"])
@pytest.mark.parametrize("case", sorted(FALLBACKS))
def test_a_mesh_with_a_fallback_draws_and_says_so(gl, tmp_path, capsys, command, case):
    write, message = FALLBACKS[case]
    path = write(tmp_path)
    assert main(COMMANDS[command](path, tmp_path)) == 0
    warnings = [line for line in _lines(capsys) if line.startswith("texlab: warning: ")]
    assert len(warnings) == 1 and message in warnings[0], warnings


def test_the_shipped_models_bring_their_own_textures_uvs_and_colours():
    crate = meshfile.load(MODELS / "crate.obj")
    assert crate.triangles == 12 and crate.has_uv and crate.texture.size == (256, 192)
    pebble = meshfile.load(MODELS / "pebble.glb")
    assert pebble.triangles == 3968 and pebble.has_colors and pebble.normal_map is not None
    for model in (crate, pebble):  # fitted to the unit sphere, centred
        radius = np.linalg.norm(model.mesh.positions, axis=1).max()
        assert radius == pytest.approx(1.0, abs=1e-5)
    # The crate's texture is its own atlas, not the technique's: the -y face is cyan.
    atlas = np.asarray(Image.open(MODELS / "crate.png").convert("RGBA"))
    assert np.array_equal(crate.texture.pixels, atlas)


def test_the_shipped_models_are_their_generator_s_output(tmp_path):
    from app.tools import models

    models.write(tmp_path)
    for name in ("crate.obj", "crate.mtl", "crate.png"):
        assert (tmp_path / name).read_bytes() == (MODELS / name).read_bytes(), name
    made, shipped = meshfile.load(tmp_path / "pebble.glb"), meshfile.load(MODELS / "pebble.glb")
    assert np.array_equal(made.mesh.positions, shipped.mesh.positions)
    assert np.array_equal(made.texture.pixels, shipped.texture.pixels)


def test_a_model_drawn_by_the_gpu_matches_the_cpu_reference(gl, capsys):
    """The model in the cube's place, GPU against the reference, as for the technique's
    own objects: its mesh goes through both renderers."""
    assert main(["compare", "--technique", "texture-mapping", "--mesh",
                 str(MODELS / "pebble.glb"), "--size", "96x60", "--json", *ONE_STATE]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["passed"] and len(report["cases"]) == 1


def test_the_model_replaces_the_cube_and_wears_its_texture(gl, tmp_path):
    plain, crate = tmp_path / "plain.png", tmp_path / "crate.png"
    assert main(["shot", "--technique", "texture-mapping", "--size", "160x100",
                 "-o", str(plain)]) == 0
    assert main(["shot", "--technique", "texture-mapping", "--size", "160x100",
                 "--mesh", str(MODELS / "crate.obj"), "-o", str(crate)]) == 0
    a, b = (np.asarray(Image.open(p)).astype(int) for p in (plain, crate))
    right = (slice(None), slice(80, None))
    assert np.abs(a[right] - b[right]).mean() > 5  # the crate, not the cube
    assert np.array_equal(a[:, :40], b[:, :40])  # the floor quad as before


def test_the_uv_layout_view_draws_the_model_s_triangles():
    from app.techniques import Inputs, get

    technique = get("texture-mapping").with_model(meshfile.load(MODELS / "crate.obj"))
    frame = technique.frame(technique.state({"view": "texture-space"}), Inputs((160, 100)))
    layout = next(d for d in frame.draws if d.mesh.label == "strokes"
                  and len(d.mesh.indices) > 30)
    assert len(layout.mesh.indices) == 2 * 30  # 30 distinct UV edges, one quad each


def test_meshes_go_only_to_the_techniques_that_draw_them(tmp_path, capsys):
    assert main(["shot", "--technique", "lightmaps", "--mesh", str(MODELS / "crate.obj"),
                 "-o", str(tmp_path / "x.png")]) == 2
    line, = _lines(capsys)
    assert "lightmaps draws its own objects" in line and "texture-mapping" in line


def test_the_cpu_reference_and_the_window_have_triangle_limits(tmp_path, capsys, monkeypatch):
    grid = 4
    vertices = [(x, y, 0) for y in range(grid + 1) for x in range(grid + 1)]
    faces = [(y * 5 + x, y * 5 + x + 1, y * 5 + x + 6) for y in range(grid) for x in range(grid)]
    path = _ply(tmp_path, "grid.ply", vertices, faces)  # 16 triangles
    monkeypatch.setattr(meshfile, "REFERENCE_TRIANGLES", 10)
    assert main(COMMANDS["compare"](path, tmp_path)) == 2
    line, = [s for s in _lines(capsys) if "warning" not in s]
    assert "has 16 triangles; the CPU reference draws at most 10" in line
    assert main(["probe", "--technique", "texture-mapping", "--mesh", str(path), "--size",
                 "64x40", "--pixel", "32,20"]) == 2
    line, = [s for s in _lines(capsys) if "warning" not in s]
    assert line.startswith("texlab: probe: grid.ply has 16 triangles; the CPU reference draws "
                           "at most 10 (the window draws up to 1,000,000)"), line
    monkeypatch.setattr(meshfile, "WINDOW_TRIANGLES", 10)
    meshfile._load.cache_clear()
    assert main(COMMANDS["run"](path, tmp_path)) == 2
    assert "16 triangles, more than the 10 texlab draws" in _lines(capsys)[-1]
    monkeypatch.setattr(meshfile, "MAX_FILE_MB", 0)
    assert main(COMMANDS["shot"](path, tmp_path)) == 2
    assert "more than the 0 MB texlab reads" in _lines(capsys)[-1]


def test_quads_and_polygons_are_split_into_triangles(tmp_path):
    path = _ply(tmp_path, "quad.ply", [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)],
                [(0, 1, 2, 3)])
    model = meshfile.load(path)  # no UVs: a warning, box-projected
    assert model.triangles == 2 and not model.has_uv
    assert model.mesh.uv.min() >= 0.0 and model.mesh.uv.max() <= 1.0


def test_mirrored_uvs_give_left_handed_tangent_frames():
    """The crate's -z and -y faces run u backwards: their 8 vertices get w = -1, so the
    bitangent N x T w still points where v grows."""
    mesh = meshfile.load(MODELS / "crate.obj").mesh
    assert (mesh.tangents[:, 3] == -1).sum() == 8 and (mesh.tangents[:, 3] == 1).sum() == 16
    faces = mesh.indices
    p, uv = mesh.positions.astype(float), mesh.uv.astype(float)
    for a, b, c in faces:  # B = N x T * w agrees with dP/dv on every triangle
        e1, e2, d1, d2 = p[b] - p[a], p[c] - p[a], uv[b] - uv[a], uv[c] - uv[a]
        dp_dv = (e2 * d1[0] - e1 * d2[0]) / (d1[0] * d2[1] - d2[0] * d1[1])
        t = mesh.tangents[a]
        assert np.dot(np.cross(mesh.normals[a], t[:3]) * t[3], dp_dv) > 0


@pytest.mark.parametrize("technique, state", [
    ("bump-mapping", {"method": "normal-map"}),
    ("blend-modes", {"view": "scene"}),
    ("seams", {"scene": "cube"}),
])
def test_the_other_techniques_draw_a_model_as_the_reference_does(renderer, technique, state):
    """bump-mapping lights the model with its own normal map, blend-modes takes its vertex
    colours as the primary colour, seams shows its texture's mipmaps: GPU against the CPU
    reference, one state each."""
    from app.compare import compare_case
    from app.techniques import get

    configured = get(technique).with_model(meshfile.load(MODELS / "pebble.glb"))
    case = compare_case(renderer, configured, configured.state(state), (48, 30))
    assert case.metrics.passed


def test_blend_modes_takes_the_model_s_vertex_colours_as_the_primary_colour():
    from app.techniques import Inputs, get

    model = meshfile.load(MODELS / "pebble.glb")
    technique = get("blend-modes").with_model(model)
    frame = technique.frame(technique.state({"view": "scene"}), Inputs((64, 40)))
    drawn = [draw.mesh for draw in frame.draws if draw.mesh.label == model.mesh.label]
    assert np.array_equal(drawn[0].colors, model.mesh.colors)
    assert model.mesh.colors[:, 2].max() > model.mesh.colors[:, 0].min()  # cool to warm


def test_the_seams_are_the_edges_whose_corners_carry_two_uvs():
    """The pebble (64 x 32 latitude-longitude): its meridian seam between the 31 rings
    (30 edges) and the 2 x 64 edges into the poles, whose corner has a u of its own in every
    triangle; the crate: all 12 edges (each face its own cell of the atlas)."""
    from app.techniques import seams

    assert len(seams.uv_seams(meshfile.load(MODELS / "pebble.glb").mesh)) == 30 + 2 * 64
    assert len(seams.uv_seams(meshfile.load(MODELS / "crate.obj").mesh)) == 12


def test_a_model_s_gutters_are_dilated_from_its_charts():
    """The crate's atlas has empty cells around the cross: with gutter=on the texels beside
    a chart take its colour, GUTTER rings deep; the charts themselves stay as they were."""
    from app.imaging.uvraster import rasterise
    from app.techniques import seams

    model = meshfile.load(MODELS / "crate.obj")
    plain, dilated = (seams.model_texture(model, g).pixels.astype(int) for g in (False, True))
    covered = rasterise(model.mesh.uv.astype(float), model.mesh.indices, (256, 192)).covered
    assert covered.mean() == pytest.approx(6 / 12, abs=0.02)  # six of the twelve cells
    assert np.array_equal(plain[covered], dilated[covered])
    beside = np.roll(covered, 3, axis=1) & ~covered  # 3 texels right of a chart's edge
    assert np.abs(dilated[beside] - plain[beside]).max(axis=-1).mean() > 20
    reach = covered.copy()
    for _ in range(seams.GUTTER):  # 8-neighbour rings, as the dilation grows
        grown = np.pad(reach, 1)
        reach = np.max([grown[1 + dy:1 + dy + 192, 1 + dx:1 + dx + 256]
                        for dy in (-1, 0, 1) for dx in (-1, 0, 1)], axis=0)
    assert np.array_equal(plain[~reach], dilated[~reach])  # and no further than GUTTER
    assert not np.array_equal(plain[reach], dilated[reach])


def test_a_gltf_s_own_tangents_are_used_and_generated_ones_otherwise(tmp_path):
    """TANGENT's direction from the file wins (here deliberately not what the UVs give:
    +y); without it the frames come from the UVs: +x. The handedness comes from the UVs as
    read (glTF's v runs down, texlab's up: this triangle's frame is left-handed, w = -1)."""
    with_tangents = meshfile.load(_gltf_triangle(tmp_path, "own.gltf",
                                                 tangents=[[0, 1, 0, 1]] * 3))
    assert with_tangents.has_uv
    assert np.array_equal(with_tangents.mesh.tangents, [[0, 1, 0, -1]] * 3)
    generated = meshfile.load(_gltf_triangle(tmp_path, "plain.gltf")).mesh.tangents
    assert np.allclose(generated, [[1, 0, 0, -1]] * 3, atol=1e-6)
