"""`texlab fingerprint`: what the current driver does where the specification leaves it free,
measured with small probe renders (64 x 64, float32 render target, so filtered values come
back unrounded), and written as a driver card the conformance model narrows its intervals
with (app.core.conformance: `--model profile`).

Each probe draws texel coordinates that are an exact function of the pixel centre
(shaders/fingerprint.frag), so the answer it expects is known in float64:

- weights: bilinear between texels 0 and 255 at 4,096 sub-texel positions, and the trilinear
  weight at 4,096 explicit LOD fractions: which quantisation (bits, rounding, an 8-bit lerp
  or a float one) reproduces every value;
- level choice: NEAREST_MIPMAP_NEAREST across lambda = 1/2, the boundary and its side;
- lambda: levels of alternating 0 / 255 (red) and 32 x level (green) give lambda per pixel;
  from it rho at 45 degrees against rho along an axis (exact, max(mu, mv) or mu + mv), the
  log2 error, per-quad or per-pixel derivatives (du/dx changing from row to row), and the
  anisotropic lookup's level, which implies its probe count;
- rasterisation: a square with its edges on pixel centres (which edges own them, and whether
  its diagonal gives each centre to exactly one triangle), and left edges a little right of a
  centre (how far a vertex may move before the centre changes sides: the sub-pixel grid);
- glGenerateMipmap: level 1 of a random 8 x 8 against the candidate 2 x 2 filters.
"""

from __future__ import annotations

import math
from dataclasses import replace

import moderngl
import numpy as np

from app.core.conformance import SPEC_MINIMUM, Precision, card
from app.core.scene import Sampler
from app.gpu.shaders import ShaderLibrary

VIEW = 64  # the probe target's side: a power of two keeps window coordinates exact
RAMP = VIEW * VIEW  # probes in one ramp: index x + 64 y
RESOLUTION_BITS = 12  # a ramp steps by 2^-12: the finest quantisation it can tell apart


class Probes:
    """The probe program, a float32 target and additive blending for coverage counts."""

    def __init__(self, gl):
        self.gl, self.ctx = gl, gl.ctx
        self.shaders = ShaderLibrary(self.ctx)
        self.program = self.shaders.program("fingerprint")
        self.target = self.ctx.framebuffer([self.ctx.renderbuffer((VIEW, VIEW), 4, dtype="f4")])
        self.max_anisotropy = float(self.ctx.max_anisotropy or 1.0)
        self._objects = []

    def release(self) -> None:
        self.gl.gl.glBindSampler(0, 0)
        for item in self._objects:
            if isinstance(item, int):
                self.gl.gl.delete_sampler(item)
            else:
                item.release()
        self.shaders.release()
        for attachment in self.target.color_attachments:
            attachment.release()
        self.target.release()

    def texture(self, levels: list[np.ndarray], generate: bool = False) -> moderngl.Texture:
        """An RGBA8 texture from its levels (each H x W x 4 uint8, GL row order), or with
        `generate` from level 0 and glGenerateMipmap."""
        height, width = levels[0].shape[:2]
        texture = self.ctx.texture((width, height), 4, levels[0].tobytes(), alignment=1)
        if generate:
            texture.build_mipmaps()
        elif len(levels) > 1:
            texture.build_mipmaps(0, len(levels) - 1)
            for level, pixels in enumerate(levels[1:], start=1):
                texture.write(pixels.tobytes(), level=level, alignment=1)
        self._objects.append(texture)
        return texture

    def draw(self, rects, texture=None, sampler: Sampler | None = None, *, map_=(1, 0, 0, 1),
             bend=0.0, offset=(0.0, 0.0), lod=-1.0, lod_step=0.0, anisotropy=1.0,
             count=False) -> np.ndarray:
        """Draw rectangles (x0, y0, x1, y1 in window pixels); the target as float32 RGBA,
        row 0 at the bottom (window y). `count`: white, added up (coverage per pixel)."""
        self.target.use()
        self.ctx.viewport = (0, 0, VIEW, VIEW)
        self.target.clear(0.0, 0.0, 0.0, 0.0)
        values = {"u_viewport": (VIEW, VIEW), "u_origin": (0.0, 0.0), "u_map": map_,
                  "u_bend": bend, "u_offset": offset, "u_lod": lod, "u_lod_step": lod_step,
                  "u_mode": 1 if count else 0, "u_texture": 0}
        for name, value in values.items():
            if name in self.program:
                self.program[name].value = value
        if texture is not None:
            texture.use(0)
            glo = self.gl.gl.create_sampler(replace(sampler, max_anisotropy=anisotropy),
                                            self.max_anisotropy)
            self._objects.append(glo)
            self.gl.gl.glBindSampler(0, glo)
        self.ctx.enable_only(moderngl.BLEND if count else moderngl.NOTHING)
        self.ctx.blend_func = moderngl.ONE, moderngl.ONE
        vertices = np.array([corner for x0, y0, x1, y1 in rects for corner in
                             ((x0, y0), (x1, y0), (x1, y1), (x0, y0), (x1, y1), (x0, y1))],
                            dtype="f4")
        buffer = self.ctx.buffer(vertices.tobytes())
        vao = self.ctx.vertex_array(self.program, [(buffer, "2f", "in_position")])
        vao.render(moderngl.TRIANGLES)
        vao.release()
        buffer.release()
        self.ctx.disable(moderngl.BLEND)
        data = self.target.read(components=4, dtype="f4")
        return np.frombuffer(data, np.float32).reshape(VIEW, VIEW, 4).astype(np.float64)


