"""Repeated measurements: every figure is the min / median / max of several runs, because
this machine is shared and noisy."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

REPEATS = 5


def timings(work: Callable[[], object], repeats: int = REPEATS, warm_up: bool = True) -> dict:
    """min / median / max wall time of `work` in milliseconds (after one warm-up run)."""
    if warm_up:
        work()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        samples.append((time.perf_counter() - start) * 1000.0)
    return summary(samples)


def finished_ms(ctx, work: Callable[[], object]) -> float:
    """Wall time of `work` in milliseconds, glFinish before and after: the GL work it queued is
    counted, and none queued before it."""
    ctx.finish()
    start = time.perf_counter()
    work()
    ctx.finish()
    return (time.perf_counter() - start) * 1000.0


def summary(samples_ms: list[float]) -> dict:
    return {"min_ms": min(samples_ms), "median_ms": statistics.median(samples_ms),
            "max_ms": max(samples_ms)}


def milliseconds(figure: dict, unit: str = "ms") -> str:
    """'min / median / max ms' (or s) of a summary."""
    scale = 1000.0 if unit == "s" else 1.0
    return " / ".join(f"{figure[k] / scale:.{1 if unit == 'ms' else 2}f}"
                      for k in ("min_ms", "median_ms", "max_ms")) + f" {unit}"
