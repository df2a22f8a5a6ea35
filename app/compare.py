"""GPU against the CPU reference: per-case metrics, the tolerances the techniques declare,
diff pictures and the HTML report. Tests, `texlab compare` and the report all go through
`compare_case`."""

from __future__ import annotations

import html
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from app import techniques
from app.core import conformance
from app.core.scene import ImageTexture
from app.cpu import renderer as cpu
from app.cpu.renderer import Reference
from app.cpu.sampling import MODELS as ARITHMETIC
from app.cpu.sampling import TextureStore
from app.imaging.io import write_bytes, write_json, write_picture, write_png
from app.techniques import Inputs, Technique
from app.techniques.base import State, state_label
from app.techniques.tolerances import Cap, Numbers, Rules, Tolerance

# -- the bounds each technique declares (app.techniques.tolerances) ------------------------


def tolerance_for(technique: Technique | str, state: State, model: str = "spec") -> Tolerance:
    """The technique's Tolerance for `state` (a technique or a registered one's name), the
    reference drawn with the arithmetic `model` ("spec" or "llvmpipe")."""
    return bound_for(_declaring(technique).tolerances, {**state, "model": model})


def cap_for(technique: Technique | str, state: State) -> Cap:
    """The technique's Cap on the share of unconstrained pixels in `state`."""
    return bound_for(_declaring(technique).caps, state)


def bound_for(rules: Rules, facts: State) -> Tolerance | Cap:
    """The bound of the first rule whose conditions all hold of `facts`, else the default."""
    for rule in rules.rules:
        if all(_holds(facts.get(name), condition) for name, condition in rule.when.items()):
            return rule.bound
    return rules.default


def _holds(value, condition) -> bool:
    return value in condition if isinstance(condition, (tuple, Numbers)) else value == condition


def _declaring(technique: Technique | str) -> Technique:
    return technique if isinstance(technique, Technique) else techniques.get(technique)


# -- the conformance model's verdicts ----------------------------------------------------

@dataclass(frozen=True)
class Model:
    """A way of checking the GPU: `conformance` and `profile` by intervals (app.core.conformance),
    `spec` and `llvmpipe` by one reference picture within the technique's tolerances."""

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


def judged_statistically(frame, max_anisotropy: float = 16.0) -> bool:
    """States the conformance model has no interval for: anisotropic filtering (its
    footprint and probes are implementation-defined, EXT_texture_filter_anisotropic) and
    the bump shader's normals perturbed from filtered heights. They are judged against the
    spec model's statistical tolerances instead."""
    for draw in _all_draws(frame):
        if not draw.material.model.bounded(draw.material):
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
    furthest = np.zeros(4, dtype=np.int16)  # a pixel inside its interval is 0 from it
    if not passed:
        shown, lo, hi = gpu[outside].astype(np.int16), reference.lo[outside], reference.hi[outside]
        furthest = np.maximum(np.maximum(lo - shown, shown - hi), 0).max(axis=0)
    width = (reference.hi.astype(np.int16) - reference.lo).max(axis=-1)
    share = float(reference.unconstrained.mean())
    return IntervalMetrics(tuple(int(v) for v in furthest), int(outside.sum()),
                           float(outside.mean()), share, float(width.mean()),
                           passed and share <= cap.max_unconstrained)


def interval_heat_map(gpu: np.ndarray, reference: Reference) -> np.ndarray:
    """Black inside a constrained interval, grey inside an unconstrained one, red outside."""
    _, outside = conformance.verdict(gpu, reference.lo, reference.hi)
    picture = np.zeros((*outside.shape, 4), dtype=np.uint8)
    picture[..., 3] = 255
    picture[reference.unconstrained] = (110, 110, 110, 255)
    picture[outside] = (255, 40, 40, 255)
    return picture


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
    reference, bound, metrics = judge(renderer, technique, state, frame, size, gpu, model,
                                      read_back)
    return Case(technique.name, dict(state), size, gpu, reference, bound, metrics, model)


def judge(renderer, technique: Technique | str, state: State, frame, size, gpu, model: str,
          read_back, textures: TextureStore | None = None, draw_reference=cpu.render):
    """(reference, bound, metrics) of the GPU's picture of `frame`. Under "conformance" (or
    "profile": this driver's card) every pixel must lie in its interval, the bound being the
    technique's Cap; under "spec" or "llvmpipe", and where a state has no interval model, the
    reference follows that arithmetic and the difference must be within the Tolerance.
    `textures`: textures' levels kept between calls (the window's reference view);
    `draw_reference`: cpu.render, or what draws the same picture with its arguments (the
    reference view's two processes, app.ui.reference_helper)."""
    if MODELS[model].intervals and not judged_statistically(frame, renderer.max_anisotropy):
        precision = (driver_precision(renderer.gl.renderer) if model == "profile"
                     else conformance.SPEC_MINIMUM)
        device = cpu.Device(max_anisotropy=renderer.max_anisotropy, read_back=read_back,
                            precision=precision)
        reference = draw_reference(frame, size, device, textures=textures)
        cap = cap_for(technique, state)
        return reference, cap, measure_interval(gpu, reference, cap)
    arithmetic = arithmetic_of(model)
    device = cpu.Device(arithmetic, renderer.max_anisotropy, read_back)
    reference = draw_reference(frame, size, device, textures=textures)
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
