"""Bench item: the floor. Every showcase state is drawn twice, interleaved: texlab's frame
through its GpuRenderer, and the least GL work that draws the same picture, with the same
meshes, textures and sampler objects (from the renderer's own caches) and the simplest
shader for each draw: `texture(t, uv) * colour` and its kin, written out per draw below.

A draw that no minimal shader covers (a texture environment other than REPLACE or
MODULATE, the procedural pattern, the LOD heat map, bump mapping) is drawn with texlab's
program specialised to its state, the straight-line code of its formula, so the ratio of
such a draw measures the renderer's set-up; the item names those states. texlab's frames
are timed once every state of the frame has its program (frames.settle). Each pair of
pictures (texlab's first frame against the floor's) is checked to agree within the
comparison model. The first frame after a state change, its compiles and llvmpipe's JIT,
is app.bench.switch's.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass

import moderngl
import numpy as np

from app.bench.frames import DEFAULT_SIZE, _framebuffer, _release, settle
from app.bench.timing import finished_ms
from app.core.scene import Combine, Draw, Frame, ImageTexture, Material, TextureEnvironment
from app.gpu.renderer import _intersection, blending, read_rgba, variant_of

# Interleaved pairs per state: as many as fit in PAIR_BUDGET_MS, within these bounds. The
# ratio is the median of the pairs' ratios, which follows the shared machine's load.
MIN_PAIRS, MAX_PAIRS = 5, 25
PAIR_BUDGET_MS = 600.0
TARGET_TECHNIQUE_RATIO = 1.3
TARGET_STATE_RATIO = 2.0
# States whose floor is itself slow: there the ratio, not the frame rate, is the target.
SLOW_FLOOR_MS = 1000.0 / 60.0

VERTEX = """#version 330 core
uniform mat4 u_mvp;
uniform vec4 u_uv_transform[2];
in vec3 in_position;
in vec4 in_color;
in vec2 in_uv;
in vec2 in_uv2;
out vec4 v_color;
out vec2 v_uv[2];
out float v_w;
void main() {
    gl_Position = u_mvp * vec4(in_position, 1.0);
    v_w = AFFINE ? gl_Position.w : 1.0;
    vec2 uv[2] = vec2[](UV0, UV1);
    for (int k = 0; k < 2; ++k)
        v_uv[k] = (uv[k] * u_uv_transform[k].xy + u_uv_transform[k].zw) * v_w;
    v_color = in_color * v_w;
}
"""
FRAGMENT = """#version 330 core
uniform sampler2D u_texture0;
uniform sampler2D u_texture1;
uniform float u_alpha_test;
in vec4 v_color;
in vec2 v_uv[2];
in float v_w;
out vec4 colour;
void main() {
    float unweight = AFFINE ? 1.0 / v_w : 1.0;
    vec4 c = v_color * unweight;
    BODY
    ALPHA_TEST
    colour = c;
}
"""


@dataclass
class FloorDraw:
    """One draw of the floor, everything looked up in advance: a program and vertex array
    of its own, the renderer's textures and samplers, or None to let texlab draw it."""

    draw: Draw
    program: moderngl.Program | None = None
    vertex_array: moderngl.VertexArray | None = None
    textures: tuple = ()


def minimal_body(material: Material) -> str | None:
    """The fragment statements of the simplest shader for a material, or None when it needs
    more than REPLACE and MODULATE of RGB(A) images (and GL_COMBINE MODULATE, scaled)."""
    if not isinstance(material.shading, TextureEnvironment):
        return None
    lines = []
    for index, unit in enumerate(material.units):
        texture, env = unit.texture, unit.env
        if not isinstance(texture, ImageTexture) or texture.base_format not in ("RGB", "RGBA"):
            return None
        texel = f"texture(u_texture{index}, v_uv[{index}] * unweight)"
        if texture.base_format == "RGB":
            texel = f"vec4({texel}.rgb, 1.0)"
        if env.mode == "REPLACE":
            lines.append(f"c = {texel};" if texture.base_format == "RGBA"
                         else f"c = vec4({texel}.rgb, c.a);")
        elif env.mode == "MODULATE":
            lines.append(f"c *= {texel};")
        elif env.mode == "COMBINE" and _plain_modulate(env.combine):
            scale = f"vec4(vec3({env.combine.rgb_scale}), {env.combine.alpha_scale})"
            lines.append(f"c = min(c * {texel} * {scale}, 1.0);")
        else:
            return None
    return "\n    ".join(lines)


def _plain_modulate(combine) -> bool:
    """COMBINE as its defaults: MODULATE of TEXTURE and PREVIOUS (in either order), colour
    and alpha as they are."""
    default = Combine()
    return (combine.rgb, combine.alpha, set(combine.rgb_args[:2]),
            set(combine.alpha_args[:2])) == (default.rgb, default.alpha,
                                             set(default.rgb_args[:2]),
                                             set(default.alpha_args[:2]))


