"""Bench item: start-up. A cold `texlab shot` of a 1280 x 720 PNG in a fresh process, its
wall time and its phases (TEXLAB_PHASES, see app.phases), against the floor: the baseline
script shipped beside this module, run the same way, interleaved with it.

Both run with their modules' bytecode cached, as an installed program's is (pip compiles a
package when it installs it): Python writes and reads it under a folder of the bench's own
(PYTHONPYCACHEPREFIX, whatever PYTHONDONTWRITEBYTECODE says), and each program runs once,
untimed, to fill it. Otherwise the figure would depend on the environment: under
PYTHONDONTWRITEBYTECODE in a checkout, texlab would compile its own modules from source in
every run (5,600 lines for this shot) while numpy, Pillow and moderngl load their installed
bytecode."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from app.bench.timing import summary

RUNS = 5
TARGET_RATIO = 1.25
TECHNIQUE = "minification"  # one mipmapped, textured plane: the baseline's picture
ROOT = Path(__file__).resolve().parents[2]
BASELINE = Path(__file__).with_name("baseline_shot.py")


def startup(renderer=None, options=None) -> dict:
    width, height = (options or {}).get("size") or (1280, 720)
    texlab_ms, baseline_ms, phases = [], [], []
    with tempfile.TemporaryDirectory() as folder:
        env = dict(os.environ, TEXLAB_PHASES="1", PYTHONPATH=str(ROOT),
                   PYTHONPYCACHEPREFIX=str(Path(folder) / "bytecode"))
        env.pop("PYTHONDONTWRITEBYTECODE", None)

        def shot(name):
            return [sys.executable, "-m", "app", "shot", "--technique", TECHNIQUE, "--size",
                    f"{width}x{height}", "-o", str(Path(folder) / f"{name}.png")]

        def baseline(name):
            return [sys.executable, str(BASELINE), str(Path(folder) / f"{name}.png"),
                    str(width), str(height)]

        _timed(shot("warm-up"), env)  # untimed: fills the bytecode folder
        _timed(baseline("warm-up-baseline"), env)
        for run in range(RUNS):
            elapsed, stderr = _timed(shot(f"shot-{run}"), env)
            texlab_ms.append(elapsed)
            phases.append(_phases(stderr))
            baseline_ms.append(_timed(baseline(f"baseline-{run}"), env)[0])
    texlab, floor = summary(texlab_ms), summary(baseline_ms)
    median_phases = {name: sorted(p[name] for p in phases)[len(phases) // 2] * 1000.0
                     for name in phases[0]}
    return {"texlab_shot": texlab, "baseline": floor, "phases_ms": median_phases,
            "ratio_to_baseline": texlab["median_ms"] / floor["median_ms"],
            "size": [width, height], "bytecode": "cached, for both",
            "targets": {"ratio_to_baseline": TARGET_RATIO}}


def _timed(command: list[str], env: dict | None = None) -> tuple[float, str]:
    """Wall time and stderr of `command`, run from the checkout with TEXLAB_PHASES on (the
    bench's probe item times its cold commands with this too, in the environment as it is)."""
    env = env or dict(os.environ, TEXLAB_PHASES="1", PYTHONPATH=str(ROOT))
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, env=env, cwd=ROOT)
    elapsed = (time.perf_counter() - start) * 1000.0
    if done.returncode != 0:
        raise RuntimeError(f"{command[1:3]} failed: {done.stderr.strip()[-300:]}")
    return elapsed, done.stderr


def _phases(stderr: str) -> dict:
    for line in reversed(stderr.splitlines()):
        if line.startswith('{"texlab_phases"'):
            return json.loads(line)["texlab_phases"]
    return {}


def rows(start: dict) -> list[str]:
    phases = ", ".join(f"{name} {ms:.0f}" for name, ms in start["phases_ms"].items())
    size = "x".join(map(str, start["size"]))
    t, b = start["texlab_shot"], start["baseline"]
    return [f"| start-up: cold texlab shot --technique {TECHNIQUE}, {size} PNG | "
            f"{start['ratio_to_baseline']:.2f}x the baseline (target <= {TARGET_RATIO}x); "
            f"phases (ms): {phases} | "
            f"{t['min_ms']:.0f} / {t['median_ms']:.0f} / {t['max_ms']:.0f} ms |",
            f"| start-up: baseline script (numpy, Pillow, moderngl, EGL, one quad) | | "
            f"{b['min_ms']:.0f} / {b['median_ms']:.0f} / {b['max_ms']:.0f} ms |"]
