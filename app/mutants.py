"""The mutation suite: real bug classes injected into the GPU side, each of which the GPU-vs-CPU
comparison must catch. A comparison that passes a broken renderer proves nothing, so every
mutant here must fail at least one of its states, and the unmutated renderer must pass them
(a state it fails is reported, and proves nothing about a mutant: it is left out of the kill).
`texlab mutants`, `make mutants`; tests/test_mutants.py runs a reduced set.

A mutant is data: an exact snippet of a file under shaders/ and its replacement (the rest of
the tree copied unchanged), or a hook on the sampler or texture set-up, which re-issues the
GL parameters a buggy host program would have passed. Each names the few states that exercise
it, so the suite stays fast. A snippet that no longer occurs exactly once in its file fails
loudly (`check_mutants`), so shader rewrites cannot silently turn mutants into no-ops.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from app.compare import compare_case
from app.core.scene import MAG_FILTERS, ImageTexture, Sampler
from app.errors import UsageError
from app.gpu.glraw import (
    GL_ENUMS,
    GL_TEXTURE_LOD_BIAS,
    GL_TEXTURE_MAG_FILTER,
    GL_TEXTURE_MIN_FILTER,
    GL_TEXTURE_WRAP_S,
    GL_TEXTURE_WRAP_T,
)
from app.gpu.renderer import GpuRenderer
from app.gpu.shaders import SHADER_DIR, ShaderLibrary

# The comparison the mutants must fail: the conformance model, which holds on any conformant
# driver and so is the loosest check the suite must still make strict enough.
DEFAULT_MODEL = "conformance"
SIZE = (96, 96)


@dataclass(frozen=True)
class Mutant:
    """One bug class. `states`: (technique, option values) pairs, each one state: the
    technique's defaults with those values. Exactly one of: `file` + `snippet` +
    `replacement`, `sampler` (Sampler -> {GL parameter: value} re-issued after the sampler
    is made), `texture` (called with the moderngl texture and the ImageTexture after
    upload)."""

    name: str
    bug: str
    states: tuple[tuple[str, dict], ...]
    file: str = ""
    snippet: str = ""
    replacement: str = ""
    sampler: Callable[[Sampler], dict] | None = field(default=None, compare=False)
    texture: Callable | None = field(default=None, compare=False)

    @property
    def where(self) -> str:
        if self.file:
            return self.file
        return "sampler set-up" if self.sampler else "texture upload"


def _swap(a: str, b: str) -> Callable[[str], str]:
    return lambda value: {a: b, b: a}.get(value, value)


def _wraps_swapped(a: str, b: str) -> Callable[[Sampler], dict]:
    swap = _swap(a, b)
    return lambda s: {GL_TEXTURE_WRAP_S: GL_ENUMS[swap(s.wrap_s)],
                      GL_TEXTURE_WRAP_T: GL_ENUMS[swap(s.wrap_t)]}


def _filters_swapped(s: Sampler) -> dict:
    # glSamplerParameteri(MIN, mag) and (MAG, min): a mipmapped filter is no magnification
    # filter, GL refuses it (INVALID_ENUM) and MAG keeps its default, LINEAR.
    mag = s.min_filter if s.min_filter in MAG_FILTERS else "LINEAR"
    return {GL_TEXTURE_MIN_FILTER: GL_ENUMS[s.mag_filter], GL_TEXTURE_MAG_FILTER: GL_ENUMS[mag]}


def _level_one_not_uploaded(gl_texture, texture: ImageTexture) -> None:
    # The upload loop misses level 1 of texlab's own chain: its storage, allocated with the
    # chain, holds zeros (what Mesa gives new storage) instead of the level.
    if texture.levels:
        width, height = texture.levels[0].shape[1], texture.levels[0].shape[0]
        gl_texture.write(bytes(width * height * 4), level=1, alignment=1)


FF_VERT, FF_FRAG = "shaders/fixed_function.vert", "shaders/fixed_function.frag"
TEXENV, BUMP = "shaders/include/texenv.glsl", "shaders/bump.frag"
UNIT_TEXEL = "return unit == 0 ? texture(u_texture0, st) : texture(u_texture1, st);"
UV_SET = "vec2 uv = u_uv_set[unit] == 1 ? in_uv2 : in_uv;"
NEAREST_SCENE = {"filter": "NEAREST", "view": "scene", "texture": "checker"}
TRILINEAR = {"filter": "LINEAR_MIPMAP_LINEAR", "anisotropy": 1}
LEVEL_COLOURS = {"view": "colours", "source": "cpu"}
BUMPED_NORMALS = {"surface": "quad", "view": "normals", "strength": 3}

MUTANTS: tuple[Mutant, ...] = (
    Mutant("half-texel offset", "(u, v) moved by half a texel, as if texel centres were at "
           "integers", (("magnification", {"filter": "NEAREST", "zoom": 8}),
                        ("texture-mapping", NEAREST_SCENE)),
           FF_FRAG, UNIT_TEXEL,
           "vec2 half_texel = 0.5 / vec2(unit == 0 ? textureSize(u_texture0, 0) "
           ": textureSize(u_texture1, 0));\n    st += half_texel;\n    " + UNIT_TEXEL),
    Mutant("v flipped", "v = 1 - v: the image rows uploaded top first",
           (("magnification", {"zoom": 8}), ("texture-mapping", NEAREST_SCENE)),
           FF_VERT, UV_SET, UV_SET + "\n        uv.y = 1.0 - uv.y;"),
    Mutant("REPEAT and MIRRORED_REPEAT swapped", "the two wrap enums exchanged",
           (("seams", {"scene": "wall"}),
            ("texture-mapping", {**NEAREST_SCENE, "wrap": "REPEAT", "scale": 3}),
            ("texture-mapping", {**NEAREST_SCENE, "wrap": "MIRRORED_REPEAT", "scale": 3})),
           sampler=_wraps_swapped("REPEAT", "MIRRORED_REPEAT")),
    Mutant("CLAMP_TO_EDGE and CLAMP_TO_BORDER swapped", "the two clamp enums exchanged",
           (("seams", {"scene": "sphere", "wrap": "CLAMP_TO_EDGE"}),
            ("texture-mapping", {**NEAREST_SCENE, "wrap": "CLAMP_TO_EDGE", "scale": 3}),
            ("texture-mapping", {**NEAREST_SCENE, "wrap": "CLAMP_TO_BORDER", "scale": 3})),
           sampler=_wraps_swapped("CLAMP_TO_EDGE", "CLAMP_TO_BORDER")),
    Mutant("MIN and MAG filter swapped", "GL_TEXTURE_MIN_FILTER given the magnification "
           "filter and the other way round",
           (("minification", {**TRILINEAR, "bias": 0, "mips": "hardware"}),
            ("minification", {"filter": "NEAREST", "bias": 0})),
           sampler=_filters_swapped),
    Mutant("LOD bias sign", "GL_TEXTURE_LOD_BIAS set to -bias",
           (("minification", {**TRILINEAR, "bias": 1, "mips": "hardware"}),
            ("minification", {**TRILINEAR, "bias": -1, "mips": "hardware"})),
           sampler=lambda s: {GL_TEXTURE_LOD_BIAS: -s.lod_bias}),
    Mutant("a missing mip level", "level 1 of texlab's chain never uploaded",
           (("mipmap-levels", {"view": "chain", "source": "cpu"}),
            ("mipmap-levels", {**LEVEL_COLOURS, "size": "200x120"}),
            ("minification", {"mips": "cpu", "filter": "NEAREST_MIPMAP_NEAREST"})),
           texture=_level_one_not_uploaded),
    Mutant("trilinear weight reversed", "the two levels blended with 1 - frac(lambda)",
           (("mipmap-levels", {**LEVEL_COLOURS, "filter": "LINEAR_MIPMAP_LINEAR"}),
            ("minification", {**TRILINEAR, "bias": 0, "mips": "hardware"})),
           FF_FRAG, UNIT_TEXEL,
           # lambda from the derivatives, then the level pair read at integer LODs and
           # blended with the weights exchanged (magnification left as it is)
           "vec2 texels = vec2(unit == 0 ? textureSize(u_texture0, 0) "
           ": textureSize(u_texture1, 0));\n"
           "    vec2 dx = dFdx(st * texels), dy = dFdy(st * texels);\n"
           "    float lambda = 0.5 * log2(max(dot(dx, dx), dot(dy, dy)));\n"
           "    if (lambda > 0.0) {\n"
           "        float lower = floor(lambda), weight = lambda - lower;\n"
           "        vec4 fine = unit == 0 ? textureLod(u_texture0, st, lower) "
           ": textureLod(u_texture1, st, lower);\n"
           "        vec4 coarse = unit == 0 ? textureLod(u_texture0, st, lower + 1.0) "
           ": textureLod(u_texture1, st, lower + 1.0);\n"
           "        return mix(fine, coarse, 1.0 - weight);\n"
           "    }\n    " + UNIT_TEXEL),
    Mutant("sRGB decode applied", "texels decoded from sRGB as if the texture were "
           "GL_SRGB8_ALPHA8", (("magnification", {"zoom": 8}),
                               ("texture-mapping", NEAREST_SCENE),
                               ("blend-modes", {"mode": "REPLACE", "format": "RGBA"})),
           FF_FRAG, UNIT_TEXEL,
           "vec4 stored = unit == 0 ? texture(u_texture0, st) : texture(u_texture1, st);\n"
           "    vec3 c = stored.rgb;\n"
           "    return vec4(mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), "
           "step(0.04045, c)), stored.a);"),
    Mutant("DECAL's alpha", "DECAL of RGBA sets A = Ap As (MODULATE's) instead of Ap",
           (("blend-modes", {"mode": "DECAL", "format": "RGBA", "view": "scene"}),
            ("blend-modes", {"view": "table"})),
           TEXENV, "else if (format == FORMAT_RGBA) color = mix(cp, s.color, s.alpha);",
           "else if (format == FORMAT_RGBA) { color = mix(cp, s.color, s.alpha); "
           "alpha = ap * s.alpha; }"),
    Mutant("BLEND's Cc", "BLEND ignores GL_TEXTURE_ENV_COLOR: C = Cp (1 - Cs) + Cs",
           (("blend-modes", {"mode": "BLEND", "format": "RGB", "view": "scene"}),
            ("blend-modes", {"view": "table", "color": "teal"})),
           TEXENV, "color = cp * (1.0 - s.color) + env_color.rgb * s.color;",
           "color = cp * (1.0 - s.color) + s.color;"),
    Mutant("ADD_SIGNED's offset", "ADD_SIGNED subtracts 0.25, not 0.5",
           (("blend-modes", {"mode": "COMBINE", "recipe": "detail"}),
            ("blend-modes", {"view": "combine"})),
           TEXENV, "return a0 + a1 - 0.5;\n    if (function == FN_INTERPOLATE) return a0 * a2 + "
           "a1 * (1.0 - a2);\n    if (function == FN_SUBTRACT) return a0 - a1;\n    return vec3(",
           "return a0 + a1 - 0.25;\n    if (function == FN_INTERPOLATE) return a0 * a2 + "
           "a1 * (1.0 - a2);\n    if (function == FN_SUBTRACT) return a0 - a1;\n    return vec3("),
    Mutant("DOT3's factor 4", "DOT3 scaled by 2, not 4",
           (("blend-modes", {"mode": "COMBINE", "recipe": "dot3"}),
            ("blend-modes", {"view": "combine"})),
           TEXENV, "vec3(4.0 * dot(a0 - 0.5, a1 - 0.5))", "vec3(2.0 * dot(a0 - 0.5, a1 - 0.5))"),
    Mutant("a COMBINE operand", "ONE_MINUS_SRC_COLOR read as SRC_COLOR",
           (("blend-modes", {"view": "scene", "mode": "COMBINE", "recipe": "custom",
                             "operand": "ONE_MINUS_SRC_COLOR"}),
            ("blend-modes", {"view": "combine"})),
           TEXENV, "if (operand == OP_ONE_MINUS_SRC_COLOR) return 1.0 - value.rgb;",
           "if (operand == OP_ONE_MINUS_SRC_COLOR) return value.rgb;"),
    Mutant("tangent handedness ignored", "B = N x T even where the texture is mirrored (w = -1)",
           (("bump-mapping", {"surface": "torus", "view": "normals", "method": "bump"}),
            ("bump-mapping", {"surface": "torus", "view": "lit", "method": "normal-map"})),
           BUMP, "vec3 B = cross(N, T) * (v_handedness < 0.0 ? -1.0 : 1.0);",
           "vec3 B = cross(N, T);"),
    Mutant("bU and bV swapped", "N' = N + s (bV T + bU B)",
           (("bump-mapping", {**BUMPED_NORMALS, "method": "bump"}),),
           BUMP, "(bu * T + bv * B)", "(bv * T + bu * B)"),
    Mutant("bV sign-flipped", "bV = h(x, y + 1) - h(x, y - 1): v taken as growing downwards",
           (("bump-mapping", {**BUMPED_NORMALS, "method": "bump"}),),
           BUMP, "(bu * T + bv * B)", "(bu * T - bv * B)"),
    Mutant("normal map's green flipped", "a DirectX (green down) normal map read as OpenGL's",
           (("bump-mapping", {**BUMPED_NORMALS, "method": "normal-map"}),),
           BUMP, "vec3 n = texture(u_texture1, uv).xyz * 2.0 - 1.0;",
           "vec3 n = texture(u_texture1, uv).xyz * 2.0 - 1.0;\n        n.y = -n.y;"),
    Mutant("parallax towards the wrong side", "(u, v) shifted away from the eye",
           (("bump-mapping", {**BUMPED_NORMALS, "method": "parallax"}),),
           BUMP, "return uv + view.xy / view.z * (height - 0.5) * u_parallax_depth;",
           "return uv - view.xy / view.z * (height - 0.5) * u_parallax_depth;"),
    Mutant("occlusion marching upwards", "the view ray marched out of the surface",
           (("bump-mapping", {**BUMPED_NORMALS, "method": "occlusion"}),),
           BUMP, "here -= step_uv;", "here += step_uv;"),
    Mutant("lightmap's UV set swapped", "the lightmap read through uv, the textures through uv2",
           (("lightmaps", {"mode": "lightmap"}), ("lightmaps", {"mode": "both"})),
           FF_VERT, UV_SET, "vec2 uv = u_uv_set[unit] == 1 ? in_uv : in_uv2;"),
    Mutant("perspective correction lost", "(u, v) interpolated affinely in every state",
           (("minification", {"filter": "NEAREST", "bias": 0}),
            ("texture-mapping", {**NEAREST_SCENE, "interpolation": "perspective"})),
           FF_VERT, "v_w = u_affine ? gl_Position.w : 1.0;", "v_w = gl_Position.w;"),
)


def _in(shader_dir: Path, file: str) -> Path:
    """A mutant's file ("shaders/x.frag") in the shader folder `shader_dir`."""
    return shader_dir / Path(file).relative_to("shaders")


