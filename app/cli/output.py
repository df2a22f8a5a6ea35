"""The output guard: every file a command writes is claimed before the work starts, so a
refused output costs no render, and nothing a user has is replaced without --force.

A command makes one Outputs(args.force), claims its files (`file`, `files`) and folders
(`folder`), then writes each claimed file through it: the guard hands the bytes to
app.imaging.io's writers, which write atomically (a temporary file beside the target, then a
link that never replaces a file or, with --force, a rename that replaces it whole), and
makes a claimed folder only when its first file is written.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from app.errors import NoFolder, OutputExists, UsageError


class Outputs:
    def __init__(self, force: bool, inputs: Iterable[Path] = ()):
        self.force = force
        self._inputs = {Path(path).resolve() for path in inputs}  # never written over
        self._files: dict[Path, str] = {}  # resolved path -> what it holds
        self._folders: set[Path] = set()

    def file(self, path: Path, what: str = "output", hint: str = "") -> Path:
        """`path` is to be written: not a folder, in a folder that is there (or claimed), not
        an input, not claimed for something else, and new unless --force. `hint`: more ways
        out, after the --force one."""
        path = Path(path)
        resolved = path.resolve()
        if path.is_dir():
            raise UsageError(f"{path}: is a folder, not a file")
        if not (path.parent.is_dir() or resolved.parent in self._folders):
            raise NoFolder(path)
        if resolved in self._inputs:
            raise UsageError(f"{path}: is the input; texlab never overwrites it")
        if resolved in self._files:
            raise UsageError(f"{path}: given for both the {self._files[resolved]} and the {what}")
        if path.exists() and not self.force:
            raise OutputExists(path, hint)
        self._files[resolved] = what
        return path

    def files(self, paths: Iterable[Path], hint: str = "") -> list[Path]:
        """Each of `paths` claimed as a file; the first that is refused says why."""
        return [self.file(path, hint=hint) for path in paths]

    def folder(self, path: Path) -> Path:
        """`path` is to hold outputs: a folder, or nothing yet (made at the first write)."""
        path = Path(path)
        if path.exists() and not path.is_dir():
            raise UsageError(f"{path}: is a file, not a folder")
        self._folders.add(path.resolve())
        return path

    def write(self, writer, path: Path, *data, **options) -> Path:
        """writer(path, *data, force=...), one of app.imaging.io's atomic writers, for a
        claimed `path`."""
        path = Path(path)
        resolved = path.resolve()
        if resolved not in self._files:
            raise RuntimeError(f"{path} is written without being claimed first")
        if resolved.parent in self._folders:
            path.parent.mkdir(parents=True, exist_ok=True)
        return writer(path, *data, force=self.force, **options)
