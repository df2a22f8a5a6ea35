"""GPU against the CPU reference: per-case metrics, the declared tolerances, diff pictures
and the HTML report. Tests, `texlab compare` and the report all go through `compare_case`."""

from __future__ import annotations

import html
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from app import conformance
from app.cpu import renderer as cpu
from app.cpu.renderer import Reference
from app.cpu.sampling import MODELS as ARITHMETIC
from app.cpu.sampling import TextureStore
from app.imaging.io import write_bytes, write_json, write_picture, write_png
from app.scene import ImageTexture
from app.techniques import Inputs, Technique
from app.techniques.base import State, state_label


@dataclass(frozen=True)
class Tolerance:
    """Per-channel error allowed on every pixel that is not a tie (in 8-bit steps, LSB), the
    share of tie pixels allowed (ties hide nothing when they are this rare), and why. Where
    hardware may rightly do otherwise (trilinear weights, anisotropic footprints) the bound
    is statistical too: the share of non-tie pixels within 1 and within 2 LSB, and PSNR."""

    max_lsb: int
    max_tie_share: float
    reason: str
    min_within_1: float = 0.0
    min_within_2: float = 0.0
    min_psnr_db: float = 0.0
    statistical: bool = False  # measure every pixel, ties too: the algorithms differ anyway


