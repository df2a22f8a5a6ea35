"""The scene data model and the technique/option machinery."""

import dataclasses

import numpy as np
import pytest

from app.core.geometry import cube, quad
from app.core.scene import Camera, Frame, ImageTexture, Material, Mesh, Sampler, TextureUnit
from app.errors import UsageError
from app.techniques import TECHNIQUES, get, texture_mapping
from app.techniques.base import Inputs, Option


def test_frames_are_immutable():
    frame = Frame(Camera(), ())
    with pytest.raises(dataclasses.FrozenInstanceError):
        frame.camera = Camera(eye=(1, 2, 3))
    mesh = cube()
    with pytest.raises(ValueError):
        mesh.positions[0, 0] = 5.0  # arrays are read-only


def test_invalid_state_names_are_rejected():
    with pytest.raises(ValueError, match="wrap mode 'CLAMP'"):
        Sampler(wrap_s="CLAMP")
    with pytest.raises(ValueError, match="interpolation"):
        Material(interpolation="linear")
    with pytest.raises(ValueError, match="H x W x 4"):
        ImageTexture(np.zeros((4, 4, 3), dtype=np.uint8))


def test_a_material_is_drawn_by_the_model_its_parameters_registered():
    from app.core.scene import TextureEnvironment, register_shading
    from app.shading import BUMP, FIXED_FUNCTION, LOD_HEAT_MAP, MODELS
    from app.shading.bump import Lighting
    from app.shading.lod import LodHeatMap

    assert Material().model is FIXED_FUNCTION and isinstance(Material().shading,
                                                             TextureEnvironment)
    assert Material(shading=LodHeatMap()).model is LOD_HEAT_MAP
    assert Material(shading=Lighting(method="parallax")).model is BUMP
    assert len({model.name for model in MODELS}) == len(MODELS)

    @dataclasses.dataclass(frozen=True)
    class Unregistered:
        pass

    with pytest.raises(LookupError, match="no shading model draws Unregistered"):
        _ = Material(shading=Unregistered()).model
    with pytest.raises(ValueError, match="already has a shading model"):
        register_shading(Lighting, BUMP)  # registered once


def test_mesh_build_checks_its_arrays():
    with pytest.raises(ValueError, match="index points past"):
        Mesh.build([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 3)], np.zeros((3, 2)))
    with pytest.raises(ValueError, match="uv has 2 rows for 3 vertices"):
        Mesh.build([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)], np.zeros((2, 2)))


def test_quad_normals_and_tangents_follow_u_with_right_handedness():
    mesh = quad(((-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)))
    assert mesh.normals == pytest.approx(np.tile([0, 0, 1], (4, 1)))
    assert mesh.tangents == pytest.approx(np.tile([1, 0, 0, 1], (4, 1)))


def test_mirrored_uvs_flip_the_tangent_handedness():
    mirrored = quad(((-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)),
                    uv=((1, 0), (0, 0), (0, 1), (1, 1)))
    assert mirrored.tangents[:, :3] == pytest.approx(np.tile([-1, 0, 0], (4, 1)))
    assert (mirrored.tangents[:, 3] == -1).all()


def test_cube_faces_point_outwards_and_wind_counter_clockwise():
    mesh = cube()
    a, b, c = (mesh.positions[mesh.indices[:, k]].astype(float) for k in range(3))
    face_normal = np.cross(b - a, c - a)
    centre = (a + b + c) / 3
    assert (np.sum(face_normal * centre, axis=1) > 0).all()
    assert len(mesh.positions) == 24 and len(mesh.indices) == 12


def test_option_parse_step_and_errors():
    option = Option("wrap", ("REPEAT", "CLAMP_TO_EDGE"), "REPEAT", "w", "doc")
    assert option.parse("clamp_to_edge") == "CLAMP_TO_EDGE"
    assert option.step("CLAMP_TO_EDGE") == "REPEAT" and option.step("REPEAT", -1) == "CLAMP_TO_EDGE"
    with pytest.raises(UsageError, match=r"unknown value 'x' \(choose REPEAT, CLAMP_TO_EDGE\)"):
        option.parse("x")
    with pytest.raises(ValueError, match="reserved"):
        Option("bad", (1,), 1, "h", "help is the window's key")


def test_numeric_option_values_parse_from_text():
    technique = get("texture-mapping")
    assert technique.state({"scale": "3"})["scale"] == 3


def test_states_skip_options_that_do_not_matter():
    technique = get("texture-mapping")
    states = list(technique.states())
    assert len(states) == len({tuple(s.values()) for s in states})
    texture_space = [s for s in states if s["view"] == "texture-space"]
    assert {s["interpolation"] for s in texture_space} == {"perspective"}  # unused there
    assert {s["env"] for s in texture_space} == {"MODULATE"}
    procedural = [s for s in states if s["texture"] == "procedural"]
    assert {s["filter"] for s in procedural} == {"LINEAR"}  # no texels to filter


def test_every_state_builds_a_frame_of_valid_draws():
    for technique in TECHNIQUES:
        for state in technique.states():
            frame = technique.frame(state, Inputs((64, 40)))
            assert frame.draws and all(isinstance(d.material, Material) for d in frame.draws)