FULL = ((0.0, 0.0, float(VIEW), float(VIEW)),)


def _solid(width: int, height: int, red: int, green: int = 0) -> np.ndarray:
    level = np.zeros((height, width, 4), np.uint8)
    level[..., 0], level[..., 1], level[..., 3] = red, green, 255
    return level


# -- weights -------------------------------------------------------------------------------

def _quantised(fraction: np.ndarray, bits: int, rounding: str, lerp: str) -> np.ndarray:
    """A lerp from 0 to 255 at `fraction`, in 8-bit steps: the weight kept to `bits` (rounded
    half up, half to even, or truncated), the result rounded to 8 bits ("8-bit") or not."""
    scale = 2.0 ** bits
    weight = {"round": lambda x: np.floor(x + 0.5), "half-even": np.rint,
              "floor": np.floor}[rounding](fraction * scale) / scale
    value = 255.0 * weight
    return np.floor(value + 0.5) if lerp == "8-bit" else value


def weight_quantisation(fraction: np.ndarray, measured: np.ndarray) -> dict:
    """The simplest quantisation that reproduces every measured value (8-bit steps)."""
    if np.abs(measured - 255.0 * fraction).max() < 1e-3:
        return {"bits": RESOLUTION_BITS, "rounding": "none", "lerp": "float",
                "note": f"float weights (at least {RESOLUTION_BITS} bits, the probe's "
                        "resolution)"}
    best = None
    for lerp in ("8-bit", "float"):
        for rounding in ("round", "half-even", "floor"):
            for bits in range(1, 17):
                misses = int((np.abs(_quantised(fraction, bits, rounding, lerp) - measured)
                              > 1e-3).sum())
                key = (misses, bits)
                if best is None or key < best[0]:
                    best = key, {"bits": bits, "rounding": rounding, "lerp": lerp}
    (misses, _), found = best
    found["mismatches"] = misses
    found["note"] = (f"{found['bits']}-bit weights ({found['rounding']}), {found['lerp']} "
                     "lerp" + ("" if misses == 0 else f", {misses} of {RAMP} probes off"))
    return found


def _ramp() -> np.ndarray:
    """The probe index x + 64 y of every pixel, times 2^-12: fractions 0 ... 4095/4096."""
    y, x = np.mgrid[0:VIEW, 0:VIEW]
    return (x + VIEW * y) / RAMP


