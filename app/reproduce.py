"""How to draw a window's picture again: the state, the camera and the equivalent
`texlab shot` command, written into each screenshot's PNG text chunks."""

from __future__ import annotations

import json
import shlex

from app.core.orbit import Orbit
from app.techniques.base import State, Technique


def shot_command(technique: Technique, state: State, time: float, orbit: Orbit, size,
                 texture=None, split: tuple[str, object] | None = None) -> str:
    """`texlab shot ...` that renders the same picture: the options that differ from the
    defaults, the time, the camera when it was moved, the size."""
    words = ["texlab", "shot", "--technique", technique.name]
    defaults = technique.state()
    for name, value in state.items():
        if value != defaults[name]:
            words += ["--set", f"{name}={value}"]
    if split is not None:
        words += ["--split", f"{split[0]}={split[1]}"]
    if texture is not None:
        words += ["--texture", str(texture)]
    if time:
        words += ["--time", repr(time)]
    if not orbit.is_identity:
        words.append(f"--camera={orbit.text()}")  # = : a yaw may start with a minus
    words += ["--size", f"{size[0]}x{size[1]}", "-o", "shot.png"]
    return shlex.join(words)


def screenshot_text(technique: Technique, state: State, time: float, orbit: Orbit, size,
                    texture=None, split=None) -> dict[str, str]:
    return {"texlab:technique": technique.name,
            "texlab:state": json.dumps(dict(state)),
            "texlab:camera": orbit.text(),
            "texlab:time": repr(time),
            "texlab:command": shot_command(technique, state, time, orbit, size, texture,
                                           split)}
