"""Bench item: the headless soak. Thousands of switches between random techniques and
states, as a student pressing keys would make them; a technique switch releases the
previous technique's GL objects, as the window does. The count of live GL objects must
return to its baseline and the process must not grow: a leak of one texture per switch
would show as megabytes here long before it showed on screen."""

from __future__ import annotations

import os
import random

SWITCHES = 2000
SIZE = (64, 48)  # small: the soak is about objects and memory, not fill rate
RSS_GROWTH_TARGET_MB = 10.0


def soak(renderer, options=None, switches: int = SWITCHES, seed: int = 1) -> dict:
    """A random walk of `switches` (technique, state) frames, walked twice. The first walk
    fills what is meant to fill (the techniques' bounded caches of textures and meshes,
    the driver's memory pools); the second meets exactly the same states, so whatever it
    adds is a leak."""
    from app.progress import Progress

    walk = random_walk(switches, seed)
    renderer.release_all()
    baseline = renderer.live_objects()
    progress = Progress("bench soak", 2 * switches)
    _walk(renderer, walk, progress)
    rss_warm = resident_mb()
    most_objects = _walk(renderer, walk, progress)
    after = renderer.live_objects()
    rss_after = resident_mb()
    progress.done(f"{switches} switches, twice")
    return {"switches": switches, "baseline_objects": baseline, "objects_after": after,
            "most_live_objects": most_objects, "rss_after_first_walk_mb": rss_warm,
            "rss_after_mb": rss_after, "rss_growth_mb": rss_after - rss_warm,
            "targets": {"rss_growth_mb": RSS_GROWTH_TARGET_MB}}


def random_walk(switches: int, seed: int) -> list[tuple]:
    from app.techniques import TECHNIQUES

    rng = random.Random(seed)
    states = {t.name: list(t.states()) for t in TECHNIQUES}
    walk = []
    for _ in range(switches):
        technique = rng.choice(TECHNIQUES)
        walk.append((technique, rng.choice(states[technique.name])))
    return walk


def _walk(renderer, walk, progress) -> int:
    """Draw the walk's frames, releasing everything whenever the technique changes (as the
    window does) and at the end; returns the most GL objects alive at once."""
    from app.techniques import Inputs

    shown, most_objects = None, 0
    for number, (technique, state) in enumerate(walk):
        if technique is not shown:
            renderer.release_all()
            shown = technique
        renderer.render(technique.frame(state, Inputs(SIZE, time=number / 30.0)), SIZE)
        most_objects = max(most_objects, sum(renderer.live_objects().values()))
        progress.step(technique.name)
    renderer.release_all()
    return most_objects


def resident_mb() -> float:
    """This process's resident memory now (Linux /proc; 0 where there is none)."""
    try:
        with open("/proc/self/statm") as statm:
            pages = int(statm.read().split()[1])
    except OSError:
        return 0.0
    return pages * os.sysconf("SC_PAGE_SIZE") / (1024.0 * 1024.0)


def rows(figures: dict) -> list[str]:
    back = "back to" if figures["objects_after"] == figures["baseline_objects"] else "NOT at"
    return [f"| headless soak, {figures['switches']} switches walked twice: GL objects {back} "
            f"baseline "
            f"(at most {figures['most_live_objects']} live) | RSS growth in the second walk, "
            f"target <= "
            f"{RSS_GROWTH_TARGET_MB:.0f} MB | {figures['rss_growth_mb']:+.1f} MB |"]
