"""Draws docs/architecture.svg from pyproject.toml's layers contract: the layers of app/,
highest first, and the path of one picture through them. `make docs` runs it; the suite
checks that the committed picture is what this draws (tests/test_layers.py)."""

from __future__ import annotations

import sys
from pathlib import Path
from xml.sax.saxutils import escape

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "architecture.svg"
WIDTH, ROW, LEFT, TOP = 860, 34, 20, 56
NAMES_PER_LINE = 6  # a layer of many modules takes two lines
# What each layer holds, in a few words (the contract names the packages).
ROLES = {
    "__main__": "python -m app",
    "cli": "texlab COMMAND: one module per command",
    "bench": "texlab bench: the figures and their baselines",
    "ui": "the window: session + key tables, HUD, panel, inspector, tour",
    "studio": "the normal-map studio's model",
    "compare": "what the commands and the window report",
    "techniques": "options as data -> Frame; tolerances beside them",
    "tools": "normal maps, seamless tiling, mip chains, models",
    "lightmap": "the room and the bakers",
    "shading": "shading models: programs, uniforms, numpy stages",
    "cpu": "the two renderers, never importing each other",
    "core": "Frame, Mesh, Material, Sampler...; mesh maths, features, memo",
    "imaging": "numpy images: I/O, mip chains, font, patterns",
    "errors": "exit codes, progress, phases",
}
FLOW = ("key", "Session", "state", "Technique.frame", "Frame", "GpuRenderer | cpu.render",
        "compare.judge")


def layers() -> list[list[str]]:
    contract = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    stack = next(c for c in contract["contracts"] if c["id"] == "layers")["layers"]
    return [[part.strip(" ()") for part in line.replace("|", ":").split(":")] for line in stack]


def _lines(names: list[str]) -> list[str]:
    return [" . ".join(names[i:i + NAMES_PER_LINE])
            for i in range(0, len(names), NAMES_PER_LINE)]


def svg() -> str:
    rows = layers()
    height = TOP + ROW * sum(len(_lines(names)) for names in rows) + 150
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" '
           f'font-family="DejaVu Sans, sans-serif" font-size="12">',
           f'<rect width="{WIDTH}" height="{height}" fill="#1c1e24"/>',
           f'<text x="{LEFT}" y="28" fill="#f0f0f0" font-size="16">app/ in layers: each '
           'imports only from its own layer and those below</text>']
    y = TOP
    for index, names in enumerate(rows):
        lines = _lines(names)
        role = next((ROLES[n] for n in names if n in ROLES), "")
        shade = "#2f3440" if index % 2 else "#363c4a"
        out += [f'<rect x="{LEFT}" y="{y}" width="{WIDTH - 2 * LEFT}" '
                f'height="{ROW * len(lines) - 4}" rx="4" fill="{shade}"/>',
                f'<text x="{WIDTH - LEFT - 10}" y="{y + 20}" fill="#c8c8c8" '
                f'text-anchor="end">{escape(role)}</text>']
        for line in lines:
            out.append(f'<text x="{LEFT + 10}" y="{y + 20}" fill="#ffd966">{escape(line)}</text>')
            y += ROW
    y += 36
    out.append(f'<text x="{LEFT}" y="{y}" fill="#f0f0f0" font-size="14">one picture:</text>')
    x, y = LEFT, y + 34
    for step, name in enumerate(FLOW):
        width = 7 * len(name) + 18
        out += [f'<rect x="{x}" y="{y - 18}" width="{width}" height="26" rx="4" '
                f'fill="#3d6b8c"/>',
                f'<text x="{x + 8}" y="{y}" fill="#ffffff">{escape(name)}</text>']
        x += width
        if step < len(FLOW) - 1:
            out.append(f'<text x="{x + 5}" y="{y}" fill="#ffd966">&#8594;</text>')
            x += 22
    out.append("</svg>")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    OUT.write_text(svg())
    print(f"wrote {OUT.relative_to(ROOT)}", file=sys.stderr)
