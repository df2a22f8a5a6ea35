"""Bench item: a 1M-triangle glTF from the file to its first frame (target 3 s)."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

FIRST_FRAME_TARGET_S = 3.0
TRIANGLES = 1_000_000


def meshload(renderer, options=None) -> dict:
    """`texlab shot --mesh` in-process on a rippled sheet of a million triangles (written
    first, not timed): reading it (trimesh), checking it, normals and tangents, the upload
    and the first frame at 1280 x 720. Wall and CPU seconds (the machine is shared)."""
    from app.techniques import Inputs, get, technique_with_mesh
    from app.tools.models import wavy_sheet, write_glb

    with tempfile.TemporaryDirectory() as folder:
        path = write_glb(Path(folder) / "sheet.glb", *wavy_sheet(TRIANGLES))
        start, cpu = time.perf_counter(), time.process_time()
        technique = technique_with_mesh(get("texture-mapping"), path, "shot")
        loaded = time.perf_counter() - start
        renderer.render(technique.frame(technique.state(), Inputs((1280, 720))), (1280, 720))
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    return {"triangles": technique.model.triangles, "load_s": round(loaded, 2),
            "first_frame_s": round(wall, 2), "cpu_s": round(cpu, 2),
            "targets": {"first_frame_s": FIRST_FRAME_TARGET_S}}


def rows(result: dict) -> list[str]:
    return [f"| 1M-triangle glTF to the first frame ({result['triangles']:,} triangles) | "
            f"target <= {FIRST_FRAME_TARGET_S:.0f} s | {result['first_frame_s']:.2f} s wall "
            f"({result['load_s']:.2f} s reading and checking), {result['cpu_s']:.2f} s CPU |"]
