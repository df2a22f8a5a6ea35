"""Minification: pixels bigger than texels. A ground plane receding to the horizon and a
tunnel, both far more texels than pixels away from the camera. Without mipmaps each pixel
reads one texel (or four) of the hundreds it covers: the picture aliases, and in motion the
far texels pop on and off. Mipmaps replace that with the right average, blurred; anisotropic
filtering takes several samples along the long side of each pixel's footprint.

The camera glides forward (the texture moves towards it), so the shimmer shows in motion.
"""

from __future__ import annotations

from app import textures
from app.core.geometry import ground, tunnel
from app.core.memo import memo
from app.core.scene import (
    MIN_FILTERS,
    Camera,
    Draw,
    Frame,
    ImageTexture,
    Material,
    Sampler,
    TexEnvStage,
    TextureUnit,
)
from app.imaging.mipmap import box_chain
from app.techniques.base import Inputs, Option, Range, State, Technique
from app.techniques.tolerances import Cap, Numbers, Rule, Rules, Tolerance

SKY = (154 / 255, 184 / 255, 214 / 255, 1.0)
TUNNEL_DARK = (8 / 255, 8 / 255, 10 / 255, 1.0)
SCENES = {"ground": "checker", "tunnel": "bricks"}
SPEED = {"ground": 0.35, "tunnel": 0.6}  # texture repeats per second towards the camera


def _mipmapped(state: State) -> bool:
    return "MIPMAP" in state["filter"]


def _trilinear(state: State) -> bool:
    return state["filter"] == "LINEAR_MIPMAP_LINEAR"


OPTIONS = (
    Option("scene", tuple(SCENES), "ground", "c",
           "a checkered ground plane to the horizon, or a brick tunnel",
           gl=lambda v: f"{SCENES[v]} texture, GL_REPEAT"),
    Option("filter", MIN_FILTERS, "NEAREST", "f",
           "the minification filter: one texel, four, or mipmap levels (the one the pixel's "
           "footprint picks, or the two closest blended)",
           gl=lambda v: f"GL_TEXTURE_MIN_FILTER = GL_{v}"),
    Option("anisotropy", Range(1, 16, 1, log=True, grid=(1.0, 2.0, 4.0, 8.0, 16.0)), 1.0, "a",
           "samples along the long side of a pixel's footprint (trilinear only here), 1 to "
           "the context's maximum; keys double or halve it",
           gl=lambda v: f"GL_TEXTURE_MAX_ANISOTROPY = {v:g}", used_when=_trilinear,
           needs=lambda v, features: None if v <= features.max_anisotropy else
           f"this context filters at most {features.max_anisotropy:g}x anisotropically"),
    # Under *_MIPMAP_NEAREST a bias of 1/2 moves every level boundary onto the places where
    # the unbiased lambda is a whole number: the grid samples either side of it.
    Option("bias", Range(-4, 4, 0.25, boundaries=(0.5,), grid=(-1.0, 0.0, 1.0)), 0.0, "b",
           "LOD bias, -4 to 4: negative picks sharper (aliasing) levels, positive blurrier ones",
           gl=lambda v: f"GL_TEXTURE_LOD_BIAS = {v:g}", used_when=_mipmapped),
    Option("mips", ("hardware", "cpu"), "hardware", "m",
           "who builds the mipmap levels: glGenerateMipmap, or texlab's 2 x 2 box filter",
           gl=lambda v: "glGenerateMipmap(GL_TEXTURE_2D)" if v == "hardware"
           else "glTexImage2D for each level of the CPU chain", used_when=_mipmapped),
    Option("texture", ("scene", "image"), "scene", "t",
           "the scene's own texture, or your image repeated (--texture FILE; pebbles when "
           "none is given)", gl=lambda v: "its shipped texture" if v == "scene"
           else "your image, GL_REPEAT"),
)


