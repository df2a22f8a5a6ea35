"""The studio's live maps: `texlab normalmap`'s steps at preview resolution, on numpy or on
the GPU path (app.tools.normalmap_gpu), whichever this machine runs faster, timed once at start.

Measured on the 2-core llvmpipe machine this was written on, 512 x 512 with the cavity map:
numpy 47 ms, the GPU path 215 ms (llvmpipe runs the passes' fragments on the same CPU). A
real GPU turns that round, which is why the choice is measured, not assumed.
"""

from __future__ import annotations

import time

import numpy as np
from PIL import Image

from app.errors import UsageError
from app.tools import normalmap
from app.tools.normalmap import DEFAULT_RECIPE, Maps, Recipe

PREVIEW_LONG_SIDE = 512  # live maps are made at most this large; Save makes them full size


def preview_height(height: np.ndarray) -> np.ndarray:
    """Heights (0..1) scaled down, where needed, so the long side is at most 512 texels:
    each new texel the mean of the area it covers (Pillow's box filter, in float)."""
    rows, columns = height.shape
    scale = PREVIEW_LONG_SIDE / max(rows, columns)
    if scale >= 1.0:
        return height.astype(np.float32)
    size = (max(1, round(columns * scale)), max(1, round(rows * scale)))
    image = Image.fromarray(height.astype(np.float32), mode="F")
    return np.asarray(image.resize(size, Image.Resampling.BOX), dtype=np.float32)


PATHS = ("numpy", "GPU")  # where the live maps can be made


class MapMaker:
    """Maps of the preview heights for a recipe. `path` is "numpy" or "GPU": the faster one
    measured here, unless asked for (the bench times each); `status` says both figures."""

    def __init__(self, height: np.ndarray, gl=None, path: str | None = None):
        self.height = preview_height(height)
        self.size = (self.height.shape[1], self.height.shape[0])
        self.gpu, self.gpu_ms, self.gpu_missing = None, None, None
        self._kept = {}  # the CPU path's steps, by what they depend on
        recipe = DEFAULT_RECIPE  # the command's, timed through make_maps (nothing kept)
        self.cpu_ms = self._time(lambda: normalmap.make_maps(self.height, recipe))
        if gl is not None and path != "numpy":
            self._try_gpu(gl, recipe)
        if path == "GPU" and self.gpu is None:
            raise UsageError(f"the GPU path: {self.gpu_missing or 'no OpenGL context'}")
        faster = self.gpu_ms is not None and self.gpu_ms < self.cpu_ms
        self.path = path or ("GPU" if faster else "numpy")
        if self.path == "numpy" and self.gpu is not None:
            self.gpu.release()
            self.gpu = None

    def _try_gpu(self, gl, recipe: Recipe) -> None:
        from app.tools.normalmap_gpu import GpuNormalMapper

        try:
            self.gpu = GpuNormalMapper(gl)
        except UsageError as error:  # under OpenGL 4.0: numpy alone
            self.gpu_missing = str(error).split(": ", 1)[-1].split(";")[0]
            return
        heights = normalmap.quantise(self.height)
        self.gpu_ms = self._time(lambda: self.gpu.make_maps(heights, recipe))

    @staticmethod
    def _time(work) -> float:
        """Milliseconds of the second run (the first compiles shaders, fills caches)."""
        work()
        start = time.perf_counter()
        work()
        return (time.perf_counter() - start) * 1000.0

    def maps(self, recipe: Recipe, invert: bool) -> Maps:
        height = 1.0 - self.height if invert else self.height
        if self.gpu is not None:
            return self.gpu.make_maps(normalmap.quantise(height), recipe)
        return self._cpu_keeping(height, recipe, invert)

    def _cpu_keeping(self, height, recipe: Recipe, invert: bool) -> Maps:
        """make_maps's steps, each kept while its inputs stay: a move of the intensity or of
        a band's weight redoes only the weighted sum, the normalising and the encoding."""
        heights_key = (invert, recipe.denoise, recipe.sharpen, recipe.wrap)
        if self._kept.get("heights_key") != heights_key:
            self._kept = {"heights_key": heights_key, "bands": {},
                          "heights": normalmap.prepare(normalmap.quantise(height), recipe)}
        heights, bands = self._kept["heights"], self._kept["bands"]
        if self._kept.get("bits") != recipe.bits:
            self._kept["bits"] = recipe.bits
            self._kept["images"] = normalmap.height_images(heights, recipe)

        def band(heights, radius, wrap):
            if radius not in bands:
                bands[radius] = normalmap.band_differences(heights, radius, wrap)
            return bands[radius]

        return Maps(normalmap.normal_image(heights, recipe, band), *self._kept["images"])

    @property
    def status(self) -> str:
        width, height = self.size
        other = (f"GPU path {self.gpu_ms:.0f} ms" if self.gpu_ms is not None else
                 f"no GPU path: {self.gpu_missing}" if self.gpu_missing else "no GPU path")
        if self.path == "GPU":
            other = f"numpy {self.cpu_ms:.0f} ms"
            return f"maps at {width}x{height} on the GPU path: {self.gpu_ms:.0f} ms ({other})"
        return f"maps at {width}x{height} on numpy: {self.cpu_ms:.0f} ms ({other})"

    def release(self) -> None:
        if self.gpu is not None:
            self.gpu.release()
            self.gpu = None
