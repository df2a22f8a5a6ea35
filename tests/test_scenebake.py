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