def check_mutants(shader_dir: Path = SHADER_DIR) -> list[str]:
    """What is wrong with the table, one line each: a snippet that does not occur exactly once
    in its file (a shader rewritten under the mutant), or a state that no longer exists."""
    problems = []
    for mutant in MUTANTS:
        try:
            chosen_states(mutant)
        except (ValueError, UsageError) as error:
            problems.append(str(error))
        if not mutant.file:
            continue
        path = _in(shader_dir, mutant.file)
        count = path.read_text().count(mutant.snippet) if path.exists() else 0
        if count != 1:
            problems.append(f"{mutant.name}: {mutant.file} holds its snippet {count} times, "
                            f"not once: {mutant.snippet.splitlines()[0]!r}")
    return problems


class MutantRenderer(GpuRenderer):
    """The GPU renderer with one mutant in it: shaders from a mutated copy of shaders/, and
    the sampler and texture hooks applied to each object as it is made."""

    def __init__(self, gl, mutant: Mutant, shader_root: Path):
        super().__init__(gl, ShaderLibrary(gl.ctx, shader_root))
        self.mutant = mutant

    def sampler(self, state: Sampler) -> int:
        fresh = state not in self._samplers
        glo = super().sampler(state)
        if fresh and self.mutant.sampler:
            for name, value in self.mutant.sampler(state).items():
                if isinstance(value, float):
                    self.gl.gl.glSamplerParameterf(glo, name, value)
                else:
                    self.gl.gl.glSamplerParameteri(glo, name, value)
        return glo

    def texture(self, texture: ImageTexture):
        fresh = texture.key not in self._textures
        gl_texture = super().texture(texture)
        if fresh and self.mutant.texture:
            self.mutant.texture(gl_texture, texture)
        return gl_texture


