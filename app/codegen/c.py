"""A Frame as the lecture's legacy OpenGL: a complete small C program in the style of the Red
Book's ex11.c (init, display, main), fixed-function texturing through glTexImage2D,
glTexParameteri and glTexEnv, the geometry as glBegin/glTexCoord2f/glVertex3f with the
frame's own numbers. It draws off screen through OSMesa (Mesa's fixed-function pipeline)
and writes the picture as a PAM file, so a test can hold it to `texlab shot`.

Textures are read from raw files beside the program (`texlab code -o DIR` writes them):
width x height RGBA texels, the bottom row first, as glTexImage2D takes them.
"""

from __future__ import annotations

import math

import numpy as np

from app.core.scene import Draw, Frame, ImageTexture, Mesh, TextureEnvironment, TextureUnit, gl_rows
from app.errors import UsageError


class Program:
    """The C text being written, and the texture files it reads."""

    def __init__(self):
        self.textures: dict[tuple, tuple[int, ImageTexture, TextureUnit]] = {}

    def texture_index(self, unit: TextureUnit) -> int:
        """The texName slot of a texture with its parameters: legacy GL keeps the sampler
        state in the texture object, so one image under two samplers is two objects."""
        key = (unit.texture.key, unit.sampler, unit.base_level, unit.max_level,
               unit.texture.base_format)
        if key not in self.textures:
            self.textures[key] = (len(self.textures), unit.texture, unit)
        return self.textures[key][0]


def texture_file(texture: ImageTexture) -> str:
    """The file name a texture's texels are written to and read from: its label, and the
    start of its content key (labels need not be unique)."""
    safe = "".join(c if c.isalnum() else "_" for c in texture.label.split(":", 1)[-1])
    return f"{safe.strip('_') or 'texture'}-{texture.key[:8]}.rgba"


def texture_files(frame: Frame) -> dict[str, np.ndarray]:
    """file name -> texels (rows bottom first, RGBA8): what the program reads."""
    files = {}
    for draw in _all_draws(frame):
        for unit in draw.material.units:
            if isinstance(unit.texture, ImageTexture):
                files[texture_file(unit.texture)] = gl_rows(unit.texture.pixels)
                for level, pixels in enumerate(unit.texture.levels, start=1):
                    files[_level_file(unit.texture, level)] = gl_rows(pixels)
    return files


def _level_file(texture: ImageTexture, level: int) -> str:
    return texture_file(texture).replace(".rgba", f".level{level}.rgba")


def _all_draws(frame: Frame):
    yield from frame.draws
    for inset in frame.insets:
        yield from _all_draws(inset.frame)


def check_fixed_function(frame: Frame, technique: str) -> None:
    """Refuse what the fixed-function pipeline cannot draw, in one clear line."""
    if frame.insets:
        raise UsageError(f"{technique}: this picture has an inset view; the C program draws "
                         "single views only (use --lang python or glsl)")
    for draw in frame.draws:
        material = draw.material
        if not isinstance(material.shading, TextureEnvironment):
            raise UsageError(f"{technique}: this picture needs texlab's {material.model.name!r} "
                             "fragment shader, which fixed-function OpenGL has no equivalent "
                             "of (use --lang glsl or python)")
        if material.interpolation != "perspective":
            raise UsageError(f"{technique}: affine (noperspective) texture coordinates have "
                             "no fixed-function equivalent (use --lang glsl)")
        for unit in material.units:
            if not isinstance(unit.texture, ImageTexture):
                raise UsageError(f"{technique}: a procedural texture is computed in a "
                                 "shader; fixed-function OpenGL reads texels only (use "
                                 "--lang glsl)")


def emit(frame: Frame, size: tuple[int, int], title: str, command: str) -> str:
    """The whole C program for `frame` drawn at `size`."""
    program = Program()
    draws = [_draw(program, frame, draw) for _, draw in frame.drawing_order]
    width, height = size
    return "\n".join([
        _header(title, command),
        f"#define WIDTH {width}",
        f"#define HEIGHT {height}",
        f"#define TEXTURES {max(1, len(program.textures))}",
        "",
        "static GLuint texName[TEXTURES];",
        "",
        READ_TEXELS,
        _init(program, frame),
        _display(frame, size, draws),
        MAIN,
    ])


def _header(title: str, command: str) -> str:
    return f"""/*
 * {title}: the picture texlab draws, in the lecture's legacy OpenGL.
 * Written by: {command}
 *
 * Fixed-function texturing as in the Red Book's ex11.c, drawn off screen by OSMesa.
 * Build and run (the texture files come with `texlab code -o DIR`):
 *   cc picture.c -lOSMesa -o picture && ./picture picture.pam
 */
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <stdio.h>
#include <stdlib.h>
"""


