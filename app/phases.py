"""Where start-up time goes: `texlab shot` marks the end of each phase, and with
TEXLAB_PHASES=1 in the environment prints their lengths in seconds, from the moment this
module was first imported (the first thing `python -m app` does), and the process's peak
resident memory, as one JSON line on stderr. `texlab bench` reads that line; nothing is
recorded otherwise. The window (`texlab run`) marks its phases too, and as it does not end by
itself it says its first presented frame at once (`first_frame`)."""

from __future__ import annotations

import json
import os
import sys
import time

ENABLED = os.environ.get("TEXLAB_PHASES") == "1"
_START = time.perf_counter()
_marks: list[tuple[str, float]] = []


def mark(name: str) -> None:
    """The phase `name` ends now."""
    if ENABLED:
        _marks.append((name, time.perf_counter()))


def first_frame() -> None:
    """The first frame is presented (read back by `shot`, swapped to the screen by the
    window): the phase "first frame" ends, and with TEXLAB_PHASES=1 one JSON line on stderr
    says so now, with the phases so far and the seconds since start-up."""
    mark("first frame")
    if ENABLED:
        print(json.dumps({"texlab_first_frame": round(_marks[-1][1] - _START, 4),
                          "phases": _phases(), "peak_rss_mb": peak_resident_mb()}),
              file=sys.stderr, flush=True)


def report() -> None:
    if not ENABLED:
        return
    print(json.dumps({"texlab_phases": _phases(), "peak_rss_mb": peak_resident_mb()}),
          file=sys.stderr)


def _phases() -> dict[str, float]:
    phases, last = {}, _START
    for name, at in _marks:
        phases[name] = round(at - last, 4)
        last = at
    return phases


def peak_resident_mb() -> float | None:
    """VmHWM, the high-water mark of this process's own address space. Not getrusage's
    ru_maxrss: Linux carries that over an exec, so a child forked from a big parent (the
    bench) would report the parent's size."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None
