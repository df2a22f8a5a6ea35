"""The studio's live update: a slider moved to its preview drawn again, the very code the
window runs (app.studio.live), at 512 x 512 maps and a 512 x 512 preview, on each path."""

from __future__ import annotations

from itertools import cycle

from app.bench.timing import milliseconds, timings
from app.errors import UsageError
from app.imaging.io import asset_photo
from app.studio.engine import PREVIEW_LONG_SIDE
from app.studio.live import Live
from app.tools import normalmap

TARGETS_MS = {"numpy": 100.0, "GPU": 33.0}  # the GPU's only where it is the faster path


def slider_to_preview(renderer, options=None) -> dict:
    """Median over changes of the intensity slider: maps, the panel's pictures, the
    preview drawn and finished (a one-pixel read waits for the GPU)."""
    height = normalmap.height_from_image(asset_photo("gravel"))  # 512 x 512
    result = {"targets_median_ms": TARGETS_MS}
    for path in TARGETS_MS:
        try:
            live = Live(renderer, height, path)
        except UsageError as error:
            result[f"{path}_missing"] = str(error)
            continue
        result[path] = timings(_slider_moves(live))
        result[f"{path}_maps_only"] = timings(_slider_moves(live, draw=False))
        result["measured_at_start_ms"] = {"numpy": live.maker.cpu_ms, "GPU": live.maker.gpu_ms}
        live.release()
    measured = [path for path in TARGETS_MS if path in result]
    result["faster"] = min(measured, key=lambda path: result[path]["median_ms"])
    result["renderer"] = renderer.gl.renderer
    return result


def _slider_moves(live: Live, draw: bool = True):
    values = cycle((2.5, 3.0, 3.5, 4.0))

    def move():
        live.settings = live.settings.with_value("intensity", next(values))
        live.update_maps()
        if draw:
            live.draw_preview(PREVIEW_LONG_SIDE).read(viewport=(0, 0, 1, 1))

    return move


def rows(studio: dict) -> list[str]:
    rows = []
    for path, target in studio["targets_median_ms"].items():
        if path in studio:
            where = "" if path == "numpy" else " (where it is the faster path)"
            rows.append(f"| studio: slider to updated preview, 512x512, {path} path | target "
                        f"<= {target:.0f} ms{where} | {milliseconds(studio[path])} |")
            rows.append(f"| studio: of which the maps, {path} path | | "
                        f"{milliseconds(studio[f'{path}_maps_only'])} |")
    rows.append(f"| studio: the faster path here | {studio['faster']} | |")
    return rows
