"""`texlab bake --scene FILE.glb`: the scene baker against physics (a closed glowing box),
its seams stitched, its files, and the lightmaps technique drawing the baked scene. The
scenes are made here (app.tools.models.lit_room, and a glowing box)."""

import json

import numpy as np
import pytest

from app.cli import main
from app.lightmap import radiosity, scenebake
from app.tools import models


def _glb(scene, path):
    path.write_bytes(scene.export(file_type="glb"))
    return path


@pytest.fixture(scope="module")
def room_scene(tmp_path_factory):
    return _glb(models.lit_room(0), tmp_path_factory.mktemp("scene") / "room.glb")


def _glowing_box(path, albedo):
    """A unit cube whose six faces face in, each emitting E = 1 with albedo rho."""
    import trimesh
    from trimesh.visual.material import PBRMaterial

    cube = trimesh.creation.box(bounds=[(0, 0, 0), (1, 1, 1)])
    cube = trimesh.Trimesh(cube.vertices, cube.faces[:, ::-1], process=False).subdivide()
    cube.visual = trimesh.visual.TextureVisuals(material=PBRMaterial(
        baseColorFactor=[albedo, albedo, albedo, 1.0], emissiveFactor=[1.0, 1.0, 1.0]))
    return _glb(trimesh.Scene(cube), path)


def test_a_closed_glowing_box_reaches_its_geometric_series(tmp_path):
    """Every texel sees the box's inside over its whole hemisphere: H = E after the direct
    light, E (1 + rho + ... + rho^N) after N bounces (E / (1 - rho) in the limit)."""
    albedo, bounces = 0.5, 8
    path = _glowing_box(tmp_path / "box.glb", albedo)
    baked = scenebake.bake_scene(path, resolution=8, bounces=bounces, shadow_samples=256)
    scene = scenebake.read_scene(path)
    found = scenebake.texels(scene, baked.unwrapped)
    irradiance = baked.irradiance[found.rows, found.columns, 0] / baked.exposure
    rho = scene.albedo[0, 0]  # 0.5 as glTF stores it: 128 / 255
    assert rho == pytest.approx(albedo, abs=0.005)
    expected = sum(rho ** k for k in range(bounces + 1))
    assert np.median(irradiance) == pytest.approx(expected, rel=0.01)
    assert np.abs(irradiance / expected - 1).max() < 0.02  # texels on chart edges too


def test_the_bake_writes_its_files_and_stitches_its_seams(room_scene, capsys):
    assert main(["bake", "--scene", str(room_scene), "--resolution", "6", "--bounces", "1"]) == 0
    folder = scenebake.default_folder(room_scene)
    assert sorted(p.name for p in folder.iterdir()) == sorted(scenebake.FILES)
    parameters = json.loads((folder / "lightmap.json").read_text())
    seams = parameters["seams"]
    assert parameters["charts"] > 10 and seams["edges"] > 50  # the ball is cut into charts
    assert seams["after"]["seam_jump"] < 0.2 * seams["before"]["seam_jump"]
    assert seams["after"]["seam_jump"] < seams["after"]["interior_jump"]  # no seam shows
    assert "bake: " in capsys.readouterr().err
    assert main(["bake", "--scene", str(room_scene), "--resolution", "6"]) == 2
    assert "already exists (use --force" in capsys.readouterr().err


def test_the_lightmaps_technique_draws_the_baked_scene(room_scene, renderer):
    from app.compare import compare_case
    from app.techniques import get, lightmap_scene

    if not scenebake.default_folder(room_scene).exists():
        assert main(["bake", "--scene", str(room_scene), "--resolution", "6", "--bounces",
                     "1"]) == 0
    technique = get("lightmaps").with_scene(lightmap_scene.load(room_scene))
    pictures = {}
    for mode in ("both", "lightmap", "texture"):
        case = compare_case(renderer, technique, technique.state({"mode": mode}), (64, 40))
        assert case.metrics.passed, mode
        pictures[mode] = case.gpu.astype(float) / 255
    both, light, texture = pictures["both"], pictures["lightmap"], pictures["texture"]
    assert np.abs(both - light * texture).mean() < 0.02  # MODULATE: rho H
    assert light.std() > 0.05  # light and shadow, not a flat colour


