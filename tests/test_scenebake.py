"""`texlab bake --scene FILE.glb`: the scene baker against physics (a closed glowing box),
its seams stitched, its files, and the lightmaps technique drawing the baked scene. The
scenes are made here (app.tools.models.lit_room, and a glowing box)."""

import json

import numpy as np
import pytest

from app.cli import main
from app.lightmap import scenebake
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
