"""Lightmaps: diffuse illumination precomputed offline with a global model (radiosity, by
`texlab bake`), stored as textures, and blended at run time with the surface textures.

The room's surfaces carry two sets of coordinates: uv repeats each surface texture, uv2
places the surface in the lightmap, which every surface shares without overlap. The modes:
- lightmap: the baked light alone (unit 0 on uv2, REPLACE), the lecture's "lightmaps only";
- texture: the surface textures alone, unlit;
- both: texture MODULATE lightmap, the lecture's "lightmaps blended with other textures";
- overbright: the classic recipe: the lightmap stored at half intensity, combined with
  GL_COMBINE MODULATE and GL_RGB_SCALE 2, so that light may brighten a texture up to twice;
- dynamic: what a frame can afford without precomputation: per-pixel diffuse light from a
  point at the lamp, no shadows, no bounced light, a constant ambient;
- density: the lightmap's texels as a checker, to see how many each surface gets.
"""

from __future__ import annotations

import json

import numpy as np

from app.core.memo import memo
from app.core.scene import (
    Camera,
    Combine,
    CombineArg,
    Draw,
    Frame,
    ImageTexture,
    Light,
    Material,
    Sampler,
    TexEnvStage,
    TextureUnit,
)
from app.imaging.io import ASSETS, load_image
from app.lightmap import room
from app.shading.bump import Lighting
from app.techniques.base import Inputs, Option, State, Technique
from app.techniques.tolerances import Cap, Rule, Rules, Tolerance

LIGHTMAPS = ASSETS / "lightmaps"
SURFACE_SAMPLER = Sampler("LINEAR_MIPMAP_LINEAR", "LINEAR")
CAMERA = Camera(eye=(2.0, 1.55, 4.75), target=(2.0, 1.15, 0.0), fov_y_degrees=72.0, near=0.1,
                far=20.0)
LAMP_CENTRE = (2.0, room.HEIGHT - 0.05, 2.5)
MODES = ("both", "lightmap", "texture", "overbright", "dynamic", "density")
USES_LIGHTMAP = ("both", "lightmap", "overbright")
SHOWS_SURFACES = ("both", "texture", "overbright", "dynamic")
EXPOSURES = (1, 2)
TIMES_TWO = Combine("MODULATE", "MODULATE",
                    (CombineArg("PREVIOUS", "SRC_COLOR"), CombineArg("TEXTURE", "SRC_COLOR"),
                     CombineArg("CONSTANT", "SRC_COLOR")),
                    rgb_scale=2.0)

OPTIONS = (
    Option("mode", MODES, "both", "m",
           "lightmap only, textures only, both (MODULATE), overbright (MODULATE x 2), "
           "dynamic lighting without global illumination, or the lightmap's texel density",
           gl=lambda v: {"both": "unit 1: GL_MODULATE, C = Cp * Cs",
                         "lightmap": "unit 0: lightmap on uv2, GL_REPLACE",
                         "texture": "unit 0: GL_REPLACE",
                         "overbright": "GL_COMBINE_RGB = GL_MODULATE, GL_RGB_SCALE = 2",
                         "dynamic": "per pixel: albedo (ka + kd N.L), point light",
                         "density": "lightmap texels as a checker, GL_NEAREST"}[v]),
    Option("filter", ("LINEAR", "NEAREST"), "LINEAR", "f",
           "the lightmap's filter: bilinear between texels, or each texel flat",
           gl=lambda v: f"lightmap GL_TEXTURE_MAG_FILTER = GL_{v}",
           used_when=lambda s: s["mode"] in USES_LIGHTMAP),
    Option("floor", ("checker", "plain"), "checker", "g",
           "the floor's texture: the checker, or plain (its mean colour, the albedo the bake "
           "used), so that colour bleeding and soft shadows show on it; in a scene from a "
           "file (--scene), every base colour texture as its mean",
           gl=lambda v: "checker texture" if v == "checker" else "one colour: the albedo",
           used_when=lambda s: s["mode"] in SHOWS_SURFACES),
    Option("exposure", EXPOSURES, 1, "x",
           "the lightmap's brightness: 1 as baked (98% of its texels under white), 2 twice "
           "as bright, where MODULATE clips at white and the overbright recipe does not",
           gl=lambda v: "as baked" if v == 1 else "H x 2: MODULATE clips, x 2 keeps up to 2",
           used_when=lambda s: s["mode"] in USES_LIGHTMAP),
)