@dataclass
class FloorView:
    """A frame's floor draws, and its insets' (rectangle, view)."""

    frame: Frame
    draws: tuple[FloorDraw, ...]
    insets: tuple = ()

    def all_draws(self) -> list[FloorDraw]:
        return [*self.draws, *(d for _, inset in self.insets for d in inset.all_draws())]


class Floor:
    """The minimal programs of a frame's draws, compiled once per distinct source."""

    def __init__(self, renderer):
        self.renderer = renderer
        self.ctx = renderer.ctx
        self._programs: dict[str, moderngl.Program] = {}
        self._arrays: list[moderngl.VertexArray] = []
        self._buffers: list[moderngl.Buffer] = []

    def prepare(self, frame: Frame) -> FloorView:
        """The floor of `frame`, its textures uploaded (texlab's too: its first frame is
        then timed without them)."""
        draws = []
        for _, draw in frame.drawing_order:  # as GpuRenderer draws them
            for unit in draw.material.units:
                if isinstance(unit.texture, ImageTexture):
                    self.renderer.texture(unit.texture)
            body = minimal_body(draw.material)
            draws.append(FloorDraw(draw) if body is None else self._floor_draw(draw, body))
        insets = tuple((inset.rect, self.prepare(inset.frame)) for inset in frame.insets)
        return FloorView(frame, tuple(draws), insets)

    def _floor_draw(self, draw: Draw, body: str) -> FloorDraw:
        material = draw.material
        affine = "true" if material.interpolation == "affine" else "false"
        uv = [("in_uv2" if unit.uv_set else "in_uv") for unit in material.units]
        uv += ["in_uv"] * (2 - len(uv))
        test = "" if material.alpha_test is None else "if (c.a < u_alpha_test) discard;"
        vertex = (VERTEX.replace("AFFINE", affine).replace("UV0", uv[0])
                  .replace("UV1", uv[1]))
        fragment = (FRAGMENT.replace("AFFINE", affine).replace("BODY", body)
                    .replace("ALPHA_TEST", test))
        key = vertex + fragment
        if key not in self._programs:
            self._programs[key] = self.ctx.program(vertex_shader=vertex,
                                                   fragment_shader=fragment)
        program = self._programs[key]
        mesh = draw.mesh
        fields = (("in_position", mesh.positions), ("in_color", mesh.colors),
                  ("in_uv", mesh.uv), ("in_uv2", mesh.uv2))
        content = []
        for name, array in fields:
            if name in program:
                buffer = self.ctx.buffer(array.tobytes())
                self._buffers.append(buffer)
                content.append((buffer, f"{array.shape[1]}f", name))
        indices = self.ctx.buffer(mesh.indices.tobytes())
        self._buffers.append(indices)
        array = self.ctx.vertex_array(program, content, indices, index_element_size=4)
        self._arrays.append(array)
        transforms = [unit.uv_transform for unit in material.units]
        transforms += [(1.0, 1.0, 0.0, 0.0)] * (2 - len(transforms))
        if "u_uv_transform" in program:  # the compiler may trim the array to the units used
            uniform = program["u_uv_transform"]
            kept = transforms[:uniform.array_length]
            uniform.value = kept if uniform.array_length > 1 else kept[0]
        if "u_alpha_test" in program:
            program["u_alpha_test"].value = material.alpha_test
        for index in range(len(material.units)):
            if f"u_texture{index}" in program:
                program[f"u_texture{index}"].value = index
        textures = tuple((self.renderer.texture(unit.texture),
                          self.renderer.sampler(unit.sampler)) for unit in material.units)
        return FloorDraw(draw, program, array, textures)

    def draw(self, view: FloorView, target, size) -> None:
        """The frame with its minimal programs, as GpuRenderer.draw lays it out."""
        target.use()
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.depth_func = "<"
        self._view(view, target, (0, 0, *size), (0, 0, *size))
        self.ctx.scissor = None

    def _view(self, view: FloorView, target, viewport, scissor) -> None:
        ctx, frame, size = self.ctx, view.frame, viewport[2:]
        ctx.viewport = viewport
        ctx.scissor = scissor
        target.clear(*frame.clear_color, depth=1.0, viewport=scissor)
        for floor_draw in view.draws:
            draw = floor_draw.draw
            if floor_draw.program is None:
                # no minimal shader: the state's own specialised program
                self.renderer._draw(frame, draw, size, variant_of(draw.material))
                continue
            if draw.material.cull_back_faces:
                ctx.enable(moderngl.CULL_FACE)
            else:
                ctx.disable(moderngl.CULL_FACE)
            floor_draw.program["u_mvp"].write(frame.mvp(draw, size).to_bytes())
            for index, (texture, sampler) in enumerate(floor_draw.textures):
                texture.use(location=index)
                self.renderer.gl.gl.glBindSampler(index, sampler)
            with blending(ctx, draw.material):
                floor_draw.vertex_array.render(moderngl.TRIANGLES)
        for (x, y, width, height), inset in view.insets:
            rect = (viewport[0] + x, viewport[1] + y, width, height)
            self._view(inset, target, rect, _intersection(rect, scissor))

    def release(self) -> None:
        for array in self._arrays:
            array.release()
        for buffer in self._buffers:
            buffer.release()
        for program in self._programs.values():
            program.release()
        self._arrays.clear()
        self._buffers.clear()
        self._programs.clear()