# The one table of tolerances: (technique, conditions, tolerance); the first rule whose
# conditions all hold wins. A condition is an option's value, or a tuple of values (any of
# them); "model" is the reference's precision model ("spec" or "llvmpipe").
FIXED_POINT_WRAPS = ("REPEAT", "CLAMP_TO_EDGE")
TOLERANCES: tuple[tuple[str, dict, Tolerance], ...] = (
    ("texture-mapping", {"texture": "procedural"}, Tolerance(
        1, 0.02, "the pattern is evaluated in float32 GLSL and in float64 numpy; it is smooth, "
                 "so they differ by less than one step")),
    ("texture-mapping", {"filter": "NEAREST"}, Tolerance(
        0, 0.02, "nearest sampling and the texture environment are exact; samples on a texel "
                 "edge and results halfway between two steps are ties")),
    ("texture-mapping", {"model": "llvmpipe", "wrap": FIXED_POINT_WRAPS}, Tolerance(
        0, 0.15, "llvmpipe's 8-bit bilinear weights and lerps, modelled exactly; a weight "
                 "within the coordinates' error of a rounding step is a tie, which is common "
                 "where texels and pixels line up at small ratios (texture-space views)")),
    ("texture-mapping", {}, Tolerance(
        1, 0.02, "llvmpipe weighs bilinear samples in 8-bit fixed point (REPEAT, CLAMP_TO_EDGE) "
                 "or float32, the reference in float64: at most one step apart; minified "
                 "without mipmaps, more samples sit on steep slopes and are ties")),
    ("blend-modes", {"rgb": ("DOT3_RGB", "DOT3_RGBA")}, Tolerance(
        2, 0.08, "texels read unfiltered; DOT3's 4 * (a - 1/2)(b - 1/2) quadruples float32's "
                 "last bits (measured: 0 LSB outside ties)")),
    ("blend-modes", {"recipe": "dot3"}, Tolerance(
        2, 0.08, "texels read unfiltered; DOT3 quadruples float32's last bits (measured: 0 LSB "
                 "outside ties)")),
    ("blend-modes", {}, Tolerance(
        1, 0.08, "texels read unfiltered (NEAREST), so only the texture environment's float32 "
                 "arithmetic differs; ADD_SIGNED of two 8-bit values lands exactly halfway "
                 "between two steps, where float32 may round either way: ties (measured: 0 LSB "
                 "outside ties)")),
    # Bump mapping: every rule counts every pixel (ties too), as the issue's "99.9% within
    # 2 LSB" does. Measured at 128 x 128 over all 763 states.
    ("bump-mapping", {"view": ("height", "frames")}, Tolerance(
        1, 1.0, "flat textures and unlit lines: one step of float32 against float64 "
                "(measured: max 1)", statistical=True)),
    ("bump-mapping", {"method": "off"}, Tolerance(
        1, 1.0, "the interpolated normal lit in float32 and in float64 (measured: max 1)",
        statistical=True)),
    ("bump-mapping", {"model": "llvmpipe", "method": ("bump", "normal-map")}, Tolerance(
        16, 1.0, "llvmpipe's 8-bit filtering modelled exactly: outside the rare samples "
                 "whose 8-bit weight is a tie, equal; such a tie moves bU by 1/255, and "
                 "strength 3 and the (N.H)^32 highlight make that up to 10 steps (measured: "
                 "99.99% within 2 LSB, max 10)", min_within_2=0.999, min_psnr_db=65.0,
        statistical=True)),
    ("bump-mapping", {"model": "llvmpipe"}, Tolerance(
        255, 1.0, "parallax moves (u, v) by the height, and occlusion mapping stops its march "
                  "at the first layer below the surface: at grazing angles a float32 "
                  "difference in the view ray moves the sample to another texel, or the "
                  "march to another layer, a different colour altogether; bounded looser "
                  "than the others (measured: 99.93% within 2 LSB for parallax, 99.85% for "
                  "occlusion, PSNR 47.8 dB or more)", min_within_2=0.998, min_psnr_db=45.0,
        statistical=True)),
    ("bump-mapping", {"method": "normal-map"}, Tolerance(
        255, 1.0, "float bilinear normals against llvmpipe's 8-bit ones: a step in a normal's "
                  "channel, sharpened by the (N.H)^32 highlight (measured: 97.3% within 2 "
                  "LSB, max 8, PSNR 51.4 dB)", min_within_2=0.96, min_psnr_db=48.0,
        statistical=True)),
    ("bump-mapping", {}, Tolerance(
        255, 1.0, "the heights' float bilinear samples against llvmpipe's 8-bit ones differ "
                  "by up to a step, and bump differences multiply that by the strength; "
                  "parallax and occlusion move (u, v) by it too (measured: 90.4% within 2 "
                  "LSB or more, PSNR 40.6 dB or more)", min_within_2=0.89, min_psnr_db=39.0,
        statistical=True)),
    ("lightmaps", {"model": "llvmpipe"}, Tolerance(
        0, 0.25, "llvmpipe's filtering modelled exactly (measured: 0 LSB outside ties in all 9 "
                 "states); the surface textures' trilinear weight steps are ties (up to 19%)")),
    ("lightmaps", {"mode": "density"}, Tolerance(
        0, 0.02, "one texel per lightmap texel, NEAREST: exact")),
    ("lightmaps", {"mode": "lightmap", "filter": "NEAREST"}, Tolerance(
        0, 0.02, "the lightmap's texels, NEAREST: exact")),
    ("lightmaps", {"mode": "lightmap"}, Tolerance(
        1, 0.02, "the lightmap filtered bilinearly: 8-bit fixed point against float64, one "
                 "step (measured: max 1)")),
    ("lightmaps", {"mode": "overbright", "exposure": 2}, Tolerance(
        8, 0.05, "as below, with GL_RGB_SCALE 2 doubling the trilinear weight's error where "
                 "the exposed light passes one half (measured: max 6 LSB, 88% within 1, 98.3% "
                 "within 2)", min_within_1=0.85, min_within_2=0.97)),
    ("lightmaps", {}, Tolerance(
        5, 0.05, "the surface textures are trilinear: the weight frac(lambda) follows "
                 "llvmpipe's approximated lambda (measured: max 4 LSB, 95.7% within 1, 99.8% "
                 "within 2)", min_within_1=0.94, min_within_2=0.99)),
    ("seams", {"model": "llvmpipe"}, Tolerance(
        0, 0.35, "llvmpipe's fast log2, 8-bit weights and lerps and truncated mip weight, "
                 "modelled exactly (measured: 0 LSB outside ties in all 16 states); weight "
                 "steps within the error bounds are ties (up to 31% on the near cube)")),
    ("seams", {"scene": "sphere"}, Tolerance(
        1, 0.02, "the 16 x 8 texture is magnified: 8-bit fixed-point bilinear against float64, "
                 "one step (measured: max 1)")),
    ("seams", {"scene": "cube", "filter": "LINEAR"}, Tolerance(
        1, 0.08, "8-bit fixed-point bilinear against float64 on level 0: one step (measured: "
                 "max 1)")),
    ("seams", {}, Tolerance(
        5, 0.05, "trilinear: the weight between two levels is frac(lambda), and llvmpipe's "
                 "lambda is up to 0.043 from log2 (measured: max 4 LSB, 96.9% within 1, "
                 "99.8% within 2)", min_within_1=0.95, min_within_2=0.99)),
    ("magnification", {"filter": "NEAREST", "zoom": lambda v: not isinstance(v, str) and
                       v != int(v)}, Tolerance(
        0, 0.06, "at a fractional zoom (1.5, 2.5 pixels per texel) texel edges fall on pixel "
                 "centres every few pixels: ties, still exact elsewhere (measured: 3.5%)")),
    ("magnification", {"filter": "NEAREST"}, Tolerance(
        0, 0.02, "nearest texels are exact; pixel centres on texel edges are ties")),
    ("magnification", {"model": "llvmpipe"}, Tolerance(
        0, 0.15, "llvmpipe's 8-bit bilinear weights and lerps, modelled exactly")),
    ("magnification", {}, Tolerance(
        1, 0.15, "8-bit fixed-point bilinear against float64: one step; at 2 pixels per texel "
                 "the weights are 1/4 and 3/4, and a quarter of the results fall exactly "
                 "halfway between two steps: ties")),
    ("mipmap-levels", {"view": "chain"}, Tolerance(
        0, 0.02, "each level drawn at its own LOD with NEAREST: exact")),
    ("mipmap-levels", {"view": "lod", "model": "llvmpipe"}, Tolerance(
        1, 0.05, "llvmpipe's lambda modelled exactly; the colour ramp is interpolated in "
                 "float32 and in float64")),
    ("mipmap-levels", {"view": "lod"}, Tolerance(
        5, 0.05, "llvmpipe's lambda is within 0.043 of log2 (the spec allows it), and the ramp "
                 "changes by up to 0.38 per unit of lambda: up to 4 steps")),
    ("mipmap-levels", {"filter": "NEAREST_MIPMAP_NEAREST"}, Tolerance(
        0, 0.08, "nearest texel of the level chosen; level boundaries within llvmpipe's log2 "
                 "approximation are ties")),
    ("mipmap-levels", {"model": "llvmpipe"}, Tolerance(
        0, 0.35, "llvmpipe's fast log2, 8-bit weights and lerps and truncated mip weight, "
                 "modelled exactly; weight steps within the error bounds are ties (many where "
                 "neighbouring levels are different solid colours)")),
    ("mipmap-levels", {"filter": "LINEAR_MIPMAP_NEAREST", "max_lod": lambda v: v < 3},
     Tolerance(1, 0.2, "GL_TEXTURE_MAX_LOD keeps the far ground on a fine level, minified "
                       "without a coarser one: samples on steep slopes there are ties")),
    ("mipmap-levels", {"filter": "LINEAR_MIPMAP_NEAREST"}, Tolerance(
        1, 0.08, "8-bit fixed-point bilinear against float64 within the level chosen")),
    ("mipmap-levels", {"view": "colours"}, Tolerance(
        12, 0.05, "neighbouring levels are colours up to 255 steps apart, and the blend weight "
                  "frac(lambda) moves with llvmpipe's log2 approximation (0.043): up to 11 "
                  "steps; bounded statistically (measured: 55% within 1 LSB, 60% within 2)",
        min_within_1=0.5, min_within_2=0.55, min_psnr_db=40.0)),
    ("mipmap-levels", {}, Tolerance(
        10, 0.08, "the blend weight frac(lambda) moves with llvmpipe's log2 approximation; on "
                  "the black and white checker that is up to 9 steps (measured: 95% within 1 "
                  "LSB)", min_within_1=0.93, min_within_2=0.94)),
    # Minification at 128 x 128: near the horizon one pixel covers hundreds of texels, and
    # without mipmaps the last bits of float32 decide which it reads: those are ties.
    ("minification", {"anisotropy": lambda v: v > 1}, Tolerance(
        255, 1.0, "anisotropic filtering is implementation-defined: the reference takes the "
                  "extension's N probes along the major axis, llvmpipe weighs an elliptical "
                  "footprint; bounded statistically over every pixel (measured: 15-76% within "
                  "1 LSB, 24-78% within 2, PSNR 26.6 dB or more)", min_within_1=0.12,
        min_within_2=0.20, min_psnr_db=25.0,
        statistical=True)),
    ("minification", {"filter": ("NEAREST", "NEAREST_MIPMAP_NEAREST")}, Tolerance(
        0, 0.15, "nearest texels of the level chosen are exact; texel edges and level "
                 "boundaries within the error bounds are ties (most near the horizon)")),
    ("minification", {"filter": "LINEAR", "texture": "image"}, Tolerance(
        1, 0.30, "as LINEAR below; a photo's texels differ from their neighbours everywhere, "
                 "so more horizon pixels are ties (measured on pebbles: 22-26%)")),
    ("minification", {"filter": "LINEAR_MIPMAP_LINEAR", "bias": lambda v: v <= -2}, Tolerance(
        8, 0.25, "a bias of -2 or less keeps most of the ground on level 0, as LINEAR does: "
                 "near the horizon many samples sit on steep slopes and are ties; between two "
                 "levels as below (measured at -4: max 6 LSB, 99% within 1)",
        min_within_1=0.85, min_within_2=0.94)),
    ("minification", {"filter": "LINEAR"}, Tolerance(
        1, 0.15, "8-bit fixed-point bilinear against float64: one step; modelled, one pixel "
                 "of the horizon still differs by a step from llvmpipe")),
    ("minification", {"model": "llvmpipe"}, Tolerance(
        0, 0.35, "llvmpipe's fast log2, 8-bit weights and lerps and truncated mip weight, "
                 "modelled exactly; weight steps within the error bounds are ties")),
    ("minification", {"filter": "LINEAR_MIPMAP_NEAREST"}, Tolerance(
        1, 0.15, "8-bit fixed-point bilinear against float64: one step")),
    ("minification", {}, Tolerance(
        8, 0.10, "between two levels the weight is frac(lambda), and llvmpipe's lambda is up "
                 "to 0.043 from log2 (the spec allows the approximation): bounded "
                 "statistically (measured: 88% within 1 LSB, 96% within 2, max 7)",
        min_within_1=0.85, min_within_2=0.94)),
)


