"""Explain one pixel: the reference's own steps for it, in pipeline order, with numbers.

`trace_pixel` renders the reference with a one-pixel scissor while app.cpu.trace records
(so every number below is one the renderer computed with), and `explain` tells the story:
the draw and triangle that own the pixel centre, the interpolated attributes, the quad and
its derivatives, lambda and the levels, the texels and their weights, each texture
environment stage or the lighting, and the framebuffer's RGBA8. `probe` adds the GPU's
value read back at that pixel, the interval the reference allows there and the verdict.

Pixels are given in picture coordinates (origin top-left, as in any image viewer); the
reference works in GL window coordinates (y up), and each trace says both.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from app.cpu import renderer as cpu
from app.cpu import trace
from app.cpu.sampling import TextureStore
from app.errors import UsageError
from app.shading.bump import Lighting

# The specification sections each step follows (OpenGL 4.6 core, and 2.1 for the texture
# environment), in one place. Where the section's number moved between 4.x revisions and was
# not checked against the 4.6 text, the step names the section by its title.
SPEC = {
    "pixel": "GL 4.6 sec. 14.6.1 (pixel centres at (x + 1/2, y + 1/2)), sec. 14.9.2 (scissor)",
    "triangle": "GL 4.6 'Primitive Clipping', 'Controlling the Viewport', sec. 14.6.1 "
                "basic polygon rasterization (barycentric coordinates, the fill rule)",
    "depth": "GL 4.6 'Depth Buffer Test' (GL_LESS)",
    "attributes": "GL 4.6 sec. 14.6.1 (perspective-correct: barycentrics over w)",
    "lod": "GL 4.6 sec. 8.14.1 scale factor and level of detail (eq. 8.6); the derivatives "
           "of the 2 x 2 quad (GLSL 4.60 'Derivative Functions')",
    "texels": "GL 4.6 sec. 8.14.2 coordinate wrapping and texel selection (table 8.20)",
    "mipmap": "GL 4.6 sec. 8.14.3 mipmapping",
    "anisotropic": "GL 4.6 sec. 8.14.1 (anisotropic filtering), EXT_texture_filter_anisotropic",
    "procedural": "a pattern computed per fragment (shaders/include/procedural.glsl; "
                  "app.cpu.sampling.rings)",
    "texenv": "GL 2.1 sec. 3.8.13 texture environments and functions (tables 3.22, 3.23)",
    "bump": "the lecture's bump mapping: bU = h(x-1, y) - h(x+1, y), bV = h(x, y-1) - h(x, y+1)",
    "lighting": "Blinn-Phong: ka + kd (N.L) + ks (N.H)^s",
    "alpha": "GL 2.1 sec. 4.1.4 alpha test",
    "blend": "GL 4.6 sec. 17.3.6 blending (GL 2.1 sec. 4.1.8): glBlendFunc(GL_SRC_ALPHA, "
             "GL_ONE_MINUS_SRC_ALPHA), after the fragment stage, not glTexEnv",
    "framebuffer": "GL 4.6 sec. 2.3.5.2 float to normalized fixed point: floor(c x 255 + 1/2)",
}


@dataclass
class Step:
    """One step of the story: a title that says the result, the section it follows, the
    lines with the numbers (what a panel shows folded open), and its data for --json."""

    title: str
    spec: str
    lines: list[str] = field(default_factory=list)
    data: dict = field(default_factory=dict)


@dataclass
class Interval:
    low: tuple[int, int, int, int]
    high: tuple[int, int, int, int]
    reason: str


@dataclass
class Trace:
    technique: str
    state: dict
    size: tuple[int, int]
    time: float
    pixel: tuple[int, int]
    model: str
    steps: list[Step]
    reference: tuple[int, int, int, int]
    tie: bool
    gpu: tuple[int, int, int, int] | None = None
    interval: Interval | None = None
    verdict: str | None = None
    footprints: list[dict] = field(default_factory=list)
    facts: dict = field(default_factory=dict)  # lambda, levels, texel addresses per unit

    def as_json(self) -> dict:
        data = asdict(self)
        data["size"], data["pixel"] = list(self.size), list(self.pixel)
        return _plain(data)

    def text(self) -> str:
        lines = [f"texlab probe: {self.technique} pixel ({self.pixel[0]}, {self.pixel[1]}) of "
                 f"{self.size[0]}x{self.size[1]} (picture coordinates, origin top-left), "
                 f"time {self.time:g} s, reference model {self.model}"]
        for number, step in enumerate(self.steps, start=1):
            lines.append(f"\n{number}. {step.title}\n   [{step.spec}]")
            lines += [f"   {line}" for line in step.lines]
        return "\n".join(lines)


def _plain(value):
    """numpy values as JSON's: lists, floats, ints, bools; inf and nan as None."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return None if not np.isfinite(value) else float(value)
    return value


# -- numbers as the lecture writes them ------------------------------------------------------

def v(values, digits: int = 3) -> str:
    """A vector as (0.800, 0.400, 0.200); a scalar as 0.800."""
    values = np.atleast_1d(np.asarray(values, dtype=np.float64))
    parts = [f"{x:.{digits}f}" if np.isfinite(x) else str(x) for x in values]
    return parts[0] if len(parts) == 1 else f"({', '.join(parts)})"


def _bytes(colour) -> tuple[int, ...]:
    return tuple(int(x) for x in np.floor(np.clip(colour, 0.0, 1.0) * 255.0 + 0.5))


# -- tracing -----------------------------------------------------------------------------------

def check_pixel(pixel: tuple[int, int], size: tuple[int, int]) -> None:
    x, y = pixel
    if not (0 <= x < size[0] and 0 <= y < size[1]):
        raise UsageError(f"--pixel must be inside the {size[0]}x{size[1]} picture (x from 0 "
                         f"to {size[0] - 1}, y from 0 to {size[1] - 1}, origin top-left), "
                         f"got {x},{y}")


