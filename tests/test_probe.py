"""`texlab probe`: the trace of a pixel is the reference's own computation. Its final value is
the reference picture's pixel, its lambda is the one the whole-picture render computes from
that fragment's quad, its texels and weights give the unit's filtered value again, and its
GPU value is the picture the GPU renders."""

import json
import os
import subprocess
import sys

import jsonschema
import numpy as np
import pytest
from PIL import Image

from app.core.scene import ImageTexture, TextureEnvironment
from app.cpu import renderer as cpu
from app.cpu import sampling
from app.probe import probe_frame
from app.shading.lod import LodHeatMap
from app.techniques import TECHNIQUES, Inputs, get

from conftest import ROOT

SIZE = (64, 48)
SCHEMA = json.loads((ROOT / "docs" / "probe.schema.json").read_text())
SHOWCASE_PIXELS = 14  # per showcase state
RANDOM_STATES, RANDOM_PIXELS = 4, 40  # per technique


def texlab(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "app", *args], capture_output=True, text=True,
                          env=env)


def plan():
    """(technique, state, pixels): the showcase states on a grid of pixels, and random states
    at random pixels; at least 2,000 pixels in all."""
    rng = np.random.default_rng(13)
    cases = []
    for technique in TECHNIQUES:
        for state in technique.showcase_states():
            xs = np.linspace(3, SIZE[0] - 4, SHOWCASE_PIXELS).astype(int)
            ys = rng.integers(0, SIZE[1], SHOWCASE_PIXELS)
            cases.append((technique, state, list(zip(xs, ys, strict=True))))
        for _ in range(RANDOM_STATES):  # a random value of every option (not states():
            # enumerating blend-modes' 578 takes seconds)
            state = technique.canonical({option.name: option.values[
                rng.integers(len(option.values))] for option in technique.options})
            pixels = zip(rng.integers(0, SIZE[0], RANDOM_PIXELS),
                         rng.integers(0, SIZE[1], RANDOM_PIXELS), strict=True)
            cases.append((technique, state, list(pixels)))
    return cases


PLAN = plan()


def test_the_plan_covers_every_technique_and_2000_pixels():
    assert {technique.name for technique, _, _ in PLAN} == {t.name for t in TECHNIQUES}
    assert sum(len(pixels) for _, _, pixels in PLAN) >= 2000


def _draw_quads(frame, draw_index, device):
    """The fragments of a draw over the whole picture, as the renderer shades them."""
    fragments, _ = cpu._draw_fragments(frame, frame.draws[draw_index], draw_index, SIZE,
                                       device, sampling.TextureStore(), (0, 0, *SIZE))
    return fragments


def _check_lambda(frame, trace, device, whole_picture):
    """Each unit's lambda equals level_of_detail of the fragment's derivatives in the
    whole-picture rasterisation (not the one-pixel scissor's)."""
    triangle = next((s.data for s in trace.steps if "triangle" in s.data), None)
    if triangle is None or trace.steps[0].data["inset"]:
        return 0
    key = (id(frame), triangle["draw"])
    if key not in whole_picture:
        whole_picture[key] = _draw_quads(frame, triangle["draw"], device)
    fragments = whole_picture[key]
    x, y = trace.steps[0].data["window"]
    index = np.flatnonzero((fragments.x == x) & (fragments.y == y) &
                           (fragments.primitive == triangle["triangle"]))
    assert len(index) == 1
    checked = 0
    material = frame.draws[triangle["draw"]].material
    for unit in trace.facts["units"]:
        if unit["lambda"] is None:
            continue
        texture_unit = material.units[unit["unit"]]
        name = f"coord{unit['unit']}"
        # the heat map shows textureQueryLod's lambda', before MIN_LOD and MAX_LOD clamp it
        lod_of = sampling.unclamped_lod if isinstance(material.shading, LodHeatMap) else \
            sampling.level_of_detail
        lod = lod_of(fragments.footprint(name)[index], texture_unit.texture.size,
                     texture_unit.sampler, device.model)
        assert unit["lambda"] == lod[0]
        checked += 1
    return checked


def _check_texels(frame, trace):
    """The texels the trace names, with its weights, give the unit's value again."""
    triangle = next((s.data for s in trace.steps if "triangle" in s.data), None)
    if triangle is None or trace.steps[0].data["inset"]:
        return 0
    material = frame.draws[triangle["draw"]].material
    if not isinstance(material.shading, TextureEnvironment):
        return 0
    checked = 0
    for unit in trace.facts["units"]:
        texture = material.units[unit["unit"]].texture
        if not isinstance(texture, ImageTexture) or "value" not in unit or not unit["texels"]:
            continue
        levels = sampling.image_levels(texture)
        if any(not (0 <= t["i"] < levels.size(t["level"])[0] and
                    0 <= t["j"] < levels.size(t["level"])[1]) for t in unit["texels"]):
            continue  # the border colour
        total = sum(t["weight"] * levels.texels[t["level"]].gather(
            np.array([t["i"]]), np.array([t["j"]]))[:, 0] for t in unit["texels"]) / 255.0
        assert np.allclose(total, unit["value"], atol=2e-4), (total, unit["value"])
        assert abs(sum(t["weight"] for t in unit["texels"]) - 1.0) < 1e-9
        checked += 1
    return checked


