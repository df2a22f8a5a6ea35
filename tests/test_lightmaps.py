"""The lightmap baker against physics (closed forms, energy balance, shadows), the shipped
lightmaps against the baker, and `texlab bake`."""

import json
import math

import numpy as np
import pytest
from PIL import Image

from app.lightmap import baker, radiosity, room
from app.lightmap.radiosity import Rectangle
from app.techniques import Inputs, get

from conftest import ROOT
from test_cli import one_line_error, texlab

SHIPPED = ROOT / "assets" / "lightmaps"


def _grid(n):
    g = (np.arange(n) + 0.5) / n
    s, t = np.meshgrid(g, g)
    return s.ravel(), t.ravel()


def _form_factor(receiver: Rectangle, emitter: Rectangle, n: int = 40) -> float:
    """Area to area: the exact point-to-polygon factor averaged over an n x n grid."""
    s, t = _grid(n)
    points = receiver.points(s, t)
    corners = emitter.points(np.array([0.0, 1, 1, 0]), np.array([0.0, 0, 1, 1]))
    normals = np.tile(receiver.normal, (len(points), 1))
    return float(radiosity.point_to_polygon(points, normals, corners[None]).mean())


def test_parallel_unit_squares_match_the_closed_form():
    x = y = 1.0  # side / distance
    a, b = 1 + x * x, 1 + y * y
    exact = 2 / (math.pi * x * y) * (math.log(math.sqrt(a * b / (1 + x * x + y * y)))
                                     + x * math.sqrt(b) * math.atan(x / math.sqrt(b))
                                     + y * math.sqrt(a) * math.atan(y / math.sqrt(a))
                                     - x * math.atan(x) - y * math.atan(y))
    below = Rectangle((0, 0, 0), (1, 0, 0), (0, 1, 0))  # facing +z
    above = Rectangle((0, 0, 1), (0, 1, 0), (1, 0, 0))  # facing -z
    assert exact == pytest.approx(0.19982, abs=1e-5)
    assert _form_factor(below, above) == pytest.approx(exact, rel=0.02)


def test_perpendicular_unit_squares_sharing_an_edge_match_the_closed_form():
    w = h = 1.0
    ww, hh, d = w * w, h * h, w * w + h * h
    logarithm = 0.25 * math.log((1 + ww) * (1 + hh) / (1 + d)
                                * (ww * (1 + d) / ((1 + ww) * d)) ** ww
                                * (hh * (1 + d) / ((1 + hh) * d)) ** hh)
    exact = (w * math.atan(1 / w) + h * math.atan(1 / h)
             - math.sqrt(d) * math.atan(1 / math.sqrt(d)) + logarithm) / (math.pi * w)
    floor = Rectangle((0, 0, 0), (1, 0, 0), (0, 1, 0))  # z = 0, facing +z
    wall = Rectangle((0, 0, 0), (0, 1, 0), (0, 0, 1))  # x = 0, facing +x
    assert exact == pytest.approx(0.20004, abs=1e-5)
    assert _form_factor(floor, wall) == pytest.approx(exact, rel=0.02)


def _closed_box(emission, albedo):
    """A unit cube's six faces, facing in."""
    e, a = (emission,) * 3, (albedo,) * 3
    return [Rectangle((0, 0, 0), (1, 0, 0), (0, 1, 0), a, e),  # z = 0
            Rectangle((0, 0, 1), (0, 1, 0), (1, 0, 0), a, e),  # z = 1
            Rectangle((0, 0, 0), (0, 1, 0), (0, 0, 1), a, e),  # x = 0
            Rectangle((1, 0, 0), (0, 0, 1), (0, 1, 0), a, e),  # x = 1
            Rectangle((0, 0, 0), (0, 0, 1), (1, 0, 0), a, e),  # y = 0
            Rectangle((0, 1, 0), (1, 0, 0), (0, 0, 1), a, e)]  # y = 1


def _bake(rectangles, receivers, bounces, shadow_samples=4, patch_size=0.5):
    """Direct light plus `bounces` bounces read from the patches, at arbitrary receivers."""
    tracer = radiosity.Tracer(rectangles)
    patches = radiosity.make_patches(rectangles, patch_size)
    factors = radiosity.patch_form_factors(patches, tracer)
    solved = radiosity.solve(patches, factors, bounces)
    irradiance = radiosity.direct(receivers, patches, tracer, shadow_samples)
    if bounces:
        hits = radiosity.gather_rays(receivers, tracer)
        irradiance += radiosity.indirect(hits, radiosity.Field(patches.grid,
                                                               solved - patches.emission))
    return patches, factors, solved, irradiance