def mutated_shaders(mutant: Mutant, folder: Path) -> Path:
    """A copy of shaders/ under `folder` with the mutant's replacement made."""
    root = folder / "shaders"
    shutil.copytree(SHADER_DIR, root)
    if mutant.file:
        path = _in(root, mutant.file)
        text = path.read_text()
        if text.count(mutant.snippet) != 1:
            raise ValueError(f"mutant {mutant.name!r}: its snippet is not in {mutant.file} "
                             "exactly once (see check_mutants)")
        path.write_text(text.replace(mutant.snippet, mutant.replacement))
    return root


def chosen_states(mutant: Mutant, first_only: bool = False):
    """The (technique, state) pairs a mutant runs (only the first for the reduced set): each
    the technique's defaults with the entry's values, which must all matter in that state."""
    from app import techniques

    chosen = []
    for name, overrides in mutant.states[:1] if first_only else mutant.states:
        technique = techniques.get(name)
        state = technique.canonical(technique.state(overrides))
        lost = {k: v for k, v in overrides.items() if state[k] != technique.option(k).parse(v)}
        if lost:
            raise ValueError(f"mutant {mutant.name!r}: {lost} do not matter in that {name} "
                             f"state, so it would not be the one meant")
        chosen.append((technique, state))
    return chosen