def trace_pixel(frame, size, pixel, device: cpu.Device,
                textures: TextureStore | None = None):
    """The reference at one pixel (picture coordinates), recorded: (recording, RGBA8, tie).
    `textures`: the textures' levels kept from earlier probes."""
    check_pixel(pixel, size)
    window = (pixel[0], size[1] - 1 - pixel[1])
    with trace.recording() as recording:
        reference = cpu.render(frame, size, device, scissor=(*window, 1, 1), textures=textures)
    return recording, tuple(int(c) for c in reference.image[0, 0]), bool(reference.ties[0, 0])


def explain(recording: trace.Recording, frame, size, pixel) -> tuple[list[Step], list[dict],
                                                                      dict]:
    """The steps of the story, the texture footprints (for the inspector's inset) and the
    facts a test checks against the renderer (lambda, levels, texel addresses)."""
    return _Story(recording, frame, size, pixel).tell()


class _Story:
    def __init__(self, recording, frame, size, pixel):
        self.recording, self.frame, self.size, self.pixel = recording, frame, size, pixel
        self.steps: list[Step] = []
        self.footprints: list[dict] = []
        self.facts: dict = {"units": []}

    # -- where the pixel is: which frame (insets), which draw and fragment ------------------

    def tell(self):
        window = (self.pixel[0], self.size[1] - 1 - self.pixel[1])
        insets, frame, local = (), self.frame, window
        for event in self.recording.events:
            if event.step == "inset" and len(event.where[0]) > len(insets):
                insets = event.where[0]
                frame = frame.insets[insets[-1]].frame
                x, y, _, _ = event.values["rect"]
                local = (local[0] - x, local[1] - y)
        lines = [f"picture pixel ({self.pixel[0]}, {self.pixel[1]}) is window pixel "
                 f"({window[0]}, {window[1]}) (y up), centre ({window[0] + 0.5}, "
                 f"{window[1] + 0.5})"]
        if insets:
            lines.append(f"inside an inset drawn over the picture: its own viewport, where it "
                         f"is window pixel ({local[0]}, {local[1]})")
        self.steps.append(Step(f"pixel ({self.pixel[0]}, {self.pixel[1]})", SPEC["pixel"],
                               lines, {"window": window, "inset": list(insets),
                                       "local": local}))
        self.insets, self.local, self.frame_here = insets, local, frame
        winner = self._winner()
        if winner is None:
            self._no_fragment()
        else:
            self._fragment(*winner)
        self._blends()
        self._framebuffer()
        return self.steps, self.footprints, self.facts

    def _winner(self):
        """(draw, fragment index, depth test event) of the fragment the depth test kept."""
        tests = self.recording.find("depth test", insets=self.insets, draw=None)
        if not tests:
            return None
        test = tests[-1].values
        if not len(test["order"]):
            return None
        order = int(test["order"][0])
        draw, primitive = order >> 32, order & 0xFFFFFFFF
        fragments = self.recording.find("fragments", insets=self.insets, draw=draw)[-1].values
        index = int(np.flatnonzero(fragments["primitive"] == primitive)[0])
        return draw, index, test

    def _no_fragment(self):
        discarded = [e for e in self.recording.find("fragments", insets=self.insets)
                     if len(e.values["x"])]
        lines = ["no triangle of any draw covers this pixel centre (or every fragment was "
                 "discarded): the framebuffer keeps the clear colour",
                 f"glClearColor = {v(self.frame_here.clear_color)}"]
        for event in discarded:
            values = event.values
            lines.append(f"draw {event.where[1]}: {len(values['x'])} fragment(s) here, alpha "
                         f"{v(values['colour'][:, 3])} < the alpha test's "
                         f"{values['alpha_test']}: discarded ({SPEC['alpha']})")
        self.steps.append(Step("no fragment: the clear colour", SPEC["triangle"], lines,
                               {"clear_color": self.frame_here.clear_color}))

    # -- the fragment ------------------------------------------------------------------------

    def _fragment(self, draw_index, fragment, test):
        draw = self.frame_here.draws[draw_index]
        fragments = self.recording.find("fragments", insets=self.insets, draw=draw_index)[-1]
        primitive = int(fragments.values["primitive"][fragment])
        self._triangle(draw_index, draw, primitive, fragments.values["depth"][fragment], test)
        where = (self.insets, draw_index, fragment)
        shading = [e for e in self.recording.events if e.where == where]
        _Shading(self, draw, shading).tell()
        colour = fragments.values["colour"][fragment]
        if fragments.values["alpha_test"] is not None:
            self.steps.append(Step(f"alpha test passes: {colour[3]:.3f} >= "
                                   f"{fragments.values['alpha_test']}", SPEC["alpha"]))

    def _triangle(self, draw_index, draw, primitive, depth, test):
        quads = self.recording.find("quads", insets=self.insets, draw=draw_index)
        vertices = self.recording.find("vertices", insets=self.insets, draw=draw_index)[-1]
        self.columns = vertices.values["columns"]
        quad_event, row = self._quad_of(quads, primitive)
        self.quad = {name: value[row] for name, value in quad_event.values.items()}
        q = self.quad
        corner = draw.mesh.indices[primitive]
        near_cut = bool(np.any(vertices.values["near_cut"][vertices.values["primitive"]
                                                              == primitive]))
        cy, cx = self._in_quad()
        bary, weights = q["barycentric"][cy, cx], q["weights"][cy, cx]
        lines = [f"draw {draw_index} (mesh {draw.mesh.label}), triangle {primitive}: vertices "
                 f"{', '.join(str(int(i)) for i in corner)}",
                 "window corners (x, y, z): " + ", ".join(v(p, 2) for p in q["window"]),
                 f"clip w: {v(q['w'])}",
                 f"clipped: {_clipping(near_cut, q['clipped'])}",
                 f"barycentrics at the centre (window space): (a, b, c) = {v(bary, 4)}",
                 f"depth z = a z0 + b z1 + c z2 = {depth:.6f}"]
        candidates = test["pixel"] == test["pixel"][0]
        if candidates.sum() > 1:
            for rank, (order, z) in enumerate(zip(test["order"][candidates],
                                                  test["depth"][candidates], strict=True)):
                lines.append(f"{'kept' if rank == 0 else 'hidden'}: draw {int(order) >> 32} "
                             f"triangle {int(order) & 0xFFFFFFFF} at depth {z:.6f} "
                             f"({SPEC['depth']})")
        self.steps.append(Step(f"draw {draw_index}, triangle {primitive} covers the centre",
                               SPEC["triangle"], lines,
                               {"draw": draw_index, "triangle": primitive,
                                "barycentric": bary, "depth": depth, "clipped": bool(
                                    near_cut or q["clipped"]), "near_clipped": near_cut}))
        self._attributes(draw, bary, weights)

    def _quad_of(self, quads, primitive):
        for event in quads:
            values = event.values
            for row in np.flatnonzero(values["primitive"] == primitive):
                xs, ys = values["x"][row].ravel(), values["y"][row].ravel()
                if self.local[0] in xs and self.local[1] in ys and \
                        values["covered"][row][self.local[1] - ys[0], self.local[0] - xs[0]]:
                    return event, row
        raise AssertionError("the kept fragment has no quad in the recording")

    def _in_quad(self):
        """(row, column) of the pixel in its quad (row 0 is the quad's bottom)."""
        return self.local[1] - int(self.quad["y"].ravel()[0]), \
            self.local[0] - int(self.quad["x"].ravel()[0])

    def _attributes(self, draw, bary, weights):
        q = self.quad
        perspective = draw.material.interpolation == "perspective"
        cy, cx = self._in_quad()
        lines = []
        if perspective:
            lines += [f"1/w at the corners: {v(1.0 / q['w'], 5)}",
                      f"weights (a/w0, b/w1, c/w2) / (a/w0 + b/w1 + c/w2) = {v(weights, 4)}"]
        else:
            lines.append(f"noperspective: the window-space barycentrics {v(weights, 4)} "
                         "(linear on the screen)")
        vertices = draw.mesh.indices[int(self.steps[-1].data["triangle"])]
        for name, columns in self.columns.items():
            value = q["values"][cy, cx, columns]
            label = name
            if name.startswith("coord"):
                unit = draw.material.units[int(name[5:])]
                scale_u, scale_v, offset_u, offset_v = unit.uv_transform
                uvs = draw.mesh.uv if unit.uv_set == 0 else draw.mesh.uv2
                label = (f"unit {name[5:]} (s, t) = (u, v) x ({scale_u:g}, {scale_v:g}) + "
                         f"({offset_u:g}, {offset_v:g}) (the texture matrix; (u, v) at the "
                         f"corners {', '.join(v(uvs[i], 3) for i in vertices)})")
            lines.append(f"{label}: {v(value, 4)}")
        self.steps.append(Step("interpolated attributes" + (" (perspective-correct)"
                                                            if perspective else " (affine)"),
                               SPEC["attributes"], lines,
                               {"perspective": perspective, "weights": weights,
                                "values": {name: q["values"][cy, cx, c]
                                           for name, c in self.columns.items()}}))

    def _blends(self):
        """Each blended draw that reached the pixel, in the order drawn: its source colour
        over what the framebuffer held (the blended fragment's own shading is not retold)."""
        for event in self.recording.find("blend", insets=self.insets):
            for source, destination, result in zip(event.values["source"],
                                                   event.values["destination"],
                                                   event.values["result"], strict=True):
                alpha = float(np.clip(source[3], 0.0, 1.0))
                self.steps.append(Step(
                    f"draw {event.where[1]} blended over it: {v(result, 4)}", SPEC["blend"],
                    [f"source (Rs, Gs, Bs, As) = {v(source, 4)} (its fragment stage's "
                     f"result, clamped: As = {alpha:.4f})",
                     f"destination (Rd, Gd, Bd, Ad) = {v(destination, 4)} (the stored RGBA8 "
                     "value)",
                     f"source x As + destination x (1 - As) = {v(result, 4)}"],
                    {"draw": event.where[1], "source": source, "destination": destination,
                     "result": result}))

    # -- the framebuffer ----------------------------------------------------------------------

    def _framebuffer(self):
        top = self.recording.find("framebuffer", insets=())[-1].values
        colour, image = top["colour"][0, 0], top["image"][0, 0]
        self.final = tuple(int(c) for c in image)
        self.steps.append(Step(f"framebuffer RGBA8 {self.final}", SPEC["framebuffer"],
                               [f"colour {v(colour, 5)} x 255 = {v(colour * 255, 3)} -> "
                                f"{self.final}"] +
                               (["a tie: the reference cannot say which of two answers a "
                                 "conforming float32 GPU must give here"] if top["ties"][0, 0]
                                else []),
                               {"colour": colour, "rgba8": self.final,
                                "tie": bool(top["ties"][0, 0])}))


