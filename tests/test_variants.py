"""Shader variants: a program per state, compiled on demand from the same GLSL, drawing the
same pixels as the generic program whose choices are uniforms."""

import re
import sys

import numpy as np
import pytest

from app.bench.frames import settle
from app.core.scene import RINGS_COUNT, RINGS_DARK
from app.fingerprint import VIEW
from app.gpu import renderer as gpu
from app.gpu.shaders import SHADER_DIR
from app.gpu.variants import ENUMERATIONS, enumeration_defines, generic
from app.shading import BUMP, MODELS, lod, texture_environment
from app.techniques import TECHNIQUES, Inputs, get
from app.tools.normalmap import BANDS

SIZE = (48, 48)


def _render(renderer, technique, state, time=0.0):
    return renderer.render(technique.frame(technique.state(state), Inputs(SIZE, time)), SIZE)


def _preludes() -> list[str]:
    """Every prelude texlab writes: each shading model's generic variant, the tools' programs
    with defines of their own, and a plain one."""
    from app.fingerprint import PROGRAM
    from app.tools.normalmap_gpu import PROGRAMS

    variants = [generic(model) for model in MODELS] + [*PROGRAMS.values(), PROGRAM]
    return [variant.prelude() for variant in variants] + [generic("present").prelude()]


def _prelude_constants() -> dict[str, object]:
    """Every name a prelude defines -> its value: an int, a float, or a list of vectors."""
    constants = {}
    for line in "\n".join(_preludes()).splitlines():
        words = line.replace("[", " ").split()
        if words[0] == "#define":
            constants[words[1]] = int(words[2])
        elif words[0] == "const":
            numbers = [float(x) for x in NUMBER.findall(line.partition("=")[2])]
            vectors = VECTOR.findall(line.partition("=")[2])
            constants[words[2]] = [tuple(float(x) for x in v.split(",")) for v in vectors] \
                or numbers[0]
    return constants


NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?(?![\w.])")
VECTOR = re.compile(r"\bvec\d\(([-\d.,\s]+)\)")


def _shader_files():
    return [path for path in SHADER_DIR.rglob("*.*") if path.suffix in (".vert", ".frag", ".glsl")]


def test_no_shader_file_declares_a_name_the_prelude_defines():
    names = "|".join(_prelude_constants())
    by_hand = re.compile(rf"(const\s+\w+|#\s*define)\s+({names})\b")
    for path in _shader_files():
        assert not by_hand.search(path.read_text()), path.name


def test_no_shader_file_spells_a_value_the_prelude_names():
    """No file writes a vector the prelude names (the LOD ramp, the undefined stripes' and
    the rings' colours); a file that reads a prelude number does not also write its value:
    no float other than 0 and 1 (the LOD range, the rings' count), no number equal to an int
    past 2 (a cell size, a table's length, the probes' row). The enumerations' ordinals are
    compared by name (the test above)."""
    constants = _prelude_constants()
    for path in _shader_files():
        text = re.sub(r"//[^\n]*", "", path.read_text())
        vectors = {tuple(float(x) for x in v.split(",")) for v in VECTOR.findall(text)}
        literals = NUMBER.findall(text)
        for name, value in constants.items():
            if isinstance(value, list):
                assert not vectors & set(value), (path.name, name)
            elif not re.search(rf"\b{name}\b", text):
                continue
            elif isinstance(value, float) and value not in (0.0, 1.0):
                assert not [x for x in literals if "." in x and float(x) == value], \
                    (path.name, name)
            elif isinstance(value, int) and value > 2 and not _ordinal(name):
                assert not [x for x in literals if float(x) == value], (path.name, name)


def _ordinal(name: str) -> bool:
    return any(name.startswith(f"{prefix}_") for prefix, _ in ENUMERATIONS) or \
        name.startswith(("METHOD_", "SOURCE_"))


def test_the_defines_are_the_python_values():
    defines = enumeration_defines()
    assert "#define ENV_COMBINE 5" in defines and "#define FN_DOT3_RGBA 7" in defines
    assert "#define MAX_UNITS 2" in defines
    assert "#define METHOD_NORMAL_MAP 2" in generic(BUMP).prelude()
    constants = _prelude_constants()
    assert constants["LOD_RAMP"] == [tuple(row) for row in lod.LOD_RAMP.tolist()]
    assert (constants["LOD_LOW"], constants["LOD_HIGH"]) == lod.LOD_RANGE
    assert constants["LOD_RAMP_SIZE"] == len(lod.LOD_RAMP)
    assert constants["UNDEFINED_LIGHT"] == [texture_environment.UNDEFINED_LIGHT]
    assert constants["UNDEFINED_CELL"] == texture_environment.UNDEFINED_CELL
    assert constants["RINGS_DARK"] == [RINGS_DARK] and constants["RINGS_COUNT"] == RINGS_COUNT
    assert constants["BANDS"] == len(BANDS) and constants["VIEW"] == VIEW


