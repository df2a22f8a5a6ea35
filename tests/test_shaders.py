"""Shader files: includes resolved with #line, errors as shaders/file.glsl:LINE, reloads."""

import shutil
from pathlib import Path

import pytest

from app.errors import ShaderError
from app.gpu.shaders import LINE_BLOCK, SHADER_DIR, ShaderLibrary, ShaderSource, map_log, preprocess

VERTEX = """#version 330 core
in vec3 in_position;
void main() { gl_Position = vec4(in_position, 1.0); }
"""
FRAGMENT = """#version 330 core
#include "include/colour.glsl"
out vec4 frag_color;
void main() { frag_color = colour(); }
"""
INCLUDE = """// colour.glsl
vec4 colour() {
    return vec4(1.0, 0.5, 0.25, 1.0);
}
"""


@pytest.fixture
def shader_root(tmp_path):
    root = tmp_path / "shaders"
    (root / "include").mkdir(parents=True)
    (root / "probe.vert").write_text(VERTEX)
    (root / "probe.frag").write_text(FRAGMENT)
    (root / "include" / "colour.glsl").write_text(INCLUDE)
    return root


def test_include_is_pasted_with_line_directives(shader_root):
    source = preprocess(shader_root / "probe.frag", shader_root)
    lines = source.text.splitlines()
    assert lines[1] == f"#line {LINE_BLOCK + 1} 1"
    assert "vec4 colour() {" in lines
    assert "#line 3 0" in lines  # back in probe.frag after the include on line 2
    assert [p.name for p in source.files] == ["probe.frag", "colour.glsl"]


def test_include_cycles_are_an_error(shader_root):
    (shader_root / "include" / "colour.glsl").write_text('#include "colour.glsl"\n')
    with pytest.raises(ShaderError, match="cycle"):
        preprocess(shader_root / "probe.frag", shader_root)


def test_missing_include_names_the_including_file(shader_root):
    (shader_root / "probe.frag").write_text('#version 330 core\n#include "nope.glsl"\n')
    with pytest.raises(ShaderError, match=r"shaders/probe.frag: cannot read shaders/nope.glsl"):
        preprocess(shader_root / "probe.frag", shader_root)


def _sources(root):
    return {"fragment_shader": ShaderSource("", (root / "probe.frag",
                                                 root / "include" / "colour.glsl"))}


@pytest.mark.parametrize("log", [
    "fragment_shader\n===============\n0:10003(12): error: `undefined' undeclared\n",  # Mesa
    "fragment_shader\n===============\n1(10003) : error C1008: undefined variable\n",  # NVIDIA
    "fragment_shader\n===============\nERROR: 1:10003: 'undefined' : undeclared\n",  # AMD
])
def test_compiler_logs_map_back_to_the_included_file(shader_root, log):
    messages = map_log(log, _sources(shader_root), shader_root)
    assert messages[0].startswith("shaders/include/colour.glsl:3: ")


def test_a_line_of_the_stage_file_itself_maps_to_that_file(shader_root):
    messages = map_log("fragment_shader\n0:4(5): error: syntax error\n", _sources(shader_root),
                       shader_root)
    assert messages == ["shaders/probe.frag:4: error: syntax error"]


def test_a_real_compile_error_in_an_include_reports_file_and_line(gl, shader_root):
    (shader_root / "include" / "colour.glsl").write_text(INCLUDE.replace("1.0, 0.5", "oops"))
    with pytest.raises(ShaderError) as error:
        ShaderLibrary(gl.ctx, shader_root).program("probe")
    assert str(error.value).startswith("shaders/include/colour.glsl:3: ")


def test_a_real_compile_error_in_the_stage_file_reports_its_line(gl, shader_root):
    (shader_root / "probe.frag").write_text(FRAGMENT.replace("colour();", "colour() + nope;"))
    with pytest.raises(ShaderError) as error:
        ShaderLibrary(gl.ctx, shader_root).program("probe")
    assert str(error.value).startswith("shaders/probe.frag:4: ")
    assert "nope" in str(error.value)


def test_failed_reload_keeps_the_last_good_program(gl, shader_root):
    library = ShaderLibrary(gl.ctx, shader_root)
    good = library.program("probe")
    (shader_root / "probe.frag").write_text("#version 330 core\nthis is not glsl\n")
    errors = library.reload()
    assert len(errors) == 1 and errors[0].startswith("shaders/probe.frag:2: ")
    assert library.program("probe") is good
    (shader_root / "probe.frag").write_text(FRAGMENT.replace("colour()", "colour() * 0.5"))
    assert library.reload() == []
    assert library.program("probe") is not good
    library.release()


def test_the_shipped_shaders_compile(gl):
    """Every shader whose #version the context offers (lod.frag needs GLSL 4.00, for
    textureQueryLod: the techniques do not draw it on an OpenGL 3.3 context)."""
    from app.fingerprint import PROGRAM
    from app.gpu.variants import generic
    from app.shading import MODELS
    from app.tools.normalmap_gpu import PROGRAMS

    library = ShaderLibrary(gl.ctx)
    # the variants with their choices and defines; the other programs by their stem
    models = {model.programs[1]: generic(model) for model in MODELS}
    models |= {f"{v.stem}.frag": v for v in (*PROGRAMS.values(), PROGRAM)}
    compiled = 0
    for path in sorted(SHADER_DIR.glob("*.frag")):
        version = int(path.read_text().split()[1])
        if version <= gl.ctx.version_code:
            library.program(models.get(path.name, path.stem))
            compiled += 1
    library.release()
    assert compiled >= 3


def test_a_broken_shipped_shader_at_start_up_exits_2_with_file_and_line(tmp_path):
    import subprocess
    import sys

    root = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, root)
    path = root / "include" / "texenv.glsl"
    path.write_text(path.read_text().replace("vec3 cp = previous.rgb;", "vec3 cp = ;"))
    result = subprocess.run([sys.executable, "-m", "app", "shot", "--technique",
                             "texture-mapping", "-o", str(tmp_path / "x.png")],
                            capture_output=True, text=True, env=_env(TEXLAB_SHADERS=str(root)))
    assert result.returncode == 2
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1)
                if "vec3 cp = ;" in text)
    assert result.stderr.startswith(f"texlab: shaders/include/texenv.glsl:{line}: ")
    assert "Traceback" not in result.stderr and not (tmp_path / "x.png").exists()


def _env(**extra):
    import os

    env = dict(os.environ)
    env.update(extra)
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[1])
    return env
