"""The code of a picture: the chosen state's Frame written as code, and the `texlab code`
command line that writes it again (the command itself: app.cli.code)."""

from __future__ import annotations

from app.codegen import emit


def code_for(technique, state, size, language: str, user_texture=None, orbit=None,
             time: float = 0.0):
    """The code of `technique` in `state` at `size`, and the Frame it was written from (as
    the window's `orbit` turns its camera, when given)."""
    from app.techniques import Inputs

    frame = technique.frame(state, Inputs(size, time, user_texture))
    if orbit is not None:
        frame = orbit.apply(frame)
    return emit(frame, size, language, technique.name, command_line(technique, state, size,
                                                                   language)), frame


def command_line(technique, state, size, language: str) -> str:
    """The `texlab code` command that writes this code again: every option off its default."""
    from app.techniques.base import format_value

    settings = [f"--set {option.name}={format_value(state[option.name])}"
                for option in technique.options if state[option.name] != option.default]
    return " ".join(["texlab code", f"--technique {technique.name}", *settings,
                     f"--size {size[0]}x{size[1]}", f"--lang {language}"])
