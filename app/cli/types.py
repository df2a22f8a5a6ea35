"""The argument types of texlab's options: each turns the text typed into a value, or
refuses it with argparse's ArgumentTypeError (one line, exit 2)."""

from __future__ import annotations

import argparse

from app.errors import UsageError


def size_type(text: str) -> tuple[int, int]:
    try:
        width, height = (int(part) for part in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT such as 640x400, not {text!r}") from None
    if not (1 <= width <= 8192 and 1 <= height <= 8192):
        raise argparse.ArgumentTypeError(f"{text}: each side must be 1 to 8192 pixels")
    return width, height


def bench_item(text: str) -> str:
    # The items are the registry's (app.bench.ITEMS), imported only when --only is given:
    # the bench modules pull in the whole renderer, which other commands' start-up skips.
    from app.bench import ITEMS

    if text not in ITEMS:
        raise argparse.ArgumentTypeError(f"unknown item {text!r} (choose {', '.join(ITEMS)})")
    return text


def pixel_type(text: str) -> tuple[int, int]:
    from app.probe import parse_pixel

    try:
        return parse_pixel(text)
    except UsageError as error:
        raise argparse.ArgumentTypeError(str(error).removeprefix("--pixel: ")) from None


def jobs_type(text: str) -> int:
    if not text.isdigit() or not 1 <= int(text) <= 256:
        raise argparse.ArgumentTypeError(f"expected a number of workers, 1 to 256, not {text!r}")
    return int(text)


def camera_type(text: str):
    from app.ui.orbit import Orbit

    try:
        return Orbit.parse(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def setting_type(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    if not sep or not name or not value:
        raise argparse.ArgumentTypeError(f"expected OPTION=VALUE such as wrap=REPEAT, not {text!r}")
    return name.strip(), value.strip()
