"""The registry: every technique, in the order of the lecture (and of the window's number
keys: 1 is the first)."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from app import meshfile
from app.errors import UsageError
from app.techniques.base import Inputs, Option, Technique
from app.techniques.blend_modes import TECHNIQUE as BLEND_MODES
from app.techniques.bump_mapping import TECHNIQUE as BUMP_MAPPING
from app.techniques.lightmaps import TECHNIQUE as LIGHTMAPS
from app.techniques.magnification import TECHNIQUE as MAGNIFICATION
from app.techniques.minification import TECHNIQUE as MINIFICATION
from app.techniques.mipmap_levels import TECHNIQUE as MIPMAP_LEVELS
from app.techniques.seams import TECHNIQUE as SEAMS
from app.techniques.texture_mapping import TECHNIQUE as TEXTURE_MAPPING


class Registry(Sequence):
    """The techniques in key order. Everything that lists techniques (the window's number
    keys, the HUD, `texlab list`, the gallery, the comparison grid) iterates this one object,
    so a technique added here is found by all of them."""

    def __init__(self, techniques: Sequence[Technique]):
        self._techniques: list[Technique] = list(techniques)

    def __getitem__(self, index):
        found = self._techniques[index]
        return tuple(found) if isinstance(index, slice) else found

    def __iter__(self) -> Iterator[Technique]:
        return iter(tuple(self._techniques))  # a snapshot: registering meanwhile is safe

    def __len__(self) -> int:
        return len(self._techniques)

    def add(self, technique: Technique) -> Technique:
        if any(t.name == technique.name for t in self._techniques):
            raise ValueError(f"a technique named {technique.name!r} is registered already")
        self._techniques.append(technique)
        return technique

    @contextmanager
    def registered(self, technique: Technique) -> Iterator[Technique]:
        """`technique` registered for the duration of a with-block (a test's example)."""
        self.add(technique)
        try:
            yield technique
        finally:
            self._techniques.remove(technique)


TECHNIQUES = Registry((TEXTURE_MAPPING, BLEND_MODES, SEAMS, MAGNIFICATION, MINIFICATION,
                       MIPMAP_LEVELS, LIGHTMAPS, BUMP_MAPPING))

__all__ = ["TECHNIQUES", "Inputs", "Option", "Technique", "get", "technique_with_mesh"]


def get(name: str) -> Technique:
    """A technique by name, or by its number (the window's key: 1 is the first)."""
    for number, technique in enumerate(TECHNIQUES, start=1):
        if name in (technique.name, str(number)):
            return technique
    names = ", ".join(technique.name for technique in TECHNIQUES)
    raise UsageError(f"--technique: unknown technique {name!r} (choose {names}, or its "
                     f"number 1 to {len(TECHNIQUES)})")


def technique_with_mesh(technique: Technique, path: Path | None, command: str) -> Technique:
    """`technique` drawing the model in `path` (--mesh FILE), checked for `command`: the CPU
    reference (compare, probe) takes at most meshfile.REFERENCE_TRIANGLES."""
    if path is None:
        return technique
    if not technique.draws_mesh_files:
        takers = ", ".join(t.name for t in TECHNIQUES if t.draws_mesh_files)
        raise UsageError(f"--mesh: {technique.name} draws its own objects (meshes from files: "
                         f"{takers})")
    model = meshfile.load(path)
    if command in ("compare", "probe"):
        meshfile.check_reference(model, command)
    return technique.with_model(model)