def _receivers(rect: Rectangle, n: int = 5, owner: int = 0) -> radiosity.Receivers:
    s, t = _grid(n)
    return radiosity.Receivers(rect.points(s, t), np.tile(rect.normal, (len(s), 1)),
                               np.full(len(s), owner))


@pytest.mark.parametrize("albedo", [0.3, 0.5, 0.8])
def test_a_closed_glowing_box_reaches_e_over_one_minus_rho(albedo):
    emission = 1.0
    rectangles = _closed_box(emission, albedo)
    for rect in rectangles:  # every face faces in
        centre = rect.points(np.array(0.5), np.array(0.5))
        assert np.dot(rect.normal, np.array([0.5, 0.5, 0.5]) - centre) > 0
    receivers = _receivers(rectangles[3], owner=3)
    patches, factors, solved, irradiance = _bake(rectangles, receivers, 80, patch_size=0.25)
    assert factors.sum(axis=1) == pytest.approx(1.0, rel=0.02)  # a closed room: all of it
    expected = emission / (1 - albedo)
    assert solved == pytest.approx(expected, rel=0.02)
    # The texels' own gather agrees: B = E + rho H at any point of a wall.
    assert emission + albedo * irradiance == pytest.approx(expected, rel=0.02)


def test_what_lies_behind_a_receiver_or_shows_its_back_sends_nothing():
    """Lambert's contour integral counts a polygon behind the receiver's plane, or seen
    from its back, with the sign that makes it positive: only the part in front, and only a
    front, may count."""
    point, up = np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]])
    square = Rectangle((-0.5, -0.5, -1.0), (1, 0, 0), (0, 1, 0))  # below, facing up
    corners = square.points(np.array([0.0, 1, 1, 0]), np.array([0.0, 0, 1, 1]))
    assert radiosity.point_to_polygon(point, up, corners[None])[0, 0] == 0.0
    assert radiosity.point_to_polygon(point, -up, corners[None])[0, 0] > 0.1  # its front
    assert radiosity.point_to_polygon(point, -up, corners[None, ::-1])[0, 0] == 0.0  # back
    # A wall standing across the horizon counts only its upper half: as much as a wall
    # that ends at the receiver's plane.
    across = Rectangle((1.0, -0.5, -1.0), (0, 0, 2), (0, 1, 0))  # x = 1, facing -x
    upper = Rectangle((1.0, -0.5, 0.0), (0, 0, 1), (0, 1, 0))
    quad = lambda r: r.points(np.array([0.0, 1, 1, 0]), np.array([0.0, 0, 1, 1]))[None]  # noqa: E731
    whole = radiosity.point_to_polygon(point, up, quad(across))[0, 0]
    assert whole == pytest.approx(radiosity.point_to_polygon(point, up, quad(upper))[0, 0],
                                  rel=1e-9)
    assert whole > 0.01


def _box_on_the_floor(x, z, size, albedo):
    """A hollow box with no bottom, as the room's boxes: five faces facing out."""
    (x0, x1), (z0, z1), h = x, z, size
    w, d, a = x1 - x0, z1 - z0, (albedo,) * 3
    return [Rectangle((x0, h, z1), (w, 0, 0), (0, 0, -d), a),  # top, +y
            Rectangle((x0, 0, z1), (w, 0, 0), (0, h, 0), a),  # front, +z
            Rectangle((x1, 0, z0), (-w, 0, 0), (0, h, 0), a),  # back, -z
            Rectangle((x0, 0, z0), (0, 0, d), (0, h, 0), a),  # left, -x
            Rectangle((x1, 0, z1), (0, 0, -d), (0, h, 0), a)]  # right, +x


def test_a_box_in_a_glowing_room_sees_the_room_not_its_own_inside():
    """The furnace: a room whose walls all emit E and reflect nothing, and a convex box on
    its floor. Every point of the box's faces sees the room over its whole hemisphere, so
    its irradiance is exactly E. Gathering through the box's hollow inside (its faces
    behind each other's planes) adds rho E and more."""
    room_box = [Rectangle(r.origin, r.edge_u, r.edge_v, (0, 0, 0), (1, 1, 1))
                for r in _closed_box(1.0, 0.0)]
    room_box = [Rectangle(tuple(2 * np.array(r.origin)), tuple(2 * np.array(r.edge_u)),
                          tuple(2 * np.array(r.edge_v)), r.albedo, r.emission)
                for r in room_box]  # 2 m
    box = _box_on_the_floor((0.5, 1.5), (0.5, 1.5), 1.0, 0.8)
    rectangles = room_box + box
    for index, face in enumerate(box):
        receivers = _receivers(face, n=4, owner=len(room_box) + index)
        patches, _, solved, irradiance = _bake(rectangles, receivers, bounces=4)
        assert irradiance == pytest.approx(1.0, rel=0.02), index  # at the texels
    on_box = patches.owner >= len(room_box)
    assert solved[on_box] == pytest.approx(0.8, rel=0.02)  # and patch to patch: B = rho E