class _Shading:
    """The fragment stage's events, in order, as steps."""

    def __init__(self, story: _Story, draw, events):
        self.story, self.draw, self.events = story, draw, events
        self.unit = None
        self.lighting = draw.material.shading
        self.anisotropic = False
        self.in_texture = False

    def add(self, step: Step) -> None:
        self.story.steps.append(step)

    def tell(self):
        for event in self.events:
            handler = getattr(self, "on_" + event.step.replace(" ", "_").replace("-", "_"),
                              None)
            if handler is not None:
                handler(event.values)

    # -- texture units ----------------------------------------------------------------------

    def on_unit(self, e):
        index = int(e["unit"])
        unit = self.draw.material.units[index]
        self.unit = {"unit": index, "st": e["st"][0], "ddx": e["ddx"][0], "ddy": e["ddy"][0],
                     "texels": [], "probes": [], "levels": [], "lambda": None,
                     "texture": unit.texture.key}
        self.story.footprints.append(self.unit)
        self.story.facts["units"].append(self.unit)
        self.unit_record = unit
        self.groups = []

    def on_lambda(self, e):
        self.pending_lambda = e

    def on_texture(self, e):
        self.in_texture = True
        sampler = e["sampler"]
        lines, data = self._lambda(e["ddx"][0], e["ddy"][0], e["size"])
        lines.append(f"clamped to [MIN_LOD {sampler.min_lod:g}, MAX_LOD {sampler.max_lod:g}]: "
                     f"lambda = {e['lod'][0]:.4f}")
        magnified = bool(e["magnified"][0])
        chosen = sampler.mag_filter if magnified else sampler.min_filter
        lines.append(f"lambda {'<=' if magnified else '>'} 0: "
                     f"{'magnified' if magnified else 'minified'}, filter GL_{chosen}")
        self.unit["lambda"] = float(e["lod"][0])
        self.unit["filter"] = chosen
        self.unit["size"] = tuple(int(side) for side in e["size"])
        self.lod_step = Step(f"unit {self.unit['unit']}: lambda = {e['lod'][0]:.3f}, "
                             f"GL_{chosen}", SPEC["lod"], lines,
                             {**data, "lambda": e["lod"][0], "filter": chosen})
        self.add(self.lod_step)

    def _lambda(self, ddx, ddy, size):
        """The lines and data from the quad to lambda before its clamp: the derivatives, rho
        and the range its allowed approximations give, log2 and the bias."""
        lam = self.pending_lambda
        width, height = size
        ux, vx, uy, vy = ddx[0] * width, ddx[1] * height, ddy[0] * width, ddy[1] * height
        rho_x, rho_y = np.hypot(ux, vx), np.hypot(uy, vy)
        rho = float(np.sqrt(lam["rho_squared"][0]))
        mu, mv = max(abs(ux), abs(uy)), max(abs(vx), abs(vy))
        q = self.story.quad
        cy, cx = self.story._in_quad()
        columns = self.story.columns.get(f"coord{self.unit['unit']}")
        lines = []
        if columns is not None:
            at = q["values"][:, :, columns]
            lines.append("the 2 x 2 quad (s, t): bottom-left " + v(at[0, 0], 4) +
                         ", bottom-right " + v(at[0, 1], 4) + ", top-left " + v(at[1, 0], 4) +
                         ", top-right " + v(at[1, 1], 4) +
                         f" (this pixel: {'top' if cy else 'bottom'}-"
                         f"{'right' if cx else 'left'}; uncovered corners are helper pixels)")
        lines += [f"d(s, t)/dx = right - left = {v(ddx, 5)}, d(s, t)/dy = top - bottom = "
                  f"{v(ddy, 5)}",
                  f"in texels of the {width} x {height} base level: (du/dx, dv/dx) = "
                  f"{v((ux, vx), 4)}, (du/dy, dv/dy) = {v((uy, vy), 4)}",
                  f"rho = max(|d/dx|, |d/dy|) = max({rho_x:.4f}, {rho_y:.4f}) = {rho:.4f}",
                  f"allowed approximations: max(mu, mv) <= f <= mu + mv: rho in "
                  f"[{max(mu, mv):.4f}, {mu + mv:.4f}], lambda in "
                  f"[{_log2(max(mu, mv))}, {_log2(mu + mv)}]",
                  f"lambda_base = {'0.5 fast_log2(rho^2)' if lam['fast_log2'] else 'log2(rho)'}"
                  f" = {lam['log2_rho'][0]:.4f}",
                  f"+ bias {float(lam['bias']):g} (GL_TEXTURE_LOD_BIAS, clamped to "
                  f"+-MAX_TEXTURE_LOD_BIAS) = {lam['log2_rho'][0] + lam['bias']:.4f}"]
        return lines, {"rho": rho, "rho_range": (max(mu, mv), mu + mv),
                       "lambda_base": lam["log2_rho"][0], "bias": lam["bias"],
                       "ddx_texels": (ux, vx), "ddy_texels": (uy, vy)}

    def on_mipmap_nearest(self, e):
        if self.anisotropic:
            return
        level = int(e["level"][0])
        self.lod_step.lines.append(f"*_MIPMAP_NEAREST: level d = ceil(lambda + 1/2) - 1 = "
                                   f"{level} (of 0 to {e['last']})")
        self.lod_step.data["levels"] = [level]

    def on_mipmap_linear(self, e):
        if self.anisotropic:
            return
        level, fraction = int(e["level"][0]), float(e["fraction"][0])
        second = min(level + 1, int(e["last"]))
        self.lod_step.lines.append(f"*_MIPMAP_LINEAR: levels d1 = floor(lambda) = {level}, "
                                   f"d2 = {second}; weight frac(lambda) = {fraction:.4f}")
        self.lod_step.data["levels"] = [level, second]
        self.lod_step.data["trilinear_weight"] = fraction

    def on_incomplete(self, e):
        self.add(Step("incomplete texture: (0, 0, 0, 1)", SPEC["mipmap"],
                      ["a mipmap filter on a texture without its levels: the texture is "
                       "incomplete, and sampling returns (0, 0, 0, 1)"]))

    def on_level(self, e):
        self.level = e

    def _texel_addresses(self, level, i_list, j_list, weights):
        """The texels one filter call read (per sample: one, or each anisotropic probe),
        with their weights in it; the trilinear blend and the probes' average scale them
        later, so that in the end each weight is the texel's share of the unit's value."""
        if self.unit is None:
            return
        group = []
        for row in range(len(i_list[0])):
            for i, j, weight in zip(i_list, j_list, weights, strict=True):
                group.append((row, {"level": level, "i": int(i[row]), "j": int(j[row]),
                                    "weight": float(weight[row])}))
        self.groups.append(group)
        self.unit["texels"] += [texel for _, texel in group]

    def _scale_groups(self, groups, factor_of_row):
        for group in groups:
            for row, texel in group:
                texel["weight"] *= float(factor_of_row(row))

    def on_nearest(self, e):
        level = int(self.level["level"])
        width, height = self.level["size"]
        self._texel_addresses(level, [e["i"]], [e["j"]], [np.ones(len(e["i"]))])
        if self._quiet():
            return
        sampler = self._sampler()
        texel = e["texels"][:, 0]
        lines = [f"level {level} ({width} x {height}): (u, v) = (s w, t h) = "
                 f"{v((e['u'][0], e['v'][0]), 4)}",
                 f"i = wrap_{sampler.wrap_s}(floor(u) = {int(np.floor(e['u'][0]))}) = "
                 f"{int(e['i'][0])}, j = wrap_{sampler.wrap_t}(floor(v) = "
                 f"{int(np.floor(e['v'][0]))}) = {int(e['j'][0])}",
                 f"texel [{int(e['i'][0])}, {int(e['j'][0])}] = {_rgba8(texel)}"]
        self.add(Step(f"level {level}: GL_NEAREST texel [{int(e['i'][0])}, "
                      f"{int(e['j'][0])}] = {_rgba8(texel)}", SPEC["texels"], lines,
                      {"level": level, "i": int(e["i"][0]), "j": int(e["j"][0]),
                       "texel": texel}))

    def on_bilinear(self, e):
        level = int(self.level["level"])
        alpha, beta = e["alpha"], e["beta"]
        weights = [(1 - alpha) * (1 - beta), alpha * (1 - beta), (1 - alpha) * beta,
                   alpha * beta]
        (i0, i1), (j0, j1) = e["i"], e["j"]
        self._texel_addresses(level, [i0, i1, i0, i1], [j0, j0, j1, j1], weights)
        self.bilinear = e
        self.bilinear_weights = [w[0] for w in weights]
        self.weights8 = None

    def on_8_bit_weights(self, e):
        self.weights8 = e

    def on_bilinear_result(self, e):
        if self._quiet():
            return
        b, level = self.bilinear, int(self.level["level"])
        width, height = self.level["size"]
        sampler = self._sampler()
        (i0, i1), (j0, j1) = (int(b["i"][0][0]), int(b["i"][1][0])), \
            (int(b["j"][0][0]), int(b["j"][1][0]))
        x0, y0 = int(b["x0"][0]), int(b["y0"][0])
        lines = [f"level {level} ({width} x {height}): (u, v) = (s w, t h) = "
                 f"{v((b['u'][0], b['v'][0]), 4)}",
                 f"u - 1/2 = {b['u'][0] - 0.5:.4f}: i0 = floor = {x0}, alpha = frac = "
                 f"{b['alpha'][0]:.4f}; v - 1/2 = {b['v'][0] - 0.5:.4f}: j0 = {y0}, beta = "
                 f"{b['beta'][0]:.4f}",
                 f"wrapped ({sampler.wrap_s}, {sampler.wrap_t}): i0, i1 = {x0}, {x0 + 1} -> "
                 f"{i0}, {i1}; j0, j1 = {y0}, {y0 + 1} -> {j0}, {j1}"]
        names = ((i0, j0), (i1, j0), (i0, j1), (i1, j1))
        factors = ("(1-a)(1-b)", "a(1-b)", "(1-a)b", "ab")
        for (i, j), factor, weight, texel in zip(names, factors, self.bilinear_weights,
                                                 b["texels"], strict=True):
            lines.append(f"texel [{i}, {j}] = {_rgba8(texel[:, 0])} x {factor} = {weight:.4f}")
        if e["fixed_point"] and self.weights8 is not None:
            lines.append(f"llvmpipe model: 8-bit weights alpha x 256 = "
                         f"{int(self.weights8['alpha256'][0])}, beta x 256 = "
                         f"{int(self.weights8['beta256'][0])}; each lerp rounded to 8 bits")
        result = e["texels"][:, 0]
        lines.append(f"filtered: {v(result / 255.0)} (x 255 = {v(result, 2)})")
        self.add(Step(f"level {level}: GL_LINEAR of texels [{i0}..{i1}, {j0}..{j1}] = "
                      f"{v(result / 255.0)}", SPEC["texels"], lines,
                      {"level": level, "i": (i0, i1), "j": (j0, j1),
                       "weights": self.bilinear_weights, "texels": b["texels"][:, :, 0],
                       "filtered": result / 255.0}))

    def on_trilinear(self, e):
        if self.unit is not None and len(self.groups) >= 2:
            fraction = e["weight"]
            self._scale_groups(self.groups[-2:-1], lambda row: 1.0 - fraction[row])
            self._scale_groups(self.groups[-1:], lambda row: fraction[row])
            self.groups = self.groups[:-2] + [self.groups[-2] + self.groups[-1]]
        if self._quiet():
            return
        weight = float(e["weight"][0])
        first, second, blend = e["first"][:, 0], e["second"][:, 0], e["texels"][:, 0]
        self.add(Step(f"trilinear blend = {v(blend / 255.0)}", SPEC["mipmap"],
                      [f"tau = (1 - f) tau(d1) + f tau(d2) = (1 - {weight:.4f}) "
                       f"{v(first / 255.0)} + {weight:.4f} {v(second / 255.0)} = "
                       f"{v(blend / 255.0)}"] +
                      (["llvmpipe model: the weight truncated to 8 bits, the lerp rounded"]
                       if e["fixed_point"] else []),
                      {"weight": weight, "first": first / 255.0, "second": second / 255.0,
                       "blended": blend / 255.0}))

    def on_anisotropic(self, e):
        self.anisotropic = True
        self.aniso = e
        self.groups = []

    def on_probes(self, e):
        self.anisotropic = False
        a = self.aniso
        self._scale_groups(self.groups, lambda row: e["weight"][row])
        count = int(a["probes"][0])
        lines = [f"N = min(ceil(Pmax / Pmin), max anisotropy {a['anisotropy']:g}) = {count} "
                 f"probes along the longer axis {v(a['axis'][0], 5)} (in s, t)",
                 f"each a trilinear sample at lambda' = log2(Pmax / N) + bias = "
                 f"{a['lod'][0]:.4f}, weight 1/N = {1.0 / count:.4f}"]
        for k in range(count):
            lines.append(f"probe {k + 1}: (s, t) = {v(e['st'][k], 5)} -> {v(e['colour'][k])}")
            self.unit["probes"].append({"st": e["st"][k], "weight": 1.0 / count})
        lines.append(f"average: {v(e['average'][0])}")
        self.unit["lambda_anisotropic"] = float(a["lod"][0])
        self.add(Step(f"anisotropic: {count} probes, average {v(e['average'][0])}",
                      SPEC["anisotropic"], lines,
                      {"probes": count, "lambda": a["lod"][0], "positions": e["st"][:count],
                       "colours": e["colour"][:count], "average": e["average"][0]}))

    def on_sampled(self, e):
        self.in_texture = False
        self.unit["value"] = e["colour"][0]

    def on_procedural(self, e):
        sampler = e["sampler"]
        self.add(Step(f"unit {self.unit['unit']}: pattern {e['pattern']} = "
                      f"{v(e['colour'][0])}", SPEC["procedural"],
                      [f"(s, t) = {v(e['st'][0], 4)} wrapped ({sampler.wrap_s}, "
                       f"{sampler.wrap_t}) = {v(e['wrapped'][0], 4)}",
                       f"the {e['pattern']} pattern there: {v(e['colour'][0])}"],
                      {"st": e["st"][0], "wrapped": e["wrapped"][0], "colour": e["colour"][0]}))

    def _quiet(self) -> bool:
        """Texel fetches told elsewhere: the anisotropic probes (their own step) and the bump
        shader's height samples (the bump step lists them)."""
        return self.anisotropic or (isinstance(self.draw.material.shading, Lighting)
                                    and not self.in_texture)

    def _sampler(self):
        return self.unit_record.sampler

    # -- the texture environment ---------------------------------------------------------------

    def on_texenv(self, e):
        self.add(_texenv_step(e))

    def on_combine(self, e):
        self.add(_combine_step(e))

    def on_fixed_function(self, e):
        if e["undefined"][0]:
            self.add(Step("undefined by the tables: texlab's magenta stripes", SPEC["texenv"],
                          ["GL 2.1 leaves DECAL of this base format undefined"]))

    def on_lod_colour(self, e):
        lo, hi = e["range"]
        lines, data = self._lambda(self.unit["ddx"], self.unit["ddy"],
                                   self.pending_lambda["size"])
        self.unit["lambda"] = float(e["lod"][0])
        lines.append(f"lambda' (textureQueryLod's y, before the MIN_LOD/MAX_LOD clamp) = "
                     f"{e['lod'][0]:.4f} through the heat map's ramp over [{lo:g}, {hi:g}] = "
                     f"{v(e['colour'][0])}")
        self.add(Step(f"textureQueryLod: lambda' {e['lod'][0]:.3f} as a colour "
                      f"{v(e['colour'][0])}", SPEC["lod"], lines,
                      {**data, "lambda": e["lod"][0], "colour": e["colour"][0]}))

    # -- bump mapping -------------------------------------------------------------------------

    def on_tangent_frame(self, e):
        self.add(Step("tangent frame", SPEC["bump"],
                      [f"N = {v(e['n'][0])}, T = {v(e['t'][0])} (Gram-Schmidt against N), "
                       f"B = w (N x T) = {v(e['b'][0])}",
                       f"V (to the eye) = {v(e['v'][0])}, in tangent space {v(e['view'][0])}",
                       f"(u, v) = {v(e['uv'][0], 4)}"],
                      {"N": e["n"][0], "T": e["t"][0], "B": e["b"][0], "V": e["v"][0]}))

    def on_parallax(self, e):
        self.add(Step(f"parallax: (u, v) shifted to {v(e['shifted'][0], 4)}", SPEC["bump"],
                      [f"height h = {e['height'][0]:.4f} at {v(e['uv'][0], 4)}",
                       f"(u, v) + V.xy / V.z x (h - 1/2) x depth {e['depth']:g} = "
                       f"{v(e['uv'][0], 4)} + {v(e['view'][0][:2] / e['view'][0][2], 4)} x "
                       f"{(e['height'][0] - 0.5) * e['depth']:.5f} = {v(e['shifted'][0], 4)}"],
                      {"uv": e["uv"][0], "height": e["height"][0], "shifted": e["shifted"][0]}))

    def on_occlusion(self, e):
        layers = int(round(float(e["layers"][0])))
        self.add(Step(f"parallax occlusion: {layers} of {e['of']} layers marched, (u, v) = "
                      f"{v(e['shifted'][0], 4)}", SPEC["bump"],
                      [f"step per layer {v(e['step'][0], 5)} from {v(e['uv'][0], 4)}",
                       f"below the surface after {layers} layers, between "
                       f"{v(e['before'][0], 4)} and {v(e['after'][0], 4)}",
                       f"crossing interpolated with weight {e['weight'][0]:.4f}: "
                       f"{v(e['shifted'][0], 4)}"],
                      {"layers": layers, "shifted": e["shifted"][0]}))

    def on_bump(self, e):
        left, right, below, above = (h[0] for h in e["heights"])
        du, dv = e["texel"]
        uv = e["uv"][0]
        self.add(Step(f"bump: bU = {e['bu'][0]:.4f}, bV = {e['bv'][0]:.4f}", SPEC["bump"],
                      [f"heights one texel apart around (u, v) = {v(uv, 4)}: h(x-1) = "
                       f"{left:.4f}, h(x+1) = {right:.4f}, h(y-1) = {below:.4f}, h(y+1) = "
                       f"{above:.4f} (du = {du:.5f}, dv = {dv:.5f})",
                       f"bU = h(x-1, y) - h(x+1, y) = {e['bu'][0]:.4f}, bV = h(x, y-1) - "
                       f"h(x, y+1) = {e['bv'][0]:.4f}",
                       f"N' = normalize(N + {e['strength']:g} (bU T + bV B)) = "
                       f"{v(e['normal'][0])}"],
                      {"heights": (left, right, below, above), "bU": e["bu"][0],
                       "bV": e["bv"][0], "N'": e["normal"][0]}))

    def on_normal_map(self, e):
        self.add(Step(f"normal map: N' = {v(e['normal'][0])}", SPEC["bump"],
                      [f"n = texel x 2 - 1 = {v(e['mapped'][0])} at {v(e['uv'][0], 4)}",
                       f"N' = normalize(T n.x + B n.y + N n.z) = {v(e['normal'][0])}"],
                      {"n": e["mapped"][0], "N'": e["normal"][0]}))

    def on_normal_as_colour(self, e):
        normal = e["normal"][0]
        self.add(Step("the normal as a colour", SPEC["bump"],
                      [f"N' x 0.5 + 0.5 = {v(normal)} x 0.5 + 0.5 = {v(normal * 0.5 + 0.5)}"]))

    def on_blinn_phong(self, e):
        lit = e["lighting"]
        normal, light, half = e["normal"][0], e["light"][0], e["half"][0]
        albedo = np.broadcast_to(e["albedo"], (1, 3))[0] if np.ndim(e["albedo"]) < 2 \
            else e["albedo"][0]
        n_l, n_h = float(e["n_dot_l"][0]), float(e["n_dot_h_power"][0])
        ambient, diffuse = albedo * lit.ambient, albedo * lit.diffuse * n_l
        specular = lit.specular * n_h
        self.add(Step(f"Blinn-Phong = {v(e['colour'][0])}", SPEC["lighting"],
                      [f"N' = {v(normal)}, L = {v(light)}, H = normalize(L + V) = {v(half)}",
                       f"ambient ka albedo = {lit.ambient:g} x {v(albedo)} = {v(ambient)}",
                       f"diffuse kd (N.L) albedo = {lit.diffuse:g} x {n_l:.4f} x {v(albedo)} "
                       f"= {v(diffuse)}",
                       f"specular ks (N.H)^{lit.shininess:g} = {lit.specular:g} x {n_h:.4f} = "
                       f"{specular:.4f}" + ("" if n_l > 0 else " (the light is behind: 0)"),
                       f"sum = {v(e['colour'][0])}, clamped to [0, 1]"],
                      {"N'": normal, "L": light, "H": half, "N.L": n_l,
                       "(N.H)^s": n_h, "ambient": ambient, "diffuse": diffuse,
                       "specular": specular, "colour": e["colour"][0]}))


