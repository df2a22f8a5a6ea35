"""`texlab tour --html DIR`: the tour as a static deck. One page (index.html, its style and
script inline: no network, no external scripts or fonts) and the pictures beside it. Each
stop shows its picture and caption; a stop that compares two states gets a before/after
slider over the two full pictures; a stop where motion matters gets a GIF. The arrow keys,
PageUp/PageDown, Home and End move between stops, and the address (#stop-7) keeps the place.
"""

from __future__ import annotations

import html
from pathlib import Path

from app.errors import warn
from app.imaging.io import gif_bytes, write_bytes, write_picture
from app.progress import Progress
from app.split import differences, half_label
from app.techniques.base import Inputs
from app.tour import Stop, Tour

GIF_FRAMES, GIF_FPS = 24, 12.0  # two seconds of motion
PAGE = "index.html"


def write_deck(renderer, tour: Tour, folder: Path, size: tuple[int, int],
               force: bool = False) -> Path:
    """folder/PAGE and its pictures; nothing is replaced without `force`."""
    page = folder / PAGE
    folder.mkdir(parents=True, exist_ok=True)
    progress = Progress("tour", len(tour.stops))
    sections = []
    for stop in tour.stops:
        reason = stop.technique.unavailable(stop.state, renderer.features)
        if reason:
            warn(f"tour: stop {stop.number} left out here: {stop.technique.name} {reason}")
            continue
        sections.append(_section(stop, _pictures(renderer, stop, folder, size, force), size))
        progress.step(stop.title)
    text = _PAGE.format(title=html.escape(tour.title), sections="\n".join(sections),
                        count=len(sections), width=max(size[0], 720), script=_SCRIPT)
    write_bytes(page, text.encode(), force=force)
    progress.done(f"{len(sections)} stops in {page}")
    return page


def _render(renderer, stop: Stop, state, size, time: float):
    frame = stop.camera.apply(stop.technique.frame(state, Inputs(size, time)))
    return renderer.render(frame, size)


def _pictures(renderer, stop: Stop, folder: Path, size, force: bool) -> dict[str, str]:
    """The stop's files: `after` (its state), `before` (the split's other state), `motion`
    (a GIF from the stop's time on); names relative to the page."""
    stem = f"stop-{stop.number:02d}"
    files = {"after": f"{stem}.png"}
    write_picture(folder / files["after"], _render(renderer, stop, stop.state, size, stop.time),
                  force)
    if stop.split is not None:
        files["before"] = f"{stem}-before.png"
        write_picture(folder / files["before"],
                      _render(renderer, stop, stop.left_state, size, stop.time), force)
    if stop.motion:
        files["motion"] = f"{stem}.gif"
        frames = [_render(renderer, stop, stop.state, size, stop.time + n / GIF_FPS)
                  for n in range(GIF_FRAMES)]
        write_bytes(folder / files["motion"], gif_bytes(frames, GIF_FPS), force)
    return files


def _section(stop: Stop, files: dict[str, str], size) -> str:
    alt = html.escape(stop.title, quote=True)
    if "before" in files:
        names = differences(stop.technique, stop.left_state, stop.state)
        figure = _SLIDER.format(before=files["before"], after=files["after"], alt=alt,
                                left=html.escape(half_label(stop.left_state, names)),
                                right=html.escape(half_label(stop.state, names)))
    else:
        figure = f'<img class="still" src="{files["after"]}" alt="{alt}">'
    if "motion" in files:
        figure += f'\n<img class="motion" src="{files["motion"]}" alt="{alt}, in motion">'
    formula = f'<p class="formula">{html.escape(stop.formula)}</p>' if stop.formula else ""
    return _SECTION.format(number=stop.number, title=html.escape(stop.title), figure=figure,
                           point=html.escape(stop.point), formula=formula,
                           look=html.escape(stop.look),
                           command=html.escape(" ".join(["texlab", "shot",
                                                         *stop.shot_args(size),
                                                         "-o", f"stop-{stop.number}.png"])))


_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<meta name="viewport" content="width=device-width, initial-scale=1">
<style>
body {{ font: 16px/1.5 system-ui, sans-serif; margin: 0; background: #16181d; color: #ddd; }}
header {{ padding: 0.6em 1.5em; color: #ffd75a; display: flex; flex-wrap: wrap; gap: 2em; }}
section {{ padding: 0 1.5em 2em; max-width: {width}px; }}
section[hidden] {{ display: none; }}
h2 {{ margin: 0.2em 0; font-size: 1.3em; }}
figure {{ margin: 0; }} img {{ display: block; max-width: 100%; image-rendering: pixelated; }}
.motion {{ margin-top: 8px; }}
.slider {{ position: relative; display: inline-block; }}
.slider .before {{ position: absolute; left: 0; top: 0; clip-path: inset(0 50% 0 0); }}
.slider input {{ width: 100%; }}
.labels {{ display: flex; justify-content: space-between; font-size: 0.85em; color: #9cf; }}
.formula {{ color: #ffd75a; font-family: ui-monospace, monospace; }}
.look {{ color: #aaa; }} code {{ color: #9cf; font-size: 0.85em; }}
nav button {{ background: #2a2d35; color: #ddd; border: 1px solid #444; padding: 2px 10px; }}
</style></head><body>
<header><b>{title}</b><span>stop <span id="number">1</span> of {count}</span>
<nav><button id="back">&larr; back</button> <button id="next">next &rarr;</button></nav>
<span>keys: &larr; &rarr; PageUp PageDown Home End</span></header>
{sections}
<script>{script}</script>
</body></html>
"""

_SECTION = """<section class="stop" id="stop-{number}" hidden>
<h2>{number}. {title}</h2>
<figure>{figure}</figure>
<p class="point">{point}</p>
{formula}
<p class="look">Look: {look}</p>
<p><code>{command}</code></p>
</section>"""

_SLIDER = """<div class="slider"><img class="after" src="{after}" alt="{alt}, after">
<img class="before" src="{before}" alt="{alt}, before">
<input type="range" min="0" max="100" value="50" aria-label="before / after">
<div class="labels"><span>&larr; {left}</span><span>{right} &rarr;</span></div></div>"""

# The deck's behaviour: one stop shown at a time, the keys and buttons move, the address
# keeps the place; each slider clips the 'before' picture at its handle.
_SCRIPT = """
const stops = [...document.querySelectorAll("section.stop")];
let current = 0;
function show(index) {
  current = Math.max(0, Math.min(stops.length - 1, index));
  stops.forEach((stop, k) => { stop.hidden = k !== current; });
  document.getElementById("number").textContent = current + 1;
  history.replaceState(null, "", "#" + stops[current].id);
}
document.addEventListener("keydown", event => {
  const moves = {ArrowRight: 1, PageDown: 1, " ": 1, ArrowLeft: -1, PageUp: -1};
  if (event.target.tagName === "INPUT" && event.key.startsWith("Arrow")) return;
  if (event.key in moves) show(current + moves[event.key]);
  else if (event.key === "Home") show(0);
  else if (event.key === "End") show(stops.length - 1);
  else return;
  event.preventDefault();
});
document.getElementById("next").onclick = () => show(current + 1);
document.getElementById("back").onclick = () => show(current - 1);
for (const slider of document.querySelectorAll(".slider")) {
  const range = slider.querySelector("input"), before = slider.querySelector(".before");
  range.addEventListener("input", () => {
    before.style.clipPath = `inset(0 ${100 - range.value}% 0 0)`;
  });
}
const start = stops.findIndex(stop => "#" + stop.id === location.hash);
show(start < 0 ? 0 : start);
"""