def _lamp():
    return Rectangle((-0.5, 2.0, -0.5), (1, 0, 0), (0, 0, 1), (0, 0, 0), (1, 1, 1))  # faces -y


def _irradiance(rectangles, points, normal, samples=16):
    receivers = radiosity.Receivers(points, np.tile(normal, (len(points), 1)),
                                    np.full(len(points), len(rectangles) - 1))
    return _bake(rectangles, receivers, 3, samples)[-1][:, 0]


def test_a_surface_facing_away_and_out_of_reach_stays_black():
    facing_down = Rectangle((-1, 0, -1), (2, 0, 0), (0, 0, 2))  # y = 0, x cross z = -y
    facing_up = Rectangle((-1, 0, -1), (0, 0, 2), (2, 0, 0))  # y = 0, z cross x = +y
    centre = np.array([[0.0, 0.0, 0.0]])
    assert _irradiance([_lamp(), facing_down], centre, facing_down.normal)[0] == 0.0
    assert _irradiance([_lamp(), facing_up], centre, facing_up.normal)[0] > 0.05


def test_an_occluder_casts_a_soft_shadow():
    floor = Rectangle((-2, 0, 2), (4, 0, 0), (0, 0, -4))  # y = 0, normal +y
    blocker = Rectangle((-0.3, 1.0, -0.3), (0.6, 0, 0), (0, 0, 0.6))  # y = 1, faces down
    x = np.linspace(-1.5, 1.5, 31)
    points = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1)
    lit = _irradiance([_lamp(), floor], points, floor.normal, samples=64)
    shadowed = _irradiance([_lamp(), blocker, floor], points, floor.normal, samples=64)
    ratio = shadowed / lit
    assert ratio[15] < 0.1  # under the blocker the lamp is hidden (umbra),
    assert ratio[0] > 0.99  # far out it is not at all,
    assert ((ratio > 0.2) & (ratio < 0.8)).sum() >= 4  # and a penumbra between


def test_the_room_bleeds_colour_from_its_walls():
    """On the floor, light near the red wall is redder than near the green one."""
    atlas = np.load(SHIPPED / "room-irradiance.npy")
    plan = room.layout(json.loads((SHIPPED / "room-lightmap.json").read_text())["resolution"])
    names = [name for name, *_ in room.SURFACES]
    left, top, count_u, count_v = plan.blocks[names.index("floor")]
    floor = atlas[top:top + count_v, left:left + count_u]
    near_red, near_green = floor[:, :3].mean(axis=(0, 1)), floor[:, -3:].mean(axis=(0, 1))
    assert near_red[0] / near_red[1] > 1.15 * near_green[0] / near_green[1]


def test_the_shipped_lightmaps_are_the_baker_s_output():
    parameters = json.loads((SHIPPED / "room-lightmap.json").read_text())
    baked = baker.bake(parameters["resolution"], parameters["bounces"],
                          parameters["shadow_samples"])
    shipped = np.asarray(Image.open(SHIPPED / "room-lightmap.png").convert("RGBA")).astype(int)
    assert shipped.shape == baked.lightmap().shape
    assert np.abs(shipped - baked.lightmap()).max() <= 1
    assert baked.exposure == pytest.approx(parameters["exposure"], rel=1e-6)
    overbright = np.asarray(Image.open(SHIPPED / "room-lightmap-overbright.png")
                            .convert("RGBA")).astype(int)
    assert np.abs(overbright - baked.overbright()).max() <= 1


def test_bake_writes_its_files_and_keeps_existing_ones(tmp_path):
    out = tmp_path / "maps"
    result = texlab("bake", "-o", str(out), "--resolution", "2", "--bounces", "1",
                    "--shadow-samples", "4")
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in out.iterdir()) == sorted(baker.FILES)
    parameters = json.loads((out / "room-lightmap.json").read_text())
    assert (parameters["resolution"], parameters["bounces"]) == (2, 1)
    assert Image.open(out / "room-lightmap.png").size == tuple(room.layout(2).size)
    assert np.load(out / "room-irradiance.npy").shape == (*room.layout(2).size[::-1], 3)
    assert "bake: " in result.stderr  # progress and a summary line
    before = (out / "room-lightmap.png").read_bytes()
    line = one_line_error(texlab("bake", "-o", str(out), "--resolution", "3"), 2)
    assert "already exists (use --force" in line
    assert (out / "room-lightmap.png").read_bytes() == before