def test_the_checks_catch_values_written_by_hand(tmp_path, monkeypatch):
    """The checks above fail on the shaders as they were: lod.frag with its own ramp and
    range, fixed_function.frag with the stripes' cell and colours spelled out."""
    monkeypatch.setattr(sys.modules[__name__], "SHADER_DIR", tmp_path)
    for text, check in (
            ("const vec3 RAMP[2] = vec3[](vec3(0.10, 0.15, 0.60), vec3(0.05, 0.65, 0.85));",
             test_no_shader_file_spells_a_value_the_prelude_names),
            ("const float LOD_HIGH = 9.0;",
             test_no_shader_file_declares_a_name_the_prelude_defines),
            ("float x = (lod - -1.0) / (LOD_HIGH - LOD_LOW);",
             test_no_shader_file_spells_a_value_the_prelude_names),
            ("ivec2 cell = ivec2(gl_FragCoord.xy) / 4; bool b = cell.x < UNDEFINED_CELL;",
             test_no_shader_file_spells_a_value_the_prelude_names),
            ("vec4 c = vec4(0.25, 0.0, 0.25, 1.0);",
             test_no_shader_file_spells_a_value_the_prelude_names)):
        (tmp_path / "lod.frag").write_text(text + "\n")
        with pytest.raises(AssertionError, match="lod.frag"):
            check()


def _settled(renderer, technique, state):
    """The picture once every state in it has its specialised program."""
    frame = technique.frame(technique.state(state), Inputs(SIZE))
    target = renderer.target(SIZE)
    settle(renderer, frame, target, SIZE)
    assert all(gpu.variant_of(draw.material) in renderer.shaders.programs
               for draw in gpu._all_draws(frame))  # so every draw takes its own
    return renderer.render(frame, SIZE)


@pytest.mark.parametrize("technique", TECHNIQUES, ids=lambda t: t.name)
def test_specialised_programs_draw_what_the_generic_program_draws(renderer, monkeypatch,
                                                                  technique):
    for state in technique.showcase_states():
        if technique.unavailable(state, renderer.features):
            continue  # an OpenGL 3.3 context cannot draw the LOD heat map
        renderer.release_all()
        specialised = _settled(renderer, technique, state)
        renderer.release_all()
        monkeypatch.setattr(gpu, "MAX_NEW_VARIANTS_PER_FRAME", 0)  # every draw generic
        generic = _render(renderer, technique, state)
        monkeypatch.undo()
        assert all(variant.generic for variant in renderer.shaders.programs)
        if not np.array_equal(specialised, generic):
            _only_ties_differ(renderer, technique, state, specialised, generic)


def _only_ties_differ(renderer, technique, state, specialised, generic):
    """Constants let the compiler reassociate (ADD_SIGNED of ONE_MINUS_SRC_COLOR: (1 - x) +
    a1 - 0.5 becomes a1 - x + 0.5), which moves results that lie exactly halfway between two
    steps: the ties the reference marks. Nothing else may move, and by one step at most."""
    from app.compare import hardware_mipmapped
    from app.cpu import renderer as cpu
    from app.cpu.sampling import MODELS

    frame = technique.frame(technique.state(state), Inputs(SIZE))
    levels = {t.key: renderer.texture_levels(t) for t in hardware_mipmapped(frame)}
    reference = cpu.render(frame, SIZE, cpu.Device(MODELS["spec"], renderer.max_anisotropy,
                                                   levels))
    error = np.abs(specialised.astype(int) - generic.astype(int)).max(axis=2)
    assert error.max() <= 1 and not (error[~reference.ties]).any(), state


def _the_scene_s_own(renderer) -> dict:
    """The programs a blend-modes scene drew with, less the checkerboard's behind it (the
    same in every state)."""
    from app.techniques.blend_modes import _checkerboard

    checkerboard = gpu.variant_of(_checkerboard().material)
    return {variant: program for variant, program in renderer.shaders.programs.items()
            if variant != checkerboard}


def test_a_specialised_program_holds_its_choices_as_constants(renderer):
    technique = get("blend-modes")
    _render(renderer, technique, {"mode": "DECAL"})
    programs = list(_the_scene_s_own(renderer).items())
    assert len(programs) == 1
    variant, program = programs[0]
    assert not variant.generic
    assert "u_env_mode" not in program and "u_unit_count" not in program
    assert "u_env_color" in program or "u_texture0" in program  # values stay uniforms


def test_variants_compile_on_demand_one_per_new_state(renderer):
    technique = get("blend-modes")
    assert renderer.shaders.programs == {}
    _render(renderer, technique, {"mode": "MODULATE"})
    assert len(_the_scene_s_own(renderer)) == 1
    _render(renderer, technique, {"mode": "REPLACE"})  # a new mode: one new program
    assert len(_the_scene_s_own(renderer)) == 2
    _render(renderer, technique, {"mode": "MODULATE"}, time=1.0)  # seen before: none
    _render(renderer, technique, {"mode": "MODULATE", "color": "teal"})  # a value, not a choice
    assert len(_the_scene_s_own(renderer)) == 2
    assert len(renderer.shaders.compile_ms) == 3  # and the checkerboard's, once


def test_a_frame_of_many_states_compiles_a_few_programs_per_frame_until_specialised(renderer):
    technique = get("blend-modes")
    first = _render(renderer, technique, {"view": "table"})
    variants = list(renderer.shaders.programs)
    assert sum(v.generic for v in variants) == 1
    assert sum(not v.generic for v in variants) == gpu.MAX_NEW_VARIANTS_PER_FRAME
    second = _render(renderer, technique, {"view": "table"})
    assert len(renderer.shaders.programs) == len(variants) + gpu.MAX_NEW_VARIANTS_PER_FRAME
    settled = _settled(renderer, technique, {"view": "table"})
    assert len(renderer.shaders.programs) > 40  # a program per cell
    assert np.array_equal(first, second) and np.array_equal(first, settled)
