"""Key tables: which key does what, and the words the help and the HUD say about it, in one
place, so the keys shown and the keys handled cannot drift apart.

A key is named as the help writes it ("w", "1", "F2", "PageDown", "Enter"); the window's
shell (app.ui.window) translates glfw's key codes into these names. A `Layer` is a table of
`Binding`s that is active in some modes (the inspector's keys while it is open); the
session asks its active layers in order, and the first binding that holds the key acts.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Press:
    """One key press: its name, and whether Shift was held."""

    key: str
    shift: bool = False


@dataclass(frozen=True)
class Binding:
    """The keys one action takes, and how the help writes them (`shown`, default the keys
    joined by " or ") and what they do. A binding with no keys is words only (the mouse's
    drag / wheel); `beside` writes it on the row before, after a gap."""

    keys: tuple[str, ...]
    does: str
    act: Callable | None = None  # act(session, press)
    shown: str = ""
    beside: bool = False

    @property
    def label(self) -> str:
        return self.shown or " or ".join(self.keys)

    @property
    def hint(self) -> str:
        """`Enter opens or folds every step`: the key and what it does, for a one-line footer."""
        return f"{self.label} {self.does}"


@dataclass(frozen=True)
class Layer:
    name: str
    bindings: tuple[Binding, ...]

    def find(self, key: str) -> Binding | None:
        return next((b for b in self.bindings if key in b.keys), None)

    @property
    def keys(self) -> set[str]:
        return {key for binding in self.bindings for key in binding.keys}

    def help_rows(self) -> list[tuple[str, str]]:
        """(keys, what they do) per binding; a binding `beside` the one before shares its
        row."""
        rows: list[tuple[str, str]] = []
        for binding in self.bindings:
            if binding.beside and rows:
                keys, does = rows[-1]
                rows[-1] = (keys, f"{does}      {binding.label}  {binding.does}")
            else:
                rows.append((binding.label, binding.does))
        return rows

    def hint(self) -> str:
        """The layer's bindings in one line: `arrows move (Shift: 10), Enter opens ...`."""
        return ", ".join(binding.hint for binding in self.bindings)


def dispatch(layers: list[Layer], session, press: Press) -> Binding | None:
    """The first active binding for the key acts on the session; which one, or None."""
    for layer in layers:
        binding = layer.find(press.key)
        if binding is not None:
            if binding.act is not None:
                binding.act(session, press)
            return binding
    return None
