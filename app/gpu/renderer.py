"""The GPU renderer: a Frame drawn with moderngl, sampled and filtered by the hardware.

It owns every GL object it creates (programs, vertex buffers and arrays, textures, sampler
objects, framebuffers), caches them by the key of what they hold, and releases them all on
`release_all()`, which the front ends call when the technique changes.
"""

from __future__ import annotations

from contextlib import nullcontext
from dataclasses import dataclass

import moderngl
import numpy as np
from pyglm import glm

from app.core.features import Features
from app.core.memo import memo
from app.core.scene import (
    MAX_TEXTURE_UNITS,
    Draw,
    Frame,
    ImageTexture,
    Material,
    Mesh,
    Sampler,
    TextureUnit,
    gl_rows,
)
from app.errors import UsageError
from app.gpu.context import GLContext
from app.gpu.glraw import GL_MAX_TEXTURE_SIZE
from app.gpu.shaders import ShaderLibrary
from app.gpu.variants import Variant, generic, shared, specialised
from app.imaging.mipmap import level_sizes

# Vertex attributes: shader input name -> Mesh field.
ATTRIBUTES = (("in_position", "positions"), ("in_normal", "normals"), ("in_uv", "uv"),
              ("in_uv2", "uv2"), ("in_color", "colors"), ("in_tangent", "tangents"))


@dataclass
class _MeshBuffers:
    """A mesh's index buffer, and a buffer for each attribute some program drawing it reads,
    uploaded when first needed (a model's tangents are not even computed until a program
    reads in_tangent; a million triangles' worth of unused attributes is 20 MB)."""

    buffers: dict[str, moderngl.Buffer]
    index_buffer: moderngl.Buffer

    def attribute(self, ctx, mesh: Mesh, field: str) -> moderngl.Buffer:
        if field not in self.buffers:
            self.buffers[field] = ctx.buffer(getattr(mesh, field))  # the frozen array itself
        return self.buffers[field]


