"""Where start-up time goes: `texlab shot` marks the end of each phase, and with
TEXLAB_PHASES=1 in the environment prints their lengths in seconds, from the moment this
module was first imported (the first thing `python -m app` does), as one JSON line on
stderr. `texlab bench` reads that line; nothing is recorded otherwise."""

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


def report() -> None:
    if not ENABLED:
        return
    phases, last = {}, _START
    for name, at in _marks:
        phases[name] = round(at - last, 4)
        last = at
    print(json.dumps({"texlab_phases": phases}), file=sys.stderr)
