"""Bench items on the CPU reference: its time per 256 x 256 frame over every state of every
technique, and its bilinear sampling throughput against scipy's map_coordinates (order 1,
each of the four channels) and OpenCV's remap, where those are installed (the `bench`
extra). The reference filters 8-bit texels in float32 and reports ties as well; the others
only sample.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from app.bench.timing import timings

FRAME_SIZE = (256, 256)
FRAME_TARGET_MS = 150.0
# Each state is drawn this many times and its median taken: one draw of a state on a shared
# machine is as likely as not to catch another process's burst, and the figure is a maximum.
FRAME_REPEATS = 3
SAMPLES = 1_000_000
TEXTURE_SIDE = 1024
SAMPLING_TARGET = 4.0  # times map_coordinates' throughput


def reference_frames(renderer, options: dict, progress=None) -> dict:
    """Every state of every technique through the reference (the GPU supplies the levels it
    generates, as in the comparison), each the median of FRAME_REPEATS draws."""
    from app.compare import hardware_mipmapped
    from app.cpu import renderer as cpu
    from app.cpu.sampling import SPEC
    from app.techniques import TECHNIQUES, Inputs

    result = {"size": list(FRAME_SIZE), "techniques": {}}
    for technique in TECHNIQUES:
        times, slowest = [], (0.0, None)
        for state in technique.states():
            frame = technique.frame(state, Inputs(FRAME_SIZE))
            device = cpu.Device(SPEC, renderer.max_anisotropy,
                                {t.key: renderer.texture_levels(t)
                                 for t in hardware_mipmapped(frame)})
            elapsed = statistics.median(_draw_ms(cpu, frame, device)
                                        for _ in range(FRAME_REPEATS))
            times.append(elapsed)
            slowest = max(slowest, (elapsed, state), key=lambda pair: pair[0])
            if progress:
                progress(technique.name)
        result["techniques"][technique.name] = {
            "states": len(times), "min_ms": min(times), "median_ms": statistics.median(times),
            "max_ms": max(times), "slowest_state": slowest[1],
            "over_target": sum(t > FRAME_TARGET_MS for t in times)}
    result["targets"] = {"max_ms": FRAME_TARGET_MS}
    result["repeats_per_state"] = FRAME_REPEATS
    return result


def _draw_ms(cpu, frame, device) -> float:
    start = time.perf_counter()
    cpu.render(frame, FRAME_SIZE, device)
    return (time.perf_counter() - start) * 1000.0


def state_count() -> int:
    from app.techniques import TECHNIQUES

    return sum(1 for technique in TECHNIQUES for _ in technique.states())


def sampling(renderer=None, options=None) -> dict:
    """1M random bilinear samples of a 1024 x 1024 RGBA texture under REPEAT."""
    from app.core.scene import Sampler
    from app.cpu import sampling as reference

    rng = np.random.default_rng(0)
    texture = rng.integers(0, 256, (TEXTURE_SIDE, TEXTURE_SIDE, 4), dtype=np.uint8)
    texels = reference.Levels([texture]).texels[0]  # as the frames store it
    u, v = rng.random(SAMPLES) * TEXTURE_SIDE, rng.random(SAMPLES) * TEXTURE_SIDE
    repeat = Sampler("LINEAR", "LINEAR", "REPEAT", "REPEAT")
    no_error = np.zeros(SAMPLES)
    result = {"samples": SAMPLES, "texture": [TEXTURE_SIDE, TEXTURE_SIDE],
              "reference": timings(lambda: reference.bilinear(texels, u, v, repeat, no_error,
                                                              no_error), repeats=3)}
    try:
        from scipy import ndimage
    except ImportError:
        result["map_coordinates"] = "scipy not installed (pip install .[bench])"
    else:
        channels = [texture[..., c].astype(np.float64) for c in range(4)]
        where = [v - 0.5, u - 0.5]  # texel centres sit at integers for map_coordinates
        result["map_coordinates"] = timings(lambda: [ndimage.map_coordinates(
            channel, where, order=1, mode="grid-wrap") for channel in channels], repeats=3)
        result["ratio_reference_to_map_coordinates"] = (
            result["map_coordinates"]["median_ms"] / result["reference"]["median_ms"])
    try:
        import cv2
    except ImportError:
        result["opencv_remap"] = "OpenCV not installed (pip install .[bench])"
    else:
        side = int(np.sqrt(SAMPLES))
        map_x = (u[:side * side] - 0.5).astype(np.float32).reshape(side, side)
        map_y = (v[:side * side] - 0.5).astype(np.float32).reshape(side, side)
        result["opencv_remap"] = timings(lambda: cv2.remap(
            texture, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP), repeats=3)
    result["targets"] = {"ratio_reference_to_map_coordinates": SAMPLING_TARGET}
    return result


def frame_rows(frames: dict) -> list[str]:
    found = []
    for name, figures in frames["techniques"].items():
        over = figures["over_target"]
        verdict = "all within" if over == 0 else f"{over} over"
        found.append(f"| CPU reference, {name} ({figures['states']} states, 256x256) | "
                     f"{verdict} the target of {FRAME_TARGET_MS:.0f} ms | "
                     f"{figures['min_ms']:.0f} / {figures['median_ms']:.0f} / "
                     f"{figures['max_ms']:.0f} ms |")
    return found


def sampling_rows(figures: dict) -> list[str]:
    from app.bench.timing import milliseconds

    found = [f"| bilinear, 1M samples of 1024x1024 RGBA: the reference (float32, with ties) "
             f"| | {milliseconds(figures['reference'])} |"]
    for key, label in (("map_coordinates", "scipy map_coordinates(order=1), 4 channels"),
                       ("opencv_remap", "OpenCV remap, INTER_LINEAR")):
        value = figures[key]
        found.append(f"| bilinear: {label} | | "
                     f"{value if isinstance(value, str) else milliseconds(value)} |")
    if "ratio_reference_to_map_coordinates" in figures:
        found.append(f"| reference throughput / map_coordinates | "
                     f"{figures['ratio_reference_to_map_coordinates']:.2f}x (target >= "
                     f"{SAMPLING_TARGET:.0f}x) | |")
    return found


# -- the conformance model against the spec model ------------------------------------------

CONFORMANCE_STRIDE = 10  # every 10th state of each technique: about 230 of the 2307
CONFORMANCE_SIZE = (128, 128)  # the test grid's size
CONFORMANCE_TARGET = 1.5  # at most this many times the spec model's cost per state


def conformance_cost(renderer, options=None) -> dict:
    """The whole comparison of a state (GPU draw, read-back, reference, verdict) under the
    conformance model and under the spec model, the two interleaved state by state in one
    run, over every CONFORMANCE_STRIDE-th state of every technique this context can draw."""
    from app.compare import compare_case
    from app.techniques import TECHNIQUES

    spent = {"spec": [], "conformance": []}
    for technique in TECHNIQUES:
        for state in list(technique.states())[::CONFORMANCE_STRIDE]:
            if technique.unavailable(state, renderer.features):
                continue
            compare_case(renderer, technique, state, CONFORMANCE_SIZE)  # warm the caches
            for model in spent:
                start = time.perf_counter()
                compare_case(renderer, technique, state, CONFORMANCE_SIZE, model=model)
                spent[model].append((time.perf_counter() - start) * 1000.0)
    return {"states": len(spent["spec"]), "size": list(CONFORMANCE_SIZE),
            "spec_ms": statistics.median(spent["spec"]),
            "conformance_ms": statistics.median(spent["conformance"]),
            "ratio": sum(spent["conformance"]) / sum(spent["spec"]),
            "targets": {"ratio": CONFORMANCE_TARGET}}


def conformance_rows(figures: dict) -> list[str]:
    return [f"| compare, conformance model / spec model, per state ({figures['states']} states, "
            f"{figures['size'][0]}x{figures['size'][1]}) | {figures['ratio']:.2f}x (target <= "
            f"{CONFORMANCE_TARGET}x) | median {figures['spec_ms']:.0f} ms (spec), "
            f"{figures['conformance_ms']:.0f} ms (conformance) |"]
