"""Shader variants: a program per state, compiled on demand from the same GLSL, drawing the
same pixels as the generic program whose choices are uniforms."""

import re
import sys

import numpy as np
import pytest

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


def _drawn_with(renderer, programs_for, technique, state):
    """The picture with every draw's own specialised program, or the generic one, or as
    the renderer chooses ("auto": shared programs for frames of many new states)."""
    renderer.release_all()
    renderer.programs_for = programs_for
    try:
        picture = _render(renderer, technique, state)
    finally:
        renderer.programs_for = "auto"
    return picture


@pytest.mark.parametrize("technique", TECHNIQUES, ids=lambda t: t.name)
def test_specialised_programs_draw_what_the_generic_program_draws(renderer, technique):
    for state in technique.showcase_states():
        if technique.unavailable(state, renderer.features):
            continue  # an OpenGL 3.3 context cannot draw the LOD heat map
        specialised = _drawn_with(renderer, "specialised", technique, state)
        assert not any(variant.uniform_choices for variant in renderer.shaders.programs
                       if variant.choices)
        generic = _drawn_with(renderer, "generic", technique, state)
        assert all(variant.generic for variant in renderer.shaders.programs)
        chosen = _drawn_with(renderer, "auto", technique, state)
        for picture in (generic, chosen):
            if not np.array_equal(specialised, picture):
                _only_ties_differ(renderer, technique, state, specialised, picture)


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


class Compiles:
    """Every program the renderer's library compiles, counted where it compiles them (a
    hook on ShaderLibrary.compile, not its own record)."""

    def __init__(self, renderer, monkeypatch):
        self.variants = []
        library = renderer.shaders
        original = library.compile

        def counted(variant):
            self.variants.append(variant)
            return original(variant)

        monkeypatch.setattr(library, "compile", counted)

    def since(self, mark: int) -> list:
        return self.variants[mark:]


def test_a_frame_of_many_new_states_compiles_one_program_per_outline(renderer, monkeypatch):
    """The modes table (every mode by every base format: 60 states at this size, which has
    no labels) compiles one program for its one-unit cells and one for its two-unit cells
    (the alpha shown by a second stage), and nothing more on the next frames; its picture
    is the one every cell's own program draws."""
    technique = get("blend-modes")
    compiles = Compiles(renderer, monkeypatch)
    first = _render(renderer, technique, {"view": "table"})
    frame = technique.frame(technique.state({"view": "table"}), Inputs(SIZE))
    states = {gpu.variant_of(draw.material) for draw in gpu._all_draws(frame)}
    outlines = {variant.outline for variant in states}
    assert len(states) == 60 and len(compiles.variants) == len(outlines) == 2
    assert all(variant.uniform_choices for variant in compiles.variants
               if len([s for s in states if s.outline == variant.outline]) > 1)
    second = _render(renderer, technique, {"view": "table"})
    assert len(compiles.variants) == 2 and np.array_equal(first, second)
    specialised = _drawn_with(renderer, "specialised", technique, {"view": "table"})
    assert np.array_equal(first, specialised)
    renderer.release_all()  # texlab shot compiles ahead of its first frame: the same programs
    mark = len(compiles.variants)
    renderer.prepare_programs(frame)
    assert len(compiles.since(mark)) == 2
    assert np.array_equal(renderer.render(frame, SIZE), first)
    assert len(compiles.since(mark)) == 2


def test_a_state_change_that_needs_a_new_variant_costs_one_compile(renderer, monkeypatch):
    technique = get("blend-modes")
    compiles = Compiles(renderer, monkeypatch)
    _render(renderer, technique, {"mode": "MODULATE"})
    mark = len(compiles.variants)
    _render(renderer, technique, {"mode": "DECAL"})
    assert [v.generic for v in compiles.since(mark)] == [False]  # its own, specialised
    mark = len(compiles.variants)
    _render(renderer, technique, {"mode": "DECAL"}, time=0.5)
    _render(renderer, technique, {"mode": "MODULATE", "color": "teal"})  # a value: none
    assert compiles.since(mark) == []
    _render(renderer, technique, {"view": "combine"})  # a table of 35 new states
    assert 1 <= len(compiles.since(mark)) <= gpu.MAX_NEW_VARIANTS_PER_FRAME