def subtexel_weights(probes: Probes) -> dict:
    """Bilinear between a texel of 0 and one of 255 (CLAMP_TO_EDGE, the fixed-point path
    where a driver has one), at texel coordinate 0.5 + f: weight f."""
    texture = probes.texture([np.concatenate([_solid(1, 1, 0), _solid(1, 1, 255)], axis=1)])
    sampler = Sampler("LINEAR", "LINEAR", "CLAMP_TO_EDGE", "CLAMP_TO_EDGE")
    # t = (x + 0.5) / 4096 + (y + 0.5) / 64 + 0.5 - 1/8192 - 1/128: fraction = index / 4096
    step = 1.0 / RAMP
    offset = (0.5 - 0.5 * step - 0.5 * VIEW * step, 0.5)
    picture = probes.draw(FULL, texture, sampler, map_=(step, 0.0, VIEW * step, 0.0),
                          offset=offset)
    return weight_quantisation(_ramp(), picture[..., 0] * 255.0)


def lod_fraction(probes: Probes) -> dict:
    """The trilinear weight at explicit LOD 1 + f between level 1 (0) and level 2 (255)."""
    texture = probes.texture([_solid(4, 4, 128), _solid(2, 2, 0), _solid(1, 1, 255)])
    sampler = Sampler("LINEAR_MIPMAP_LINEAR", "LINEAR", "CLAMP_TO_EDGE", "CLAMP_TO_EDGE")
    picture = probes.draw(FULL, texture, sampler, lod=1.0, lod_step=1.0 / RAMP)
    return weight_quantisation(_ramp(), picture[..., 0] * 255.0)


def level_rounding(probes: Probes) -> dict:
    """NEAREST_MIPMAP_NEAREST at explicit LOD 0.25 ... 0.75 (steps of 2^-13): where level 1
    takes over from level 0, and which way lambda = 1/2 goes."""
    texture = probes.texture([_solid(4, 4, 0), _solid(2, 2, 255), _solid(1, 1, 255)])
    sampler = Sampler("NEAREST_MIPMAP_NEAREST", "NEAREST", "CLAMP_TO_EDGE", "CLAMP_TO_EDGE")
    picture = probes.draw(FULL, texture, sampler, lod=0.25, lod_step=0.5 / RAMP)
    lods = 0.25 + 0.5 * _ramp()
    coarse = picture[..., 0] > 0.5
    boundary = float(lods[coarse].min()) if coarse.any() else math.nan
    monotonic = bool(coarse.any() and (coarse == (lods >= boundary)).all())
    half_up = bool(coarse[lods == 0.5].all())
    rule = "floor(lambda + 1/2)" if half_up else "ceil(lambda + 1/2) - 1"
    if not monotonic or abs(boundary - 0.5) > 2.0 / RAMP:
        rule = f"level 1 from lambda = {boundary:.5f}"
    return {"rule": rule, "boundary": boundary, "half_goes_up": half_up}


# -- lambda ----------------------------------------------------------------------------------

LEVEL_TEXTURE = 128  # 8 levels: green 32 x level stays within 8 bits


def _lambda_texture(probes: Probes) -> moderngl.Texture:
    """Level d: red 0 (d even) or 255 (odd), green 32 d. Trilinear between d and d + 1 then
    gives red = the weight (or 1 - it) and green = 32 (d + weight): lambda, decoded below."""
    levels, size, level = [], LEVEL_TEXTURE, 0
    while size >= 1:
        levels.append(_solid(size, size, 255 * (level % 2), 32 * level))
        size //= 2
        level += 1
    return probes.texture(levels)


def decode_lambda(picture: np.ndarray) -> np.ndarray:
    """lambda per pixel from the level texture's trilinear result."""
    red, coarse = picture[..., 0], picture[..., 1] * 255.0 / 32.0
    best = np.full(red.shape, np.inf)
    found = np.zeros(red.shape)
    for shift in (-1, 0, 1):
        level = np.floor(coarse) + shift
        weight = np.where(level % 2 == 0, red, 1.0 - red)
        candidate = level + weight
        closer = np.abs(candidate - coarse) < best
        best = np.where(closer, np.abs(candidate - coarse), best)
        found = np.where(closer, candidate, found)
    return found


