"""The normal-map tool on the GPU: the CPU path's steps (app.tools.normalmap) as
render-to-texture passes over integer height textures, one fragment per texel.

Heights go up as R32I texels in GL's row order (app.core.scene.gl_rows), so texel row 0 is the
bottom (v grows up, as the lecture's bV), and come back through it again. Box sums are
integer passes (exact, as on the CPU); only the normal's last float operations and the GL's
conversion to 8 or 16 bits differ from numpy, by at most one step.
"""

from __future__ import annotations

import numpy as np

from app.core.scene import gl_rows
from app.errors import UsageError
from app.gpu.context import GLContext
from app.gpu.shaders import ShaderLibrary
from app.gpu.variants import Variant, constant
from app.tools.normalmap import BANDS, CAVITY_GAIN, CAVITY_RADIUS, TOP, Maps, Recipe

UNORM = {8: "nu1", 16: "nu2"}  # normalised-integer targets: the GL rounds to nearest
PASSES = ("normalmap_box", "normalmap_prepare", "normalmap_normals", "normalmap_grey")
# The programs of the passes; the normals' prelude sizes its sampler array (a sampler array
# must be sized in GLSL itself) by app.tools.normalmap's bands.
PROGRAMS = {stem: Variant(stem, defines=constant("BANDS", len(BANDS)) if stem ==
                          "normalmap_normals" else "") for stem in PASSES}


class GpuNormalMapper:
    """Makes the tool's maps with moderngl; keeps its programs between images."""

    def __init__(self, gl: GLContext, shaders: ShaderLibrary | None = None):
        if gl.ctx.version_code < 400:  # the band loop indexes a sampler array (GLSL 4.00)
            raise UsageError(f"normalmap --gpu: needs OpenGL 4.0, this context offers "
                             f"{gl.ctx.version_code / 100:.1f}; without --gpu numpy makes "
                             f"the same maps")
        self.ctx = gl.ctx
        self._owns_shaders = shaders is None
        self.shaders = shaders or ShaderLibrary(self.ctx)
        self.vertex_arrays = {stem: self.ctx.vertex_array(self.shaders.program(program), [])
                              for stem, program in PROGRAMS.items()}
        self._resources: list = []

    def make_maps(self, heights: np.ndarray, recipe: Recipe, with_cavity: bool = True) -> Maps:
        """Quantised int32 heights (image rows, top first) in, encoded maps out."""
        try:
            texture = self._int_texture(gl_rows(heights))
            texture = self._prepare(texture, recipe)
            normal = self._normals(texture, recipe)
            grey = self._grey(texture, None, 0.0, recipe.bits)
            occlusion = None
            if with_cavity:
                sums = self._box_sums(texture, CAVITY_RADIUS, recipe.wrap)
                occlusion = self._grey(texture, sums, CAVITY_GAIN, recipe.bits)
            return Maps(normal, grey, occlusion)
        finally:
            self._release_resources()

    def release(self) -> None:
        for vertex_array in self.vertex_arrays.values():
            vertex_array.release()
        if self._owns_shaders:
            self.shaders.release()

    # -- passes ----------------------------------------------------------------------------

    def _prepare(self, heights, recipe: Recipe):
        if recipe.denoise:
            sums = self._box_sums(heights, recipe.denoise, recipe.wrap)
            heights = self._pass("normalmap_prepare", heights.size, "i4", 1,
                                 {"u_heights": heights, "u_sums": sums},
                                 u_area=(2 * recipe.denoise + 1) ** 2, u_sharpen=0.0)
        if recipe.sharpen:
            sums = self._box_sums(heights, 1, recipe.wrap)
            heights = self._pass("normalmap_prepare", heights.size, "i4", 1,
                                 {"u_heights": heights, "u_sums": sums},
                                 u_area=9, u_sharpen=float(recipe.sharpen))
        return heights

    def _box_sums(self, heights, radius: int, wrap: bool):
        """Exact integer sums over the (2 radius + 1)^2 box: along rows, then columns."""
        if radius == 0:
            return heights
        rows = self._pass("normalmap_box", heights.size, "i4", 1, {"u_heights": heights},
                          u_axis=(1, 0), u_radius=radius, u_wrap=wrap)
        return self._pass("normalmap_box", heights.size, "i4", 1, {"u_heights": rows},
                          u_axis=(0, 1), u_radius=radius, u_wrap=wrap)

    def _normals(self, heights, recipe: Recipe) -> np.ndarray:
        sums, scales, steps = [], [], []
        weights = recipe.bands.weights()
        for name, radius in BANDS.items():  # every band has a unit; unused ones scale by 0
            weight, step = weights[name], max(1, radius)
            sums.append(self._box_sums(heights, radius, recipe.wrap) if weight else heights)
            scales.append(recipe.intensity * weight / ((2 * radius + 1) ** 2 * TOP * step))
            steps.append(step)
        target = self._pass("normalmap_normals", heights.size, UNORM[recipe.bits], 4,
                            {"u_band": sums},
                            u_scale=scales, u_step=steps, u_wrap=recipe.wrap,
                            u_directx=recipe.convention == "directx")
        image = self._read(target, recipe.bits)
        return image if recipe.bits == 8 else image[..., :3]

    def _grey(self, heights, sums, gain: float, bits: int) -> np.ndarray:
        target = self._pass("normalmap_grey", heights.size, UNORM[bits], 4,
                            {"u_heights": heights, "u_sums": heights if sums is None else sums},
                            u_area=(2 * CAVITY_RADIUS + 1) ** 2, u_gain=gain)
        return self._read(target, bits)[..., 0]

    # -- plumbing --------------------------------------------------------------------------

    def _pass(self, stem: str, size, dtype: str, components: int, textures: dict, **uniforms):
        """Draw one full-target triangle with `stem`, sampling `textures` (a sampler's name:
        a texture, or a list of them for a sampler array); returns the target texture."""
        program = self.shaders.program(PROGRAMS[stem])
        target = self._keep(self.ctx.texture(size, components, dtype=dtype))
        target.filter = (self.ctx.NEAREST, self.ctx.NEAREST)  # integer maps: texelFetch only
        framebuffer = self._keep(self.ctx.framebuffer([target]))
        unit = 0
        for name, bound in textures.items():
            units = []
            for texture in bound if isinstance(bound, list) else [bound]:
                texture.use(unit)
                units.append(unit)
                unit += 1
            program[name] = units if isinstance(bound, list) else units[0]
        for name, value in uniforms.items():
            if name in program:
                program[name] = value
        framebuffer.use()
        self.vertex_arrays[stem].render(vertices=3)
        return target

    def _int_texture(self, values: np.ndarray):
        texture = self._keep(self.ctx.texture(values.shape[::-1], 1, values.astype(np.int32),
                                              dtype="i4"))
        texture.filter = (self.ctx.NEAREST, self.ctx.NEAREST)  # integer maps: texelFetch only
        return texture

    def _read(self, target, bits: int) -> np.ndarray:
        dtype = np.uint8 if bits == 8 else np.uint16
        data = target.read()
        width, height = target.size
        return gl_rows(np.frombuffer(data, dtype).reshape(height, width, 4))

    def _keep(self, resource):
        self._resources.append(resource)
        return resource

    def _release_resources(self) -> None:
        for resource in self._resources:
            resource.release()
        self._resources.clear()