class GpuRenderer:
    def __init__(self, gl: GLContext, shaders: ShaderLibrary | None = None):
        self.gl = gl
        self.ctx = gl.ctx
        self.shaders = shaders or ShaderLibrary(self.ctx)
        self.max_texture_size = gl.gl.get_integer(GL_MAX_TEXTURE_SIZE)
        self.max_anisotropy = float(self.ctx.max_anisotropy or 1.0)
        self.features = Features(max_anisotropy=self.max_anisotropy,
                                 query_lod=self.ctx.version_code >= 400)
        self._meshes: dict[str, _MeshBuffers] = {}
        self._vaos: dict[tuple[Variant, str], moderngl.VertexArray] = {}
        self._textures: dict[str, moderngl.Texture] = {}
        self._levels_set: dict[str, tuple[int, int]] = {}  # base and max level, where set
        self._samplers: dict[Sampler, int] = {}
        self._targets: dict[tuple[int, int], moderngl.Framebuffer] = {}
        self._picture = 0  # pictures drawn so far: draw and draw_split each draw one
        self._last_used: dict[str, int] = {}  # mesh or texture key -> the last picture using it
        # "auto": as variant() says; "specialised": every draw its own program, however many
        # a frame needs; "generic": every draw the generic program (tests compare the three)
        self.programs_for = "auto"
        self._shared: dict[Variant, Variant] = {}  # specialised -> the shared one drawn instead
        self._planned = -1  # the picture whose new variants were last planned
        self._views: tuple[Frame, ...] = ()  # the frames of the picture being drawn
        self.uniforms = Uniforms()

    # -- drawing ---------------------------------------------------------------------------

    def render(self, frame: Frame, size: tuple[int, int]) -> np.ndarray:
        """Draw `frame` offscreen at `size` (width, height); RGBA8, row 0 on top."""
        target = self.target(size)
        self.draw(frame, target, size)
        return read_rgba(target, size)

    def draw(self, frame: Frame, target: moderngl.Framebuffer, size: tuple[int, int]) -> None:
        """Draw `frame` over the whole of `target`: one picture."""
        self._draw_picture(((frame, (0, 0, *size)),), target, size)

    def draw_split(self, left: Frame, right: Frame, target: moderngl.Framebuffer,
                   size: tuple[int, int]) -> None:
        """Two frames side by side, each over the whole viewport but kept to its half (so
        neither is squeezed): the A/B comparison of a split screen, one picture."""
        half = size[0] // 2
        self._draw_picture(((left, (0, 0, half, size[1])),
                            (right, (half, 0, size[0] - half, size[1]))), target, size)

    def _draw_picture(self, views, target: moderngl.Framebuffer, size: tuple[int, int]) -> None:
        """Each (frame, scissor) of `views` over the whole viewport, kept to its scissor
        rectangle; then what the pictures in flight did not use may go (_evict_unused)."""
        target.use()
        self._picture += 1
        self._views = tuple(frame for frame, _ in views)
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.depth_func = "<"
        for frame, scissor in views:
            self._view(frame, target, (0, 0, *size), scissor)
        self.ctx.scissor = None  # moderngl: a rectangle enables the scissor test, None ends it
        self._evict_unused()

    def render_split(self, left: Frame, right: Frame, size: tuple[int, int]) -> np.ndarray:
        target = self.target(size)
        self.draw_split(left, right, target, size)
        return read_rgba(target, size)

    def _view(self, frame: Frame, target, viewport, scissor) -> None:
        """One frame in a viewport (clear included), then its insets in their rectangles."""
        self.ctx.viewport = viewport
        self.ctx.scissor = scissor
        target.clear(*frame.clear_color, depth=1.0, viewport=scissor)
        size = viewport[2:]
        for _, draw in frame.drawing_order:
            self._draw(frame, draw, size)
        for inset in frame.insets:
            x, y, width, height = inset.rect
            rect = (viewport[0] + x, viewport[1] + y, width, height)
            self._view(inset.frame, target, rect, _intersection(rect, scissor))

    def variant(self, material: Material) -> Variant:
        """The program a material is drawn with: its own specialised variant once compiled.
        A picture that needs more than MAX_NEW_VARIANTS_PER_FRAME new ones (the blend-modes
        tables: 32 and 60 cells, each its own state) would pay a compile and llvmpipe's JIT
        per cell in one frame; its new states of one shading model are drawn instead with
        one shared variant (constants where they agree, uniforms where they differ), which
        stays their program: one compile, and the same pixels but at ties (_plan_variants)."""
        if self.programs_for == "generic":
            return generic(material.model)
        variant = variant_of(material)
        if self.programs_for == "specialised":
            return variant
        drawn_with = self._shared.get(variant)
        if drawn_with is not None:
            return drawn_with
        if variant in self.shaders.programs:
            return variant
        if self._planned != self._picture:
            self._plan_variants(self._views)
        return self._shared.get(variant, variant)

    def _plan_variants(self, frames) -> None:
        """Decide, once per picture, which of its new specialised variants are compiled and
        which are drawn with a shared variant: at most MAX_NEW_VARIANTS_PER_FRAME new ones
        compile their own; past that, those of one outline (model, unit count, alpha test,
        affine) share one, a program per outline however many cells the frame has."""
        self._planned = self._picture
        programs, new = self.shaders.programs, {}
        for frame in frames:
            for draw in _all_draws(frame):
                variant = variant_of(draw.material)
                if variant not in programs and variant not in self._shared:
                    new.setdefault(variant.outline, {})[variant] = None
        if sum(map(len, new.values())) <= MAX_NEW_VARIANTS_PER_FRAME:
            return  # each compiles its own
        for variants in new.values():
            if len(variants) > 1:
                one = shared(variants)
                for variant in variants:
                    self._shared[variant] = one

    def prepare_programs(self, frame: Frame) -> None:
        """Compile the programs `frame` needs, ahead of drawing it (start-up timings can
        then tell shader compilation from the first frame)."""
        self._plan_variants((frame,))
        for draw in _all_draws(frame):
            self.shaders.program(self.variant(draw.material))

    def _draw(self, frame: Frame, draw: Draw, size: tuple[int, int],
              variant: Variant | None = None) -> None:
        material = draw.material
        model = material.model  # its programs and uniforms (app.shading)
        variant = variant or self.variant(material)
        program = self.shaders.program(variant)
        if material.cull_back_faces:
            self.ctx.enable(moderngl.CULL_FACE)
        else:
            self.ctx.disable(moderngl.CULL_FACE)
        uniform = self.uniforms.set
        uniform(program, "u_mvp", frame.mvp(draw, size))
        if variant.uniform_choices:  # a specialised program holds them as constants
            for name, value in model.choice_values(material):
                uniform(program, name, value)
        for name, value in model.uniforms(frame, draw).items():
            uniform(program, name, value)
        if material.alpha_test is not None:
            uniform(program, "u_alpha_test", material.alpha_test)
        self._bind_units(program, material)
        with blending(self.ctx, material):
            self._vertex_array(variant, program, draw.mesh).render(moderngl.TRIANGLES)

    def _bind_units(self, program: moderngl.Program, material: Material) -> None:
        uniform = self.uniforms.set
        columns, units = unit_columns(material), material.units
        # Draws that differ only in their textures share every unit uniform: one comparison
        # of the group instead of one per array.
        if self.uniforms.changed(program, "unit columns", columns):
            for name, column in columns:
                uniform(program, name, column)
        for index, unit in enumerate(units):
            uniform(program, f"u_texture{index}", index)
            if isinstance(unit.texture, ImageTexture):
                self.texture(unit.texture).use(location=index)
                self._texture_levels(index, unit)
                self.gl.gl.glBindSampler(index, self.sampler(unit.sampler))

    def _texture_levels(self, index: int, unit: TextureUnit) -> None:
        """Base and max level are texture state: set where the unit asks for others than the
        texture object holds (only then: most frames never change them)."""
        wanted = (unit.base_level, unit.max_level)
        if self._levels_set.get(unit.texture.key, (0, 1000)) != wanted:
            self.gl.gl.set_texture_levels(index, *wanted)
            self._levels_set[unit.texture.key] = wanted

    # -- cached GL objects -----------------------------------------------------------------

    def target(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        """An RGBA8 + 24-bit depth framebuffer of `size`, single-sampled (compared pixels
        must not be resolved from several samples). Only the latest size is kept: a window
        being resized asks for a new one every frame."""
        if size not in self._targets:
            for old in list(self._targets):
                _release_target_objects(self._targets.pop(old))
            color = self.ctx.renderbuffer(size, components=4)
            depth = self.ctx.depth_renderbuffer(size)
            self._targets[size] = self.ctx.framebuffer([color], depth)
        return self._targets[size]

    def texture(self, texture: ImageTexture) -> moderngl.Texture:
        """The GL texture holding `texture`'s data: one per content key, however many
        ImageTexture objects carry that data."""
        self._last_used[texture.key] = self._picture
        if texture.key not in self._textures:
            width, height = texture.size
            if max(width, height) > self.max_texture_size:
                raise UsageError(f"{texture.label}: {width}x{height} is larger than this GPU's "
                                 f"GL_MAX_TEXTURE_SIZE ({self.max_texture_size})")
            gl_texture = self.ctx.texture((width, height), 4, gl_rows(texture.pixels),
                                          alignment=1)
            if texture.mipmaps != "none":
                gl_texture.build_mipmaps()  # allocates levels 1..q (and fills them)
            for level, pixels in enumerate(texture.levels, start=1):
                gl_texture.write(gl_rows(pixels), level=level, alignment=1)
            self._textures[texture.key] = gl_texture
        return self._textures[texture.key]

    def texture_levels(self, texture: ImageTexture) -> list[np.ndarray]:
        """Every level the GPU holds for `texture`, read back (row 0 on top): what the CPU
        reference must sample when the hardware built the chain."""
        gl_texture = self.texture(texture)
        sizes = level_sizes(*texture.size) if texture.mipmaps != "none" else [texture.size]
        return [gl_rows(np.frombuffer(gl_texture.read(level=level, alignment=1), np.uint8)
                        .reshape(height, width, 4)) for level, (width, height) in enumerate(sizes)]

    def sampler(self, state: Sampler) -> int:
        if state not in self._samplers:
            self._samplers[state] = self.gl.gl.create_sampler(state, self.max_anisotropy)
        return self._samplers[state]

    def _vertex_array(self, variant: Variant, program: moderngl.Program,
                      mesh: Mesh) -> moderngl.VertexArray:
        key = (variant, mesh.key)
        self._last_used[mesh.key] = self._picture
        if key not in self._vaos:
            buffers = self._mesh_buffers(mesh)
            content = [(buffers.attribute(self.ctx, mesh, field), _format(getattr(mesh, field)),
                        name) for name, field in ATTRIBUTES if name in program]
            self._vaos[key] = self.ctx.vertex_array(program, content, buffers.index_buffer,
                                                    index_element_size=4)
        return self._vaos[key]

    def _mesh_buffers(self, mesh: Mesh) -> _MeshBuffers:
        if mesh.key not in self._meshes:
            self._meshes[mesh.key] = _MeshBuffers({}, self.ctx.buffer(mesh.indices))
        return self._meshes[mesh.key]

    # -- lifetime --------------------------------------------------------------------------

    def _evict_unused(self) -> None:
        """Past CACHE_LIMIT meshes or textures, drop those none of the last PICTURES_IN_FLIGHT
        pictures used (labels and diagrams that depend on the window size leave stale ones
        behind on every resize). What the pictures in flight use always stays, however much
        it is: a split screen, or a frame of more than CACHE_LIMIT, is not rebuilt."""
        stale = self._picture - PICTURES_IN_FLIGHT

        def unused(keys):
            return [key for key in keys if self._last_used.get(key, stale) <= stale]

        if len(self._meshes) > CACHE_LIMIT:
            for key in unused(self._meshes):
                for vao_key in [v for v in self._vaos if v[1] == key]:
                    self._vaos.pop(vao_key).release()
                mesh = self._meshes.pop(key)
                for buffer in (*mesh.buffers.values(), mesh.index_buffer):
                    buffer.release()
                self._last_used.pop(key, None)
        if len(self._textures) > CACHE_LIMIT:
            for key in unused(self._textures):
                self._textures.pop(key).release()
                self._levels_set.pop(key, None)
                self._last_used.pop(key, None)

    def reload_shaders(self) -> list[str]:
        """Recompile the cached programs; vertex arrays are rebuilt against the new ones.
        Returns the errors of programs that kept their last good version."""
        errors = self.shaders.reload()
        self.uniforms.forget()
        for vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        return errors

    def live_objects(self) -> dict[str, int]:
        """How many GL objects of each kind this renderer holds right now."""
        return {name: len(names) for name, names in self.gl_names().items()}

    def gl_names(self) -> dict[str, list[int]]:
        """The GL names this renderer holds, by kind (tests check them with glIs*)."""
        buffers = [b.glo for m in self._meshes.values() for b in (*m.buffers.values(),
                                                                    m.index_buffer)]
        return {
            "programs": [p.glo for p in self.shaders.programs.values()],
            "buffers": buffers,
            "vertex_arrays": [v.glo for v in self._vaos.values()],
            "textures": [t.glo for t in self._textures.values()],
            "samplers": list(self._samplers.values()),
            "framebuffers": [f.glo for f in self._targets.values()],
        }

    def release_all(self) -> None:
        """Release everything cached; the next frame creates what it needs again."""
        # A program still in use is only flagged for deletion (and glIsProgram still says
        # yes) until it stops being current: stop using it first.
        self.gl.gl.glUseProgram(0)
        for unit in range(MAX_TEXTURE_UNITS):
            self.gl.gl.glBindSampler(unit, 0)
        for vao in self._vaos.values():
            vao.release()
        for mesh in self._meshes.values():
            for buffer in (*mesh.buffers.values(), mesh.index_buffer):
                buffer.release()
        for texture in self._textures.values():
            texture.release()
        for glo in self._samplers.values():
            self.gl.gl.delete_sampler(glo)
        for target in self._targets.values():
            _release_target_objects(target)
        self.shaders.release()
        self.uniforms.forget()
        self._shared.clear()
        self._planned = -1
        self._vaos.clear()
        self._meshes.clear()
        self._textures.clear()
        self._levels_set.clear()
        self._last_used.clear()
        self._samplers.clear()
        self._targets.clear()


class ByIdentity:
    """A function of immutable scene data, looked up by the object's identity before its
    value: techniques keep their materials from frame to frame, and hashing one (its units,
    samplers, environments) costs more than the rest of a draw's set-up. Each entry holds
    its object, so an id is never taken for a later object's."""

    def __init__(self, function, limit: int = 1024):
        self.function, self.limit, self.seen = function, limit, {}

    def __call__(self, key):
        seen = self.seen.get(id(key))
        if seen is not None and seen[0] is key:
            return seen[1]
        value = self.function(key)
        if len(self.seen) >= self.limit:
            self.seen.clear()
        self.seen[id(key)] = (key, value)
        return value


@ByIdentity
@memo(size=256)
def unit_columns(material: Material) -> tuple[tuple[str, list], ...]:
    """The per-unit uniform arrays of a material's model for its units: computed once per
    distinct material, and the same lists each time, which Uniforms then recognises without
    comparing them."""
    return material.model.unit_columns(material.units)


# A blended material's glBlendFunc (source and destination factors, the same for colour and
# alpha): "over", result = src * As + dst * (1 - As).
BLEND_FUNC = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA)


