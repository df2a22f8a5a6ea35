"""A tour: the lecture as data. A TOML file of stops, each a technique's state, a camera and
a caption (the slide's title, the point, the formula, what to look at). `texlab tour` steps
through it in the window, `texlab tour --html DIR` writes it as a static deck, and a tour
file is checked whole before either starts: a bad one is refused in one line naming the
file, the line and the stop.

    title = "My lecture"

    [[stop]]
    title = "No filter against bilinear"      # the slide's title
    technique = "magnification"               # name or number
    set = { filter = "LINEAR", zoom = 16 }    # option values (default: the defaults)
    split = { filter = "NEAREST" }            # optional: the left half with this value
    camera = [20.0, -10.0, 0.9]               # optional: yaw, pitch (degrees), zoom
    time = 2.5                                # optional: animation time in seconds
    motion = true                             # optional: the deck shows a GIF
    point = "What the stop shows."
    formula = "C = ..."                       # optional
    look = "Where to look."
"""

from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

from app.core.orbit import Orbit
from app.errors import UsageError
from app.techniques.base import State, Technique

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the same parser, packaged (a dependency there)
    import tomli as tomllib

DEFAULT_TOUR = Path(__file__).resolve().parents[1] / "tours" / "lecture.toml"
STOP_KEYS = {"title": str, "technique": (str, int), "set": dict, "split": dict,
             "camera": list, "time": (int, float), "motion": bool, "point": str,
             "formula": str, "look": str}
REQUIRED = ("title", "technique", "point", "look")
TYPE_NAMES = {str: "a string", dict: "a table", list: "an array", bool: "true or false",
              (int, float): "a number", (str, int): "a name or number"}


class TourError(UsageError):
    """A tour file that cannot be shown: exit 2, one line."""


@dataclass(frozen=True)
class Stop:
    number: int
    title: str
    technique: Technique
    state: State
    point: str
    look: str
    formula: str = ""
    camera: Orbit = field(default_factory=Orbit)
    time: float = 0.0
    split: tuple[str, object] | None = None  # the left half: (option, value)
    motion: bool = False

    @property
    def left_state(self) -> State | None:
        return None if self.split is None else {**self.state, self.split[0]: self.split[1]}

    def shot_args(self, size) -> list[str]:
        """`texlab shot` arguments that draw this stop (without -o)."""
        import shlex

        from app.reproduce import shot_command

        words = shlex.split(shot_command(self.technique, self.state, self.time, self.camera,
                                         size, split=self.split))
        return words[2:-2]


@dataclass(frozen=True)
class Tour:
    path: Path
    title: str
    stops: tuple[Stop, ...]


def load(path: Path) -> Tour:
    """The tour in `path`, every stop checked; TourError names the first problem."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise TourError(f"{path}: cannot read the tour ({error})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        line = re.search(r"line (\d+)", str(error))
        where = f"{path}:{line.group(1)}" if line else f"{path}"
        raise TourError(f"{where}: not valid TOML ({str(error).split(' (at')[0]})") from None
    lines = _StopLines(text)
    unknown = sorted(set(data) - {"title", "stop"})
    if unknown:
        raise TourError(f"{path}:{lines.top_key(unknown[0])}: unknown key {unknown[0]!r} "
                        "(a tour has a title and [[stop]] tables)")
    title = data.get("title", Path(path).stem)
    if not isinstance(title, str):
        raise TourError(f"{path}:{lines.top_key('title')}: the title must be a string")
    stops = data.get("stop")
    if not isinstance(stops, list) or not stops:
        raise TourError(f"{path}:1: no stops (each stop is a [[stop]] table)")
    return Tour(Path(path), title, tuple(_stop(path, lines, number, raw)
                                          for number, raw in enumerate(stops, start=1)))


def _stop(path, lines, number: int, raw: dict) -> Stop:
    def fail(key, message):
        label = raw.get("title") if isinstance(raw.get("title"), str) else None
        name = f"stop {number}" + (f" ({label!r})" if label else "")
        raise TourError(f"{path}:{lines.key(number, key)}: {name}: {message}")

    for key, value in raw.items():
        if key not in STOP_KEYS:
            fail(key, f"unknown key {key!r} (a stop has {', '.join(STOP_KEYS)})")
        wanted = STOP_KEYS[key]
        if not isinstance(value, wanted) or (isinstance(value, bool) and wanted is not bool):
            fail(key, f"{key} must be {TYPE_NAMES[wanted]}, not {type(value).__name__}")
    for key in REQUIRED:
        if key not in raw:
            fail(None, f"no {key} (a stop needs {', '.join(REQUIRED)})")
    technique = _technique(raw["technique"], lambda m: fail("technique", m))
    settings = {name: _text(value) for name, value in raw.get("set", {}).items()}
    try:
        state = technique.state(settings)
    except UsageError as error:
        fail("set", str(error))
    split = None
    if "split" in raw:
        if len(raw["split"]) != 1:
            fail("split", "split names one option: the left half's value, e.g. "
                 "{ filter = \"NEAREST\" }")
        (name, value), = raw["split"].items()
        try:
            split = (name, technique.option(name).parse(_text(value)))
        except UsageError as error:
            fail("split", str(error))
    camera = Orbit()
    if "camera" in raw:
        values = raw["camera"]
        if len(values) != 3 or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                       for v in values):
            fail("camera", "camera must be [yaw, pitch, zoom]: three numbers (degrees, "
                 "degrees, distance factor)")
        try:
            camera = Orbit.parse(",".join(repr(float(v)) for v in values))
        except ValueError as error:
            fail("camera", str(error))
    time = float(raw.get("time", 0.0))
    if not math.isfinite(time) or time < 0:
        fail("time", f"time must be 0 or more seconds, not {time}")
    return Stop(number, raw["title"], technique, state, raw["point"], raw["look"],
                raw.get("formula", ""), camera, time, split, raw.get("motion", False))


def _technique(name, fail) -> Technique:
    from app import techniques

    try:
        return techniques.get(str(name))
    except UsageError as error:
        fail(str(error).removeprefix("--technique: "))


def _text(value) -> str:
    """A TOML value as an option value's name: 8 and "8" are the same zoom."""
    if isinstance(value, bool):
        return "on" if value else "off"
    return str(value)


class _StopLines:
    """Where in the file each stop and each of its keys is (tomllib gives no positions):
    found by reading the lines, for the error messages only."""

    def __init__(self, text: str):
        self.lines = text.splitlines()
        self.starts = [n for n, line in enumerate(self.lines, start=1)
                       if re.match(r"\s*\[\[\s*stop\s*\]\]", line)]

    def key(self, number: int, key: str | None) -> int:
        if number > len(self.starts):  # stops written as an inline array
            return self.top_key("stop")
        start = self.starts[number - 1]
        end = self.starts[number] if number < len(self.starts) else len(self.lines) + 1
        if key is not None:
            for n in range(start + 1, end):
                if re.match(rf"\s*{re.escape(key)}\s*=", self.lines[n - 1]):
                    return n
        return start

    def top_key(self, key: str) -> int:
        for n, line in enumerate(self.lines, start=1):
            if re.match(rf"\s*{re.escape(key)}\s*=", line):
                return n
        return 1