def test_every_showcase_state_change_compiles_at_most_a_program_per_outline(renderer,
                                                                            monkeypatch):
    """Walking each technique's showcase states in order, a state's first frame compiles its
    new specialised programs, one each, where it needs at most MAX_NEW_VARIANTS_PER_FRAME;
    past that one per outline. Its second frame compiles none."""
    compiles = Compiles(renderer, monkeypatch)
    for technique in TECHNIQUES:
        renderer.release_all()
        for state in technique.showcase_states():
            if technique.unavailable(state, renderer.features):
                continue
            frame = technique.frame(state, Inputs(SIZE))
            new = {gpu.variant_of(d.material) for d in gpu._all_draws(frame)} - \
                set(renderer.shaders.programs) - set(renderer._shared)
            mark = len(compiles.variants)
            renderer.render(frame, SIZE)
            compiled = compiles.since(mark)
            if len(new) <= gpu.MAX_NEW_VARIANTS_PER_FRAME:
                assert set(compiled) == new and len(compiled) == len(new), state
            else:
                assert len(compiled) == len({v.outline for v in new}), state
            renderer.render(frame, SIZE)
            assert len(compiles.variants) == mark + len(compiled), state


def test_variant_keys_tell_apart_what_compiles_differently():
    """The program cache's key: equal where the preludes are equal, different where a
    choice's value, or its being a constant or a uniform, differs."""
    from app.gpu.variants import shared

    technique = get("blend-modes")
    frame = technique.frame(technique.state({"view": "table"}), Inputs(SIZE))
    states = list(dict.fromkeys(gpu.variant_of(d.material) for d in gpu._all_draws(frame)))
    by_outline = {}
    for variant in states:
        by_outline.setdefault(variant.outline, []).append(variant)
    cells = max(by_outline.values(), key=len)
    one, two = cells[0], cells[1]
    assert one != two and one.prelude() != two.prelude()
    same = gpu.specialised(frame.draws[-1].material,
                           dict(gpu.unit_columns(frame.draws[-1].material)))
    assert same == gpu.variant_of(frame.draws[-1].material)
    assert hash(same) == hash(gpu.variant_of(frame.draws[-1].material))
    model = generic(texture_environment.MODEL)
    table = shared(cells)
    pair = shared(cells[:2])
    assert len({model, table, pair, one}) == 4  # all distinct keys
    assert len({model.prelude(), table.prelude(), pair.prelude(), one.prelude()}) == 4
    assert set(table.uniform_choices) <= set(model.uniform_choices)
    assert shared(list(reversed(cells))) == table  # the set, not its order
    for name, _, _, value in table.choices:
        differs = len({c for n, _, _, c in (c for v in cells for c in v.choices)
                       if n == name}) > 1
        assert (value is None) == differs, name
        declared = next(line for line in table.prelude().splitlines()
                        if re.search(rf"\b{name}\b", line))
        assert declared.startswith("uniform ") == differs, declared
    with pytest.raises(ValueError):
        shared([one, generic("present")])


def test_a_lit_state_without_a_specular_term_compiles_none():
    """The dynamic lightmap (specular 0) gets a variant whose u_specular is false, so no half
    vector and no pow per fragment (the window's rate, issue 18); the bump-mapping states,
    lit with a specular term, keep it. That the pictures are the generic program's is the
    test above."""
    def specular(name, state):
        technique = get(name)
        material = technique.frame(technique.state(state), Inputs(SIZE)).draws[0].material
        return dict(material.model.choice_values(material))["u_specular"]

    assert specular("lightmaps", {"mode": "dynamic"}) is False
    assert specular("bump-mapping", {}) is True
    assert "u_specular" in generic(BUMP).prelude()
