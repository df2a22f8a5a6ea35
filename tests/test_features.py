"""A context that lacks a feature texlab can use (anisotropic filtering, textureQueryLod):
its options are unavailable, said in one line, and nothing crashes. Mesa's overrides make
llvmpipe a real OpenGL 3.3 context without anisotropy, so these run the real driver."""

import os
import subprocess
import sys

import pytest

from app.core.features import Features
from app.techniques import get

from conftest import ROOT

OLD_GL = {"MESA_GL_VERSION_OVERRIDE": "3.3", "MESA_GLSL_VERSION_OVERRIDE": "330",
          "MESA_EXTENSION_OVERRIDE": "-GL_EXT_texture_filter_anisotropic "
                                     "-GL_ARB_texture_filter_anisotropic"}


def texlab(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT), **OLD_GL)
    return subprocess.run([sys.executable, "-m", "app", *args], capture_output=True, text=True,
                          env=env)


@pytest.fixture(scope="module")
def old_gl(gl):
    if "Mesa" not in gl.ctx.info["GL_VERSION"]:
        pytest.skip("the OpenGL 3.3 context is made with Mesa's version overrides")
    probe = texlab("list")  # any command: the overrides must not break start-up
    assert probe.returncode == 0, probe.stderr


def test_unavailable_says_which_value_and_why():
    lod = get("mipmap-levels").state({"view": "lod"})
    assert get("mipmap-levels").unavailable(lod, Features(query_lod=False)) == (
        "view=lod: the heat map needs textureQueryLod (OpenGL 4.0), which this context lacks")
    assert get("mipmap-levels").unavailable(lod, Features()) is None
    sharp = get("minification").state({"filter": "LINEAR_MIPMAP_LINEAR", "anisotropy": 16})
    assert "at most 1x" in get("minification").unavailable(sharp, Features(max_anisotropy=1.0))
    unused = get("minification").state({"filter": "LINEAR", "anisotropy": 16})
    assert get("minification").unavailable(unused, Features(max_anisotropy=1.0)) is None


@pytest.mark.parametrize("args, message", [
    (["shot", "--technique", "mipmap-levels", "--set", "view=lod"],
     "texlab: mipmap-levels: view=lod: the heat map needs textureQueryLod (OpenGL 4.0)"),
    (["shot", "--technique", "minification", "--set", "filter=LINEAR_MIPMAP_LINEAR",
      "--set", "anisotropy=16"],
     "texlab: minification: anisotropy=16: this context filters at most 1x anisotropically"),
])
def test_a_shot_of_an_unavailable_state_is_one_line_and_exit_2(old_gl, tmp_path, args, message):
    result = texlab(*args, "--size", "32x20", "-o", str(tmp_path / "x.png"))
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.strip().startswith(message) and len(result.stderr.splitlines()) == 1
    assert not (tmp_path / "x.png").exists()


def test_the_gallery_skips_what_the_context_cannot_show(old_gl, tmp_path):
    result = texlab("gallery", "--size", "64x40", "-o", str(tmp_path / "g"))
    assert result.returncode == 0, result.stderr
    skipped = [line for line in result.stderr.splitlines() if "skipped" in line]
    assert skipped == [
        "texlab: warning: gallery: minification-03.png skipped, minification anisotropy=16: "
        "this context filters at most 1x anisotropically",
        "texlab: warning: gallery: mipmap-levels-03.png skipped, mipmap-levels view=lod: the "
        "heat map needs textureQueryLod (OpenGL 4.0), which this context lacks"]
    assert (tmp_path / "g" / "minification-02.png").exists()
    assert not (tmp_path / "g" / "minification-03.png").exists()


def test_compare_skips_them_and_checks_the_rest(old_gl):
    result = texlab("compare", "--technique", "mipmap-levels",
                    "--set", "filter=NEAREST_MIPMAP_NEAREST", "--set", "texture=pebbles",
                    "--set", "averaging=box", "--size", "96x60")
    assert result.returncode == 0, result.stderr
    assert "states skipped, mipmap-levels view=lod: the heat map needs textureQueryLod" in \
        result.stderr
    assert " passed" in result.stdout  # compare's summary line


def test_the_gpu_normal_map_needs_opengl_4(old_gl, tmp_path):
    result = texlab("normalmap", str(ROOT / "assets" / "photos" / "gravel.png"), "--gpu",
                    "-o", str(tmp_path / "n.png"))
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.strip() == ("texlab: normalmap --gpu: needs OpenGL 4.0, this context "
                                     "offers 3.3; without --gpu numpy makes the same maps")


def test_compare_with_nothing_drawable_says_so(old_gl):
    result = texlab("compare", "--technique", "mipmap-levels", "--set", "view=lod")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.strip().endswith(
        "texlab: compare: this context can draw none of the states asked for")