TRILINEAR = Sampler("LINEAR_MIPMAP_LINEAR", "LINEAR", "REPEAT", "REPEAT")


def _lambda_of(probes, texture, map_, bend=0.0, anisotropy=1.0, rects=FULL) -> np.ndarray:
    return decode_lambda(probes.draw(rects, texture, TRILINEAR, map_=map_, bend=bend,
                                     anisotropy=anisotropy))


def rho_and_lambda(probes: Probes) -> dict:
    """rho at 45 degrees against along u, with the same length L = 2^2.25 texels per pixel:
    exact rho gives the same lambda, max(mu, mv) half a level less, mu + mv half more. And
    lambda against log2(L) for L from 2^1.25 to 2^5.25: the log2 approximation's error."""
    texture = _lambda_texture(probes)
    length = 2.0 ** 2.25
    axis = float(np.median(_lambda_of(probes, texture, (length, 0.0, 0.0, 0.0))))
    diagonal = length / math.sqrt(2.0)
    slanted = float(np.median(_lambda_of(probes, texture, (diagonal, diagonal, 0.0, 0.0))))
    difference = slanted - axis
    rho = min((("exact", 0.0), ("max(mu, mv)", -0.5), ("mu + mv", 0.5)),
              key=lambda item: abs(item[1] - difference))
    approximation = rho[0] if abs(rho[1] - difference) < 0.05 else \
        f"{2.0 ** difference:.3f} x exact at 45 degrees"
    errors = []
    for step in range(17):
        exponent = 1.25 + step / 4.0
        measured = _lambda_of(probes, texture, (2.0 ** exponent, 0.0, 0.0, 0.0))
        errors.append(float(np.abs(measured - exponent).max()))
    return {"rho": approximation, "lambda_45_minus_axis": difference,
            "lambda_error": max(errors)}


def derivative_mode(probes: Probes) -> dict:
    """du/dx = 4 + y / 32 changes by 1/32 from one row to the next (and du/dy = x / 32 stays
    below it): per-pixel derivatives give the two rows of a 2 x 2 quad different lambdas,
    per-quad ones the same."""
    texture = _lambda_texture(probes)
    lambdas = _lambda_of(probes, texture, (4.0, 0.0, 0.0, 0.0), bend=1.0 / 32.0)
    rows_equal = np.abs(lambdas[0::2] - lambdas[1::2]) < 1e-6
    share = float(rows_equal.mean())
    mode = "coarse" if share > 0.9 else "fine" if share < 0.1 else "mixed"
    found = {"mode": mode, "quads_with_equal_rows": share}
    if mode == "coarse":
        found.update(row=_quad_side(probes, texture, "row"),
                     column=_quad_side(probes, texture, "column"))
    return found


# The reference's quad derivatives (app/cpu/raster.py, _quad_fragments): d/dx along the lower
# row of the quad, d/dy along its left column, in window coordinates (y up).
REFERENCE_QUAD = ("lower", "left")


def _quad_side(probes: Probes, texture, axis: str) -> str:
    """Which row of a quad its d/dx comes from ("lower" or "upper"), or which column its
    d/dy ("left" or "right"). Row probe: t = p.x (4 + p.y), so d/dx = 4 + p.y of the row
    taken, and d/dy = p.x stays below it in the first 4 columns; the column probe is its
    transpose. Near the origin one row moves lambda by 0.1 to 0.3, more than any log2
    approximation's error."""
    map_ = (4.0, 0.0, 0.0, 0.0) if axis == "row" else (0.0, 0.0, 4.0, 0.0)
    lambdas = _lambda_of(probes, texture, map_, bend=1.0)
    quads = lambdas[0:10:2, 0:4:2] if axis == "row" else lambdas[0:4:2, 0:10:2].T
    along = np.arange(5)[:, None] * 2.0  # the quads' first row (or column) index
    first = np.abs(quads - np.log2(4.0 + along + 0.5)).sum()
    second = np.abs(quads - np.log2(4.0 + along + 1.5)).sum()
    if axis == "row":
        return "lower" if first < second else "upper"
    return "left" if first < second else "right"