def test_describe_names_the_opengl_state_and_marks_unused_options():
    technique = get("texture-mapping")
    state = technique.state({"filter": "NEAREST", "wrap": "MIRRORED_REPEAT"})
    meanings = {option.name: meaning for option, _, meaning in technique.describe(state)}
    assert meanings["filter"] == "GL_TEXTURE_MAG_FILTER, GL_TEXTURE_MIN_FILTER = GL_NEAREST"
    assert meanings["wrap"] == "GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T = GL_MIRRORED_REPEAT"
    assert "C = Cp * Cs" in meanings["env"]
    flat = technique.state({"view": "texture-space"})
    assert {o.name: m for o, _, m in technique.describe(flat)}["env"] == "unused here"


def test_the_texture_unit_follows_the_state():
    technique = get("texture-mapping")
    frame = technique.frame(technique.state({"scale": 3, "wrap": "CLAMP_TO_BORDER",
                                             "filter": "NEAREST"}), Inputs((64, 40)))
    unit: TextureUnit = frame.draws[0].material.units[0]
    assert unit.uv_transform == (3.0, 3.0, -1.0, -1.0)  # [0, 1] -> [-1, 2]
    assert unit.uv_skew == (0.0, 0.0)
    assert unit.sampler.wrap_s == unit.sampler.wrap_t == "CLAMP_TO_BORDER"
    assert unit.sampler.min_filter == unit.sampler.mag_filter == "NEAREST"


def test_the_texture_matrix_rotates_about_the_centre_then_translates():
    technique = get("texture-mapping")
    state = technique.state({"rotate": "90", "centre": "0,0", "translate_u": "0.25",
                             "uv": "0,0,1,0,1,1,0,1"})
    corners = texture_mapping.quad_coordinates(state)
    assert np.allclose(corners, [(0.25, 0), (0.25, 1), (-0.75, 1), (-0.75, 0)])


@pytest.mark.parametrize("setting, message", [
    ("lod_bias=9", "option lod_bias: '9' is not -4 to 4"),
    ("lod_bias=nan", "option lod_bias: 'nan' is not -4 to 4"),
    ("anisotropy=0.5", "option anisotropy: '0.5' is not 1 to 16"),
])
def test_out_of_range_values_name_the_range(setting, message):
    name, value = setting.split("=")
    with pytest.raises(UsageError, match=message):
        get("minification").state({name: value})


def test_vectors_parse_numbers_colours_and_names():
    technique = get("texture-mapping")
    assert technique.state({"border": "#ff0000"})["border"] == (1.0, 0.0, 0.0, 1.0)
    assert technique.state({"border": "0,0.5,1"})["border"] == (0.0, 128 / 255, 1.0, 1.0)
    assert technique.state({"centre": "origin"})["centre"] == (0.0, 0.0)
    with pytest.raises(UsageError, match="option uv: '0,0' is not 8 numbers"):
        technique.state({"uv": "0,0"})


def test_range_keys_step_and_stop_at_the_ends():
    bias = get("minification").option("lod_bias")
    assert bias.step(0.0) == 0.25 and bias.step(4.0) == 4.0 and bias.step(-4.0, -1) == -4.0
    scale = get("texture-mapping").option("scale")
    assert scale.step(1.0) == pytest.approx(2 ** 0.5)


@pytest.mark.parametrize("size", [(1, 1), (2, 3), (7, 5), (3, 40), (40, 3)])
def test_tiny_windows_draw_every_showcase_state(renderer, size):
    """A window dragged down to a few pixels keeps drawing (insets that would not fit go)."""
    for technique in TECHNIQUES:
        for state in technique.showcase_states():
            if technique.unavailable(state, renderer.features):
                continue  # an OpenGL 3.3 context: the LOD heat map needs 4.0
            picture = renderer.render(technique.frame(state, Inputs(size)), size)
            assert picture.shape == (size[1], size[0], 4)


@pytest.mark.parametrize("technique", TECHNIQUES, ids=lambda t: t.name)
def test_an_option_that_does_not_matter_changes_nothing(renderer, technique):
    """The window reaches every raw combination of option values (a key steps one option),
    not only the canonical states the comparisons cover: a raw state must draw exactly what
    its canonical form draws (once, an unused anisotropy stalled llvmpipe for a minute)."""
    import itertools
    import random

    rng = random.Random(technique.name)
    names = [option.name for option in technique.options]
    raw_states = (dict(zip(names, values, strict=True)) for values in
                  itertools.product(*(option.values for option in technique.options)))
    reasons = {}  # millions of raw states share a few hundred canonical ones: ask each once

    def differs_and_draws(state):
        canonical = technique.canonical(state)
        if canonical == state:
            return False
        key = tuple(map(id, canonical.values()))  # the options' own value objects
        if key not in reasons:
            reasons[key] = technique.unavailable(canonical, renderer.features)
        return not reasons[key]

    differing = [s for s in raw_states if differs_and_draws(s)]
    for state in rng.sample(differing, min(12, len(differing))):
        pictures = [renderer.render(technique.frame(s, Inputs((24, 16))), (24, 16))
                    for s in (state, technique.canonical(state))]
        assert np.array_equal(*pictures), state


def test_gallery_settings_override_the_showcase_of_techniques_that_have_them():
    from app.gallery import plan

    pictures = plan(settings=[("lod_bias", "0.37")])
    biased = {t.name for t, state, _ in pictures if state.get("lod_bias") == 0.37}
    assert biased == {"minification"}
    assert len(pictures) == len(plan())
    with pytest.raises(UsageError, match="no technique has an option 'lod'"):
        plan(settings=[("lod", "1")])