class _Blending:
    """GL_BLEND on for one draw, off again after it (GL 4.6 section 17.3.6: blending follows
    the fragment stage). A class, not a generator: it wraps every draw of every frame."""

    __slots__ = ("ctx",)

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx

    def __enter__(self):
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = BLEND_FUNC

    def __exit__(self, *exc):
        self.ctx.disable(moderngl.BLEND)


_OPAQUE = nullcontext()


def blending(ctx: moderngl.Context, material: Material):
    """The context a material's draw runs in: blending on for a blended one only."""
    return _Blending(ctx) if material.blend else _OPAQUE


CACHE_LIMIT = 64
# The pictures whose meshes and textures are never evicted: the one just drawn, both halves
# of a split screen included. Frames the GPU has still queued need no more: GL defers
# deleting an object until the commands that use it have run (GL 4.5 core, section 5.1.3).
PICTURES_IN_FLIGHT = 1
# New specialised programs a picture may compile (each about 1 ms to link and 3 to 40 ms to
# JIT on llvmpipe at its first draw, from Mesa's shader cache or not); a picture that needs
# more draws its new states with one shared variant per shading model.
MAX_NEW_VARIANTS_PER_FRAME = 4


@ByIdentity
@memo(size=512)
def variant_of(material: Material) -> Variant:
    """A material's specialised program (its choices read from its unit uniforms)."""
    return specialised(material, dict(unit_columns(material)))


