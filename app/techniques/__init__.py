"""The registry: every technique, in the order of the lecture (and of the window's number
keys: 1 is the first).

A technique's module is its name with underscores (app.techniques.texture_mapping holds
TECHNIQUE, named texture-mapping), imported when that technique is first asked for: `get`
imports one module, so `texlab shot --technique minification` loads no other technique's
meshes, textures or tools; listing, indexing or iterating the registry imports them all.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from functools import cached_property
from pathlib import Path

import app.shading  # noqa: F401  registers the shading models every technique's materials name
from app.errors import UsageError
from app.techniques.base import Inputs, Option, Technique

NAMES = ("texture-mapping", "blend-modes", "seams", "magnification", "minification",
         "mipmap-levels", "lightmaps", "bump-mapping")


class Registry(Sequence):
    """The techniques in key order. Everything that lists techniques (the window's number
    keys, the HUD, `texlab list`, the gallery, the comparison grid) iterates this one object,
    so a technique added here is found by all of them."""

    def __init__(self, names: Sequence[str]):
        self._names: list[str] = list(names)
        self._added: dict[str, Technique] = {}  # registered as objects, not by module

    @property
    def names(self) -> tuple[str, ...]:
        """Every technique's name, in key order, importing none of them."""
        return tuple(self._names)

    def named(self, name: str) -> Technique:
        """The technique called `name` (one of `names`), importing its module alone."""
        if name in self._added:
            return self._added[name]
        module = importlib.import_module(f"{__name__}.{name.replace('-', '_')}")
        technique = module.TECHNIQUE
        if technique.name != name:
            raise LookupError(f"{module.__name__}.TECHNIQUE is named {technique.name!r}, "
                              f"not {name!r}")
        return technique

    @cached_property
    def _techniques(self) -> list[Technique]:
        # Every module imported, once: from then on indexing and iterating read the list.
        return [self.named(name) for name in self._names]

    def __getitem__(self, index):
        found = self._techniques[index]
        return tuple(found) if isinstance(index, slice) else found

    def __iter__(self) -> Iterator[Technique]:
        return iter(tuple(self._techniques))  # a snapshot: registering meanwhile is safe

    def __len__(self) -> int:
        return len(self._names)

    def add(self, technique: Technique) -> Technique:
        if technique.name in self._names:
            raise ValueError(f"a technique named {technique.name!r} is registered already")
        self._techniques.append(technique)
        self._names.append(technique.name)
        self._added[technique.name] = technique
        return technique

    @contextmanager
    def registered(self, technique: Technique) -> Iterator[Technique]:
        """`technique` registered for the duration of a with-block (a test's example)."""
        self.add(technique)
        try:
            yield technique
        finally:
            self._techniques.remove(technique)
            self._names.remove(technique.name)
            del self._added[technique.name]


TECHNIQUES = Registry(NAMES)

__all__ = ["TECHNIQUES", "Inputs", "Option", "Technique", "get", "technique_with_mesh"]


def get(name: str) -> Technique:
    """A technique by name, or by its number (the window's key: 1 is the first)."""
    names = TECHNIQUES.names
    for number, known in enumerate(names, start=1):
        if name in (known, str(number)):
            return TECHNIQUES.named(known)
    raise UsageError(f"--technique: unknown technique {name!r} (choose {', '.join(names)}, "
                     f"or its number 1 to {len(names)})")


def technique_with_mesh(technique: Technique, path: Path | None, command: str) -> Technique:
    """`technique` drawing the model in `path` (--mesh FILE), checked for `command`: the CPU
    reference (compare, probe) takes at most app.meshfile.REFERENCE_TRIANGLES."""
    if path is None:
        return technique
    if not technique.draws_mesh_files:
        takers = ", ".join(t.name for t in TECHNIQUES if t.draws_mesh_files)
        raise UsageError(f"--mesh: {technique.name} draws its own objects (meshes from files: "
                         f"{takers})")
    from app import meshfile

    model = meshfile.load(path)
    if command in ("compare", "probe"):
        meshfile.check_reference(model, command)
    return technique.with_model(model)
