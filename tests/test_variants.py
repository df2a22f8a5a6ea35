"""Shader variants: a program per state, compiled on demand from the same GLSL, drawing the
same pixels as the generic program whose choices are uniforms."""

import re

import numpy as np
import pytest

from app.bench.frames import settle
from app.gpu import renderer as gpu
from app.gpu.shaders import SHADER_DIR
from app.gpu.variants import ENUMERATIONS, enumeration_defines, generic
from app.shading import BUMP, FIXED_FUNCTION
from app.techniques import TECHNIQUES, Inputs, get

SIZE = (48, 48)


def _render(renderer, technique, state, time=0.0):
    return renderer.render(technique.frame(technique.state(state), Inputs(SIZE, time)), SIZE)


def test_no_shader_file_spells_out_an_enumeration_the_prelude_defines():
    prefixes = "|".join([prefix for prefix, _ in ENUMERATIONS] + ["METHOD", "SOURCE"])
    by_hand = re.compile(rf"(const\s+int|#\s*define)\s+({prefixes})_\w+\s*=?\s*\d")
    for path in SHADER_DIR.rglob("*.*"):
        assert not by_hand.search(path.read_text()), path.name


def test_the_defines_are_the_python_ordinals():
    defines = enumeration_defines()
    assert "#define ENV_COMBINE 5" in defines and "#define FN_DOT3_RGBA 7" in defines
    assert "#define MAX_UNITS 2" in defines
    assert "#define METHOD_NORMAL_MAP 2" in generic(BUMP).prelude()
    assert "#define SOURCE_PROCEDURAL 1" in generic(FIXED_FUNCTION).prelude()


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


def test_a_specialised_program_holds_its_choices_as_constants(renderer):
    technique = get("blend-modes")
    _render(renderer, technique, {"mode": "DECAL"})
    programs = list(renderer.shaders.programs.items())
    assert len(programs) == 1
    variant, program = programs[0]
    assert not variant.generic
    assert "u_env_mode" not in program and "u_unit_count" not in program
    assert "u_env_color" in program or "u_texture0" in program  # values stay uniforms


def test_variants_compile_on_demand_one_per_new_state(renderer):
    technique = get("blend-modes")
    assert renderer.shaders.programs == {}
    _render(renderer, technique, {"mode": "MODULATE"})
    assert len(renderer.shaders.programs) == 1
    _render(renderer, technique, {"mode": "REPLACE"})  # a new mode: one new program
    assert len(renderer.shaders.programs) == 2
    _render(renderer, technique, {"mode": "MODULATE"}, time=1.0)  # seen before: none
    _render(renderer, technique, {"mode": "MODULATE", "color": "teal"})  # a value, not a choice
    assert len(renderer.shaders.programs) == 2
    assert len(renderer.shaders.compile_ms) == 2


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
