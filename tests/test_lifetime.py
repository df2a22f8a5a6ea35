"""GL objects: created once, reused every frame, and really gone after a technique switch."""

import numpy as np

from app.techniques import TECHNIQUES, Inputs

GL_IS = {"programs": "glIsProgram", "buffers": "glIsBuffer", "vertex_arrays": "glIsVertexArray",
         "textures": "glIsTexture", "samplers": "glIsSampler", "framebuffers": "glIsFramebuffer"}


def _draw_every_state(renderer, technique, size=(64, 64)):
    for state in technique.states():
        renderer.render(technique.frame(state, Inputs(size)), size)


def test_release_all_returns_to_the_baseline_and_deletes_the_gl_names(gl, renderer):
    baseline = renderer.live_objects()
    assert sum(baseline.values()) == 0
    _draw_every_state(renderer, TECHNIQUES[0])
    names = renderer.gl_names()
    assert all(names[kind] for kind in ("programs", "buffers", "vertex_arrays", "textures",
                                        "samplers", "framebuffers"))
    for kind, glos in names.items():
        assert all(getattr(gl.gl, GL_IS[kind])(glo) for glo in glos), kind
    renderer.release_all()
    assert renderer.live_objects() == baseline
    for kind, glos in names.items():
        assert not any(getattr(gl.gl, GL_IS[kind])(glo) for glo in glos), kind


def test_drawing_a_frame_again_creates_no_gl_objects(renderer):
    technique = TECHNIQUES[0]
    for state in list(technique.states())[:20]:
        frame = technique.frame(state, Inputs((64, 64), time=0.0))
        renderer.render(frame, (64, 64))
        before = renderer.live_objects()
        later = technique.frame(state, Inputs((64, 64), time=1.5))  # the cube has turned
        renderer.render(later, (64, 64))
        assert renderer.live_objects() == before


def test_switch_storm_keeps_the_object_count_bounded(renderer):
    """Many states and window sizes in a row: stale size-dependent meshes are evicted."""
    technique = TECHNIQUES[0]
    state = technique.state({"view": "texture-space"})
    for width in range(64, 64 + 3 * 100, 3):
        size = (width, 64)
        renderer.render(technique.frame(state, Inputs(size)), size)
    live = renderer.live_objects()
    assert live["framebuffers"] == 1
    assert live["vertex_arrays"] <= 2 * 64 + 20


def test_two_renders_of_one_state_are_byte_identical(renderer):
    technique = TECHNIQUES[0]
    frame = technique.frame(technique.state({"texture": "bricks"}), Inputs((96, 64)))
    first = renderer.render(frame, (96, 64))
    renderer.release_all()
    second = renderer.render(frame, (96, 64))
    assert np.array_equal(first, second)