def _clipping(near_cut: bool, clipped: bool) -> str:
    if near_cut:
        return "yes, by the near plane (z_c >= -w_c): this is one of the pieces"
    if clipped:
        return "yes: it reaches outside the viewport, so the GPU clips it (edges re-snapped)"
    return "no"


def _log2(x: float) -> str:
    return f"{np.log2(x):.4f}" if x > 0 else "-inf"


def _rgba8(planes) -> str:
    """Texel values 0..255 as the integers they are."""
    return "(" + ", ".join(str(int(round(float(x)))) for x in planes) + ")"


# -- the texture environment, with its numbers --------------------------------------------------

_COLOUR_FORMULAS = {
    "REPLACE": ("C = Cs", lambda cp, cs, cc: cs),
    "MODULATE": ("C = Cp * Cs", lambda cp, cs, cc: cp * cs),
    "DECAL": ("C = Cp (1 - As) + Cs As", None),
    "BLEND": ("C = Cp (1 - Cs) + Cc Cs", None),
    "ADD": ("C = Cp + Cs", lambda cp, cs, cc: cp + cs),
}


def _texenv_step(e) -> Step:
    mode, base = e["mode"], e["format"]
    cp, ap, cs, as_ = e["cp"][0], float(e["ap"][0]), e["cs"][0], float(e["as_"][0])
    cc, ac = np.asarray(e["cc"]), float(e["ac"])
    result = e["result"][0]
    lines = [f"base format {base}: Cs = {v(cs)}, As = {as_:.3f}; Cp = {v(cp)}, Ap = {ap:.3f}"]
    if e["undefined"][0]:
        lines.append(f"{mode} of a {base} texture is undefined in GL 2.1's tables")
    elif mode == "MODULATE":
        lines.append(f"C = Cp * Cs = {v(cp)} * {v(cs)} = {v(result[:3])}" if e["has_color"]
                     else f"C = Cp = {v(cp)} (no colour in {base})")
        lines.append(f"A = Ap * As = {ap:.3f} * {as_:.3f} = {result[3]:.3f}" if e["has_alpha"]
                     else f"A = Ap = {ap:.3f}")
    elif mode == "REPLACE":
        lines.append(f"C = Cs = {v(cs)}" if e["has_color"] else f"C = Cp = {v(cp)}")
        lines.append(f"A = As = {as_:.3f}" if e["has_alpha"] else f"A = Ap = {ap:.3f}")
    elif mode == "DECAL":
        if base == "RGB":
            lines.append(f"C = Cs = {v(cs)}")
        else:
            lines.append(f"C = Cp (1 - As) + Cs As = {v(cp)} x {1 - as_:.3f} + {v(cs)} x "
                         f"{as_:.3f} = {v(result[:3])}")
        lines.append(f"A = Ap = {ap:.3f}")
    elif mode == "BLEND":
        lines.append(f"C = Cp (1 - Cs) + Cc Cs = {v(cp)} x {v(1 - cs)} + {v(cc)} x {v(cs)} = "
                     f"{v(result[:3])}" if e["has_color"] else f"C = Cp = {v(cp)}")
        lines.append(f"A = Ap (1 - As) + Ac As = {ap:.3f} x {1 - as_:.3f} + {ac:.3f} x "
                     f"{as_:.3f} = {result[3]:.3f}" if base == "INTENSITY" else
                     f"A = Ap * As = {ap:.3f} * {as_:.3f} = {result[3]:.3f}" if e["has_alpha"]
                     else f"A = Ap = {ap:.3f}")
    elif mode == "ADD":
        lines.append(f"C = Cp + Cs = {v(cp)} + {v(cs)} = {v(result[:3])} (clamped)"
                     if e["has_color"] else f"C = Cp = {v(cp)}")
        lines.append(f"A = Ap + As = {ap:.3f} + {as_:.3f} = {result[3]:.3f}" if
                     base == "INTENSITY" else f"A = Ap * As = {ap:.3f} * {as_:.3f} = "
                     f"{result[3]:.3f}" if e["has_alpha"] else f"A = Ap = {ap:.3f}")
    return Step(f"unit {e['unit']}: GL_TEXTURE_ENV_MODE = GL_{mode}: {v(result)}",
                SPEC["texenv"], lines, {"mode": mode, "format": base, "Cp": cp, "Ap": ap,
                                        "Cs": cs, "As": as_, "result": result})


