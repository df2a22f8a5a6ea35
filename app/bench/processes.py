"""Bench items run as their own processes: the peak memory of `texlab gallery`, and the
wall time of the test suite."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MEMORY_TARGET_MB = 600.0
SUITE_TARGET_S = 240.0


def gallery_memory(renderer=None, options=None) -> dict:
    """Peak resident memory (RSS) of `texlab gallery` at its default size, as the gallery
    process itself reports it (TEXLAB_PHASES, see app.phases)."""
    with tempfile.TemporaryDirectory() as folder:
        env = dict(os.environ, PYTHONPATH=str(ROOT), TEXLAB_PHASES="1")
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "app", "gallery", "-o", folder],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                              env=env, cwd=ROOT)
        seconds = time.perf_counter() - start
    if done.returncode != 0:
        raise RuntimeError(f"texlab gallery failed: {done.stderr.strip()[-300:]}")
    report = next(json.loads(line) for line in done.stderr.splitlines()
                  if line.startswith('{"texlab_phases"'))
    return {"peak_rss_mb": report["peak_rss_mb"], "seconds": seconds,
            "targets": {"peak_rss_mb": MEMORY_TARGET_MB}}


def test_suite(renderer=None, options=None) -> dict:
    """The README's test command, as CI runs it (pytest over tests/), timed once."""
    if not (ROOT / "tests").is_dir():
        return {"skipped": "no tests/ folder beside this installation"}
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           "tests"], capture_output=True, text=True, cwd=ROOT)
    summary = done.stdout.strip().splitlines()[-1] if done.stdout.strip() else done.stderr
    return {"seconds": time.perf_counter() - start, "passed": done.returncode == 0,
            "summary": summary.strip("= "), "cores": os.cpu_count(),
            "targets": {"seconds": SUITE_TARGET_S}}


def memory_rows(figures: dict) -> list[str]:
    return [f"| peak memory of texlab gallery (default size) | target <= "
            f"{MEMORY_TARGET_MB:.0f} MB | {figures['peak_rss_mb']:.0f} MB |"]


def suite_rows(figures: dict) -> list[str]:
    if "skipped" in figures:
        return [f"| test suite | {figures['skipped']} | |"]
    return [f"| test suite ({figures['cores']} cores): {figures['summary']} | target <= "
            f"{SUITE_TARGET_S / 60:.0f} minutes | {figures['seconds']:.0f} s |"]
