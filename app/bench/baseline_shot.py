"""The floor for `texlab shot`'s start-up: the least a Python program does to put a
mipmapped, textured quad into a PNG with OpenGL. Imports numpy, Pillow and moderngl, makes
an EGL context, draws one quad (a 256 x 256 random texture, glGenerateMipmap, trilinear)
into an offscreen framebuffer and saves it. `texlab bench` runs it as its own process:

    python app/bench/baseline_shot.py OUT.png WIDTH HEIGHT
"""

import sys

import moderngl
import numpy as np
from PIL import Image

VERTEX = """#version 330 core
in vec2 in_position;
out vec2 v_uv;
void main() {
    v_uv = in_position * 0.5 + 0.5;
    gl_Position = vec4(in_position * vec2(0.9, 0.6), 0.0, 1.0);
}"""
FRAGMENT = """#version 330 core
uniform sampler2D u_texture;
in vec2 v_uv;
out vec4 colour;
void main() { colour = texture(u_texture, v_uv * 4.0); }"""


def main(path: str, width: int, height: int) -> None:
    ctx = moderngl.create_standalone_context(backend="egl")
    texels = np.random.default_rng(0).integers(0, 256, (256, 256, 4), dtype=np.uint8)
    texture = ctx.texture((256, 256), 4, texels.tobytes())
    texture.build_mipmaps()
    texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    program = ctx.program(vertex_shader=VERTEX, fragment_shader=FRAGMENT)
    corners = np.array([-1, -1, 1, -1, -1, 1, 1, 1], dtype="f4")
    quad = ctx.vertex_array(program, [(ctx.buffer(corners.tobytes()), "2f", "in_position")])
    target = ctx.framebuffer([ctx.renderbuffer((width, height), 4)])
    target.use()
    target.clear(0.1, 0.1, 0.1, 1.0)
    texture.use(0)
    quad.render(moderngl.TRIANGLE_STRIP)
    pixels = np.frombuffer(target.read(components=4), np.uint8).reshape(height, width, 4)
    Image.fromarray(np.ascontiguousarray(pixels[::-1, :, :3])).save(path)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