# -- the conformance model's verdicts ----------------------------------------------------

@dataclass(frozen=True)
class Model:
    """A way of checking the GPU: `conformance` and `profile` by intervals (app.conformance),
    `spec` and `llvmpipe` by one reference picture within the tolerances above."""

    name: str
    doc: str
    intervals: bool


MODELS = {
    "conformance": Model("conformance", "every pixel within the interval any implementation "
                         "may produce at the specification's minimum precision "
                         f"({conformance.SPEC_MINIMUM.doc})", True),
    "profile": Model("profile", "the conformance intervals narrowed by this driver's card "
                     "(docs/drivers/<driver>.json)", True),
    **{name: Model(name, model.doc, False) for name, model in ARITHMETIC.items()},
}


@dataclass(frozen=True)
class Cap:
    """The conformance verdict's bound: every pixel inside its interval, and at most this
    share of the pixels unconstrained (an interval wider than conformance.UNCONSTRAINED_LSB
    says little), and why that many."""

    max_unconstrained: float
    reason: str


# Unconstrained shares at the specification's minimum precision, measured at 128 x 128 over
# every state on llvmpipe and softpipe, with headroom; the first rule that holds wins.
CAPS: tuple[tuple[str, dict, Cap], ...] = (
    ("mipmap-levels", {"view": ("colours", "lod")}, Cap(
        0.60, "the levels are solid colours (or lambda is shown as a colour ramp), and lambda "
              "may lie anywhere in [log2 max(mu, mv), log2 (mu + mv)], a whole level on an "
              "isotropic footprint: about half the pixels may show either of two colours")),
    ("minification", {"filter": ("NEAREST", "LINEAR")}, Cap(
        1.0, "no mipmaps, and far more texels than pixels: a vertex may sit 1/16 pixel from "
             "the reference's (4 sub-pixel bits), which moves a sample by more than half a "
             "texel, so any texel may be read; that is the aliasing shown. Only the near "
             "pixels are constrained (measured: up to 94% unconstrained in the tunnel)")),
    ("minification", {}, Cap(
        0.60, "towards the horizon a pixel spans many texels and lambda a whole level, so a "
              "sample may read either of two levels (measured: up to 53% with bias -1)")),
    ("lightmaps", {}, Cap(
        0.50, "the density view is a checker of lightmap texels, magnified: a pixel within "
              "1/16 texel (sub-texel bits) of a texel edge, or as far as a vertex may move, "
              "may show either colour (measured: up to 43%)")),
    ("bump-mapping", {}, Cap(
        0.75, "lit without perturbation: a vertex may move 1/16 pixel, and with it the "
              "interpolated normal, which the (N.H)^32 highlight multiplies by 32; the torus "
              "turns fast (measured: up to 68%)")),
    ("magnification", {}, Cap(
        0.35, "a texel magnified 8 times: a pixel within 1/16 texel of a texel edge may show "
              "either texel, and the magnifier's grid lines and crosshair lie on pixel "
              "centres, either side of which may own them (measured: up to 28%)")),
    ("seams", {}, Cap(
        0.40, "the near cube's gravel, trilinear: lambda anywhere in its spec range reaches "
              "a whole level, and the levels of a high-contrast texture differ widely "
              "(measured: up to 31%)")),
    ("blend-modes", {}, Cap(
        0.40, "texels read NEAREST: a pixel within 1/16 texel of a texel edge may read "
              "either texel, and RGB_SCALE 4 makes most such differences wide (measured: up "
              "to 33%)")),
    ("texture-mapping", {"view": "texture-space"}, Cap(
        0.45, "the texture flat and repeated up to 3 times across the view, without mipmaps: "
              "several texels a pixel, and a vertex 1/16 pixel away (4 sub-pixel bits) moves "
              "a sample by a texel's fraction, so high-contrast texels may be either "
              "(measured: up to 40% at scale 3)")),
    ("texture-mapping", {}, Cap(
        0.30, "a NEAREST sample within 1/16 texel of a texel edge may take either texel; the "
              "floor is minified without mipmaps towards the back (measured: up to 16% with "
              "the shipped textures, 26% with a user's texture of random noise at 64 x 40, "
              "where every texel edge has high contrast)")),
    ("", {}, Cap(0.30, "texel edges, level boundaries and owned edges, where either answer "
                       "is allowed")),
)