READ_TEXELS = r"""/* width x height RGBA texels from a raw file, the bottom row first
 * (as glTexImage2D takes them: row 0 is t = 0). */
static GLubyte *readTexels(const char *path, int width, int height)
{
   size_t size = (size_t) width * height * 4;
   GLubyte *texels = malloc(size);
   FILE *file = fopen(path, "rb");
   if (!file || fread(texels, 1, size, file) != size) {
      fprintf(stderr, "%s: cannot read %d x %d RGBA texels\n", path, width, height);
      exit(2);
   }
   fclose(file);
   return texels;
}
"""

MAIN = r"""/* The picture as a PAM file (RGBA), top row first. */
static void writePicture(const char *path, const GLubyte *pixels)
{
   int row;
   FILE *file = fopen(path, "wb");
   if (!file) {
      fprintf(stderr, "%s: cannot write\n", path);
      exit(2);
   }
   fprintf(file, "P7\nWIDTH %d\nHEIGHT %d\nDEPTH 4\nMAXVAL 255\nTUPLTYPE RGB_ALPHA\nENDHDR\n",
           WIDTH, HEIGHT);
   for (row = HEIGHT - 1; row >= 0; row--)  /* OpenGL's row 0 is the bottom */
      fwrite(pixels + (size_t) row * WIDTH * 4, 1, WIDTH * 4, file);
   fclose(file);
}

int main(int argc, char **argv)
{
   GLubyte *pixels = malloc(WIDTH * HEIGHT * 4);
   OSMesaContext context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
   if (argc != 2) {
      fprintf(stderr, "usage: %s picture.pam\n", argv[0]);
      return 2;
   }
   if (!context || !OSMesaMakeCurrent(context, pixels, GL_UNSIGNED_BYTE, WIDTH, HEIGHT)) {
      fprintf(stderr, "no OSMesa context\n");
      return 3;
   }
   init();
   display();
   writePicture(argv[1], pixels);
   OSMesaDestroyContext(context);
   free(pixels);
   return 0;
}
"""


def _init(program: Program, frame: Frame) -> str:
    red, green, blue, alpha = frame.clear_color
    lines = ["static void init(void)", "{",
             "   GLubyte *texels;",
             "",
             f"   glClearColor({_f(red)}, {_f(green)}, {_f(blue)}, {_f(alpha)});",
             "   glShadeModel(GL_SMOOTH);",
             "   glEnable(GL_DEPTH_TEST);",
             "   glDepthFunc(GL_LESS);",
             "   glPixelStorei(GL_UNPACK_ALIGNMENT, 1);",
             "   glGenTextures(TEXTURES, texName);"]
    for index, texture, unit in program.textures.values():
        lines += [""] + [f"   {line}" for line in _texture_object(index, texture, unit)]
    return "\n".join(lines + ["}", ""])


def _texture_object(index: int, texture: ImageTexture, unit: TextureUnit) -> list[str]:
    sampler = unit.sampler
    width, height = texture.size
    internal = "GL_RGBA8" if texture.base_format == "RGBA" else f"GL_{texture.base_format}"
    lines = [f"glBindTexture(GL_TEXTURE_2D, texName[{index}]);",
             f"glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_{sampler.wrap_s});",
             f"glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_{sampler.wrap_t});",
             f"glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_{sampler.mag_filter});",
             f"glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_{sampler.min_filter});"]
    if "CLAMP_TO_BORDER" in (sampler.wrap_s, sampler.wrap_t):
        lines += [f"{{ GLfloat border[4] = {{{_floats(sampler.border_color)}}};",
                  "  glTexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, border); }"]
    if sampler.lod_bias:
        lines.append(f"glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_LOD_BIAS, "
                     f"{_f(sampler.lod_bias)});")
    if sampler.min_lod != -1000.0:
        lines.append(f"glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MIN_LOD, {_f(sampler.min_lod)});")
    if sampler.max_lod != 1000.0:
        lines.append(f"glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MAX_LOD, {_f(sampler.max_lod)});")
    if unit.base_level:
        lines.append(f"glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, {unit.base_level});")
    if unit.max_level != 1000:
        lines.append(f"glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, {unit.max_level});")
    if texture.mipmaps == "hardware":  # GL 1.4: levels follow each glTexImage2D of level 0
        lines.append("glTexParameteri(GL_TEXTURE_2D, GL_GENERATE_MIPMAP, GL_TRUE);")
    levels = [(0, texture_file(texture), width, height)]
    for level, pixels in enumerate(texture.levels, start=1):
        levels.append((level, _level_file(texture, level), pixels.shape[1], pixels.shape[0]))
    for level, name, level_width, level_height in levels:
        lines += [f'texels = readTexels("{name}", {level_width}, {level_height});',
                  f"glTexImage2D(GL_TEXTURE_2D, {level}, {internal}, {level_width}, "
                  f"{level_height}, 0, GL_RGBA, GL_UNSIGNED_BYTE, texels);",
                  "free(texels);"]
    return lines