class Minification(Technique):
    name = "minification"
    title = "Minification"
    summary = "pixels bigger than texels: aliasing and popping, and mipmaps against them"
    options = OPTIONS
    image_option = {"texture": "image"}
    showcase = (
        {},
        {"filter": "LINEAR_MIPMAP_LINEAR"},
        {"filter": "LINEAR_MIPMAP_LINEAR", "anisotropy": 16},
        {"scene": "tunnel"},
        {"scene": "tunnel", "filter": "LINEAR_MIPMAP_LINEAR"},
        {"filter": "NEAREST_MIPMAP_NEAREST", "bias": -1},
    )
    # At 128 x 128: near the horizon one pixel covers hundreds of texels, and without mipmaps
    # the last bits of float32 decide which it reads: those are ties.
    tolerances = Rules(
        Rule({"anisotropy": Numbers(above=1)}, Tolerance(
            255, 1.0, "anisotropic filtering is implementation-defined: the reference takes the "
                      "extension's N probes along the major axis, llvmpipe weighs an elliptical "
                      "footprint; bounded statistically over every pixel (measured: 15-76% within "
                      "1 LSB, 24-78% within 2, PSNR 26.6 dB or more)", min_within_1=0.12,
            min_within_2=0.20, min_psnr_db=25.0,
            statistical=True)),
        Rule({"filter": ("NEAREST", "NEAREST_MIPMAP_NEAREST")}, Tolerance(
            0, 0.15, "nearest texels of the level chosen are exact; texel edges and level "
                     "boundaries within the error bounds are ties (most near the horizon)")),
        Rule({"filter": "LINEAR", "texture": "image"}, Tolerance(
            1, 0.30, "as LINEAR below; a photo's texels differ from their neighbours everywhere, "
                     "so more horizon pixels are ties (measured on pebbles: 22-26%)")),
        Rule({"filter": "LINEAR_MIPMAP_LINEAR", "bias": Numbers(at_most=-2)}, Tolerance(
            8, 0.25, "a bias of -2 or less keeps most of the ground on level 0, as LINEAR does: "
                     "near the horizon many samples sit on steep slopes and are ties; between two "
                     "levels as below (measured at -4: max 6 LSB, 99% within 1)",
            min_within_1=0.85, min_within_2=0.94)),
        Rule({"filter": "LINEAR"}, Tolerance(
            1, 0.15, "8-bit fixed-point bilinear against float64: one step; modelled, one pixel "
                     "of the horizon still differs by a step from llvmpipe")),
        Rule({"model": "llvmpipe"}, Tolerance(
            0, 0.35, "llvmpipe's fast log2, 8-bit weights and lerps and truncated mip weight, "
                     "modelled exactly; weight steps within the error bounds are ties")),
        Rule({"filter": "LINEAR_MIPMAP_NEAREST"}, Tolerance(
            1, 0.15, "8-bit fixed-point bilinear against float64: one step")),
        default=Tolerance(
            8, 0.10, "between two levels the weight is frac(lambda), and llvmpipe's lambda is up "
                     "to 0.043 from log2 (the spec allows the approximation): bounded "
                     "statistically (measured: 88% within 1 LSB, 96% within 2, max 7)",
            min_within_1=0.85, min_within_2=0.94))
    caps = Rules(
        Rule({"filter": ("NEAREST", "LINEAR")}, Cap(
            1.0, "no mipmaps, and far more texels than pixels: a vertex may sit 1/16 pixel from "
                 "the reference's (4 sub-pixel bits), which moves a sample by more than half a "
                 "texel, so any texel may be read; that is the aliasing shown. Only the near "
                 "pixels are constrained (measured: up to 94% unconstrained in the tunnel)")),
        default=Cap(
            0.60, "towards the horizon a pixel spans many texels and lambda a whole level, so a "
                  "sample may read either of two levels (measured: up to 53% with bias -1)"))

    def build(self, state: State, inputs: Inputs) -> Frame:
        scene = state["scene"]
        if state["texture"] == "image":
            texture = mipmapped(textures.user_image(inputs.user_texture), state["mips"])
        else:
            texture = scene_texture(SCENES[scene], state["mips"])
        sampler = Sampler(min_filter=state["filter"], mag_filter="LINEAR",
                          lod_bias=float(state["bias"]),
                          max_anisotropy=float(state["anisotropy"]))
        scroll = SPEED[scene] * inputs.time
        unit = TextureUnit(texture, sampler, TexEnvStage("REPLACE"),
                           uv_transform=(1.0, 1.0, 0.0, scroll))
        mesh = ground() if scene == "ground" else tunnel()
        camera = scene_camera(scene)
        background = SKY if scene == "ground" else TUNNEL_DARK
        return Frame(camera, (Draw(mesh, Material((unit,))),), clear_color=background)


def scene_texture(name: str, mips: str) -> ImageTexture:
    """A shipped texture with mipmaps from the hardware or from the CPU box filter."""
    return mipmapped(textures.shipped(name), mips)


@memo(size=8)
def mipmapped(texture: ImageTexture, mips: str) -> ImageTexture:
    """`texture` with mipmaps from the hardware or from the CPU box filter."""
    pixels = texture.pixels
    if mips == "cpu":
        return ImageTexture(pixels, mipmaps="chain", levels=tuple(box_chain(pixels)),
                            label=texture.label)
    return ImageTexture(pixels, mipmaps="hardware", label=texture.label)


def scene_camera(scene: str) -> Camera:
    if scene == "ground":
        return Camera(eye=(0.0, 1.0, 0.0), target=(0.0, 0.55, -6.0), fov_y_degrees=50.0,
                      near=0.1, far=400.0)
    return Camera(eye=(0.18, -0.1, 0.0), target=(0.0, 0.0, -8.0), fov_y_degrees=60.0,
                  near=0.1, far=200.0)


TECHNIQUE = Minification()