class Lightmaps(Technique):
    name = "lightmaps"
    title = "Lightmaps"
    summary = "radiosity baked into textures, blended with the surface textures"
    options = OPTIONS
    showcase = ({"mode": "lightmap"}, {"mode": "texture"}, {}, {"mode": "overbright"},
                {"mode": "dynamic"}, {"mode": "density"}, {"mode": "lightmap", "filter": "NEAREST"})
    tolerances = Rules(
        Rule({"model": "llvmpipe"}, Tolerance(
            0, 0.25, "llvmpipe's filtering modelled exactly (measured: 0 LSB outside ties in all 9 "
                     "states); the surface textures' trilinear weight steps are ties (up to 19%)")),
        Rule({"mode": "density"}, Tolerance(
            0, 0.02, "one texel per lightmap texel, NEAREST: exact")),
        Rule({"mode": "lightmap", "filter": "NEAREST"}, Tolerance(
            0, 0.02, "the lightmap's texels, NEAREST: exact")),
        Rule({"mode": "lightmap"}, Tolerance(
            1, 0.02, "the lightmap filtered bilinearly: 8-bit fixed point against float64, one "
                     "step (measured: max 1)")),
        Rule({"mode": "overbright", "exposure": 2}, Tolerance(
            8, 0.05, "as below, with GL_RGB_SCALE 2 doubling the trilinear weight's error where "
                     "the exposed light passes one half (measured: max 6 LSB, 88% within 1, 98.3% "
                     "within 2)", min_within_1=0.85, min_within_2=0.97)),
        default=Tolerance(
            5, 0.05, "the surface textures are trilinear: the weight frac(lambda) follows "
                     "llvmpipe's approximated lambda (measured: max 4 LSB, 95.7% within 1, 99.8% "
                     "within 2)", min_within_1=0.94, min_within_2=0.99))
    caps = Rules(
        default=Cap(
            0.50, "the density view is a checker of lightmap texels, magnified: a pixel within "
                  "1/16 texel (sub-texel bits) of a texel edge, or as far as a vertex may move, "
                  "may show either colour (measured: up to 43%)"))

    baked_scene = None  # a scene from a file and its bake (--scene FILE.glb)

    def build(self, state: State, inputs: Inputs) -> Frame:
        if self.baked_scene is not None:
            from app.techniques import lightmap_scene

            scene = self.baked_scene
            return lightmap_scene.frame(scene, state, lightmapped,
                                        lightmap_scene.density_checker(scene.lightmap.size))
        return room_frame(tuple(state.items()))

    def with_scene(self, baked_scene) -> Technique:
        """This technique drawing a baked scene from a file instead of the room."""
        import copy

        configured = copy.copy(self)
        configured.baked_scene = baked_scene
        return configured


@memo(size=16)
def room_frame(state_items: tuple) -> Frame:
    """The room is still (the window's orbit moves the camera on top): its frame depends on
    the state alone, so each state's is built once, not every frame."""
    state = dict(state_items)
    draws = tuple(Draw(mesh, material_for(material, state))
                  for material, mesh in room.meshes(baked_resolution()).items())
    return Frame(CAMERA, draws, lights=(Light((*LAMP_CENTRE, 1.0)),),
                 clear_color=(0.0, 0.0, 0.0, 1.0))


def material_for(material: str, state: State) -> Material:
    plain = material == "floor" and state["floor"] == "plain"
    surface = TextureUnit(plain_texture(material) if plain else surface_texture(material),
                          SURFACE_SAMPLER, TexEnvStage("REPLACE"))
    return lightmapped(state, surface, lambda overbright: lightmap(
        "room-lightmap-overbright" if overbright else "room-lightmap", state["exposure"]),
        density_checker)