def cap_for(technique: str, state: State) -> Cap:
    for name, when, cap in CAPS:
        if name in ("", technique) and all(_holds(state.get(k), v) for k, v in when.items()):
            return cap
    raise KeyError(technique)


def judged_statistically(frame, max_anisotropy: float = 16.0) -> bool:
    """States the conformance model has no interval for: anisotropic filtering (its
    footprint and probes are implementation-defined, EXT_texture_filter_anisotropic) and
    the bump shader's normals perturbed from filtered heights. They are judged against the
    spec model's statistical tolerances instead."""
    for draw in _all_draws(frame):
        if draw.material.shader == "bump" and draw.material.lighting.method != "off":
            return True
        if any(min(unit.sampler.max_anisotropy, max_anisotropy) > 1.0
               and unit.sampler.uses_mipmaps for unit in draw.material.units):
            return True
    return False


def _all_draws(frame):
    yield from frame.draws
    for inset in frame.insets:
        yield from _all_draws(inset.frame)


@dataclass(frozen=True)
class IntervalMetrics:
    """The conformance verdict of one picture: pixels outside their interval and by how far
    (per channel, LSB), the unconstrained share, and the mean interval width."""

    max_lsb: tuple[int, int, int, int]  # per channel: the furthest outside its interval
    pixels_over: int  # pixels outside their interval
    share_over: float
    tie_share: float  # unconstrained pixels: an interval wider than UNCONSTRAINED_LSB
    mean_width_lsb: float
    passed: bool


