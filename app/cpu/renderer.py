"""The CPU reference renderer: a Frame drawn in numpy from the OpenGL specification.

It reads the same Frame as the GPU renderer and nothing else of the GPU path, except, where
a texture's mipmaps were built by the hardware, the levels read back from it (`Device`).
Along with the picture it returns a *tie mask*: pixels where the reference itself cannot say
which of two answers a conforming float32 implementation must give (a NEAREST sample on a
texel edge, a colour exactly between two 8-bit values, two surfaces at the same depth).
Comparisons hold every other pixel to the technique's tolerance and report how many were
ties. Rasterisation, the alpha and depth tests are this module's; each draw's vertex outputs
and fragment stage are its material's shading model's (app.shading).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from app.core.conformance import Precision, unconstrained_mask
from app.core.scene import Draw, Frame, gl_rows
from app.cpu import trace
from app.cpu.raster import rasterize
from app.cpu.sampling import SPEC, PrecisionModel, TextureStore
from app.cpu.span import Span

# A result this close to the middle between two 8-bit values may round either way on
# float32 hardware (its arithmetic differs from float64 in about the 7th digit). Measured
# over 300 random frames: 1e-3 leaves no disagreement outside the ties, 3e-4 leaves some.
ROUNDING_TIE_LSB = 1e-3
# Two fragments whose window depths differ by less than this may pass the depth test in
# either order (24-bit depth buffer: one step is 6e-8).
DEPTH_TIE = 4e-7


@dataclass(frozen=True)
class Device:
    """What the reference knows of the GPU it is compared with: the precision model to
    follow, GL_MAX_TEXTURE_MAX_ANISOTROPY, and the mipmap levels the hardware generated
    (texture key -> images, level 0 first)."""

    model: PrecisionModel = SPEC
    max_anisotropy: float = 16.0
    read_back: dict = field(default_factory=dict)
    # The conformance model's parameters: with them the reference draws intervals (Span
    # colours, `Reference.lo` and `hi`) instead of one picture with ties.
    precision: Precision | None = None


@dataclass
class Reference:
    """The reference picture (RGBA8, row 0 on top) and its tie mask (H x W bool); under the
    conformance model also the interval [lo, hi] of every pixel (RGBA8), the picture being
    its middle, and the pixels whose interval says nothing (app.core.conformance)."""

    image: np.ndarray
    ties: np.ndarray
    lo: np.ndarray | None = None
    hi: np.ndarray | None = None
    unconstrained: np.ndarray | None = None


def render(frame: Frame, size: tuple[int, int], device: Device | None = None,
           scissor: tuple[int, int, int, int] | None = None,
           textures: TextureStore | None = None) -> Reference:
    """The picture of `frame` on a viewport of `size`; with a `scissor` box (x, y, width,
    height in window coordinates, y up; the GL scissor test, 4.6 section 14.9.2) only the
    pixels inside it, exactly as the whole picture has them there (derivatives still come
    from whole 2 x 2 quads). `textures` keeps the textures' levels between renders (a probe
    renders one pixel many times); it takes what it lacks of the device's read-back."""
    device = device or Device()
    textures = TextureStore() if textures is None else textures
    textures.receive(device.read_back)
    colour, ties = _render_rows(frame, size, device, textures, scissor or (0, 0, *size))
    if device.precision is not None:
        return _bounds(colour)
    ties |= _rounding_ties(colour)
    image = np.floor(np.clip(colour, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    trace.record("framebuffer", colour=colour, image=image, ties=ties)
    # window row 0 is the bottom, image row 0 the top
    return Reference(gl_rows(image), gl_rows(ties))


def _bounds(colour: Span) -> Reference:
    """RGBA8 bounds of float intervals: every value a correctly rounded conversion (GL 4.6
    section 2.3.5.1) of a value in the interval gives, with ROUNDING_TIE_LSB of slack for
    float32 arithmetic (rows flipped to image order)."""
    lo = np.floor(np.clip(colour.lo, 0.0, 1.0) * 255.0 + 0.5 - ROUNDING_TIE_LSB)
    hi = np.floor(np.clip(colour.hi, 0.0, 1.0) * 255.0 + 0.5 + ROUNDING_TIE_LSB)
    lo, hi = (gl_rows(np.clip(part, 0, 255).astype(np.uint8)) for part in (lo, hi))
    middle = ((lo.astype(np.uint16) + hi) // 2).astype(np.uint8)
    return Reference(middle, np.zeros(middle.shape[:2], dtype=bool), lo, hi,
                     unconstrained_mask(lo, hi))


def _render_rows(frame, size, device, textures, box):
    """Colour (float) and ties in window rows (row 0 at the bottom) of the scissor `box`,
    insets included; under the conformance model the colour is a Span."""
    x0, y0, box_width, box_height = box
    colour = np.tile(np.asarray(frame.clear_color, dtype=np.float64), (box_height, box_width, 1))
    if device.precision is not None:
        colour = Span(colour)
    ties = np.zeros((box_height, box_width), dtype=bool)
    layers, blended = [], []
    hidden = _hidden_fragments(frame, size, device, box) if device.precision is not None \
        else None
    for index, draw in frame.drawing_order:
        with trace.within(draw=index):
            fragments, layer = _draw_fragments(frame, draw, index, size, device, textures,
                                               box, hidden)
        tie_x, tie_y = fragments.tie_pixels
        ties[tie_y - y0, tie_x - x0] = True
        if layer is not None and draw.material.blend:
            blended.append((index, layer))
        elif layer is not None:
            layers.append(layer)
    depth = np.ones(box_height * box_width)
    if device.precision is not None:
        depth = (depth, depth.copy())
        if layers:
            depth = _resolve_depth_spans(layers, colour)
        for _, layer in blended:  # draw by draw, in the order given
            _blend_spans(layer, colour, depth)
    else:
        if layers:
            depth = _resolve_depth(layers, colour, ties)
        for index, layer in blended:
            with trace.within(draw=index):
                _blend(layer, colour, depth, ties)
    for number, inset in enumerate(frame.insets):
        x, y, inset_width, inset_height = inset.rect
        visible = (0, 0, min(inset_width, size[0] - x), min(inset_height, size[1] - y))
        inner = _overlap((x0 - x, y0 - y, box_width, box_height), visible)
        if inner is None:
            continue
        with trace.within(inset=number):
            trace.record("inset", rect=inset.rect, box=inner)
            inner_colour, inner_ties = _render_rows(inset.frame, (inset_width, inset_height),
                                                    device, textures, inner)
        left, bottom, inner_width, inner_height = inner
        region = (slice(bottom + y - y0, bottom + y - y0 + inner_height),
                  slice(left + x - x0, left + x - x0 + inner_width))
        colour[region] = inner_colour
        ties[region] = inner_ties
    return colour, ties


def _overlap(a, b):
    """The intersection of two (x, y, width, height) boxes, or None when it is empty."""
    left, bottom = max(a[0], b[0]), max(a[1], b[1])
    right, top = min(a[0] + a[2], b[0] + b[2]), min(a[1] + a[3], b[1] + b[3])
    return (left, bottom, right - left, top - bottom) if right > left and top > bottom else None


def _draw_fragments(frame: Frame, draw: Draw, draw_index: int, size, device, textures,
                    box, hidden=None):
    """Rasterise and shade one draw within the scissor `box`: its fragments, and (pixel
    index in the box, depth, order, colour, ties) of those that survive the alpha test, or
    None when there are none. `hidden` (the conformance model): the draws' fragments
    rasterised already (`_hidden_fragments`), and which of them no pixel can show."""
    material = draw.material
    model = material.model  # its vertex and fragment stages (app.shading)
    precision = device.precision
    if hidden is None:
        fragments = _rasterized(frame, draw, size, device, box)
    else:
        fragments = hidden.fragments[draw_index]
    if not len(fragments):
        return fragments, None
    if precision is not None:
        if hidden is not None and hidden.unseen[draw_index].any():
            fragments = fragments.select(~hidden.unseen[draw_index])  # tie pixels kept
            if not len(fragments):
                return fragments, None
        colour = model.span(material, fragments, device, textures, frame)
        certain, keep = fragments.certain.copy(), np.ones(len(fragments), dtype=bool)
        if material.alpha_test is not None:  # kept where it may pass, certain where it must
            keep = colour.hi[:, 3] >= material.alpha_test
            certain &= colour.lo[:, 3] >= material.alpha_test
        pixel = (fragments.y - box[1]) * box[2] + (fragments.x - box[0])
        order = draw_index * (1 << 32) + fragments.primitive
        parts = (pixel, fragments.depth, order, colour.lo, colour.hi, certain)
        if material.alpha_test is None:  # every fragment kept (nothing below writes them)
            return fragments, parts
        return fragments, tuple(part[keep] for part in parts)
    shade = model.shade
    if trace.active():  # one fragment at a time, so each one's steps are its own
        colour, ties = _shaded_one_by_one(shade, material, fragments, device, textures,
                                          frame)
    else:
        colour, ties = shade(material, fragments, device, textures, frame)
    keep = np.ones(len(fragments), dtype=bool)
    if material.alpha_test is not None:
        ties |= np.abs(colour[:, 3] - material.alpha_test) < 1e-6
        keep = colour[:, 3] >= material.alpha_test
    trace.record("fragments", x=fragments.x, y=fragments.y, depth=fragments.depth,
                 primitive=fragments.primitive, colour=colour, ties=ties, kept=keep,
                 alpha_test=material.alpha_test, shader=model.name)
    pixel = (fragments.y - box[1]) * box[2] + (fragments.x - box[0])
    order = draw_index * (1 << 32) + fragments.primitive
    return fragments, tuple(part[keep] for part in (pixel, fragments.depth, order, colour, ties))


def _rasterized(frame: Frame, draw: Draw, size, device, box):
    """One draw's fragments within the scissor `box` (with the conformance model's coverage
    band where the device has its precision)."""
    mesh, material = draw.mesh, draw.material
    mvp = np.array(frame.mvp(draw, size), dtype=np.float64)
    positions = np.concatenate([mesh.positions, np.ones((len(mesh.positions), 1))], axis=1)
    clip = positions.astype(np.float64) @ mvp.T
    band = 0.0 if device.precision is None else coverage_band(device.precision)
    return rasterize(clip, _varyings(frame, draw, material.model), mesh.indices, size,
                     perspective=material.interpolation == "perspective",
                     cull_back_faces=material.cull_back_faces, scissor=box, band=band)


@dataclass
class _Hidden:
    """Every draw's fragments (draw index -> Fragments) and per draw a mask of those no
    pixel can show (`_hidden_fragments`)."""

    fragments: dict
    unseen: dict


def _hidden_fragments(frame: Frame, size, device, box) -> _Hidden:
    """The depth test before the fragment stage, on ranges (an early depth test that
    changes nothing the reference draws): every draw rasterised first, and per pixel the
    nearest depth of a fragment certain to be drawn whatever its colour (certain coverage,
    not blended, no alpha test, passing GL_LESS against the cleared 1.0). A fragment
    farther than that by more than DEPTH_TIE is no candidate of `_resolve_depth_spans`
    (the nearest certain fragment it finds is at least as near), and a blended one cannot
    pass (the depth a pixel may hold is at most that); a fragment of a draw neither blended
    nor alpha-tested at depth 1.0 or more fails GL_LESS. Neither needs its colour."""
    fragments = {index: _rasterized(frame, draw, size, device, box)
                 for index, draw in frame.drawing_order}
    nearest = np.full(box[2] * box[3], np.inf)
    for index, draw in frame.drawing_order:
        part = fragments[index]
        if draw.material.blend or draw.material.alpha_test is not None or not len(part):
            continue
        sure = part.certain & (part.depth < 1.0)
        pixel = (part.y - box[1]) * box[2] + (part.x - box[0])
        np.minimum.at(nearest, pixel[sure], part.depth[sure])
    unseen = {}
    for index, draw in frame.drawing_order:
        part = fragments[index]
        pixel = (part.y - box[1]) * box[2] + (part.x - box[0])
        unseen[index] = part.depth > nearest[pixel] + DEPTH_TIE
        if not (draw.material.blend or draw.material.alpha_test is not None):
            unseen[index] |= part.depth >= 1.0
    return _Hidden(fragments, unseen)


def _shaded_one_by_one(shade, material, fragments, device, textures, frame):
    """The fragment stage run on each fragment alone, under trace.within(fragment=k): every
    step of it is elementwise, so the results are those of the whole batch."""
    results = []
    for k in range(len(fragments)):
        with trace.within(fragment=k):
            results.append(shade(material, fragments.select([k]), device, textures, frame))
    return (np.concatenate([colour for colour, _ in results]),
            np.concatenate([ties for _, ties in results]))


def _varyings(frame: Frame, draw: Draw, model) -> dict[str, np.ndarray]:
    """Per-vertex outputs of the vertex stage: the shading model's own (the primary colour,
    or the bump shader's world-space frame), and per texture unit its coordinates through
    the texture matrix."""
    mesh = draw.mesh
    varyings = model.varyings(frame, draw)
    for index, unit in enumerate(draw.material.units):
        uv = (mesh.uv if unit.uv_set == 0 else mesh.uv2).astype(np.float64)
        scale_u, scale_v, offset_u, offset_v = unit.uv_transform
        # as the vertex shader: uv * scale + uv.yx * skew, then the offset
        coord = uv * (scale_u, scale_v) + uv[:, ::-1] * unit.uv_skew
        varyings[f"coord{index}"] = coord + (offset_u, offset_v)
    return varyings


def _resolve_depth(layers, colour: np.ndarray, ties: np.ndarray) -> None:
    """GL_LESS against a buffer cleared to 1.0, without blending: each pixel keeps its nearest
    fragment, the first drawn among equals, which is what drawing in order leaves behind."""
    pixel, depth, order, shaded, fragment_ties = (np.concatenate(parts)
                                                  for parts in zip(*layers, strict=True))
    passes = depth < 1.0
    pixel, depth, order, shaded, fragment_ties = (a[passes] for a in
                                                  (pixel, depth, order, shaded, fragment_ties))
    ranked = np.lexsort((order, depth, pixel))
    pixel, depth, shaded, fragment_ties = pixel[ranked], depth[ranked], shaded[ranked], \
        fragment_ties[ranked]
    first = np.ones(len(pixel), dtype=bool)
    first[1:] = pixel[1:] != pixel[:-1]
    if trace.active():  # the candidates nearest first, and the winner of each pixel
        trace.record("depth test", pixel=pixel, depth=depth, order=order[ranked], wins=first)
    flat_colour = colour.reshape(-1, 4)
    flat_ties = ties.reshape(-1)
    flat_colour[pixel[first]] = shaded[first]
    flat_ties[pixel[first]] |= fragment_ties[first]
    # A runner-up almost as near as the winner, with another colour, makes the pixel a tie.
    runner_up = np.flatnonzero(~first)
    runner_up = runner_up[~first[runner_up] & first[runner_up - 1]]
    close = (depth[runner_up] - depth[runner_up - 1] < DEPTH_TIE) & \
        np.any(shaded[runner_up] != shaded[runner_up - 1], axis=1)
    flat_ties[pixel[runner_up[close]]] = True
    depth_buffer = np.ones(len(flat_ties))
    depth_buffer[pixel[first]] = depth[first]
    return depth_buffer


# -- blending: glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA), after the fragment stage -------
#
# GL 4.6 section 17.3.6.1: on a fixed-point buffer the source colour is clamped to [0, 1],
# the destination is the stored RGBA8 value, and result = src * As + dst * (1 - As), stored
# rounded to 8 bits like any colour (section 2.3.5.1). The spec leaves the blend's own
# arithmetic free ("the implementation's own precision"): the reference evaluates it in
# float64 and rounds once; the conformance model allows one 8-bit step either way.

def _over(source, destination):
    """The blending equation on 8-bit stored destination values (float or Span)."""
    source = np.clip(source, 0.0, 1.0)
    alpha = np.repeat(source[:, 3:], 4, axis=1)
    return source * alpha + destination * (1.0 - alpha)


def _stored(colour: np.ndarray, slack: float = 0.0) -> np.ndarray:
    """What an RGBA8 framebuffer holds for `colour`, back as a float; `slack` (in steps)
    moves the rounding point, so -/+ ROUNDING_TIE_LSB give the least and greatest value a
    float32 implementation may store."""
    return np.floor(np.clip(colour, 0.0, 1.0) * 255.0 + 0.5 + slack) / 255.0


def _fragment_rounds(pixel, order):
    """Indices of a draw's fragments in rounds: each round holds at most one fragment per
    pixel, and a pixel's fragments come in primitive order, round after round."""
    ranked = np.lexsort((order, pixel))
    starts = np.r_[True, pixel[ranked][1:] != pixel[ranked][:-1]]
    rank = np.arange(len(ranked)) - np.maximum.accumulate(np.where(starts,
                                                                   np.arange(len(ranked)), 0))
    return [ranked[rank == k] for k in range(int(rank.max()) + 1)] if len(ranked) else []


def _blend(layer, colour: np.ndarray, depth: np.ndarray, ties: np.ndarray) -> None:
    """One blended draw over the picture so far: each fragment that passes GL_LESS blends
    onto the stored value and writes its depth, a pixel's fragments one after another."""
    pixel, fragment_depth, order, shaded, fragment_ties = layer
    flat_colour, flat_ties = colour.reshape(-1, 4), ties.reshape(-1)
    for round_ in _fragment_rounds(pixel, order):
        at, z = pixel[round_], fragment_depth[round_]
        near = np.abs(z - depth[at]) < DEPTH_TIE
        passes = z < depth[at]
        flat_ties[at[near]] = True
        at, z, source = at[passes], z[passes], shaded[round_][passes]
        destination = _stored(flat_colour[at])
        result = _over(source, destination)
        flat_ties[at] |= fragment_ties[round_][passes] | _rounding_ties(result)
        flat_colour[at] = _stored(result)
        depth[at] = z
        trace.record("blend", fragment=round_[passes], source=source,
                     destination=destination, result=result, depth=z)


def _blend_spans(layer, colour: Span, depth) -> None:
    """A blended draw on intervals. A fragment certain to be drawn and certain to pass the
    depth test gives its pixel the blend's interval; one that may be drawn or may pass, the
    hull of that and what was there."""
    pixel, fragment_depth, order, lo, hi, certain = layer
    depth_lo, depth_hi = depth
    flat = Span(colour.lo.reshape(-1, 4), colour.hi.reshape(-1, 4))
    for round_ in _fragment_rounds(pixel, order):
        at, z = pixel[round_], fragment_depth[round_]
        may = z < depth_hi[at] + DEPTH_TIE
        must = certain[round_] & (z < depth_lo[at] - DEPTH_TIE) & may
        at, z, must = at[may], z[may], must[may]
        beneath = Span(_stored(flat.lo[at], -ROUNDING_TIE_LSB),
                       _stored(flat.hi[at], ROUNDING_TIE_LSB))
        blended = _over(Span(lo[round_][may], hi[round_][may]), beneath)
        step = 1.0 / 255.0  # the blend's own arithmetic: one 8-bit step either way
        blended = Span(blended.lo - step, blended.hi + step)
        result = Span(np.where(must[:, None], blended.lo, np.minimum(blended.lo, flat.lo[at])),
                      np.where(must[:, None], blended.hi, np.maximum(blended.hi, flat.hi[at])))
        flat[at] = result
        depth_lo[at] = np.minimum(depth_lo[at], z)
        depth_hi[at] = np.where(must, z, depth_hi[at])
    colour.lo, colour.hi = flat.lo.reshape(colour.lo.shape), flat.hi.reshape(colour.hi.shape)


def _rounding_ties(colour: np.ndarray) -> np.ndarray:
    scaled = np.clip(colour, 0.0, 1.0) * 255.0
    return np.any(np.abs(scaled - np.floor(scaled) - 0.5) < ROUNDING_TIE_LSB, axis=-1)


# -- the conformance model: Span colours (app.core.conformance) ---------------------------------

def coverage_band(precision: Precision) -> float:
    """How far (pixels) a pixel centre may lie from an edge and still be covered otherwise
    by another implementation: its vertices may sit `vertex_error` from the reference's on
    each axis, which moves an edge by up to sqrt(2) times that. A centre exactly on an edge
    is inside the band too: the fill rule (GL 4.6 section 14.6.1) gives it to one of the
    triangles sharing the edge, and which one is the implementation's."""
    return np.sqrt(2.0) * precision.vertex_error + 1e-9


def varying_error(fragments, name: str, precision: Precision) -> np.ndarray:
    """How far another implementation's value of varying `name` may lie from the exact one:
    its arithmetic (`relative_error` of the plane equation's terms), and its vertices, which
    may sit `vertex_error` pixels from these on each axis and carry the varying along with
    them (its change over that many pixels)."""
    moved = precision.vertex_error * (np.abs(fragments.ddx[name]) + np.abs(fragments.ddy[name]))
    return fragments.error_bound(name, precision.relative_error) + moved


def conformance_footprint(fragments, name: str, precision: Precision):
    """The footprint of varying `name` with another implementation's error (varying_error)."""
    return fragments.footprint(name, varying_error(fragments, name, precision))


def _resolve_depth_spans(layers, colour: Span) -> None:
    """The depth test on ranges: a pixel may show any fragment nearer than (or within
    DEPTH_TIE of) its nearest *certain* fragment, or that one; where no fragment is certain,
    also what lay beneath (the clear colour)."""
    pixel, depth, order, lo, hi, certain = (np.concatenate(parts)
                                            for parts in zip(*layers, strict=True))
    passes = depth < 1.0
    if not passes.all():  # the mask's indices found once, not once per array
        passes = np.flatnonzero(passes)
        pixel, depth, order, lo, hi, certain = (a[passes] for a in
                                                (pixel, depth, order, lo, hi, certain))
    ranked = np.lexsort((order, depth, pixel))
    pixel, depth, lo, hi, certain = (a[ranked] for a in (pixel, depth, lo, hi, certain))
    starts = np.flatnonzero(np.r_[True, pixel[1:] != pixel[:-1]])
    group = np.cumsum(np.r_[True, pixel[1:] != pixel[:-1]]) - 1
    # Depth of each pixel's nearest certain fragment (inf where none is certain).
    certain_depth = np.where(certain, depth, np.inf)
    nearest_certain = np.minimum.reduceat(certain_depth, starts)
    candidate = depth <= nearest_certain[group] + DEPTH_TIE
    flat_lo, flat_hi = colour.lo.reshape(-1, 4).copy(), colour.hi.reshape(-1, 4).copy()
    pixels = pixel[starts]
    keeps_beneath = ~np.isfinite(nearest_certain)
    big = np.where(candidate[:, None], lo, np.inf)
    small = np.where(candidate[:, None], hi, -np.inf)
    least = np.minimum.reduceat(big, starts, axis=0)
    greatest = np.maximum.reduceat(small, starts, axis=0)
    beneath_lo, beneath_hi = flat_lo[pixels], flat_hi[pixels]
    flat_lo[pixels] = np.where(keeps_beneath[:, None], np.minimum(least, beneath_lo), least)
    flat_hi[pixels] = np.where(keeps_beneath[:, None], np.maximum(greatest, beneath_hi),
                               greatest)
    colour.lo, colour.hi = flat_lo.reshape(colour.lo.shape), flat_hi.reshape(colour.hi.shape)
    # The depth each pixel may hold: from its nearest candidate to its nearest certain
    # fragment (the cleared 1.0 where none is certain).
    depth_lo, depth_hi = np.ones(len(flat_lo)), np.ones(len(flat_lo))
    depth_lo[pixels] = np.minimum.reduceat(np.where(candidate, depth, 1.0), starts)
    depth_hi[pixels] = np.minimum(nearest_certain, 1.0)
    return depth_lo, depth_hi
