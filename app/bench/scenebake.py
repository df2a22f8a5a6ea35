"""Bench item: `texlab bake --scene` on a 57k-triangle glTF at 8 texels per metre (target
120 s, peak memory 2 GB), in a process of its own so that its peak memory is its own. Its
floor is textured (lit_room's checker floor), so the albedo is read per texel."""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SCENE_TARGET_S = 120.0
MEMORY_TARGET_MB = 2048.0


def scenebake(renderer=None, options=None) -> dict:
    from app.tools.models import lit_room

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "room.glb"
        # the checker floor: the bake reads a texture per texel, as a textured scene's would
        path.write_bytes(lit_room(subdivisions=5, ball=5, checker_floor=True).export(
            file_type="glb"))
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "app", "bake", "--scene", str(path),
                        "--resolution", "8"], check=True, capture_output=True)
        seconds = time.perf_counter() - start
        parameters = json.loads((Path(folder) / "room-lightmap" / "lightmap.json").read_text())
    peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    return {"triangles": parameters["triangles"], "texels": parameters["texels"],
            "charts": parameters["charts"], "seconds": round(seconds, 1),
            "peak_rss_mb": round(peak_mb), "seams": parameters["seams"],
            "targets": {"seconds": SCENE_TARGET_S, "peak_rss_mb": MEMORY_TARGET_MB}}


def rows(result: dict) -> list[str]:
    seams = result["seams"]
    return [f"| texlab bake --scene, {result['triangles']:,}-triangle glTF at 8 texels/m "
            f"({result['charts']} charts, {result['texels']:,} texels) | target <= "
            f"{SCENE_TARGET_S:.0f} s, <= {MEMORY_TARGET_MB:.0f} MB | {result['seconds']:.1f} s, "
            f"peak {result['peak_rss_mb']} MB; seam jump {seams['before']['seam_jump']:.1%} -> "
            f"{seams['after']['seam_jump']:.1%} (inside charts "
            f"{seams['after']['interior_jump']:.1%}) |"]