def _combine_step(e) -> Step:
    settings = e["settings"]
    result = e["result"][0]
    lines = []
    used = {"REPLACE": 1, "INTERPOLATE": 3}  # the other functions read two arguments
    for k, (arg, value) in enumerate(zip(settings.rgb_args, e["rgb_args"], strict=False)):
        if k < used.get(settings.rgb, 2):
            lines.append(f"Arg{k} RGB = {arg.operand}({arg.source}) = {v(value[0])}")
    for k, (arg, value) in enumerate(zip(settings.alpha_args, e["alpha_args"], strict=False)):
        if k < used.get(settings.alpha, 2):
            lines.append(f"Arg{k} A = {arg.operand}({arg.source}) = {v(value[0])}")
    rgb_formula = {"REPLACE": "Arg0", "MODULATE": "Arg0 Arg1", "ADD": "Arg0 + Arg1",
                   "ADD_SIGNED": "Arg0 + Arg1 - 0.5", "INTERPOLATE": "Arg0 Arg2 + Arg1 (1 - Arg2)",
                   "SUBTRACT": "Arg0 - Arg1", "DOT3_RGB": "4 sum (Arg0 - 0.5)(Arg1 - 0.5)",
                   "DOT3_RGBA": "4 sum (Arg0 - 0.5)(Arg1 - 0.5)"}
    lines.append(f"GL_COMBINE_RGB = {settings.rgb}: C = ({rgb_formula[settings.rgb]}) x "
                 f"GL_RGB_SCALE {settings.rgb_scale:g} = {v(e['rgb'][0])} x "
                 f"{settings.rgb_scale:g} -> {v(result[:3])} (clamped)")
    lines.append(f"GL_COMBINE_ALPHA = {settings.alpha}: A = "
                 f"({rgb_formula.get(settings.alpha, settings.alpha)}) x GL_ALPHA_SCALE "
                 f"{settings.alpha_scale:g} = {float(np.ravel(e['alpha'])[0]):.3f} x "
                 f"{settings.alpha_scale:g} -> {result[3]:.3f}")
    return Step(f"unit {e['unit']}: GL_COMBINE {settings.rgb} / {settings.alpha}: {v(result)}",
                SPEC["texenv"], lines, {"rgb": settings.rgb, "alpha": settings.alpha,
                                        "result": result})