@pytest.mark.parametrize("args, message", [
    (["--resolution", "0"], "bake: --resolution must be an integer from 1 to 64, got 0"),
    (["--bounces", "-1"], "bake: --bounces must be an integer from 0 to 16, got -1"),
    (["--shadow-samples", "999"], "--shadow-samples must be an integer from 1 to 256, got 999"),
    (["--resolution", "many"], "--resolution must be an integer from 1 to 64, got many"),
])
def test_bad_bake_options_are_one_line_and_exit_2(tmp_path, args, message):
    line = one_line_error(texlab("bake", "-o", str(tmp_path / "maps"), *args), 2)
    assert message in line
    assert not (tmp_path / "maps").exists()


def test_bake_refuses_a_file_for_a_folder(tmp_path):
    taken = tmp_path / "maps"
    taken.write_text("mine")
    line = one_line_error(texlab("bake", "-o", str(taken)), 2)
    assert "is a file, not a folder" in line and taken.read_text() == "mine"


def test_the_modes_combine_texture_and_lightmap_as_the_formulas_say(renderer):
    technique = get("lightmaps")

    def picture(**state):
        return renderer.render(technique.frame(technique.state(state), Inputs((160, 100))),
                               (160, 100))[..., :3].astype(float) / 255

    texture, light = picture(mode="texture"), picture(mode="lightmap")
    both, overbright = picture(mode="both"), picture(mode="overbright")
    # Same geometry, so per pixel: both = texture x lightmap; overbright = texture x 2
    # (lightmap / 2), which is brighter where the light exceeds 1 (clamped in the plain map).
    assert np.abs(both - texture * light).mean() < 0.02
    brighter = overbright - both
    assert brighter.min() > -4 / 255  # never darker (but for rounding the halved map),
    assert (brighter > 0.05).mean() > 0.01  # clearly brighter where the plain map clips
    dynamic = picture(mode="dynamic")
    ceiling = (slice(9, 18), slice(50, 110))  # in front of the lamp, which faces down
    assert dynamic[ceiling].mean() < 0.5 * both[ceiling].mean()  # no bounced light there


def test_gpu_hemicubes_gather_what_the_rays_gather(gl):
    """The bench's other gatherer (app.lightmap.hemicube, lightmapper.h's way): its
    multipliers sum to 1 over the hemisphere, it reads H = 1 in the furnace (B = 1 on every
    surface) wherever a texel sees only fronts and nothing where it sees a back, and on a
    smoothly varying field it agrees with 4,096 cosine rays."""
    from app.lightmap import hemicube

    assert hemicube.multipliers(32).sum() == pytest.approx(1.0, abs=1e-3)
    rectangles = [s.rectangle for s in room.surfaces(room.albedos())]
    plan = room.layout(4)
    receivers, where, texels = baker.texel_receivers(rectangles, plan)
    chosen = np.random.default_rng(5).choice(len(receivers.owner), 48, replace=False)
    sample = radiosity.Receivers(receivers.position[chosen], receivers.normal[chosen],
                                 receivers.owner[chosen])
    values = 0.2 + receivers.position / np.array([4.0, 3.0, 5.0])  # a ramp, per channel
    atlas = np.zeros((plan.size[1], plan.size[0], 3), np.float32)
    atlas[where] = values
    baker._fill_gutters(atlas, plan)
    cube = hemicube.room_gatherer(gl.ctx, rectangles, plan, resolution=32)
    try:
        furnace = cube.gather(np.ones_like(atlas), sample.position, sample.normal)[:, 0]
        gathered = cube.gather(atlas, sample.position, sample.normal)
    finally:
        cube.release()
    hits = radiosity.gather_rays(sample, radiosity.Tracer(rectangles), rays=4096)
    seen = radiosity.indirect(hits, radiosity.Field(texels, np.ones_like(values)))[:, 0]
    rays = radiosity.indirect(hits, radiosity.Field(texels, values))
    open_sky, shut = seen > 1 - 1e-9, seen < 1e-9  # only fronts; only a back (under a box)
    assert open_sky.sum() > 30
    assert np.abs(furnace[open_sky] - 1).max() < 0.02
    assert np.all(furnace[shut] < 1e-3)
    lit = seen > 0.5
    assert np.median(np.abs(gathered[lit] / rays[lit] - 1)) < 0.01
    assert np.abs(gathered[lit] / rays[lit] - 1).max() < 0.05
