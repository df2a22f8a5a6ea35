"""`texlab code`: the code of the picture in front of you, from the Frame the renderers draw.

- c: the lecture's legacy OpenGL, a complete program (app.codegen.c);
- python: moderngl for the texture and sampler state, and the shader's uniforms;
- glsl: the lines of texlab's shaders that filter and blend in this state, with the values
  their uniforms hold.

Everything is written from the Frame, never from a technique's own notes, so the code says
what the renderers really draw.
"""

from __future__ import annotations

import re
from pathlib import Path

from app.codegen import c
from app.core.scene import Frame, ImageTexture, TextureUnit

LANGUAGES = ("c", "python", "glsl")
SHADERS = Path(__file__).resolve().parents[2] / "shaders"


def emit(frame: Frame, size: tuple[int, int], language: str, title: str, command: str) -> str:
    if language == "c":
        c.check_fixed_function(frame, title)
        return c.emit(frame, size, title, command)
    if language == "python":
        return python(frame, command)
    return glsl(frame, command)


# -- moderngl ------------------------------------------------------------------------------

# moderngl's Sampler knows REPEAT (repeat True), CLAMP_TO_EDGE (False) and CLAMP_TO_BORDER
# (a border colour set); MIRRORED_REPEAT needs glSamplerParameteri (app/gpu/glraw.py).
MODERNGL_FILTERS = {name: f"moderngl.{name}" for name in (
    "NEAREST", "LINEAR", "NEAREST_MIPMAP_NEAREST", "LINEAR_MIPMAP_NEAREST",
    "NEAREST_MIPMAP_LINEAR", "LINEAR_MIPMAP_LINEAR")}


def python(frame: Frame, command: str) -> str:
    from app.gpu.renderer import unit_uniforms

    lines = [f"# Written by: {command}", "# The texture and sampler state of each unit, in "
             "moderngl; `ctx` is the context, `program` texlab's fixed_function program.",
             "import moderngl", ""]
    seen = set()
    for number, draw in enumerate(frame.draws):
        for index, unit in enumerate(draw.material.units):
            key = (unit.texture.key, unit.sampler, index)
            if key in seen:
                continue
            seen.add(key)
            lines += [f"# draw {number} (the {c.mesh_name(draw.mesh)}), unit {index}"]
            lines += _moderngl_unit(unit, index)
            uniforms = unit_uniforms(unit)
            lines += [f"program[{name!r}].value = {value!r}  # unit {index}"
                      for name, value in uniforms.items() if name in PYTHON_UNIFORMS]
            lines.append("")
    return "\n".join(lines)


PYTHON_UNIFORMS = ("u_env_mode", "u_base_format", "u_env_color", "u_combine_rgb",
                   "u_combine_alpha", "u_combine_scale")


def _moderngl_unit(unit: TextureUnit, index: int) -> list[str]:
    sampler, texture = unit.sampler, unit.texture
    if not isinstance(texture, ImageTexture):
        return [f"# {texture.label}: computed in the shader from (s, t); no texture object"]
    width, height = texture.size
    lines = [f"texture = ctx.texture(({width}, {height}), 4, texels)  # RGBA8, bottom row first"]
    if texture.mipmaps == "hardware":
        lines.append("texture.build_mipmaps()  # glGenerateMipmap")
    for level, _ in enumerate(texture.levels, start=1):
        lines.append(f"texture.write(level_{level}, level={level})  # the CPU chain")
    args = [f"filter=({MODERNGL_FILTERS[sampler.min_filter]}, "
            f"{MODERNGL_FILTERS[sampler.mag_filter]})"]
    for axis, mode in (("x", sampler.wrap_s), ("y", sampler.wrap_t)):
        args.append(f"repeat_{axis}={mode == 'REPEAT'}")
    if "CLAMP_TO_BORDER" in (sampler.wrap_s, sampler.wrap_t):
        args.append(f"border_color={tuple(round(x, 4) for x in sampler.border_color)}")
    if sampler.lod_bias:
        args.append(f"lod_bias={sampler.lod_bias:g}")
    if sampler.min_lod != -1000.0:
        args.append(f"min_lod={sampler.min_lod:g}")
    if sampler.max_lod != 1000.0:
        args.append(f"max_lod={sampler.max_lod:g}")
    if sampler.max_anisotropy > 1:
        args.append(f"anisotropy={sampler.max_anisotropy:g}")
    lines.append(f"sampler = ctx.sampler({', '.join(args)})")
    if "MIRRORED_REPEAT" in (sampler.wrap_s, sampler.wrap_t):
        lines.append("# moderngl has no MIRRORED_REPEAT: glSamplerParameteri(sampler.glo, "
                     "GL_TEXTURE_WRAP_S and _T, GL_MIRRORED_REPEAT)")
    if (unit.base_level, unit.max_level) != (0, 1000):
        lines.append(f"texture.build_mipmaps(base={unit.base_level}, "
                     f"max_level={unit.max_level})  # sets BASE_LEVEL and MAX_LEVEL")
    return lines + [f"texture.use(location={index})", f"sampler.use(location={index})"]