# -- the verdict --------------------------------------------------------------------------------

def pixel_interval(technique: str, state: dict, model: str, reference, tie: bool, frame=None,
                   size=None, pixel=None, device=None) -> Interval:
    """The values a conforming GPU may give at this pixel, as `texlab compare --model` judges
    it: under "conformance" the pixel's own interval (app.core.conformance, the reference drawn
    with the specification's minimum precision through the same one-pixel scissor); under
    "spec" or "llvmpipe", and for the states compare judges statistically (anisotropy,
    perturbed normals), the technique's declared tolerance around the reference (one step
    wider at a tie)."""
    from app.compare import MODELS, judged_statistically, tolerance_for

    if MODELS[model].intervals and frame is not None and \
            not judged_statistically(frame, device.max_anisotropy):
        return _conformance_interval(frame, size, pixel, device)
    tolerance = tolerance_for(technique, state, "spec" if MODELS[model].intervals else model)
    spread = tolerance.max_lsb + (1 if tie else 0)
    low = tuple(max(0, c - spread) for c in reference)
    high = tuple(min(255, c + spread) for c in reference)
    scope = (" (a statistical rule: the picture as a whole is judged by its shares within 1 "
             "and 2 LSB and its PSNR)" if tolerance.statistical else "")
    tie_note = " (a tie: one more step)" if tie else ""
    return Interval(low, high, f"reference +- {spread} LSB{tie_note}: {tolerance.reason}"
                    f"{scope}")