def measure_interval(gpu: np.ndarray, reference: Reference, cap: Cap) -> IntervalMetrics:
    passed, outside = conformance.verdict(gpu, reference.lo, reference.hi)
    below = reference.lo.astype(np.int16) - gpu
    above = gpu.astype(np.int16) - reference.hi
    distance = np.maximum(np.maximum(below, above), 0)
    width = (reference.hi.astype(np.int16) - reference.lo).max(axis=-1)
    share = float(reference.unconstrained.mean())
    return IntervalMetrics(tuple(int(v) for v in distance.reshape(-1, 4).max(axis=0)),
                           int(outside.sum()), float(outside.mean()), share,
                           float(width.mean()), passed and share <= cap.max_unconstrained)


def interval_heat_map(gpu: np.ndarray, reference: Reference) -> np.ndarray:
    """Black inside a constrained interval, grey inside an unconstrained one, red outside."""
    _, outside = conformance.verdict(gpu, reference.lo, reference.hi)
    picture = np.zeros((*outside.shape, 4), dtype=np.uint8)
    picture[..., 3] = 255
    picture[reference.unconstrained] = (110, 110, 110, 255)
    picture[outside] = (255, 40, 40, 255)
    return picture


def tolerance_for(technique: str, state: State, model: str = "spec") -> Tolerance:
    facts = {**state, "model": model}
    for name, when, tolerance in TOLERANCES:
        if name == technique and all(_holds(facts.get(k), v) for k, v in when.items()):
            return tolerance
    raise KeyError(f"no tolerance declared for {technique}")


def _holds(value, condition) -> bool:
    if callable(condition):  # a range option's condition: a test of its number
        return condition(value)
    return value in condition if isinstance(condition, tuple) else value == condition


@dataclass(frozen=True)
class Metrics:
    max_lsb: tuple[int, int, int, int]  # per channel R, G, B, A over the non-tie pixels
    max_lsb_with_ties: int
    pixels_over: int  # non-tie pixels with a channel over the tolerance
    share_over: float
    within_1: float  # share of non-tie pixels whose channels are all within 1 LSB
    within_2: float
    tie_share: float
    psnr_db: float  # over every pixel, ties included; inf when identical
    passed: bool


def measure(gpu: np.ndarray, reference: Reference, tolerance: Tolerance) -> Metrics:
    error = np.abs(gpu.astype(np.int16) - reference.image.astype(np.int16))
    decided = np.ones_like(reference.ties) if tolerance.statistical else ~reference.ties
    per_channel = error[decided].max(axis=0) if decided.any() else np.zeros(4, int)
    worst = error.max(axis=2)
    over = (worst > tolerance.max_lsb) & decided
    within_1 = float((worst[decided] <= 1).mean()) if decided.any() else 1.0
    within_2 = float((worst[decided] <= 2).mean()) if decided.any() else 1.0
    tie_share = float(reference.ties.mean())
    mse = float(np.mean(error.astype(np.float64) ** 2))
    psnr = math.inf if mse == 0 else 10 * math.log10(255.0 ** 2 / mse)
    passed = (not over.any() and tie_share <= tolerance.max_tie_share
              and within_1 >= tolerance.min_within_1 and within_2 >= tolerance.min_within_2
              and psnr >= tolerance.min_psnr_db)
    return Metrics(tuple(int(v) for v in per_channel), int(error.max()), int(over.sum()),
                   float(over.mean()), within_1, within_2, tie_share, psnr, passed)


def heat_map(gpu: np.ndarray, reference: Reference, tolerance: Tolerance) -> np.ndarray:
    """Where and how much they differ: black equal, blue 1 step, green within tolerance,
    red beyond it; ties are grey unless they differ by more than one step (then magenta)."""
    error = np.abs(gpu.astype(np.int16) - reference.image.astype(np.int16)).max(axis=2)
    picture = np.zeros((*error.shape, 4), dtype=np.uint8)
    picture[..., 3] = 255
    picture[error == 1] = (40, 90, 255, 255)
    picture[(error > 1) & (error <= tolerance.max_lsb)] = (40, 220, 90, 255)
    picture[error > tolerance.max_lsb] = (255, 40, 40, 255)
    picture[reference.ties & (error <= 1)] = (110, 110, 110, 255)
    picture[reference.ties & (error > 1)] = (230, 60, 230, 255)
    return picture


