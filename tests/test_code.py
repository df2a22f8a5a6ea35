"""`texlab code`: the code we show draws the picture we show. The emitted C is compiled
against OSMesa, run headless, and its picture held to `texlab shot` of the same state through
Mesa's own fixed-function pipeline, under the state's tolerance."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from app.cli import main
from app.compare import measure, tolerance_for
from app.cpu.renderer import Reference
from app.cpu.renderer import render as reference
from app.techniques import Inputs, get

from test_cli import one_line_error, texlab

SIZE = (160, 100)  # ties (pixels on texel edges) are a small share at this size
OSMESA_HEADER = Path("/usr/include/GL/osmesa.h")
CASES = [
    ("texture-mapping", ()),
    ("texture-mapping", ("filter=NEAREST", "wrap=CLAMP_TO_EDGE", "scale=3")),
    ("texture-mapping", ("wrap=CLAMP_TO_BORDER", "border=#e628c8", "translate_v=-0.125")),
    ("texture-mapping", ("wrap=MIRRORED_REPEAT", "rotate=30", "uv=0,0,2,0,1.5,1.5,0,1")),
    ("texture-mapping", ("view=texture-space", "scale=2")),
    ("blend-modes", ("mode=BLEND", "format=LUMINANCE", "color=0.2,0.6,0.4,1")),
    ("blend-modes", ("mode=COMBINE", "rgb=INTERPOLATE", "scale=2")),
    ("blend-modes", ("recipe=dot3", "mode=COMBINE")),
]


def read_pam(path: Path) -> np.ndarray:
    data = path.read_bytes()
    end = data.index(b"ENDHDR\n") + len(b"ENDHDR\n")
    header = dict(line.split(" ", 1) for line in data[:end].decode().splitlines()[1:-1])
    width, height = int(header["WIDTH"]), int(header["HEIGHT"])
    return np.frombuffer(data[end:], np.uint8).reshape(height, width, 4)


@pytest.mark.skipif(shutil.which("cc") is None or not OSMESA_HEADER.exists(),
                    reason="needs cc and OSMesa's headers (apt-get install gcc libosmesa6-dev)")
@pytest.mark.parametrize("technique, settings", CASES, ids=[f"{t}-{'-'.join(s) or 'default'}"
                                                           for t, s in CASES])
def test_the_emitted_c_program_draws_the_shot(gl, tmp_path, capsys, technique, settings):
    renderer_name = gl.ctx.info["GL_RENDERER"]
    if not renderer_name.startswith("llvmpipe"):
        # GL 2.1 section 3.6.1 leaves the inside of a GL_QUADS quad to the implementation
        # (any convex combination of its corners): softpipe splits the quad along the other
        # diagonal from llvmpipe's (0,1,2),(0,2,3), so a quad with four corner colours
        # differs by up to 106 steps while the triangles texlab draws do not.
        pytest.skip(f"holds the quad's split as llvmpipe makes it; the driver is {renderer_name}")
    sets = [arg for setting in settings for arg in ("--set", setting)]
    size = f"{SIZE[0]}x{SIZE[1]}"
    assert main(["code", "--technique", technique, *sets, "--size", size, "--lang", "c",
                 "-o", str(tmp_path)]) == 0
    assert main(["shot", "--technique", technique, *sets, "--size", size,
                 "-o", str(tmp_path / "shot.png")]) == 0
    source = next(tmp_path.glob("*.c"))
    subprocess.run(["cc", source.name, "-lOSMesa", "-o", "picture"], cwd=tmp_path, check=True)
    subprocess.run(["./picture", "picture.pam"], cwd=tmp_path, check=True)
    drawn = read_pam(tmp_path / "picture.pam").copy()
    drawn[..., 3] = 255  # the picture as shown and as `texlab shot` saves it: opaque RGB
    shot = np.asarray(Image.open(tmp_path / "shot.png").convert("RGBA"))
    chosen = get(technique)
    state = chosen.state(dict(s.split("=") for s in settings))
    ties = reference(chosen.frame(state, Inputs(SIZE)), SIZE).ties
    metrics = measure(drawn, Reference(shot, ties), tolerance_for(technique, state))
    assert metrics.passed, metrics


def test_the_c_program_carries_the_lecture_calls_and_numbers(capsys):
    assert main(["code", "--technique", "texture-mapping", "--set", "wrap=CLAMP_TO_EDGE",
                 "--set", "uv=0,0,3,0,3,3,0,3", "--lang", "c"]) == 0
    text = capsys.readouterr().out
    for line in ("glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);",
                 "glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);",
                 "glBegin(GL_QUADS);", "glTexCoord2f(3.0, 3.0);",
                 "glVertex3f(1.0, -1.0, 0.0);", "glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 256"):
        assert line in text, line
    assert main(["code", "--technique", "blend-modes", "--set", "mode=COMBINE",
                 "--lang", "c"]) == 0
    text = capsys.readouterr().out
    assert "glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, GL_MODULATE);" in text
    assert "glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, color);" in text


def test_python_and_glsl_give_the_sampler_and_the_blending(capsys):
    assert main(["code", "--technique", "minification", "--set", "filter=LINEAR_MIPMAP_LINEAR",
                 "--set", "lod_bias=0.37", "--lang", "python"]) == 0
    text = capsys.readouterr().out
    assert "ctx.sampler(filter=(moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)" in text
    assert "lod_bias=0.37" in text and "texture.build_mipmaps()" in text
    compile(text, "emitted.py", "exec")  # it is Python
    assert main(["code", "--technique", "bump-mapping", "--set", "method=occlusion",
                 "--set", "layers=8", "--lang", "glsl"]) == 0
    text = capsys.readouterr().out
    assert "vec2 occlusion(vec2 uv, vec3 view) {" in text and "u_layers = 8" in text


def test_what_fixed_function_cannot_draw_is_one_line_and_exit_2(tmp_path):
    line = one_line_error(texlab("code", "--technique", "bump-mapping", "--lang", "c"), 2)
    assert "fixed-function OpenGL has no equivalent" in line
    (tmp_path / "texture_mapping.c").write_text("mine")
    line = one_line_error(texlab("code", "--technique", "texture-mapping", "-o", str(tmp_path)),
                          2)
    assert "already exists (use --force" in line
    assert (tmp_path / "texture_mapping.c").read_text() == "mine"
