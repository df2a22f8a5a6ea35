"""The conformance model: per pixel, the interval of values any OpenGL implementation within
the specification's freedom may produce, and the verdict on a GPU's picture against it.

In the manner of dEQP's texture lookup verifier, the freedom is named by precision
parameters (`Precision`); the reference (app.cpu.renderer with a Device that carries them)
carries every fragment's colour as a `Span` through rasterisation, sampling and the texture
environment, and takes the hull where a choice is the implementation's: which level, which
texel, which triangle owns a pixel centre on an edge. A pixel passes when the GPU's value lies
in its interval. Where an interval says nothing (a pixel that may read either of two level
colours) it is *unconstrained*: counted, and its share capped per technique (app.compare).

The defaults are the specification's minimums, each cited below; a driver's card
(docs/drivers/<driver>.json, loaded by `load_profile`) may narrow them.

    bounds = app.cpu.renderer.render(frame, size, Device(precision=precision, ...))
    passed, outside = verdict(gpu, bounds.lo, bounds.hi)

Two kinds of state have no interval model: anisotropic filtering (the footprint is
implementation-defined) and bump mapping's perturbed normals (every value: unconstrained).
`app.compare.compare_case(..., model="conformance")` is the whole verdict of a state: these
intervals and the cap on unconstrained pixels, or for those two the spec model's statistical
tolerances (`app.compare.judged_statistically`).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np

DRIVERS = Path(__file__).resolve().parents[2] / "docs" / "drivers"
# An interval wider than this (8-bit steps, any channel) says nothing worth a verdict: the
# pixel may show either of two texels or levels of different colour.
UNCONSTRAINED_LSB = 32


@dataclass(frozen=True)
class Precision:
    """The implementation's freedom, as named precision parameters. Defaults: the minimums
    the specifications allow (OpenGL 4.6 core, and where it says nothing, the limits Vulkan
    1.3 requires of every implementation, which is what current GL hardware guarantees)."""

    name: str = "spec-minimum"
    # GL 4.6 table 23.64 (implementation-dependent values): SUBPIXEL_BITS at least 4. The
    # spec does not say how a vertex reaches that grid (rounded or truncated), so it may lie
    # a whole sub-pixel step from where the reference snaps it.
    subpixel_bits: int = 4
    # GL 4.6 section 2.3.4.1: computations within 1 part in 10^5 of their magnitude. Applied
    # to interpolated varyings and to texel coordinates (about 17 bits).
    relative_error: float = 1e-5
    # Texel coordinates and bilinear weights: GL leaves their precision to the
    # implementation; Vulkan 1.3 requires subTexelPrecisionBits >= 4 (table 53, "Required
    # Limits"). A sample within 2^-bits of a texel edge may take either texel, and a weight
    # may be that far from the exact fraction.
    subtexel_bits: int = 4
    # The weight between two mipmap levels: Vulkan's mipmapPrecisionBits >= 4.
    mipmap_bits: int = 4
    # rho (GL 4.6 equation 8.7 and the conditions after it): "any" is every f with
    # max(mu, mv) <= f <= mu + mv; "exact" is equation 8.6's sqrt of the sum of squares.
    rho: str = "any"
    # Derivatives for implicit LOD (GLSL 4.60 section 8.14.1, dFdx): per 2 x 2 quad from
    # either row or column ("coarse") or per pixel ("fine"); the set the driver may use.
    derivatives: tuple[str, ...] = ("coarse", "fine")
    # lambda's own precision beyond rho: GL does not bound it; Vulkan's mipmapPrecisionBits
    # (4) snaps the level fraction to 1/16, so lambda may be off by that much.
    lod_error: float = 1.0 / 16.0
    # A filtered (LINEAR) value may be stored at 8 bits between its lerps (8-bit hardware
    # filtering units, as llvmpipe's): up to this many steps from exact arithmetic.
    filter_lsb: float = 1.0
    # Shaders evaluate their own formulas (a procedural pattern, a ramp) in float32: steps.
    shader_lsb: float = 1.0
    doc: str = ("the specification's minimums: 4 sub-pixel bits, either owner of a shared "
                "edge, 4 sub-texel and 4 mipmap bits, any rho from max(mu, mv) to mu + mv, "
                "coarse or fine derivatives, lambda within 1/16")

    @property
    def subtexel(self) -> float:
        return 2.0 ** -self.subtexel_bits

    @property
    def vertex_error(self) -> float:
        """How far (pixels, per axis) the implementation's snapped vertex may lie from the
        reference's, which rounds to 1/256 (app.cpu.raster): a step of its grid (rounded or
        truncated) and half a step of the reference's."""
        return 2.0 ** -self.subpixel_bits + 0.5 / 256.0


SPEC_MINIMUM = Precision()


def card_path(driver: str) -> Path:
    return DRIVERS / f"{driver}.json"


def load_profile(source: str | Path) -> Precision:
    """A driver's card: a driver name (docs/drivers/<name>.json) or a path. The card is a
    JSON object {"driver": name, "precision": {parameter: value, ...}, ...}; parameters not
    named keep the specification's minimum, and a card may not widen a minimum."""
    path = Path(source) if str(source).endswith(".json") else card_path(str(source))
    try:
        card = json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"{path}: no such driver card") from None
    except json.JSONDecodeError as error:
        raise ValueError(f"{path}: not JSON ({error.msg}, line {error.lineno})") from None
    return precision_from_card(card, str(path))


def precision_from_card(card: dict, where: str = "card") -> Precision:
    known = {f.name: f for f in fields(Precision)}
    values = card.get("precision") if isinstance(card, dict) else None
    if not isinstance(values, dict):
        raise ValueError(f"{where}: needs a 'precision' object")
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise ValueError(f"{where}: unknown precision parameter {', '.join(unknown)}")
    if "derivatives" in values:
        values = {**values, "derivatives": tuple(values["derivatives"])}
    precision = replace(SPEC_MINIMUM, name=str(card.get("driver", where)), **values)
    _check_narrower(precision, where)
    return precision


def _check_narrower(precision: Precision, where: str) -> None:
    spec = SPEC_MINIMUM
    wider = [name for name, is_wider in (
        ("subpixel_bits", precision.subpixel_bits < spec.subpixel_bits),
        ("subtexel_bits", precision.subtexel_bits < spec.subtexel_bits),
        ("mipmap_bits", precision.mipmap_bits < spec.mipmap_bits),
        ("relative_error", precision.relative_error > spec.relative_error),
        ("lod_error", precision.lod_error > spec.lod_error),
        ("rho", precision.rho not in ("any", "exact")),
        ("derivatives", not set(precision.derivatives) <= {"coarse", "fine"}
         or not precision.derivatives),
        ) if is_wider]
    if wider:
        raise ValueError(f"{where}: {', '.join(wider)} outside what the specification allows")


def card(precision: Precision, **facts) -> dict:
    """The JSON card of a precision (what `texlab fingerprint` writes), with measured facts."""
    values = asdict(precision)
    values.pop("name")
    values.pop("doc")
    values["derivatives"] = list(values["derivatives"])
    return {"driver": precision.name, "precision": values, **facts}


# -- the interval and the verdict ----------------------------------------------------------

def verdict(gpu: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """(passed, outside): whether every pixel of `gpu` lies in [lo, hi] in every channel, and
    the H x W mask of those that do not."""
    outside = np.any((gpu < lo) | (gpu > hi), axis=-1)
    return not outside.any(), outside


def unconstrained_mask(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.any(hi.astype(np.int16) - lo.astype(np.int16) > UNCONSTRAINED_LSB, axis=-1)