def _display(frame: Frame, size, draws: list[list[str]]) -> str:
    camera = frame.camera
    aspect = size[0] / size[1]
    if camera.ortho is None:
        projection = (f"gluPerspective({_f(camera.fov_y_degrees)}, {_f(aspect)}, "
                      f"{_f(camera.near)}, {_f(camera.far)})")
    else:
        projection = "glOrtho({}, {}, {}, {}, {}, {})".format(
            *map(_f, (*camera.ortho, camera.near, camera.far)))
    view = "gluLookAt({}, {}, {},  {}, {}, {},  {}, {}, {})".format(
        *map(_f, (*camera.eye, *camera.target, *camera.up)))
    lines = ["static void display(void)", "{",
             "   glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);",
             "   glMatrixMode(GL_PROJECTION);",
             f"   {_load_matrix(camera.projection_matrix(aspect), projection)}",
             "   glMatrixMode(GL_MODELVIEW);",
             f"   {_load_matrix(camera.view_matrix(), view)}"]
    for draw_lines in draws:
        lines += [""] + [f"   {line}" for line in draw_lines]
    return "\n".join(lines + ["   glFinish();", "}", ""])


def _load_matrix(matrix, equivalent: str) -> str:
    """glLoadMatrixf with texlab's own numbers (column-major), naming the GLU call it
    equals: the same matrix to the last bit, so the same pixels."""
    numbers = ", ".join(_f(x) for column in matrix.to_tuple() for x in column)
    return f"{{ GLfloat m[16] = {{{numbers}}};  /* = {equivalent} */\n     glLoadMatrixf(m); }}"


def _draw(program: Program, frame: Frame, draw: Draw) -> list[str]:
    material = draw.material
    lines = [f"/* the {mesh_name(draw.mesh)} */"]
    lines.append("glEnable(GL_CULL_FACE);" if material.cull_back_faces else
                 "glDisable(GL_CULL_FACE);")
    if material.alpha_test is not None:
        lines += ["glEnable(GL_ALPHA_TEST);",
                  f"glAlphaFunc(GL_GEQUAL, {_f(material.alpha_test)});"]
    else:
        lines.append("glDisable(GL_ALPHA_TEST);")
    if material.blend:  # after the texture environment, over what is drawn (GL 2.1 4.1.8)
        lines += ["glEnable(GL_BLEND);", "glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);"]
    else:
        lines.append("glDisable(GL_BLEND);")
    for index in range(2):
        lines.append(f"glActiveTexture(GL_TEXTURE{index});")
        if index >= len(material.units):
            lines.append("glDisable(GL_TEXTURE_2D);")
            continue
        unit = material.units[index]
        lines += ["glEnable(GL_TEXTURE_2D);",
                  f"glBindTexture(GL_TEXTURE_2D, texName[{program.texture_index(unit)}]);"]
        lines += _texture_matrix(unit)
        lines += _environment(unit)
    model = draw.model_matrix()
    identity = model == type(model)(1.0)
    if not identity:
        numbers = ", ".join(_f(x) for column in model.to_tuple() for x in column)
        lines += ["glPushMatrix();", f"{{ GLfloat model[16] = {{{numbers}}};",
                  "  glMultMatrixf(model); }"]
    lines += _geometry(draw.mesh, material.units)
    if not identity:
        lines.append("glPopMatrix();")
    return lines


def mesh_name(mesh: Mesh) -> str:
    """A mesh's name for a comment: its label (floor, cube, ...)."""
    return mesh.label