# -- GLSL ----------------------------------------------------------------------------------

# The functions of texlab's shaders that filter and blend, by fragment stage and, for bump
# mapping, by method.
GLSL_FUNCTIONS = {
    "fixed_function": [("include/texenv.glsl", "texel_components"),
                       ("include/texenv.glsl", "texture_function")],
    "lod": [("lod.frag", "main")],
    "bump": [("bump.frag", "height_at"), ("bump.frag", "bumped")],
}
BUMP_EXTRA = {"parallax": [("bump.frag", "parallax")], "occlusion": [("bump.frag", "occlusion")]}
COMBINE_FUNCTIONS = [("include/texenv.glsl", name) for name in (
    "combine_source", "rgb_operand", "alpha_operand", "combine_rgb", "combine_alpha", "combine")]


def glsl(frame: Frame, command: str) -> str:
    from app.gpu.renderer import unit_uniforms

    lines = [f"// Written by: {command}",
             "// The sampler filters (texture() reads through the sampler object's state);",
             "// these are the lines of texlab's shaders that blend, and their uniforms here."]
    wanted = []
    for number, draw in enumerate(frame.draws):
        material = draw.material
        lines.append(f"// draw {number} (the {c.mesh_name(draw.mesh)}): shaders/"
                     f"{material.shader}.frag")
        for index, unit in enumerate(material.units):
            sampler = unit.sampler
            lines.append(f"//   unit {index}: texture(u_texture{index}, st) with "
                         f"MIN_FILTER {sampler.min_filter}, MAG_FILTER {sampler.mag_filter}, "
                         f"WRAP {sampler.wrap_s}/{sampler.wrap_t}, LOD_BIAS {sampler.lod_bias:g}")
            if material.shader == "fixed_function":
                uniforms = unit_uniforms(unit)
                lines.append(f"//   u_env_mode = {uniforms['u_env_mode']} (GL_{unit.env.mode}), "
                             f"u_base_format = {uniforms['u_base_format']} "
                             f"(GL_{getattr(unit.texture, 'base_format', 'RGBA')})")
                if unit.env.mode == "COMBINE":
                    wanted += COMBINE_FUNCTIONS
        if material.shader == "bump":
            lighting = material.lighting
            lines.append(f"//   u_method = {lighting.method}, u_strength = {lighting.strength:g}, "
                         f"u_parallax_depth = {lighting.parallax_depth:g}, "
                         f"u_layers = {lighting.layers}")
            wanted += BUMP_EXTRA.get(lighting.method, [])
        wanted = GLSL_FUNCTIONS[material.shader] + wanted
    for file, name in dict.fromkeys(wanted):
        lines += ["", f"// shaders/{file}", glsl_function(SHADERS / file, name)]
    return "\n".join(lines) + "\n"


def glsl_function(path: Path, name: str) -> str:
    """The text of one function of a GLSL file, from its comment to its closing brace."""
    source = path.read_text()
    match = re.search(rf"^(?://[^\n]*\n)*\w+ {name}\(", source, re.MULTILINE)
    if match is None:
        raise KeyError(f"{path.name} has no function {name}")
    depth, start = 0, source.index("{", match.end())
    for position in range(start, len(source)):
        depth += {"{": 1, "}": -1}.get(source[position], 0)
        if depth == 0:
            return source[match.start():position + 1]
    raise ValueError(f"{path.name}: {name} never closes")