def lightmapped(state: State, surface: TextureUnit, light, density,
                albedo=(1.0, 1.0, 1.0)) -> Material:
    """One surface's material in the state's mode, for the room and a scene from a file
    alike: `surface` its texture (unit 0), `light(overbright)` its lightmap on uv2 (the
    overbright recipe's, halved, where true), `density()` the checker of the lightmap's
    texels, `albedo` what the dynamic mode's light multiplies the surface texture by."""
    mode = state["mode"]
    if mode == "texture":
        return Material((surface,), cull_back_faces=True)
    if mode == "dynamic":
        lighting = Lighting(albedo=albedo, ambient=0.08, diffuse=0.92, specular=0.0,
                            albedo_texture=True)
        return Material((surface,), cull_back_faces=True, shading=lighting)
    if mode == "density":
        unit = TextureUnit(density(), Sampler("NEAREST", "NEAREST", "CLAMP_TO_EDGE",
                                              "CLAMP_TO_EDGE"),
                           TexEnvStage("REPLACE"), uv_set=1)
        return Material((unit,), cull_back_faces=True)
    sampler = Sampler(state["filter"], state["filter"], "CLAMP_TO_EDGE", "CLAMP_TO_EDGE")
    if mode == "lightmap":
        return Material((TextureUnit(light(False), sampler, TexEnvStage("REPLACE"), uv_set=1),),
                        cull_back_faces=True)
    if mode == "both":
        baked = TextureUnit(light(False), sampler, TexEnvStage("MODULATE"), uv_set=1)
    else:
        baked = TextureUnit(light(True), sampler, TexEnvStage("COMBINE", combine=TIMES_TWO),
                            uv_set=1)
    return Material((surface, baked), cull_back_faces=True)


@memo(size=16)
def surface_texture(material: str) -> ImageTexture:
    return ImageTexture(room.material_pixels(material), mipmaps="hardware", label=material)


@memo(size=4)
def plain_texture(material: str) -> ImageTexture:
    """One texel of the material's mean colour: the albedo the bake gave the surface."""
    rgb = np.round(np.array(room.albedos()[material]) * 255).astype(np.uint8)
    return ImageTexture(np.array([[[*rgb, 255]]], dtype=np.uint8), label=f"{material}:plain")


@memo(size=8)
def lightmap(name: str, exposure: int = 1) -> ImageTexture:
    """A shipped lightmap (assets/lightmaps/, `make assets` bakes them again); at another
    exposure, made from the baked irradiance as the baker makes them: H x exposure (halved
    for the overbright recipe), clipped to [0, 1], in 8 bits."""
    if exposure == 1:
        return ImageTexture(load_image(LIGHTMAPS / f"{name}.png"), label=name)
    from app.lightmap.baker import Bake

    exposed = Bake(np.load(LIGHTMAPS / "room-irradiance.npy") * float(exposure), exposure)
    pixels = exposed.overbright() if name.endswith("overbright") else exposed.lightmap()
    return ImageTexture(pixels, label=f"{name}:x{exposure}")


@memo(size=1)
def baked_resolution() -> int:
    """The texels per metre the shipped lightmaps were baked at: their layout follows."""
    return int(json.loads((LIGHTMAPS / "room-lightmap.json").read_text())["resolution"])


@memo(size=1)
def density_checker() -> ImageTexture:
    """One square per lightmap texel, over the whole lightmap: gutters and unused texels
    dark blue."""
    width, height = room.layout(baked_resolution()).size
    y, x = np.mgrid[0:height, 0:width]
    light = ((x + y) % 2 == 0)
    pixels = np.zeros((height, width, 4), np.uint8)
    pixels[...] = (40, 50, 110, 255)
    for left, top, count_u, count_v in room.layout(baked_resolution()).blocks:
        block = (slice(top, top + count_v), slice(left, left + count_u))
        pixels[block] = np.where(light[block][..., None], (235, 235, 225, 255),
                                 (120, 120, 115, 255))
    return ImageTexture(pixels, label="density")


TECHNIQUE = Lightmaps()
