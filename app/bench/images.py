"""Bench items on images: the mip chain against Pillow and glGenerateMipmap, and the
normal-map tool's two paths against a one-band baseline."""

from __future__ import annotations

import numpy as np
from PIL import Image

from app.bench.timing import milliseconds, timings
from app.imaging.io import asset_photo
from app.imaging.mipmap import box_chain
from app.tools import normalmap

CHAIN_SIZE = 2048


def pillow_chain(image: np.ndarray) -> list[Image.Image]:
    """The baseline: Pillow's own Image.reduce(2), applied until 1 x 1."""
    picture, levels = Image.fromarray(image), []
    while picture.size != (1, 1):
        picture = picture.reduce((2 if picture.width > 1 else 1, 2 if picture.height > 1 else 1))
        levels.append(picture)
    return levels


def mipchain(renderer=None) -> dict:
    """A 2048 x 2048 RGBA chain: the CPU box filter (linear and sRGB) against Pillow's
    reduce(2) chain, and glGenerateMipmap on the GPU (generation only, synchronised)."""
    image = np.random.default_rng(0).integers(0, 256, (CHAIN_SIZE, CHAIN_SIZE, 4),
                                              dtype=np.uint8)
    result = {
        "pillow_reduce": timings(lambda: pillow_chain(image)),
        "cpu_linear": timings(lambda: box_chain(image)),
        "cpu_srgb": timings(lambda: box_chain(image, srgb=True)),
    }
    baseline = result["pillow_reduce"]["median_ms"]
    result["ratio_linear_to_pillow"] = result["cpu_linear"]["median_ms"] / baseline
    result["ratio_srgb_to_pillow"] = result["cpu_srgb"]["median_ms"] / baseline
    result["targets"] = {"ratio_linear_to_pillow": 1.5, "ratio_srgb_to_pillow": 3.0}
    if renderer is not None:
        texture = renderer.ctx.texture((CHAIN_SIZE, CHAIN_SIZE), 4, image.tobytes())

        def generate():
            texture.build_mipmaps()
            renderer.ctx.finish()

        result["gl_generate_mipmap"] = timings(generate)
        result["renderer"] = renderer.gl.renderer
        texture.release()
    return result


NORMAL_MAP_SIZE = 2048
NORMAL_MAP_TARGET_MS = 600.0  # a 2048 x 2048 photo on the CPU path, 2 cores


def normal_maps(renderer=None) -> dict:
    """`texlab normalmap` on a 2048 x 2048 photo (the gravel photo tiled 4 x 4), from pixels
    to encoded maps: the command's default bands, and all four bands with the cavity map;
    numpy, against the GPU path (upload, passes and read-back). Baseline: np.gradient's
    one-band normals of the same heights, the least any such tool does."""
    photo = np.tile(asset_photo("gravel"), (NORMAL_MAP_SIZE // 512, NORMAL_MAP_SIZE // 512, 1))
    default = normalmap.Recipe(2.0, normalmap.Bands(1.0, 0.5, 0.25, 0.0))
    every = normalmap.Recipe(2.0, normalmap.Bands(1.0, 0.5, 0.25, 0.125))

    def cpu(recipe, cavity):
        return lambda: normalmap.make_maps(normalmap.height_from_image(photo), recipe, cavity)

    result = {"baseline_np_gradient": timings(lambda: gradient_normals(photo)),
              "cpu_default_bands": timings(cpu(default, False)),
              "cpu_every_band_and_cavity": timings(cpu(every, True))}
    baseline = result["baseline_np_gradient"]["median_ms"]
    result["ratio_default_to_baseline"] = result["cpu_default_bands"]["median_ms"] / baseline
    result["targets"] = {"cpu_default_bands_median_ms": NORMAL_MAP_TARGET_MS,
                         "cpu_every_band_and_cavity_median_ms": NORMAL_MAP_TARGET_MS}
    if renderer is not None:
        from app.tools.normalmap_gpu import GpuNormalMapper

        mapper = GpuNormalMapper(renderer.gl, renderer.shaders)
        heights = normalmap.quantise(normalmap.height_from_image(photo))
        result["gpu_default_bands"] = timings(lambda: mapper.make_maps(heights, default, False))
        result["gpu_every_band_and_cavity"] = timings(lambda: mapper.make_maps(heights, every))
        result["ratio_gpu_to_cpu_default"] = (result["gpu_default_bands"]["median_ms"]
                                              / result["cpu_default_bands"]["median_ms"])
        result["renderer"] = renderer.gl.renderer
        mapper.release()
    return result


def gradient_normals(photo: np.ndarray) -> np.ndarray:
    height = normalmap.height_from_image(photo)
    slope_v, slope_u = np.gradient(height)
    n = np.stack([-slope_u, slope_v, np.ones_like(height)], axis=-1)
    return normalmap.to_unorm(n / np.linalg.norm(n, axis=-1, keepdims=True) * 0.5 + 0.5, 8)


def mipchain_rows(chain: dict) -> list[str]:
    rows = []
    for key, label in (("pillow_reduce", "Pillow reduce(2) chain, 2048x2048 (baseline)"),
                       ("cpu_linear", "CPU box chain"), ("cpu_srgb", "CPU sRGB chain"),
                       ("gl_generate_mipmap", "glGenerateMipmap")):
        if key in chain:
            rows.append(f"| {label} | | {milliseconds(chain[key])} |")
    rows.append(f"| CPU box chain / Pillow | {chain['ratio_linear_to_pillow']:.2f}x "
                f"(target <= 1.5x) | |")
    rows.append(f"| CPU sRGB chain / Pillow | {chain['ratio_srgb_to_pillow']:.2f}x "
                f"(target <= 3x) | |")
    return rows


def normal_map_rows(maps: dict) -> list[str]:
    rows = []
    for key, label in (("baseline_np_gradient", "np.gradient normals, 2048x2048 photo "
                                                "(baseline)"),
                       ("cpu_default_bands", "normalmap, default bands, CPU"),
                       ("cpu_every_band_and_cavity", "normalmap, 4 bands + cavity, CPU"),
                       ("gpu_default_bands", "normalmap, default bands, GPU"),
                       ("gpu_every_band_and_cavity", "normalmap, 4 bands + cavity, GPU")):
        if key in maps:
            target = maps["targets"].get(f"{key}_median_ms")
            figure = f"target <= {target:.0f} ms" if target else ""
            rows.append(f"| {label} | {figure} | {milliseconds(maps[key])} |")
    rows.append(f"| normalmap CPU / baseline | {maps['ratio_default_to_baseline']:.2f}x | |")
    if "ratio_gpu_to_cpu_default" in maps:
        rows.append(f"| normalmap GPU / CPU | {maps['ratio_gpu_to_cpu_default']:.2f}x (target "
                    f"<= 0.33x) | |")
    return rows
