"""Bench item: the lightmap bake of the default room."""

from __future__ import annotations

from app.bench.timing import milliseconds, timings

BAKE_TARGET_S = 10.0  # the default room, 2 cores


def bake(renderer=None, options=None) -> dict:
    """`texlab bake` with its defaults (16 texels per metre, 3 bounces, 36 shadow rays),
    twice. The GPU takes no part: the baker casts its rays through Embree."""
    from app.lightmap import baker

    runs = []
    result = {"default_room": timings(lambda: runs.append(baker.bake()),
                                      repeats=2, warm_up=False)}
    parameters = runs[-1].parameters
    result["texels"], result["patches"] = parameters["texels"], parameters["patches"]
    result["targets"] = {"default_room_median_ms": BAKE_TARGET_S * 1000.0}
    return result


def rows(baking: dict) -> list[str]:
    return [f"| texlab bake, default room ({baking['texels']} texels, {baking['patches']} "
            f"patches) | target <= {BAKE_TARGET_S:.0f} s | "
            f"{milliseconds(baking['default_room'], 's')} |"]