@dataclass
class Case:
    technique: str
    state: dict
    size: tuple[int, int]
    gpu: np.ndarray
    reference: Reference
    tolerance: Tolerance | Cap
    metrics: Metrics | IntervalMetrics
    model: str = "spec"

    @property
    def label(self) -> str:
        return state_label(self.state)

    def summary(self) -> dict:
        return {"technique": self.technique, "state": self.state, "label": self.label,
                "model": self.model, "size": list(self.size), "tolerance": asdict(self.tolerance),
                "metrics": _json_safe(asdict(self.metrics)), "passed": self.metrics.passed}

    def write(self, folder: Path, force: bool = True) -> dict[str, Path]:
        """gpu.png, cpu.png, diff.png and metrics.json for this case in `folder`."""
        folder.mkdir(parents=True, exist_ok=True)
        intervals = isinstance(self.metrics, IntervalMetrics)
        diff = (interval_heat_map(self.gpu, self.reference) if intervals else
                heat_map(self.gpu, self.reference, self.tolerance))
        files = {"gpu": write_picture(folder / "gpu.png", self.gpu, force),
                 "cpu": write_picture(folder / "cpu.png", self.reference.image, force),
                 "diff": write_png(folder / "diff.png", diff, force)}
        if intervals:
            files["lo"] = write_picture(folder / "lo.png", self.reference.lo, force)
            files["hi"] = write_picture(folder / "hi.png", self.reference.hi, force)
        files["metrics"] = write_json(folder / "metrics.json", self.summary(), force)
        return files


def compare_case(renderer, technique: Technique, state: State, size: tuple[int, int],
                 user_texture=None, model: str = "conformance") -> Case:
    """Draw one state with both renderers and judge the GPU's picture (see `judge`). The
    reference samples the mipmap levels the GPU generated, read back."""
    frame = technique.frame(state, Inputs(size, 0.0, user_texture))
    gpu = renderer.render(frame, size)
    read_back = {t.key: renderer.texture_levels(t) for t in hardware_mipmapped(frame)}
    reference, bound, metrics = judge(renderer, technique.name, state, frame, size, gpu, model,
                                      read_back)
    return Case(technique.name, dict(state), size, gpu, reference, bound, metrics, model)


def judge(renderer, technique: str, state: State, frame, size, gpu, model: str, read_back,
          textures: TextureStore | None = None):
    """(reference, bound, metrics) of the GPU's picture of `frame`. Under "conformance" (or
    "profile": this driver's card) every pixel must lie in its interval, the bound being the
    technique's Cap; under "spec" or "llvmpipe", and where a state has no interval model, the
    reference follows that arithmetic and the difference must be within the Tolerance.
    `textures`: textures' levels kept between calls (the window's reference view)."""
    if MODELS[model].intervals and not judged_statistically(frame, renderer.max_anisotropy):
        precision = (driver_precision(renderer.gl.renderer) if model == "profile"
                     else conformance.SPEC_MINIMUM)
        device = cpu.Device(max_anisotropy=renderer.max_anisotropy, read_back=read_back,
                            precision=precision)
        reference = cpu.render(frame, size, device, textures=textures)
        cap = cap_for(technique, state)
        return reference, cap, measure_interval(gpu, reference, cap)
    arithmetic = arithmetic_of(model)
    device = cpu.Device(arithmetic, renderer.max_anisotropy, read_back)
    reference = cpu.render(frame, size, device, textures=textures)
    tolerance = tolerance_for(technique, state, arithmetic.name)
    return reference, tolerance, measure(gpu, reference, tolerance)


def driver_name(renderer_string: str) -> str:
    """The driver's card name from GL_RENDERER: its first word ("llvmpipe (LLVM 15...)")."""
    return renderer_string.split()[0].lower() if renderer_string.strip() else "unknown"


def arithmetic_of(model: str):
    """The reference's arithmetic a model reads one picture with: its own for spec and
    llvmpipe; float64 (spec) for the interval models, where a state has no interval model and
    for the trace of a pixel."""
    return ARITHMETIC["spec" if MODELS[model].intervals else model]


def driver_precision(renderer_string: str) -> conformance.Precision:
    """The Precision of this driver's card, docs/drivers/<driver>.json (ValueError, naming
    the file, where there is none or it is broken)."""
    name = driver_name(renderer_string)
    try:
        return conformance.load_profile(name)
    except ValueError as error:
        raise ValueError(f"{error}; `texlab fingerprint --json` measures this driver") from None


def hardware_mipmapped(frame) -> list[ImageTexture]:
    """The textures of a frame (insets included) whose levels the GPU generates."""
    found = {}
    for draw in frame.draws:
        for unit in draw.material.units:
            texture = unit.texture
            if isinstance(texture, ImageTexture) and texture.mipmaps == "hardware":
                found[texture.key] = texture
    for inset in frame.insets:
        found.update((t.key, t) for t in hardware_mipmapped(inset.frame))
    return list(found.values())


