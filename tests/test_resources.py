"""Meshes and textures are named by their data, and the GPU keeps what the pictures in flight
draw: no hand-made name can make two meshes one, and no frame rebuilds what it uses."""

import numpy as np
import pytest

from app.core import scene
from app.core.geometry import quad
from app.core.memo import memo
from app.core.scene import (
    Camera,
    Draw,
    Frame,
    ImageTexture,
    Material,
    Sampler,
    TexEnvStage,
    TextureUnit,
)
from app.gpu.renderer import CACHE_LIMIT, GpuRenderer

SIZE = (32, 32)
CAMERA = Camera(eye=(0, 0, 1), target=(0, 0, 0), ortho=(0, SIZE[0], 0, SIZE[1]), near=0.1,
                far=10)
NEAREST = Sampler("NEAREST", "NEAREST", "CLAMP_TO_EDGE", "CLAMP_TO_EDGE")


def _square(x0, y0, side, label="floor", colour=(1.0, 1.0, 1.0, 1.0)):
    corners = ((x0, y0, 0), (x0 + side, y0, 0), (x0 + side, y0 + side, 0), (x0, y0 + side, 0))
    return quad(corners, colors=np.tile(colour, (4, 1)), label=label)


def _texture(value, label="decal"):
    return ImageTexture(np.full((2, 2, 4), (value, 255 - value, 40, 255), np.uint8), label=label)


def _textured(mesh, texture):
    return Draw(mesh, Material((TextureUnit(texture, NEAREST, TexEnvStage("REPLACE")),)))


def _frame(*draws):
    return Frame(CAMERA, tuple(draws), clear_color=(0, 0, 0, 1))


def test_a_mesh_s_key_is_the_digest_of_its_data_not_its_label():
    a, b = _square(0, 0, 10), _square(0, 0, 12)  # one label, as two hand keys once collided
    assert a.label == b.label and a.key != b.key and a != b
    again = _square(0, 0, 10, label="another name")
    assert again is not a and again.key == a.key and again == a and hash(again) == hash(a)
    colours = _square(0, 0, 10, colour=(1.0, 0.0, 0.0, 1.0))  # every array counts, not only
    assert colours.key != a.key  # the positions
    assert _texture(10).key != _texture(11).key and _texture(10) == _texture(10, label="x")
    same_pixels = ImageTexture(_texture(10).pixels, base_format="LUMINANCE")
    assert same_pixels.key != _texture(10).key  # read as another format: another texture
    assert scene.ProceduralTexture("rings").key == scene.ProceduralTexture("rings").key


def test_meshes_with_one_old_hand_key_draw_differently_and_equal_data_shares_one_gl_object(
        gl, renderer):
    small, large = _square(4, 4, 8), _square(4, 4, 20)  # both once "floor"
    first = renderer.render(_frame(Draw(small)), SIZE)
    second = renderer.render(_frame(Draw(large)), SIZE)
    fresh = GpuRenderer(gl)
    try:
        assert np.array_equal(second, fresh.render(_frame(Draw(large)), SIZE))
    finally:
        fresh.release_all()
    assert (first != second).any()
    names = renderer.gl_names()
    rebuilt = _square(4, 4, 8, label="another")  # the same data, another object
    assert np.array_equal(renderer.render(_frame(Draw(rebuilt)), SIZE), first)
    assert renderer.gl_names() == names


def test_textures_with_one_label_draw_differently_and_equal_pixels_share_one_gl_texture(
        renderer):
    mesh = _square(0, 0, 32)
    red = renderer.render(_frame(_textured(mesh, _texture(250))), SIZE)
    green = renderer.render(_frame(_textured(mesh, _texture(5))), SIZE)
    assert not np.array_equal(red[16, 16], green[16, 16])
    assert tuple(green[16, 16]) == (5, 250, 40, 255)
    textures = renderer.gl_names()["textures"]
    renderer.render(_frame(_textured(mesh, _texture(250, label="other"))), SIZE)
    assert renderer.gl_names()["textures"] == textures


def _many(count, start=0):
    """`count` draws, each its own mesh and its own texture."""
    return [_textured(_square((k % 16) * 2, (k // 16) * 2 + start, 2), _texture(k + start))
            for k in range(count)]


def test_a_frame_past_cache_limit_drawn_twice_creates_no_gl_objects(renderer):
    frame = _frame(*_many(CACHE_LIMIT + 8))
    first = renderer.render(frame, SIZE)
    names = renderer.gl_names()
    assert len(names["textures"]) == CACHE_LIMIT + 8
    assert np.array_equal(renderer.render(frame, SIZE), first)
    assert renderer.gl_names() == names


def test_a_split_screen_past_cache_limit_keeps_both_halves(renderer):
    """Each half alone is under the limit, both together over it: neither half may evict
    the other's meshes and textures (and rebuild its own) every frame."""
    half = CACHE_LIMIT // 2 + 4
    left, right = _frame(*_many(half)), _frame(*_many(half, start=100))
    renderer.render_split(left, right, SIZE)
    names = renderer.gl_names()
    assert len(names["textures"]) == 2 * half
    renderer.render_split(left, right, SIZE)
    assert renderer.gl_names() == names
    small = _frame(_textured(_square(0, 0, 8), _texture(7)))
    renderer.render(small, SIZE)  # the picture after: what it does not use is gone
    live = renderer.live_objects()
    one_mesh = len(names["buffers"]) // (2 * half)
    assert live["textures"] == 1 and live["buffers"] == one_mesh


def test_drawing_takes_no_digest(renderer, monkeypatch):
    frame = _frame(*_many(4))
    renderer.render(frame, SIZE)
    taken = []
    monkeypatch.setattr(scene, "content_key", lambda *parts: taken.append(parts))
    for _ in range(3):
        renderer.render(frame, SIZE)
    assert taken == []


def test_the_memo_keys_meshes_by_content_and_refuses_mutable_arguments():
    calls = []

    @memo(size=2)
    def area(mesh):
        calls.append(mesh)
        return float(np.ptp(mesh.positions[:, 0]) * np.ptp(mesh.positions[:, 1]))

    assert area(_square(0, 0, 3)) == area(_square(0, 0, 3, label="b")) == 9.0
    assert area(_square(0, 0, 4)) == 16.0 and len(calls) == 2
    area(_square(0, 0, 5))
    area(_square(0, 0, 3))  # dropped: the least recently used of three, size 2
    assert len(calls) == 4
    with pytest.raises(TypeError):
        area(np.zeros(3))
    with pytest.raises(ValueError):
        memo(size=0)