def test_scene_errors_are_one_line(tmp_path, room_scene, capsys):
    import trimesh

    dark = _glb(trimesh.Scene(trimesh.creation.box()), tmp_path / "dark.glb")
    assert main(["bake", "--scene", str(dark)]) == 2
    assert "no emissive material" in capsys.readouterr().err
    unbaked = _glb(models.lit_room(0), tmp_path / "unbaked.glb")
    assert main(["shot", "--technique", "lightmaps", "--scene", str(unbaked),
                 "-o", str(tmp_path / "x.png")]) == 2
    assert "no bake in" in capsys.readouterr().err
    assert main(["shot", "--technique", "seams", "--scene", str(room_scene),
                 "-o", str(tmp_path / "x.png")]) == 2
    assert "a baked scene goes to lightmaps" in capsys.readouterr().err
    assert main(["bake", "--scene", str(tmp_path / "none.glb")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["bake", "--scene", str(room_scene), "--resolution", "0"]) == 2
    assert "--resolution must be an integer from 1 to 64, got 0" in capsys.readouterr().err


def _box_with_a_textured_floor(path, white_half, glowing_floor=False):
    """A unit cube facing in whose six faces all emit E = 1; the walls and ceiling are black,
    the floor (y = 0, uv = (x, z)) has base colour factor 1 times a texture half black, half
    white: white where x > 1/2 ("u") or where z < 1/2 ("v", the texture's bottom rows)."""
    import trimesh
    from PIL import Image
    from trimesh.visual.material import PBRMaterial

    cube = trimesh.creation.box(bounds=[(0, 0, 0), (1, 1, 1)])
    inward = cube.faces[:, ::-1]
    walls = trimesh.Trimesh(cube.vertices, inward, process=False)
    walls = trimesh.Trimesh(walls.vertices, walls.faces[walls.face_normals[:, 1] < 0.5],
                            process=False).subdivide()
    walls.visual = trimesh.visual.TextureVisuals(material=PBRMaterial(
        baseColorFactor=[0.0, 0.0, 0.0, 1.0], emissiveFactor=[float(not glowing_floor)] * 3))
    corners = np.array([(0, 0, 0), (0, 0, 1), (1, 0, 1), (1, 0, 0)], float)
    floor = trimesh.Trimesh(corners, [(0, 1, 2), (0, 2, 3)], process=False)
    pixels = np.zeros((64, 64, 3), np.uint8)
    if white_half == "u":
        pixels[:, 32:] = 255  # u > 1/2
    else:
        pixels[32:] = 255  # the bottom rows: v < 1/2
    texture = Image.fromarray(pixels)
    floor.visual = trimesh.visual.TextureVisuals(uv=corners[:, [0, 2]], material=PBRMaterial(
        baseColorFactor=[float(not glowing_floor)] * 3 + [1.0], emissiveFactor=[1.0, 1.0, 1.0],
        baseColorTexture=texture, emissiveTexture=texture if glowing_floor else None))
    scene = trimesh.Scene()
    scene.add_geometry(walls, geom_name="walls")
    scene.add_geometry(floor, geom_name="floor")
    return _glb(scene, path)


@pytest.mark.parametrize("white_half", ["u", "v"])
def test_light_bounces_off_the_white_half_of_a_textured_floor_only(tmp_path, white_half):
    """Every face glows with E = 1, so the floor receives H = 1 everywhere and, after one
    bounce, sends rho(x) from each point: only its white half. A wall or ceiling texel's
    bounced light is then exactly the form factor from it to the floor's white half (the
    point-to-polygon formula). With the texture's mean (1/2) everywhere it would be half the
    factor to the whole floor: up to 0.25 off beside the floor."""
    path = _box_with_a_textured_floor(tmp_path / "box.glb", white_half)
    baked = scenebake.bake_scene(path, resolution=16, bounces=1, shadow_samples=128)
    scene = scenebake.read_scene(path)
    found = scenebake.texels(scene, baked.unwrapped)
    irradiance = baked.irradiance[found.rows, found.columns, 0] / baked.exposure
    floor = found.receivers.normal[:, 1] > 0.5
    albedo = scenebake.texel_albedo(scene, baked.unwrapped, found)[floor, 0]
    x, z = found.receivers.position[floor, 0], found.receivers.position[floor, 2]
    white = x > 0.5 if white_half == "u" else z < 0.5
    away = np.abs((x if white_half == "u" else z) - 0.5) > 0.07  # texels off the split
    assert np.all(albedo[white & away] > 0.99) and np.all(albedo[~white & away] < 0.01)
    if white_half == "u":
        quad = [(0.5, 0, 0), (0.5, 0, 1), (1, 0, 1), (1, 0, 0)]
    else:
        quad = [(0, 0, 0), (0, 0, 0.5), (1, 0, 0.5), (1, 0, 0)]
    others = ~floor
    factor = radiosity.point_to_polygon(found.receivers.position[others],
                                        found.receivers.normal[others],
                                        np.array([quad], float))[:, 0]
    bounced = irradiance[others] - 1.0  # less the direct light, E = 1 from every side
    assert factor.max() > 0.3  # the walls beside the white half see much of it
    error = np.abs(bounced - factor)
    assert np.median(error) < 0.01
    # Where a wall meets the floor at the split, the factor jumps from 0 to 1/2 within a
    # texel; the bake reads the floor's light between texel centres, so it is blurred there.
    position = found.receivers.position[others]
    across = position[:, 0] if white_half == "u" else position[:, 2]
    off_the_jump = np.hypot(across - 0.5, position[:, 1]) > 0.1
    assert error[off_the_jump].max() < 0.03
    uniform = scenebake.Scene(scene.positions, scene.faces, scene.albedo, scene.emission)
    flat = scenebake.texel_albedo(uniform, baked.unwrapped, found)[floor, 0]
    assert np.allclose(flat, 128 / 255, atol=0.005)  # the texture's mean, without the texture


def test_an_emissive_texture_lights_from_its_bright_half_only(tmp_path):
    """The floor alone glows, through an emissive texture half black, half white; nothing
    reflects. The ceiling's direct light is then the form factor to the white half (each
    shadow ray carries the emission where it ends), not half the factor to the floor."""
    path = _box_with_a_textured_floor(tmp_path / "box.glb", "u", glowing_floor=True)
    baked = scenebake.bake_scene(path, resolution=8, bounces=0, shadow_samples=256)
    scene = scenebake.read_scene(path)
    found = scenebake.texels(scene, baked.unwrapped)
    irradiance = baked.irradiance[found.rows, found.columns, 0] / baked.exposure
    ceiling = found.receivers.normal[:, 1] < -0.5
    quad = np.array([[(0.5, 0, 0), (0.5, 0, 1), (1, 0, 1), (1, 0, 0)]], float)
    factor = radiosity.point_to_polygon(found.receivers.position[ceiling],
                                        found.receivers.normal[ceiling], quad)[:, 0]
    x = found.receivers.position[ceiling, 0]
    assert np.median(np.abs(irradiance[ceiling] - factor)) < 0.01
    assert np.abs(irradiance[ceiling] - factor).max() < 0.03
    assert irradiance[ceiling][x > 0.75].mean() > 1.5 * irradiance[ceiling][x < 0.25].mean()


def test_a_fine_texture_bounces_its_mean_not_an_aliased_sample(tmp_path):
    """A floor texture finer than the lightmap (a checker of 1 cm texels under 12.5 cm
    lightmap texels) gives every texel about its mean, 1/2: the texture is read from the
    mipmap level as coarse as the texel's footprint, not at one point (which would give
    texels of 0 and 1)."""
    import trimesh
    from PIL import Image
    from trimesh.visual.material import PBRMaterial

    pixels = (np.add.outer(np.arange(100), np.arange(100)) % 2 * 255).astype(np.uint8)
    corners = np.array([(0, 0, 0), (0, 0, 1), (1, 0, 1), (1, 0, 0)], float)
    floor = trimesh.Trimesh(corners, [(0, 1, 2), (0, 2, 3)], process=False)
    floor.visual = trimesh.visual.TextureVisuals(uv=corners[:, [0, 2]], material=PBRMaterial(
        baseColorFactor=[1.0, 1.0, 1.0, 1.0], emissiveFactor=[1.0, 1.0, 1.0],
        baseColorTexture=Image.fromarray(np.stack([pixels] * 3, axis=2))))
    path = _glb(trimesh.Scene(floor), tmp_path / "floor.glb")
    scene = scenebake.read_scene(path)
    unwrapped = scenebake.unwrap(scene, 8.0)
    found = scenebake.texels(scene, unwrapped)
    albedo = scenebake.texel_albedo(scene, unwrapped, found)
    assert len(albedo) > 40
    assert np.abs(albedo - 0.5).max() < 0.1


def test_the_checker_floor_reaches_the_bake_as_its_squares(tmp_path):
    """lit_room(checker_floor=True), the bench's textured scene: through GLB, the floor's
    texels read the two albedos of its squares (the dark one at x, z in 0..1 m)."""
    path = _glb(models.lit_room(0, checker_floor=True), tmp_path / "checker.glb")
    scene = scenebake.read_scene(path)
    unwrapped = scenebake.unwrap(scene, 4.0)
    found = scenebake.texels(scene, unwrapped)
    floor = (found.receivers.normal[:, 1] > 0.5) & (found.receivers.position[:, 1] < 0.01)
    albedo = scenebake.texel_albedo(scene, unwrapped, found)[floor, 0]  # not the box tops
    x, z = found.receivers.position[floor, 0], found.receivers.position[floor, 2]
    dark, light = (np.asarray(c) / 255.0 for c in models.FLOOR_CHECKER)
    inside = (np.abs(x - np.round(x)) > 0.2) & (np.abs(z - np.round(z)) > 0.2)
    square = (np.floor(x) + np.floor(z)) % 2
    assert np.allclose(albedo[inside & (square == 0)], dark[0], atol=0.01)
    assert np.allclose(albedo[inside & (square == 1)], light[0], atol=0.01)


@pytest.fixture(scope="module")
def checker_scene(tmp_path_factory):
    """lit_room(checker_floor=True) through GLB, baked small: a textured floor beside
    plain-coloured walls."""
    path = _glb(models.lit_room(0, checker_floor=True),
                tmp_path_factory.mktemp("checker") / "checker.glb")
    assert main(["bake", "--scene", str(path), "--resolution", "4", "--bounces", "1"]) == 0
    return path


def test_a_textured_scene_is_drawn_with_its_own_texture(checker_scene, renderer):
    """The checker floor's texture on unit 0 (first UV set), the lightmap on unit 1: the
    texture mode shows the squares (both albedos), both = texture x lightmap, an untextured
    wall keeps its colour, and GPU and CPU reference agree in every mode."""
    from app.compare import compare_case
    from app.techniques import get, lightmap_scene

    baked = lightmap_scene.load(checker_scene)
    textured = [part for part in baked.parts if part.texture is not None]
    assert len(textured) == 1 and len(baked.parts) > 3
    scene = scenebake.read_scene(checker_scene)
    stored = next(m for m in scene.materials if m.texture is not None).texture
    assert np.array_equal(textured[0].texture.pixels[..., :3], stored)  # the bake's bytes
    technique = get("lightmaps").with_scene(baked)
    size = (96, 64)
    pictures = {}
    for mode in ("texture", "both", "lightmap", "overbright", "dynamic", "density"):
        case = compare_case(renderer, technique, technique.state({"mode": mode}), size)
        assert case.metrics.passed, (mode, case.metrics)
        pictures[mode] = case
    texture = pictures["texture"].gpu[..., :3].astype(float) / 255
    dark, light = (np.asarray(c[:3]) / 255.0 for c in models.FLOOR_CHECKER)
    lower = texture[size[1] * 3 // 4:]  # the floor, seen from the room's open side
    is_dark = np.abs(lower - dark).max(axis=2) < 0.02
    is_light = np.abs(lower - light).max(axis=2) < 0.02
    assert is_dark.mean() > 0.08 and is_light.mean() > 0.08  # both squares, as stored
    row = np.where(is_dark[len(lower) // 2], 0, np.where(is_light[len(lower) // 2], 1, -1))
    row = row[row >= 0]
    assert np.count_nonzero(np.diff(row)) >= 2  # along a row the squares alternate
    red = np.asarray((0.8, 0.2, 0.15))  # the red wall: its factor, no texture
    assert (np.abs(texture - red).max(axis=2) < 0.01).sum() > 50
    exact = {mode: compare_case(renderer, technique, technique.state({"mode": mode}), size,
                                model="llvmpipe").reference.image[..., :3].astype(float) / 255
             for mode in ("both", "lightmap", "texture")}
    product = exact["texture"] * exact["lightmap"]
    assert np.abs(exact["both"] - product).max() <= 1.01 / 255  # MODULATE: rho H, rounded
    assert np.abs(pictures["both"].gpu[..., :3] / 255 - product).mean() < 0.5 / 255
    dynamic = pictures["dynamic"].gpu[..., :3].astype(float)
    assert (dynamic[..., 0] > dynamic[..., 1] + 40).sum() > 50  # the red wall, lit, is red
    plain = compare_case(renderer, technique, technique.state({"mode": "texture",
                                                              "floor": "plain"}), size)
    assert plain.metrics.passed  # floor=plain: the texture's mean, one colour
    assert plain.gpu[size[1] * 3 // 4:].std() < pictures["texture"].gpu[size[1] * 3 // 4:].std()


def test_compare_passes_every_state_of_a_textured_scene(checker_scene, capsys):
    """`texlab compare --technique lightmaps --scene`: the whole grid (25 states) of the
    checker-floored scene, GPU against the CPU reference's intervals. At 160 x 100 the
    density view's lightmap texels are a few pixels wide; at 96 x 64 (about one pixel) 54%
    of its pixels lie within the sub-texel bits of a texel edge, over the cap of 50%."""
    assert main(["compare", "--technique", "lightmaps", "--scene", str(checker_scene),
                 "--size", "160x100"]) == 0
    assert "25 of 25 within tolerance" in capsys.readouterr().err