def anisotropy(probes: Probes) -> dict:
    """The level the anisotropic lookup reads for footprints Pmax x Pmin (Pmax = 2^5.25
    texels, ratios 1 to 32) at GL_TEXTURE_MAX_ANISOTROPY 16. With N probes along the major
    axis the extension's example takes lambda = log2(Pmax / N), so N = Pmax / 2^lambda."""
    if probes.max_anisotropy <= 1.0:
        return {"skipped": "this context has no anisotropic filtering "
                           "(GL_MAX_TEXTURE_MAX_ANISOTROPY is 1)"}
    texture = _lambda_texture(probes)
    major = 2.0 ** 5.25
    implied = {}
    for ratio in (1, 2, 4, 8, 16, 32):
        lam = float(np.median(_lambda_of(probes, texture, (major, 0.0, 0.0, major / ratio),
                                         anisotropy=16.0)))
        implied[ratio] = major / 2.0 ** lam
    # relative to the isotropic footprint's, which carries the log2 approximation's error
    relative = {ratio: n / implied[1] for ratio, n in implied.items()}
    capped = all(abs(n / min(ratio, 16) - 1) < 0.1 for ratio, n in relative.items())
    uncapped = all(abs(n / ratio - 1) < 0.1 for ratio, n in relative.items())
    rule = ("N = min(Pmax / Pmin, 16), as the extension's example" if capped else
            "lambda from the minor axis: N = Pmax / Pmin, not capped at the maximum"
            if uncapped else "neither the extension's example nor the minor axis")
    return {"max_anisotropy": probes.max_anisotropy, "rule": rule,
            "probes_implied_by_lod": {str(r): round(n, 2) for r, n in relative.items()}}


# -- rasterisation ---------------------------------------------------------------------------

def fill_rule(probes: Probes) -> dict:
    """A square from pixel centre (8.5, 8.5) to (24.5, 24.5), drawn as two triangles: which of
    its edges own the centres on them, and whether the shared diagonal draws each of its
    centres exactly once."""
    low, high = 8, 24
    count = probes.draw(((low + 0.5, low + 0.5, high + 0.5, high + 0.5),), count=True)[..., 0]
    inner = slice(low + 1, high)
    owned = {"left": bool(count[inner, low].min() > 0.5),
             "right": bool(count[inner, high].min() > 0.5),
             "bottom": bool(count[low, inner].min() > 0.5),
             "top": bool(count[high, inner].min() > 0.5)}
    diagonal = [count[k, k] for k in range(low + 1, high)]
    once = all(abs(value - 1.0) < 1e-6 for value in diagonal)
    edges = sorted(name for name, mine in owned.items() if mine)
    return {"edges_owned": edges, "shared_edge_once": once,
            "rule": "lower-left" if edges == ["bottom", "left"] else "-".join(edges) or "none"}