def _all_draws(frame: Frame) -> list[Draw]:
    return [*frame.draws, *(d for inset in frame.insets for d in _all_draws(inset.frame))]


def _intersection(a, b):
    x0, y0 = max(a[0], b[0]), max(a[1], b[1])
    x1, y1 = min(a[0] + a[2], b[0] + b[2]), min(a[1] + a[3], b[1] + b[3])
    return (x0, y0, max(0, x1 - x0), max(0, y1 - y0))


def _release_target_objects(target: moderngl.Framebuffer) -> None:
    for attachment in (*target.color_attachments, target.depth_attachment):
        attachment.release()
    target.release()


def read_rgba(target: moderngl.Framebuffer, size: tuple[int, int]) -> np.ndarray:
    data = target.read(viewport=(0, 0, *size), components=4, alignment=1)
    return gl_rows(np.frombuffer(data, dtype=np.uint8).reshape(size[1], size[0], 4))


def _format(array: np.ndarray) -> str:
    return f"{array.shape[1]}f"


_UNSET = object()


class Uniforms:
    """Uniform writes that skip what a program already holds. GL keeps uniform values per
    program, so a value equal to the last one written there need not be sent again; and each
    program's members are looked up once (moderngl searches them one by one, which cost more
    than the writes). Programs the GLSL compiler trimmed a uniform from ignore it. Forget
    everything whenever programs are replaced or released."""

    def __init__(self):
        self._members: dict[int, dict] = {}
        self._last: dict[tuple[int, str], object] = {}

    def set(self, program: moderngl.Program, name: str, value) -> None:
        members = self._members.get(id(program))
        if members is None:
            members = self._members[id(program)] = {key: program[key] for key in program}
        uniform = members.get(name)
        if uniform is None or not self.changed(program, name, value):
            return
        if isinstance(value, (glm.mat4, glm.mat3)):
            uniform.write(value.to_bytes())
        elif isinstance(value, list) and uniform.array_length > 1:
            uniform.value = value
        elif isinstance(value, list):
            uniform.value = value[0]
        else:
            uniform.value = value

    def changed(self, program: moderngl.Program, name: str, value) -> bool:
        """Whether `value` differs from the last one recorded under `name` for `program`
        (and record it): a uniform, or a group of them under one name."""
        key = (id(program), name)
        last = self._last.get(key, _UNSET)
        if last is value or (last is not _UNSET and last == value):
            return False
        self._last[key] = value
        return True

    def forget(self) -> None:
        self._members.clear()
        self._last.clear()
