"""`texlab bench`: the performance figures of the project, measured in one run.

Every figure is the min / median / max of several repetitions, and targets are ratios to a
baseline measured in the same run, because this machine is shared and noisy. Items that are
not built yet say so in their row.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import numpy as np
from PIL import Image

from app.imaging import normalmap
from app.imaging.io import asset_photo
from app.imaging.mipmap import box_chain
from app.progress import Progress

REPEATS = 5
CHAIN_SIZE = 2048


def timings(work: Callable[[], object], repeats: int = REPEATS) -> dict:
    """min / median / max wall time of `work` in milliseconds (after one warm-up run)."""
    work()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        samples.append((time.perf_counter() - start) * 1000.0)
    return {"min_ms": min(samples), "median_ms": statistics.median(samples),
            "max_ms": max(samples)}


def pillow_chain(image: np.ndarray) -> list[Image.Image]:
    """The baseline: Pillow's own Image.reduce(2), applied until 1 x 1."""
    picture, levels = Image.fromarray(image), []
    while picture.size != (1, 1):
        picture = picture.reduce((2 if picture.width > 1 else 1, 2 if picture.height > 1 else 1))
        levels.append(picture)
    return levels


def bench_mipchain(renderer=None) -> dict:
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


def bench_normalmap(renderer=None) -> dict:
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
        from app.gpu.normalmap import GpuNormalMapper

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


BAKE_TARGET_S = 30.0  # the default room, 2 cores


def bench_bake(renderer=None) -> dict:
    """`texlab bake` with its defaults (16 texels per metre, 3 bounces, 36 shadow rays),
    twice after a warm-up. The GPU takes no part: the baker casts its rays in numpy."""
    from app.imaging import lightmap

    result = {"default_room": timings(lambda: lightmap.bake(16, 3, 36), repeats=2)}
    parameters = lightmap.bake(16, 3, 36).parameters
    result["texels"], result["patches"] = parameters["texels"], parameters["patches"]
    result["targets"] = {"default_room_median_ms": BAKE_TARGET_S * 1000.0}
    return result


NOT_BUILT = ("frame cost per technique", "start-up", "CPU reference per frame",
             "peak memory of the gallery", "test suite")
ITEMS = {"mipchain": bench_mipchain, "normalmap": bench_normalmap, "bake": bench_bake}


def run(only: str | None, renderer) -> dict:
    chosen = [only] if only else list(ITEMS)
    progress = Progress("bench", len(chosen))
    report = {}
    for name in chosen:
        report[name] = ITEMS[name](renderer)
        progress.step(name)
    progress.done(f"{len(chosen)} items")
    if not only:
        report["not_built_yet"] = list(NOT_BUILT)
    return report


def markdown(report: dict) -> str:
    """The table the README's performance section shows."""
    rows = ["| item | figure | min / median / max |", "|---|---|---|"]
    chain = report.get("mipchain")
    if chain:
        for key, label in (("pillow_reduce", "Pillow reduce(2) chain, 2048x2048 (baseline)"),
                           ("cpu_linear", "CPU box chain"), ("cpu_srgb", "CPU sRGB chain"),
                           ("gl_generate_mipmap", "glGenerateMipmap")):
            if key in chain:
                t = chain[key]
                rows.append(f"| {label} | | {t['min_ms']:.1f} / {t['median_ms']:.1f} / "
                            f"{t['max_ms']:.1f} ms |")
        rows.append(f"| CPU box chain / Pillow | {chain['ratio_linear_to_pillow']:.2f}x "
                    f"(target <= 1.5x) | |")
        rows.append(f"| CPU sRGB chain / Pillow | {chain['ratio_srgb_to_pillow']:.2f}x "
                    f"(target <= 3x) | |")
    maps = report.get("normalmap")
    if maps:
        for key, label in (("baseline_np_gradient", "np.gradient normals, 2048x2048 photo "
                                                    "(baseline)"),
                           ("cpu_default_bands", "normalmap, default bands, CPU"),
                           ("cpu_every_band_and_cavity", "normalmap, 4 bands + cavity, CPU"),
                           ("gpu_default_bands", "normalmap, default bands, GPU"),
                           ("gpu_every_band_and_cavity", "normalmap, 4 bands + cavity, GPU")):
            if key in maps:
                t = maps[key]
                target = maps["targets"].get(f"{key}_median_ms")
                figure = f"target <= {target:.0f} ms" if target else ""
                rows.append(f"| {label} | {figure} | {t['min_ms']:.1f} / {t['median_ms']:.1f} "
                            f"/ {t['max_ms']:.1f} ms |")
        rows.append(f"| normalmap CPU / baseline | {maps['ratio_default_to_baseline']:.2f}x | |")
        if "ratio_gpu_to_cpu_default" in maps:
            rows.append(f"| normalmap GPU / CPU | {maps['ratio_gpu_to_cpu_default']:.2f}x | |")
    baking = report.get("bake")
    if baking:
        t = baking["default_room"]
        rows.append(f"| texlab bake, default room ({baking['texels']} texels, "
                    f"{baking['patches']} patches) | target <= {BAKE_TARGET_S:.0f} s | "
                    f"{t['min_ms'] / 1000:.2f} / {t['median_ms'] / 1000:.2f} / "
                    f"{t['max_ms'] / 1000:.2f} s |")
    for name in report.get("not_built_yet", ()):
        rows.append(f"| {name} | not built yet | |")
    return "\n".join(rows)