def failure_line(case: Case) -> str:
    """One line saying why a case failed, for `texlab compare`."""
    m = case.metrics
    if isinstance(m, IntervalMetrics):
        return (f"FAIL {case.technique} {case.label}: {m.pixels_over} pixels outside their "
                f"interval (furthest {max(m.max_lsb)} LSB), unconstrained {m.tie_share:.2%} "
                f"(cap {case.tolerance.max_unconstrained:.0%})")
    return (f"FAIL {case.technique} {case.label}: max {max(m.max_lsb)} LSB over "
            f"{m.pixels_over} pixels (tolerance {case.tolerance.max_lsb}), ties "
            f"{m.tie_share:.3%}")


def summary_line(cases: list[Case], renderer_name: str) -> str:
    passed = sum(case.metrics.passed for case in cases)
    by_interval = [c for c in cases if isinstance(c.metrics, IntervalMetrics)]
    line = f"{len(cases)} cases on {renderer_name}: {passed} passed"
    if by_interval:
        line += (f"; {len(by_interval)} by intervals (unconstrained at most "
                 f"{max(c.metrics.tie_share for c in by_interval):.2%})")
    others = [c for c in cases if not isinstance(c.metrics, IntervalMetrics)]
    if others:
        line += (f"; {len(others)} by tolerance (largest difference outside ties "
                 f"{max(max(c.metrics.max_lsb) for c in others)} LSB)")
    return line


def _json_safe(values: dict) -> dict:
    return {k: (None if isinstance(v, float) and math.isinf(v) else v) for k, v in values.items()}


# -- the report page -----------------------------------------------------------------------