def subpixel_bits(probes: Probes, owned: list[str]) -> dict:
    """Column 2j holds a rectangle whose left edge (or right, where left edges do not own
    their centres) lies j / 8192 pixels beyond the pixel centre, on its outer side. The
    centre stays drawn while the snapped vertex lands on it: up to half a sub-pixel step."""
    left = "left" in owned
    rects = []
    for j in range(VIEW // 2):
        centre, epsilon = 2 * j + 0.5, j / 8192.0
        rects.append((centre + epsilon, 0.0, centre + 1.0, float(VIEW)) if left
                     else (centre - 1.0, 0.0, centre - epsilon, float(VIEW)))
    count = probes.draw(rects, count=True)[..., 0]
    drawn = [bool(count[VIEW // 2, 2 * j] > 0.5) for j in range(VIEW // 2)]
    if not drawn[0]:
        return {"skipped": "the probe's own edge did not own its centre"}
    first_missing = next((j for j, hit in enumerate(drawn) if not hit), None)
    if first_missing is None:
        return {"bits": 4, "note": "vertices move by 1/264 pixel or more: under 8 bits"}
    threshold = first_missing / 8192.0
    bits = int(round(-math.log2(2.0 * threshold)))
    at_least = "at least " if first_missing == 1 else ""
    return {"bits": bits, "largest_move_px": threshold,
            "note": f"{at_least}{bits} bits: a vertex {first_missing} / 8192 pixel off still "
                    "snaps onto the centre" if first_missing > 1 else
                    f"{at_least}{bits} bits (the probe's resolution: 1 / 8192 pixel)"}


# -- mipmap generation -----------------------------------------------------------------------

def mipmap_filter(probes: Probes) -> dict:
    """glGenerateMipmap's level 1 of a random 8 x 8 against the candidate 2 x 2 filters."""
    rng = np.random.default_rng(12)
    image = rng.integers(0, 256, (8, 8, 4), dtype=np.uint8)
    texture = probes.texture([image], generate=True)
    level = np.frombuffer(texture.read(level=1, alignment=1), np.uint8).reshape(4, 4, 4)
    blocks = image.astype(np.int64)
    a, b = blocks[0::2, 0::2], blocks[0::2, 1::2]
    c, d = blocks[1::2, 0::2], blocks[1::2, 1::2]
    candidates = {
        "box, rounded": (a + b + c + d + 2) // 4,
        "box, truncated": (a + b + c + d) // 4,
        "box, float then rounded half to even": np.round((a + b + c + d) / 4.0),
        "two 8-bit lerps (rows then columns, each rounded)": ((a + b + 1) // 2 + (c + d + 1) // 2
                                                              + 1) // 2,
    }
    misses = {name: int((level != value).sum()) for name, value in candidates.items()}
    name = min(misses, key=misses.get)
    largest = int(np.abs(level.astype(np.int64) - candidates[name]).max())
    return {"filter": name if misses[name] == 0 else f"none exactly (nearest: {name}, "
            f"{misses[name]} of {level.size} values off by up to {largest} LSB)",
            "max_lsb_from_box": int(np.abs(level - candidates["box, rounded"]).max())}


# -- the card --------------------------------------------------------------------------------

def measure(gl) -> dict:
    """Every probe on this context: {section: result}."""
    probes = Probes(gl)
    try:
        raster = fill_rule(probes)
        found = {
            "weights": subtexel_weights(probes),
            "lod_fraction": lod_fraction(probes),
            "level_rounding": level_rounding(probes),
            "lambda": rho_and_lambda(probes),
            "derivatives": derivative_mode(probes),
            "fill_rule": raster,
            "subpixel": subpixel_bits(probes, raster["edges_owned"]),
            "mipmap_generation": mipmap_filter(probes),
            "anisotropy": anisotropy(probes),
        }
    finally:
        probes.release()
    return found


# The probe sees how a given vertex snaps to a grid, not the error of vertices a driver makes
# itself (clipping at the near plane) or of a setup without a grid. So a card claims at most
# the reference's own 1/256 pixel, and nothing where no grid showed: softpipe moves no vertex
# by 1/8192 pixel (float set-up), yet its clipped tunnel and its perspective floor put a
# pixel outside the intervals of 8 sub-pixel bits with 8 sub-texel bits; none at 4.
SUBPIXEL_BITS_TRUSTED = 8


def _subpixel_bits(found: dict) -> int:
    if found.get("largest_move_px", 0.0) * 8192 <= 1:  # at the probe's resolution: no grid
        return SPEC_MINIMUM.subpixel_bits
    return min(max(SPEC_MINIMUM.subpixel_bits, found["bits"]), SUBPIXEL_BITS_TRUSTED)


def precision_of(found: dict, driver: str) -> Precision:
    """The conformance model's parameters this driver narrows to: each measured value, where
    it is within what the specification allows (otherwise its minimum stays). The fill rule
    is not one: the model allows either owner of an edge, and the card only records it."""
    spec = SPEC_MINIMUM
    lam = found["lambda"]
    # lambda may be off by the log2 approximation measured, plus a step of the weight that
    # read it back, rounded up to 1/256 (and never wider than the specification's minimum)
    lod_error = math.ceil((lam["lambda_error"] + 2.0 ** -found["lod_fraction"]["bits"]) * 256)
    values = {
        "subpixel_bits": _subpixel_bits(found["subpixel"]),
        "subtexel_bits": max(spec.subtexel_bits, found["weights"]["bits"]),
        "mipmap_bits": max(spec.mipmap_bits, found["lod_fraction"]["bits"]),
        "rho": "exact" if lam["rho"] == "exact" else "any",
        "derivatives": _derivatives(found["derivatives"]),
        "lod_error": min(spec.lod_error, lod_error / 256.0),
    }
    return replace(spec, name=driver, doc=f"measured by texlab fingerprint on {driver}",
                   **values)


def _derivatives(found: dict) -> tuple[str, ...]:
    """The model's "coarse" is the reference's quad row and column, and "fine" adds the
    others: a driver that takes another row or column keeps both."""
    if found["mode"] == "coarse" and (found["row"], found["column"]) == REFERENCE_QUAD:
        return ("coarse",)
    return ("fine",) if found["mode"] == "fine" else SPEC_MINIMUM.derivatives


def driver_name(gl) -> str:
    """The card's name, as `compare --model profile` looks it up (docs/drivers/<name>.json)."""
    from app.compare import driver_name as name_of_renderer

    return name_of_renderer(gl.ctx.info["GL_RENDERER"])


def fingerprint(gl) -> dict:
    """The driver's card: {"driver", "precision": {...}} as app.core.conformance loads it, plus
    the renderer, version and every measurement."""
    found = measure(gl)
    driver = driver_name(gl)
    return card(precision_of(found, driver), renderer=gl.ctx.info["GL_RENDERER"],
                version=gl.ctx.info["GL_VERSION"], measured=found)


def readable(found_card: dict) -> str:
    """The card as a person reads it: one line per measurement, then the model's parameters."""
    m = found_card["measured"]
    lam, raster, aniso = m["lambda"], m["fill_rule"], m["anisotropy"]
    derivative = m["derivatives"]
    lines = [f"{found_card['renderer']}, OpenGL {found_card['version']}",
             f"  rho                {lam['rho']} (lambda at 45 degrees minus along an axis: "
             f"{lam['lambda_45_minus_axis']:+.3f})",
             f"  derivatives        {derivative['mode']}: "
             + (f"one lambda per 2 x 2 quad, d/dx along its {derivative['row']} row, d/dy "
                f"along its {derivative['column']} column" if derivative['mode'] == "coarse" else
                "a lambda per pixel" if derivative['mode'] == "fine" else "both")
             + f" ({derivative['quads_with_equal_rows']:.0%} of quads with equal rows)",
             f"  bilinear weights   {m['weights']['note']}",
             f"  LOD fraction       {m['lod_fraction']['note']}",
             f"  level choice       {m['level_rounding']['rule']} (*_MIPMAP_NEAREST: level 1 "
             f"from lambda = {m['level_rounding']['boundary']:.5f})",
             f"  lambda error       {lam['lambda_error']:.4f} from log2(rho)",
             f"  fill rule          {raster['rule']}: {', '.join(raster['edges_owned'])} edges "
             "own the centres on them; a shared edge draws each centre "
             + ("once" if raster['shared_edge_once'] else "NOT exactly once"),
             f"  sub-pixel bits     {m['subpixel'].get('note', m['subpixel'].get('skipped'))}",
             f"  mipmap generation  {m['mipmap_generation']['filter']}",
             "  anisotropy         " + (aniso["skipped"] if "skipped" in aniso else
                                        f"{aniso['rule']}; N by ratio "
                                        + ", ".join(f"{r}: {n:g}" for r, n in
                                                    aniso["probes_implied_by_lod"].items())),
             "conformance parameters (docs/drivers/<driver>.json, --model profile):",
             "  " + ", ".join(f"{k}={v}" for k, v in found_card["precision"].items())]
    return "\n".join(lines)