def _conformance_interval(frame, size, pixel, device: cpu.Device) -> Interval:
    from dataclasses import replace

    from app.core import conformance

    window = (pixel[0], size[1] - 1 - pixel[1])
    bounds = cpu.render(frame, size, replace(device, precision=conformance.SPEC_MINIMUM),
                        scissor=(*window, 1, 1))
    low, high = (tuple(int(c) for c in part[0, 0]) for part in (bounds.lo, bounds.hi))
    said = (" (unconstrained: wider than "
            f"{conformance.UNCONSTRAINED_LSB} steps, counted against the technique's cap)"
            if bounds.unconstrained[0, 0] else "")
    return Interval(low, high, "the conformance interval: every value an implementation "
                    f"within the specification's freedom may give here ("
                    f"{conformance.SPEC_MINIMUM.doc}){said}")


def verdict(gpu, interval: Interval) -> str:
    inside = all(lo <= g <= hi for g, lo, hi in zip(gpu, interval.low, interval.high,
                                                   strict=True))
    return "pass" if inside else "fail"


def probe_frame(frame, size, pixel, device, technique: str, state: dict, model: str,
                time: float = 0.0, gpu_image: np.ndarray | None = None,
                textures: TextureStore | None = None) -> Trace:
    """The whole trace of a pixel of `frame`; with the GPU's picture, its value, the interval
    and the verdict too."""
    recording, reference, tie = trace_pixel(frame, size, pixel, device, textures)
    steps, footprints, facts = explain(recording, frame, size, pixel)
    result = Trace(technique, dict(state), tuple(size), time, tuple(pixel), model, steps,
                   reference, tie, footprints=footprints, facts=facts)
    if gpu_image is not None:
        gpu = tuple(int(c) for c in gpu_image[pixel[1], pixel[0]])
        result.gpu = gpu
        result.interval = pixel_interval(technique, state, model, reference, tie, frame, size,
                                         pixel, device)
        result.verdict = verdict(gpu, result.interval)
        result.steps.append(Step(f"GPU {gpu}: {result.verdict.upper()}", "texlab's check",
                                 [f"reference {reference}, GPU {gpu} read back at the same "
                                  f"pixel", f"allowed: {result.interval.low} to "
                                  f"{result.interval.high}", result.interval.reason],
                                 {"gpu": gpu, "low": result.interval.low,
                                  "high": result.interval.high}))
    return result