_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>texlab: GPU vs CPU reference</title>
<style>
body {{ font: 14px/1.4 system-ui, sans-serif; margin: 2em; background: #16181d; color: #ddd; }}
h1 {{ font-size: 1.4em; }} table {{ border-collapse: collapse; }}
td, th {{ padding: 6px 10px; border-bottom: 1px solid #333; vertical-align: top; }}
img {{ image-rendering: pixelated; width: {thumb}px; }}
.pass {{ color: #6c6; }} .fail {{ color: #f55; font-weight: bold; }}
code {{ color: #9cf; }} .legend span {{ padding: 0 6px; }}
</style></head><body>
<h1>GPU vs CPU reference</h1>
<p id="summary"><b>{passed} passed, {failed} failed</b> of {total} cases. {renderer}.{software}
Size {size}.</p>
<p>Largest differences first: {worst}</p>
<p>Reference: {models}.</p>
<p class="legend">Diff: <span style="background:#000">equal</span>
<span style="background:#285aff">1 step</span>
<span style="background:#28dc5a">within tolerance</span>
<span style="background:#ff2828">over</span> <span style="background:#6e6e6e">tie</span>
<span style="background:#e63ce6">tie, differs</span>.
Verdict: <span style="background:#000">inside</span>
<span style="background:#6e6e6e">inside, unconstrained</span>
<span style="background:#ff2828">outside its interval</span></p>
<p class="legend"><b>LSB</b>: one step of an 8-bit channel (1/255), the unit every difference
is measured in. <b>Tie</b>: a pixel whose answer the reference cannot decide, because a sample
point sits within rounding error of a texel edge, a mipmap level boundary or a triangle edge,
or its result lies halfway between two steps; either answer is right there, so ties are
counted, not compared. <b>Interval</b> (the conformance model): the least and greatest value
any implementation within the specification's freedom may give a pixel; the GPU passes where
it lies inside; an interval too wide to say anything is <i>unconstrained</i>, and its share is
capped per technique. Click a picture to see it at
full size.</p>
{sections}
</body></html>
"""

# One section per technique, so a reader finds a technique by its heading (and #anchor).
_SECTION = """<section id="{technique}"><h2>{technique}</h2>
<table><tr><th>state</th><th>GPU</th><th>CPU reference (or interval low, high)</th>
<th>diff (or verdict)</th><th>result</th>
<th>metrics</th></tr>
{rows}
</table></section>"""

_ROW = """<tr class="case" id="{anchor}"><td><code>{state}</code></td>
<td><a href="{gpu}"><img src="{gpu}" alt="GPU: {state}"></a></td>
<td><a href="{cpu}"><img src="{cpu}" alt="CPU: {state}"></a></td>
<td><a href="{diff}"><img src="{diff}" alt="diff: {state}"></a></td>
<td class="{verdict}">{verdict_text}</td><td class="metrics">max {max_lsb} LSB,
within 1 LSB {within_1:.1%}, within 2 LSB {within_2:.1%}, ties {ties:.3%}, PSNR {psnr}
<br>tolerance: {bounds}<br><small>{reason}</small></td></tr>"""


_INTERVAL_ROW = """<tr class="case" id="{anchor}"><td><code>{state}</code></td>
<td><a href="{gpu}"><img src="{gpu}" alt="GPU: {state}"></a></td>
<td><a href="{lo}"><img src="{lo}" alt="interval low: {state}"></a>
<a href="{hi}"><img src="{hi}" alt="interval high: {state}"></a></td>
<td><a href="{diff}"><img src="{diff}" alt="verdict: {state}"></a></td>
<td class="{verdict}">{verdict_text}</td><td class="metrics">{outside} pixels outside their
interval (furthest {furthest} LSB), unconstrained {unconstrained:.2%} (cap {cap:.0%}), mean
width {width:.1f} LSB<br><small>{reason}</small></td></tr>"""


def write_report(folder: Path, cases: list[Case], renderer_name: str) -> Path:
    """folder/index.html with GPU | CPU | diff for every case, and the pictures beside it."""
    by_technique: dict[str, list[str]] = {}
    for case in cases:
        by_technique.setdefault(case.technique, []).append(_row(folder, case))
    sections = [_SECTION.format(technique=html.escape(name), rows="\n".join(rows))
                for name, rows in by_technique.items()]
    size = f"{cases[0].size[0]}x{cases[0].size[1]}" if cases else "-"
    models = "; ".join(f"<b>{name}</b>, {html.escape(MODELS[name].doc)}"
                       for name in sorted({case.model for case in cases}))
    passed = sum(c.metrics.passed for c in cases)
    page = _PAGE.format(renderer=html.escape(renderer_name), sections="\n".join(sections),
                        models=models, software=_software_note(renderer_name),
                        worst=_worst(cases), failed=len(cases) - passed,
                        passed=passed, total=len(cases),
                        size=size, thumb=max(128, cases[0].size[0]) if cases else 128)
    return write_bytes(folder / "index.html", page.encode(), force=True)


def _anchor(case: Case) -> str:
    return html.escape(f"{case.technique}-{case.model}-{case.label}")


def _worst(cases: list[Case], shown: int = 8) -> str:
    """Links to the failed cases, then the largest differences outside ties."""
    ranked = sorted(cases, key=lambda c: (c.metrics.passed, -max(c.metrics.max_lsb)))
    links = [f'<a href="#{_anchor(c)}">{html.escape(c.technique)} {html.escape(c.label)}</a> '
             f'({"PASS" if c.metrics.passed else "FAIL"}, {max(c.metrics.max_lsb)} LSB)'
             for c in ranked[:shown]]
    return "; ".join(links) or "none"


def _software_note(renderer_name: str) -> str:
    for name, what in (("llvmpipe", "Mesa's software GPU: OpenGL run on the CPU, compiled with "
                        "LLVM"), ("softpipe", "Mesa's reference software GPU")):
        if name in renderer_name.lower():
            return f" <em>{name} is {what}; a real graphics card may differ in the last bits."\
                   "</em>"
    return ""


def _row(folder: Path, case: Case) -> str:
    """The case's table row; writes its pictures into folder/technique/label/."""
    files = case.write(folder / case.technique / case.label)
    rel = {k: v.relative_to(folder).as_posix() for k, v in files.items()}
    metrics = case.metrics
    if isinstance(metrics, IntervalMetrics):
        return _INTERVAL_ROW.format(
            anchor=_anchor(case),
            state=html.escape(", ".join(f"{k}={v}" for k, v in case.state.items())),
            gpu=rel["gpu"], lo=rel["lo"], hi=rel["hi"], diff=rel["diff"],
            verdict="pass" if metrics.passed else "fail",
            verdict_text="PASS" if metrics.passed else "FAIL", outside=metrics.pixels_over,
            furthest=max(metrics.max_lsb), unconstrained=metrics.tie_share,
            cap=case.tolerance.max_unconstrained, width=metrics.mean_width_lsb,
            reason=html.escape(case.tolerance.reason))
    return _ROW.format(
        anchor=_anchor(case),
        state=html.escape(", ".join(f"{k}={v}" for k, v in case.state.items())),
        gpu=rel["gpu"], cpu=rel["cpu"], diff=rel["diff"],
        verdict="pass" if metrics.passed else "fail",
        verdict_text="PASS" if metrics.passed else "FAIL",
        max_lsb=max(metrics.max_lsb), ties=metrics.tie_share,
        within_1=metrics.within_1, within_2=metrics.within_2,
        psnr="inf" if math.isinf(metrics.psnr_db) else f"{metrics.psnr_db:.1f} dB",
        bounds=_bounds(case.tolerance), reason=html.escape(case.tolerance.reason))


def _bounds(tolerance: Tolerance) -> str:
    """The bounds `measure` decides PASS by, so the page shows what a verdict means; a tie
    share of 1 or a minimum of 0 bounds nothing, so it is left out."""
    scope = "on every pixel" if tolerance.statistical else "outside ties"
    parts = [f"max {tolerance.max_lsb} LSB {scope}"]
    if tolerance.max_tie_share < 1:
        parts.append(f"ties &le; {tolerance.max_tie_share:.0%}")
    for name, value in (("within 1 LSB", tolerance.min_within_1),
                        ("within 2 LSB", tolerance.min_within_2)):
        if value:
            parts.append(f"{name} &ge; {value:.1%}")
    if tolerance.min_psnr_db:
        parts.append(f"PSNR &ge; {tolerance.min_psnr_db:.1f} dB")
    return ", ".join(parts)