@dataclass
class Outcome:
    mutant: Mutant
    states: list[str]  # "technique label"
    failed: list[str]  # of those, the states whose comparison failed: the mutant killed there
    largest_lsb: int = 0  # the furthest a pixel lies outside its interval (conformance)
    skipped: list[str] = field(default_factory=list)  # states this context cannot draw
    unusable: list[str] = field(default_factory=list)  # states the real code fails: not run

    @property
    def killed(self) -> bool:
        return bool(self.failed)

    @property
    def kill_rate(self) -> float:
        return len(self.failed) / len(self.states) if self.states else 0.0

    def summary(self) -> dict:
        return {"mutant": self.mutant.name, "bug": self.mutant.bug, "where": self.mutant.where,
                "states": self.states, "failed": self.failed, "skipped": self.skipped,
                "unusable": self.unusable,
                "killed": self.killed, "kill_rate": self.kill_rate,
                "largest_lsb": self.largest_lsb}


def run(gl, mutants=MUTANTS, size=SIZE, model: str = DEFAULT_MODEL, first_only: bool = False,
        progress: Callable | None = None):
    """(baseline failures, outcomes): the unmutated renderer on every state the mutants use
    (each must pass), then each mutant on its states. `progress(total)`: an object whose
    step(what) is called after each of the `total` runs (app.progress.Progress)."""
    plans = []  # (mutant, the states this context draws, those it cannot)
    baseline = GpuRenderer(gl)
    try:
        for mutant in mutants:
            drawable, skipped = [], []
            for technique, state in chosen_states(mutant, first_only):
                reason = technique.unavailable(state, baseline.features)
                (skipped if reason else drawable).append((technique, state))
            plans.append((mutant, drawable, skipped))
        unique = {_label(t, s): (t, s) for _, plan, _ in plans for t, s in plan}
        step = progress(len(unique) + len(plans)).step if progress else lambda what: None
        baseline_failures = []
        for label, (technique, state) in unique.items():
            if not compare_case(baseline, technique, state, size, None, model).metrics.passed:
                baseline_failures.append(label)
            step(f"unmutated {label}")
    finally:
        baseline.release_all()
    outcomes = []
    for mutant, plan, skipped in plans:
        # A state the real code fails proves nothing about a mutant: it runs on the others.
        usable = [(t, s) for t, s in plan if _label(t, s) not in baseline_failures]
        outcomes.append(_run_one(gl, mutant, usable, size, model))
        outcomes[-1].skipped = [_label(t, s) for t, s in skipped]
        outcomes[-1].unusable = [_label(t, s) for t, s in plan if (t, s) not in usable]
        step(mutant.name)
    return baseline_failures, outcomes


