"""GLSL programs from the files under shaders/: `#include "file"` resolved, compile errors
reported as `shaders/file.glsl:LINE: message`, programs reloadable at run time.

How lines map back: file k of a program (0 = the stage's own file, then each included file in
order) is compiled from line k * LINE_BLOCK + 1 on, set with `#line`. Mesa reports the
remapped line but not the source-string number, so the line alone tells the file; NVIDIA and
AMD report both, and agree.
"""

from __future__ import annotations

import os
import re
import time
from dataclasses import dataclass
from pathlib import Path

import moderngl

from app.errors import ShaderError
from app.gpu.variants import Variant, generic

SHADER_DIR = Path(os.environ.get("TEXLAB_SHADERS", Path(__file__).resolve().parents[2] / "shaders"))
LINE_BLOCK = 10000
STAGES = (("vertex_shader", ".vert"), ("fragment_shader", ".frag"))
# Programs whose stage comes from another program's file (stem -> {stage: file}); a shading
# model's variants name both their files (ShadingModel.programs).
SHARED_STAGES = {f"normalmap_{step}": {"vertex_shader": "fullscreen.vert"}
                 for step in ("box", "prepare", "normals", "grey")}
_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*$')
_LOG_FORMATS = (
    re.compile(r"^(?P<src>\d+):(?P<line>\d+)\(\d+\): (?P<msg>.*)$"),  # Mesa: 0:12(5): error: ...
    re.compile(r"^(?P<src>\d+)\((?P<line>\d+)\) ?: (?P<msg>.*)$"),  # NVIDIA: 0(12) : error C..
    re.compile(r"^(?:ERROR|WARNING): (?P<src>\d+):(?P<line>\d+): (?P<msg>.*)$"),  # AMD, ANGLE
)


@dataclass(frozen=True)
class ShaderSource:
    """A stage's GLSL with includes pasted in, and the files it came from (index = block)."""

    text: str
    files: tuple[Path, ...]


def preprocess(path: Path, root: Path = SHADER_DIR) -> ShaderSource:
    """A stage's source with its includes pasted in."""
    files: list[Path] = []
    lines = _expand(path, root, files, ())
    return ShaderSource("\n".join(lines) + "\n", tuple(files))


def _expand(path: Path, root: Path, files: list[Path], chain: tuple[Path, ...]) -> list[str]:
    if path in chain:
        raise ShaderError(f"{_shown(chain[-1], root)}: #include cycle through {path.name}")
    try:
        text = path.read_text()
    except OSError as error:
        where = _shown(chain[-1], root) if chain else _shown(path, root)
        raise ShaderError(f"{where}: cannot read {_shown(path, root)} ({error.strerror})") from None
    index = len(files)
    files.append(path)
    out = [] if index == 0 else [f"#line {index * LINE_BLOCK + 1} {index}"]
    for number, line in enumerate(text.splitlines(), start=1):
        match = _INCLUDE.match(line)
        if not match:
            out.append(line)
            continue
        included = (path.parent / match.group(1)).resolve()
        out += _expand(included, root, files, (*chain, path))
        out.append(f"#line {index * LINE_BLOCK + number + 1} {index}")
    return out


def _shown(path: Path, root: Path) -> str:
    """A shader path as the user sees it: relative to the project, e.g. shaders/x.frag."""
    try:
        return str(path.resolve().relative_to(root.resolve().parent))
    except ValueError:
        return str(path)


def map_log(log: str, sources: dict[str, ShaderSource], root: Path = SHADER_DIR) -> list[str]:
    """Compiler and linker messages as `shaders/file:LINE: message`, one per line."""
    stage, messages = None, []
    for raw in log.splitlines():
        line = raw.strip()
        if line in sources:
            stage = line
            continue
        if not line or set(line) <= {"="} or line.startswith("GLSL "):
            continue
        source = sources.get(stage)
        for pattern in _LOG_FORMATS:
            match = pattern.match(line)
            if match and source is not None:
                number = int(match.group("line"))
                block = max(int(match.group("src")), number // LINE_BLOCK)
                if block < len(source.files):
                    where = f"{_shown(source.files[block], root)}:{number - block * LINE_BLOCK}"
                    messages.append(f"{where}: {match.group('msg')}")
                    break
        else:
            where = _shown(source.files[0], root) if source else "shader program"
            messages.append(f"{where}: {line}")
    return messages or [f"shader program: {' '.join(log.split())}"]


def with_prelude(text: str, prelude: str) -> str:
    """`prelude` pasted after the #version line; `#line 2 0` keeps the file's own numbering."""
    version, _, rest = text.partition("\n")
    return f"{version}\n{prelude}\n#line 2 0\n{rest}"


class ShaderLibrary:
    """Compiles programs by variant (its files, or shaders/STEM.vert + shaders/STEM.frag,
    after the variant's prelude, app.gpu.variants) when first asked for, and caches them. A plain
    stem means its generic variant. `compile_ms` records each compile, for the bench.
    `reload()` recompiles every cached program; one that fails keeps its last good version."""

    def __init__(self, ctx: moderngl.Context, root: Path = SHADER_DIR):
        self.ctx = ctx
        self.root = Path(root)
        self.programs: dict[Variant, moderngl.Program] = {}
        self.compile_ms: list[tuple[str, float]] = []

    def program(self, variant: Variant | str) -> moderngl.Program:
        if isinstance(variant, str):
            variant = generic(variant)
        program = self.programs.get(variant)
        if program is None:
            start = time.perf_counter()
            program = self.programs[variant] = self.compile(variant)
            self.compile_ms.append((variant.label, (time.perf_counter() - start) * 1000.0))
        return program

    def compile(self, variant: Variant | str) -> moderngl.Program:
        if isinstance(variant, str):
            variant = generic(variant)
        stem, prelude = variant.stem, variant.prelude()
        borrowed = SHARED_STAGES.get(stem, {}) if not variant.files else \
            dict(zip((stage for stage, _ in STAGES), variant.files, strict=True))
        sources = {stage: preprocess(self.root / borrowed.get(stage, f"{stem}{suffix}"),
                                     self.root)
                   for stage, suffix in STAGES}
        try:
            return self.ctx.program(**{stage: with_prelude(s.text, prelude)
                                       for stage, s in sources.items()})
        except moderngl.Error as error:
            messages = map_log(str(error), sources, self.root)
            raise ShaderError("; ".join(messages)) from None

    def reload(self) -> list[str]:
        """Recompile every cached program; returns the errors of those that kept their old one."""
        errors = []
        for variant, old in list(self.programs.items()):
            try:
                new = self.compile(variant)
            except ShaderError as error:
                errors.append(str(error))
                continue
            old.release()
            self.programs[variant] = new
        return list(dict.fromkeys(errors))  # one broken file fails every variant of it

    def release(self) -> None:
        for program in self.programs.values():
            program.release()
        self.programs.clear()
