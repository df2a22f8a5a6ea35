"""The argument types of texlab's options: each turns the text typed into a value, or
refuses it with argparse's ArgumentTypeError, which the parser reports in one line naming
the option and what it takes (exit 2): `texlab: compare: --jobs must be an integer from 1
to 256, got 0`. A numeric option's range is declared here, with its type, once.
"""

from __future__ import annotations

import argparse
import math

MAX_SIDE = 8192  # pixels: the largest side of a picture or window texlab is asked for


class RangeError(argparse.ArgumentTypeError):
    """`must be WHAT, got TEXT`: the parser puts the option's name in front."""

    def __init__(self, expected: str, text: str):
        super().__init__(f"must be {expected}, got {text if text.strip() else repr(text)}")


def integer(low: int, high: int | None = None):
    """An integer from `low` to `high` (or `low` or more)."""
    expected = "an integer " + (f"{low} or more" if high is None else f"from {low} to {high}")

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise RangeError(expected, text) from None
        if value < low or (high is not None and value > high):
            raise RangeError(expected, text)
        return value

    return parse


def number(low: float, high: float | None = None, above_low: bool = False):
    """A finite number from `low` (or just over it, `above_low`) to `high` (or no end)."""
    low_text, high_text = _figure(low), _figure(high)
    if high is None:
        span = f"over {low_text}" if above_low else f"{low_text} or more"
    else:
        span = (f"over {low_text} and up to {high_text}" if above_low
                else f"from {low_text} to {high_text}")
    expected = f"a number {span}"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise RangeError(expected, text) from None
        if not (math.isfinite(value) and (value > low if above_low else value >= low)
                and (high is None or value <= high)):
            raise RangeError(expected, text)
        return value

    return parse


def _figure(value: float | None) -> str:
    """1000000 rather than 1e+06, 0.5 as it is."""
    return "" if value is None else str(int(value)) if value == int(value) else f"{value:g}"


def size_type(text: str) -> tuple[int, int]:
    """`WIDTHxHEIGHT`, each side 1 to MAX_SIDE pixels."""
    expected = f"WIDTHxHEIGHT such as 640x400, each side from 1 to {MAX_SIDE} pixels"
    try:
        width, height = (int(part) for part in text.lower().split("x"))
    except ValueError:
        raise RangeError(expected, text) from None
    if not (1 <= width <= MAX_SIDE and 1 <= height <= MAX_SIDE):
        raise RangeError(expected, text)
    return width, height


def bench_item(text: str) -> str:
    # The items are the registry's (app.bench.ITEMS), imported only when --only is given:
    # the bench modules pull in the whole renderer, which other commands' start-up skips.
    from app.bench import ITEMS

    if text not in ITEMS:
        raise argparse.ArgumentTypeError(f"unknown item {text!r} (choose {', '.join(ITEMS)})")
    return text


def pixel_type(text: str) -> tuple[int, int]:
    """`X,Y` in picture coordinates (whether it lies in the picture, --size decides)."""
    try:
        x, y = (int(part) for part in text.split(","))
    except ValueError:
        raise RangeError("X,Y such as 120,80 (picture coordinates, origin top-left)",
                         text) from None
    return x, y


def camera_type(text: str):
    from app.core.orbit import Orbit

    try:
        return Orbit.parse(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def setting_type(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    if not sep or not name or not value:
        raise argparse.ArgumentTypeError(f"expected OPTION=VALUE such as wrap=REPEAT, not {text!r}")
    return name.strip(), value.strip()