def _texture_matrix(unit: TextureUnit) -> list[str]:
    """GL_TEXTURE's matrix: glTranslatef and glScalef, or with a rotation its numbers
    (loaded as texlab computes them) and the calls they equal."""
    scale_u, scale_v, offset_u, offset_v = unit.uv_transform
    skew_u, skew_v = unit.uv_skew
    lines = ["glMatrixMode(GL_TEXTURE);", "glLoadIdentity();"]
    if (skew_u, skew_v) != (0.0, 0.0):
        columns = (scale_u, skew_v, 0, 0, skew_u, scale_v, 0, 0, 0, 0, 1, 0,
                   offset_u, offset_v, 0, 1)
        size = math.hypot(scale_u, skew_v)
        calls = (f"glTranslatef({_f(offset_u)}, {_f(offset_v)}, 0) "
                 f"glRotatef({_f(math.degrees(math.atan2(skew_v, scale_u)))}, 0, 0, 1) "
                 f"glScalef({_f(size)}, {_f(size)}, 1)")
        return lines[:1] + [f"{{ GLfloat m[16] = {{{_floats(columns)}}};  /* = {calls} */",
                            "  glLoadMatrixf(m); }", "glMatrixMode(GL_MODELVIEW);"]
    if (offset_u, offset_v) != (0.0, 0.0):
        lines.append(f"glTranslatef({_f(offset_u)}, {_f(offset_v)}, 0.0);")
    if (scale_u, scale_v) != (1.0, 1.0):
        lines.append(f"glScalef({_f(scale_u)}, {_f(scale_v)}, 1.0);")
    return lines + ["glMatrixMode(GL_MODELVIEW);"]


def _environment(unit: TextureUnit) -> list[str]:
    env = unit.env
    lines = [f"glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_{env.mode});"]
    if env.mode in ("BLEND", "COMBINE") or any(env.color):
        lines += [f"{{ GLfloat color[4] = {{{_floats(env.color)}}};",
                  "  glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, color); }"]
    if env.mode == "COMBINE":
        combine = env.combine
        lines += [f"glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, GL_{combine.rgb});",
                  f"glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_ALPHA, GL_{combine.alpha});"]
        for part, args in (("RGB", combine.rgb_args), ("ALPHA", combine.alpha_args)):
            for n, arg in enumerate(args):
                lines += [f"glTexEnvi(GL_TEXTURE_ENV, GL_SOURCE{n}_{part}, GL_{arg.source});",
                          f"glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND{n}_{part}, GL_{arg.operand});"]
        lines += [f"glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, {_f(combine.rgb_scale)});",
                  f"glTexEnvf(GL_TEXTURE_ENV, GL_ALPHA_SCALE, {_f(combine.alpha_scale)});"]
    return lines


def _geometry(mesh: Mesh, units) -> list[str]:
    """The mesh as glBegin(GL_QUADS) where its triangles pair into quads (0 1 2, 0 2 3),
    else GL_TRIANGLES; per vertex its colour, (u, v) for each unit, and position."""
    quads = _as_quads(mesh.indices)
    primitive, corners = ("GL_QUADS", quads) if quads is not None else \
        ("GL_TRIANGLES", [tuple(t) for t in mesh.indices])
    lines = [f"glBegin({primitive});"]
    for polygon in corners:
        for vertex in polygon:
            lines.append("   " + _vertex(mesh, units, int(vertex)))
    return lines + ["glEnd();"]


def _as_quads(indices: np.ndarray):
    """Quads (a, b, c, d) when the triangles come in pairs (a, b, c), (a, c, d), else None.
    A quad's colours need not be affine, so its diagonal shows: Mesa's fixed-function
    pipeline splits (v0, v1, v2, v3) into (v0, v1, v2), (v0, v2, v3), texlab's own pair
    (tests/test_code.py compares the pictures; starting from b moves greens by 100 steps)."""
    if len(indices) % 2:
        return None
    quads = []
    for first, second in zip(indices[0::2], indices[1::2], strict=True):
        a, b, c = first
        if second[0] != a or second[1] != c:
            return None
        quads.append((a, b, c, second[2]))
    return quads


def _vertex(mesh: Mesh, units, index: int) -> str:
    parts = [f"glColor4f({_floats(mesh.colors[index])});"]
    for number, unit in enumerate(units):
        u, v = (mesh.uv if unit.uv_set == 0 else mesh.uv2)[index]
        if len(units) == 1:
            parts.append(f"glTexCoord2f({_f(u)}, {_f(v)});")
        else:
            parts.append(f"glMultiTexCoord2f(GL_TEXTURE{number}, {_f(u)}, {_f(v)});")
    parts.append(f"glVertex3f({_floats(mesh.positions[index])});")
    return " ".join(parts)


def _floats(values) -> str:
    return ", ".join(_f(x) for x in values)


def _f(value) -> str:
    """A float as C reads it back to the same float32, in the fewest digits that do
    (0.35, not 0.349999994): the program's numbers are texlab's to the last bit."""
    text = np.format_float_positional(np.float32(value), unique=True, trim="0")
    return "0.0" if text in ("-0.0", "0.0") else text