def test_every_traced_pixel_is_the_reference_pixel_and_its_own_computation():
    device = cpu.Device()
    pixels = lambdas = texel_sets = 0
    for technique, state, chosen in PLAN:
        frame = technique.frame(state, Inputs(SIZE, 0.0, None))
        reference = cpu.render(frame, SIZE, device)  # one render per state
        whole_picture, textures = {}, sampling.TextureStore()
        for x, y in chosen:
            x, y = int(x), int(y)
            trace = probe_frame(frame, SIZE, (x, y), device, technique.name, state, "spec",
                                textures=textures)
            expected = tuple(int(c) for c in reference.image[y, x])
            assert trace.reference == expected, (technique.name, state, (x, y))
            assert trace.steps[-1].data["rgba8"] == expected
            assert trace.tie == bool(reference.ties[y, x]), (technique.name, state, (x, y))
            lambdas += _check_lambda(frame, trace, device, whole_picture)
            texel_sets += _check_texels(frame, trace)
            pixels += 1
    assert pixels >= 2000 and lambdas >= 500 and texel_sets >= 300, (pixels, lambdas, texel_sets)


def test_a_trace_tells_the_lecture_s_steps_with_their_numbers():
    technique = get("texture-mapping")
    state = technique.state({"filter": "LINEAR", "env": "MODULATE"})
    frame = technique.frame(state, Inputs((160, 100), 0.0, None))
    trace = probe_frame(frame, (160, 100), (40, 72), cpu.Device(), technique.name, state,
                        "spec")
    titles = [step.title for step in trace.steps]
    assert titles[1].startswith("draw ") and "covers the centre" in titles[1]
    assert titles[2].startswith("interpolated attributes (perspective-correct)")
    assert any(t.startswith("unit 0: lambda = ") for t in titles)
    assert any("GL_LINEAR of texels" in t for t in titles)
    modulate = next(s for s in trace.steps if "GL_MODULATE" in s.title)
    cp, cs = modulate.data["Cp"], modulate.data["Cs"]
    assert np.allclose(modulate.data["result"][:3], cp * cs)
    assert any(line.startswith("C = Cp * Cs = (") for line in modulate.lines)
    assert all(step.spec for step in trace.steps)


def test_a_pixel_of_the_background_says_so_with_the_clear_colour():
    technique = get("texture-mapping")
    state = technique.state()
    frame = technique.frame(state, Inputs((160, 100), 0.0, None))
    trace = probe_frame(frame, (160, 100), (0, 0), cpu.Device(), technique.name, state, "spec")
    assert trace.steps[1].title == "no fragment: the clear colour"
    assert trace.reference == tuple(int(np.floor(c * 255 + 0.5)) for c in frame.clear_color)


def test_bump_mapping_traces_heights_frame_and_each_term():
    technique = get("bump-mapping")
    state = technique.state({"method": "bump", "surface": "quad"})
    frame = technique.frame(state, Inputs((96, 64), 0.0, None))
    trace = probe_frame(frame, (96, 64), (48, 32), cpu.Device(), technique.name, state, "spec")
    bump = next(s for s in trace.steps if s.title.startswith("bump: bU"))
    left, right, below, above = bump.data["heights"]
    assert bump.data["bU"] == left - right and bump.data["bV"] == below - above
    light = next(s for s in trace.steps if s.title.startswith("Blinn-Phong"))
    assert {"N'", "L", "H", "ambient", "diffuse", "specular"} <= set(light.data)
    parallax = get("bump-mapping").state({"method": "occlusion", "surface": "quad"})
    frame = technique.frame(parallax, Inputs((96, 64), 0.0, None))
    trace = probe_frame(frame, (96, 64), (48, 32), cpu.Device(), technique.name, parallax,
                        "spec")
    assert any("layers marched" in s.title for s in trace.steps)


@pytest.fixture(scope="module")
def probe_json(gl, tmp_path_factory):
    args = ["--technique", "minification", "--set", "filter=LINEAR_MIPMAP_LINEAR",
            "--size", "96x64"]
    result = texlab("probe", *args, "--pixel", "40,40", "--json")
    assert result.returncode == 0, result.stderr
    shot = tmp_path_factory.mktemp("probe") / "shot.png"
    made = texlab("shot", *args, "-o", str(shot))
    assert made.returncode == 0, made.stderr
    return json.loads(result.stdout), np.asarray(Image.open(shot).convert("RGBA"))


