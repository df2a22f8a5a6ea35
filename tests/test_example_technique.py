"""A technique is one module: registered, a 30-line example gets the window's keys, the HUD,
`texlab list`, the gallery and the GPU-vs-CPU comparison without a line anywhere else."""

from __future__ import annotations

import json

import pytest

from app import textures
from app.cli import main
from app.core.geometry import rectangle
from app.core.scene import Draw, Frame, Material, Sampler, TexEnvStage, TextureUnit
from app.techniques import TECHNIQUES, Inputs, Option, Technique
from app.techniques.base import Range
from app.techniques.canvas import Canvas
from app.techniques.tolerances import TEXEL_EDGES, Cap, Rule, Rules, Tolerance

SIZE = "96x60"


class Tiles(Technique):  # the example: 30 lines, as a new technique's module would be
    name = "example-tiles"
    title = "Example: tiles"
    summary = "a checker repeated across the window, filtered or not"
    options = (
        Option("filter", ("NEAREST", "LINEAR"), "NEAREST", "f",
               "the magnification filter", gl=lambda v: f"GL_TEXTURE_MAG_FILTER = GL_{v}"),
        Option("repeats", Range(1, 4, 1, integer=True), 2, "n",
               "how often the checker repeats across the window",
               gl=lambda v: f"u and v from 0 to {v}: GL_REPEAT"),
    )
    showcase = ({}, {"filter": "LINEAR", "repeats": 3})
    tolerances = Rules(default=Tolerance(1, 0.02, "bilinear may differ by one step"))
    caps = Rules(Rule({"filter": "LINEAR"}, Cap(0.6, "black against white, 6 pixels a texel: "
                                                  "most pixels blend two texels")),
                 default=TEXEL_EDGES)

    def build(self, state, inputs: Inputs) -> Frame:
        width, height = inputs.size
        canvas = Canvas(inputs.size, width / 2, height / 2, height / 2)  # world = pixels
        n = state["repeats"]
        quad = rectangle(0, 0, width, height, uv=((0, 0), (n, 0), (n, n), (0, n)))
        sampler = Sampler(state["filter"], state["filter"], "REPEAT", "REPEAT")
        unit = TextureUnit(textures.shipped("tiny-checker"), sampler, TexEnvStage("REPLACE"))
        return Frame(canvas.camera(), (Draw(quad, Material((unit,))),))


@pytest.fixture
def tiles():
    with TECHNIQUES.registered(Tiles()) as technique:
        yield technique


def test_the_window_gives_it_a_number_key_option_keys_help_and_hud(tiles):
    from app.ui.hud import hud_rows
    from app.ui.session import Session

    first = TECHNIQUES[0]
    session = Session.start(first, first.state(), size=(96, 60))
    session.press(str(len(TECHNIQUES)))  # its number: the last
    assert session.technique is tiles
    session.press("f")
    session.press("n")
    assert session.state == tiles.state({"filter": "LINEAR", "repeats": 3})
    help_text = " ".join(" ".join((row.label, *row.values)) for row in session.help_rows())
    assert "filter" in help_text and "repeats" in help_text
    rows = hud_rows(tiles, session.state, 1.0, "test", False, None)
    assert rows[0].label == f"{len(TECHNIQUES)}  Example: tiles"
    assert any("GL_TEXTURE_MAG_FILTER = GL_LINEAR" in " ".join(row.values) for row in rows)


def test_list_prints_its_options(tiles, capsys):
    assert main(["list", "--json"]) == 0
    listed = {t["name"]: t for t in json.loads(capsys.readouterr().out)}
    assert [o["name"] for o in listed["example-tiles"]["options"]] == ["filter", "repeats"]


def test_the_gallery_draws_its_showcase(gl, tmp_path, tiles):
    assert main(["gallery", "-o", str(tmp_path), "--size", SIZE]) == 0
    drawn = {entry["file"] for entry in json.loads((tmp_path / "gallery.json").read_text())}
    assert {"example-tiles-01.png", "example-tiles-02.png"} <= drawn


def test_compare_checks_every_state_against_the_reference(gl, tmp_path, tiles, capsys):
    assert main(["compare", "--technique", "example-tiles", "--size", SIZE, "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert len(report["cases"]) == 4 and all(case["passed"] for case in report["cases"])