def _run_one(gl, mutant: Mutant, plan, size, model: str) -> Outcome:
    with tempfile.TemporaryDirectory(prefix="texlab-mutant-") as folder:
        renderer = MutantRenderer(gl, mutant, mutated_shaders(mutant, Path(folder)))
        try:
            cases = [compare_case(renderer, t, s, size, None, model) for t, s in plan]
        finally:
            renderer.release_all()
    failed = [_label(t, s) for (t, s), case in zip(plan, cases, strict=True)
              if not case.metrics.passed]
    largest = max((max(case.metrics.max_lsb) for case in cases), default=0)
    return Outcome(mutant, [_label(t, s) for t, s in plan], failed, largest)


def _label(technique, state) -> str:
    from app.techniques.base import state_label

    return f"{technique.name} {state_label(state)}"


def markdown(outcomes: list[Outcome], model: str, renderer_name: str) -> str:
    """The README's kill-rate table."""
    rows = [f"{len(outcomes)} mutants on {renderer_name}, model {model}: "
            f"{sum(o.killed for o in outcomes)} killed.", "",
            "| mutant | the bug | where | states failing / run (kill rate) | furthest "
            "outside | killed |", "|---|---|---|---|---|---|"]
    for o in outcomes:
        unusable = f", {len(o.unusable)} failed unmutated" if o.unusable else ""
        rows.append(f"| {o.mutant.name} | {o.mutant.bug} | `{o.mutant.where}` | "
                    f"{len(o.failed)} / {len(o.states)} ({o.kill_rate:.0%}{unusable}) | "
                    f"{o.largest_lsb} LSB | {'yes' if o.killed else '**no**'} |")
    return "\n".join(rows)
