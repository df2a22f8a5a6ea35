"""The window's offscreen frame and its way to the screen.

The frame is drawn into a framebuffer of the window's size (so a screenshot is the very
picture `texlab shot` renders), and shown by one rectangle over the window that samples its
texels NEAREST at their centres. Drawing straight into the window would save the copy, but
not the picture: Mesa flips a window's y, and with it the 2 x 2 quads and the ties (measured
at 1280 x 720: most showcase states differ, by up to 198 steps in some pixels of the
minification ground at NEAREST).

The copy is made cheap on llvmpipe by meeting its fast integer path for compositing (the
"linear" rasteriser): a rectangle, a fragment shader that only samples one texture, NEAREST,
a texture and a window both stored B8G8R8A8, and a window with no depth or stencil buffer
(app.ui.window opens it so; the scene has its own depth buffer here). Measured at 1280 x 720:
about 0.6 ms a copy against 3.5 ms for the full-window triangle with texelFetch from an RGBA8
texture that it replaced, and the same bytes. A glBlitFramebuffer does not take that path.
The HUD and the panel's cached widgets are put over the picture the same way (screen_texture,
six vertices; blended, about 3 times faster than from RGBA8 in a strip).
"""

from __future__ import annotations

import moderngl

from app.gpu.shaders import ShaderLibrary


def screen_texture(gl, size: tuple[int, int], data: bytes | None = None) -> moderngl.Texture:
    """A texture to put on the window with llvmpipe's fast path: 8-bit RGBA stored B8G8R8A8
    (app.gpu.glraw.create_bgra_texture), NEAREST; `data` RGBA rows, byte-aligned. Release
    it with release_screen_texture: moderngl does not delete a texture it did not make."""
    texture = gl.ctx.external_texture(gl.gl.create_bgra_texture(size), tuple(size), 4, 0, "f1")
    texture.filter = moderngl.NEAREST, moderngl.NEAREST
    if data is not None:
        texture.write(data, alignment=1)
    return texture


def release_screen_texture(gl, texture: moderngl.Texture) -> None:
    glo = texture.glo
    texture.release()
    gl.gl.delete_texture(glo)


def screen_target(gl, size: tuple[int, int]) -> moderngl.Framebuffer:
    """The window's offscreen target: a screen_texture and a 24-bit depth renderbuffer (what
    the window draws the scene into, and the shader cache warm-up draws as the window does).
    Release it with release_screen_target."""
    return gl.ctx.framebuffer([screen_texture(gl, size)], gl.ctx.depth_renderbuffer(size))


def release_screen_target(gl, target: moderngl.Framebuffer) -> None:
    colour, depth = target.color_attachments[0], target.depth_attachment
    target.release()
    release_screen_texture(gl, colour)
    depth.release()


class Presenter:
    """The offscreen target (8-bit RGBA stored as BGRA + 24-bit depth, single-sampled) and its
    copy to the screen. It has its own shader library, like the HUD: the renderer's release
    on a technique switch leaves it alone."""

    def __init__(self, gl):
        self.gl = gl
        self.ctx = gl.ctx
        self.shaders = ShaderLibrary(self.ctx)
        self.program = self.shaders.program("present")
        self.vao = self.ctx.vertex_array(self.program, [])
        self.framebuffer: moderngl.Framebuffer | None = None

    def target(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        """The framebuffer of `size`; a new size (the window resized) replaces it."""
        if self.framebuffer is None or self.framebuffer.size != tuple(size):
            self._release_target()
            self.framebuffer = screen_target(self.gl, size)
        return self.framebuffer

    def show(self) -> None:
        """The frame onto the window's framebuffer, which stays bound for the HUD."""
        self.ctx.screen.use()
        self.ctx.viewport = (0, 0, *self.framebuffer.size)
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        self.gl.gl.glBindSampler(0, 0)
        self.framebuffer.color_attachments[0].use(location=0)
        self.program["u_frame"].value = 0
        self.vao.render(moderngl.TRIANGLES, vertices=6)

    def _release_target(self) -> None:
        if self.framebuffer is not None:
            release_screen_target(self.gl, self.framebuffer)
            self.framebuffer = None

    def release(self) -> None:
        self._release_target()
        self.vao.release()
        self.shaders.release()