def test_probe_json_follows_its_schema_and_reads_the_gpu_picture(probe_json):
    data, picture = probe_json
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    jsonschema.validate(data, SCHEMA)
    assert data["pixel"] == [40, 40] and data["size"] == [96, 64]
    # the GPU's value is the picture texlab shot writes for the same state
    assert tuple(data["gpu"][:3]) == tuple(int(c) for c in picture[40, 40, :3])
    low, high = data["interval"]["low"], data["interval"]["high"]
    inside = all(lo <= g <= hi for g, lo, hi in zip(data["gpu"], low, high, strict=True))
    assert data["verdict"] == ("pass" if inside else "fail")


def test_the_schema_rejects_what_it_should():
    bad = {"technique": "x", "steps": []}
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, SCHEMA)


@pytest.mark.parametrize("pixel, message", [
    ("96,10", "texlab: --pixel must be inside the 96x64 picture (x from 0 to 95, y from 0 to "
              "63, origin top-left), got 96,10"),
    ("10,-1", "texlab: --pixel must be inside the 96x64 picture"),
    ("10x20", "texlab: probe: --pixel must be X,Y such as 120,80"),
    ("a,b", "texlab: probe: --pixel must be X,Y such as 120,80"),
    ("1,2,3", "texlab: probe: --pixel must be X,Y such as 120,80 (picture coordinates, origin "
              "top-left), got 1,2,3"),
])
def test_bad_pixels_are_one_line_and_exit_2(pixel, message):
    result = texlab("probe", "--technique", "texture-mapping", "--size", "96x64",
                    f"--pixel={pixel}")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.startswith(message) and len(result.stderr.strip().splitlines()) == 1


def test_a_state_this_context_cannot_draw_is_one_line_and_exit_2(gl):
    from test_features import OLD_GL  # noqa: I001 (a sibling test module)

    if "Mesa" not in gl.ctx.info["GL_VERSION"]:
        pytest.skip("the OpenGL 3.3 context is made with Mesa's version overrides")
    env = dict(os.environ, PYTHONPATH=str(ROOT), **OLD_GL)
    result = subprocess.run([sys.executable, "-m", "app", "probe", "--technique",
                             "mipmap-levels", "--set", "view=lod", "--size", "32x20",
                             "--pixel", "3,3"], capture_output=True, text=True, env=env)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.strip().splitlines() == [
        "texlab: mipmap-levels: view=lod: the heat map needs textureQueryLod (OpenGL 4.0), "
        "which this context lacks"]


def test_probe_picture_is_the_gpu_picture_with_the_trace_beside_it(probe_json, tmp_path):
    _, shot = probe_json
    out = tmp_path / "trace.png"
    args = ["probe", "--technique", "minification", "--set", "filter=LINEAR_MIPMAP_LINEAR",
            "--size", "96x64", "--pixel", "40,40", "--picture", str(out)]
    assert texlab(*args).returncode == 0
    picture = np.asarray(Image.open(out).convert("RGB"))
    assert picture.shape[0] > 64 and picture.shape[1] > 96 * 3  # the steps beside it
    scene = picture[:64, :96].astype(int)
    away = np.ones((64, 96), dtype=bool)
    away[40 - 13:40 + 14, 40 - 13:40 + 14] = False  # the crosshair
    assert np.array_equal(scene[away], shot[:, :, :3].astype(int)[away])
    again = texlab(*args)  # an existing picture is kept
    assert again.returncode == 2 and "already exists (use --force" in again.stderr


def test_under_the_llvmpipe_model_too_the_trace_is_the_reference_pixel():
    """The fixed-point filters (8-bit weights, rounded lerps) record their steps as well."""
    from app.cpu.sampling import LLVMPIPE

    device, rng = cpu.Device(LLVMPIPE), np.random.default_rng(12)
    for technique in TECHNIQUES:
        state = technique.showcase_states()[0]
        frame = technique.frame(state, Inputs(SIZE, 0.0, None))
        reference, textures = cpu.render(frame, SIZE, device), sampling.TextureStore()
        for x, y in zip(rng.integers(0, SIZE[0], 12), rng.integers(0, SIZE[1], 12), strict=True):
            trace = probe_frame(frame, SIZE, (int(x), int(y)), device, technique.name, state,
                                "llvmpipe", textures=textures)
            assert trace.reference == tuple(int(c) for c in reference.image[y, x])
    magnified = get("magnification")
    state = magnified.state({"filter": "LINEAR", "zoom": 16})
    frame = magnified.frame(state, Inputs((128, 128), 0.0, None))
    trace = probe_frame(frame, (128, 128), (64, 64), device, magnified.name, state, "llvmpipe")
    assert any("8-bit weights alpha x 256" in line for step in trace.steps for line in step.lines)