def pictures_agree(technique, state, texlab: np.ndarray, floor: np.ndarray) -> bool:
    """Whether the floor drew texlab's picture, by the project's comparison model: the one
    call to change when the model changes."""
    from app.compare import measure, tolerance_for
    from app.cpu.renderer import Reference

    ties = np.zeros(floor.shape[:2], dtype=bool)
    return measure(texlab, Reference(floor, ties), tolerance_for(technique.name, state)).passed


def floor_ratios(renderer, options: dict) -> dict:
    from app.techniques import TECHNIQUES

    size = tuple(options.get("size") or DEFAULT_SIZE)
    techniques = {}
    target = _framebuffer(renderer.ctx, size)
    try:
        for technique in TECHNIQUES:
            renderer.release_all()
            techniques[technique.name] = _technique(renderer, technique, target, size)
    finally:
        _release(target)
    return {"size": list(size), "techniques": techniques,
            "targets": {"technique_median_ratio": TARGET_TECHNIQUE_RATIO,
                        "state_ratio": TARGET_STATE_RATIO}}


def _technique(renderer, technique, target, size) -> dict:
    from app.techniques import Inputs
    from app.techniques.base import state_label

    states = []
    for state in technique.showcase_states():
        if technique.unavailable(state, renderer.features):
            continue  # an OpenGL 3.3 context cannot draw the LOD heat map
        frame = technique.frame(state, Inputs(size, 0.0))
        floor = Floor(renderer)
        try:
            view = floor.prepare(frame)  # uploads the frame's textures

            def texlab_frame(frame=frame):
                renderer.draw(frame, target, size)

            def floor_frame(floor=floor, view=view):
                floor.draw(view, target, size)

            texlab_frame()  # its first frame: what the window shows first
            texlab_picture = read_rgba(target, size)
            settle(renderer, frame, target, size)
            floor_frame()
            floor_picture = read_rgba(target, size)
            texlab_ms, floor_ms = [], []
            ctx = renderer.ctx
            steady = finished_ms(ctx, texlab_frame) + finished_ms(ctx, floor_frame)
            pairs = int(min(MAX_PAIRS, max(MIN_PAIRS, PAIR_BUDGET_MS / steady)))
            for _ in range(pairs):
                texlab_ms.append(finished_ms(renderer.ctx, texlab_frame))
                floor_ms.append(finished_ms(renderer.ctx, floor_frame))
        finally:
            floor.release()
        draws = view.all_draws()
        texlab, minimal = statistics.median(texlab_ms), statistics.median(floor_ms)
        states.append({"state": state_label(state), "texlab_ms": texlab, "floor_ms": minimal,
                       "ratio": statistics.median(a / b for a, b in zip(texlab_ms, floor_ms,
                                                                         strict=True)),
                       "same_picture": pictures_agree(technique, state, texlab_picture,
                                                      floor_picture),
                       "own_program_draws": sum(d.program is None for d in draws),
                       "draws": len(draws)})
    ratios = [s["ratio"] for s in states]
    return {"median_ratio": statistics.median(ratios), "worst_ratio": max(ratios),
            "states": states}


def rows(report: dict) -> list[str]:
    found = []
    size = "x".join(map(str, report["size"]))
    for name, figures in report["techniques"].items():
        worst = max(figures["states"], key=lambda s: s["ratio"])
        found.append(f"| floor, {name} at {size} | texlab / minimal program "
                     f"{figures['median_ratio']:.2f}x median (target <= "
                     f"{TARGET_TECHNIQUE_RATIO}x), worst {worst['ratio']:.2f}x "
                     f"({worst['state']}) | |")
        for state in figures["states"]:
            notes = [] if state["same_picture"] else ["PICTURES DIFFER"]
            if state["own_program_draws"]:
                notes.append(f"the state's specialised program for "
                             f"{state['own_program_draws']} of {state['draws']} draws")
            if state["floor_ms"] > SLOW_FLOOR_MS:
                notes.append("the floor itself is under 60 fps")
            found.append(f"| floor, {name}: {state['state']} | {state['ratio']:.2f}x"
                         f"{'; ' + ', '.join(notes) if notes else ''} | "
                         f"{state['texlab_ms']:.1f} / {state['floor_ms']:.1f} ms |")
    return found
