"""`texlab normalmap`: a normal map from a photo or a height map (and, on request, the height
and cavity maps, and a lit preview)."""

from __future__ import annotations

from pathlib import Path

from app.cli.options import output_options
from app.cli.output import Outputs
from app.cli.steps import claim_pngs, open_renderer
from app.cli.types import integer, number, size_type
from app.errors import EXIT_OK, UsageError

WEIGHT = number(0, 1e6)  # the intensity, a band's weight, the sharpening amount

NAME = "normalmap"
HELP = ("make a normal map from a photo or a height map (brighter = higher), like CrazyBump: "
        "the lecture's differences bU = h(x-1) - h(x+1), bV = h(y-1) - h(y+1) over detail "
        "bands, n = normalize(bU, bV, 1) * 0.5 + 0.5")
EXAMPLE = "texlab normalmap wall.jpg -o wall-normals.png --medium 1 --preview wall-preview.png"


def arguments(normalmap) -> None:
    from app.tools.normalmap import BANDS, BITS, CHANNELS, CONVENTIONS, MAX_DENOISE
    from app.tools.normalmap import DEFAULT_RECIPE as DEFAULT

    normalmap.add_argument("input", type=Path, help="the photo or height map (16-bit grey "
                           "PNGs keep all 16 bits)")
    normalmap.add_argument("-o", "--output", type=Path, required=True, help="the normal map, "
                           "a .png")
    normalmap.add_argument("--channel", choices=CHANNELS,
                           default="luminance", help="where the height comes from (default: "
                           "luminance, Rec. 709 weights)")
    normalmap.add_argument("--invert", action="store_true", help="darker = higher")
    normalmap.add_argument("--intensity", type=WEIGHT, default=DEFAULT.intensity,
                           help=f"how steep the slopes are (default {DEFAULT.intensity:g}; "
                           "means the same at every band)")
    for name, radius in BANDS.items():
        band, default = name.replace("_", "-"), getattr(DEFAULT.bands, name)
        scale = "the height as it is" if radius == 0 else ("the height blurred over "
                                                  f"{2 * radius + 1} texels")
        normalmap.add_argument(f"--{band}", type=WEIGHT, default=default, metavar="W",
                               help=f"weight of the {band} detail band: slopes of {scale} "
                               f"(default {default:g})")
    normalmap.add_argument("--denoise", type=integer(0, MAX_DENOISE), default=DEFAULT.denoise,
                           metavar="R", help="blur the heights first over a (2R + 1)^2 box "
                           "(default 0: off)")
    normalmap.add_argument("--sharpen", type=WEIGHT, default=DEFAULT.sharpen, metavar="A",
                           help="unsharp "
                           "mask of amount A after denoising (default 0: off)")
    edges = normalmap.add_mutually_exclusive_group()
    edges.add_argument("--wrap", dest="wrap", action="store_true", default=DEFAULT.wrap,
                       help="slopes wrap around the edges, so tiling textures tile (default)")
    edges.add_argument("--clamp", dest="wrap", action="store_false", help="slopes stop at the "
                       "edges (for pictures that do not tile)")
    normalmap.add_argument("--convention", choices=CONVENTIONS, default=DEFAULT.convention,
                           help="green up the picture (OpenGL, default) or down (DirectX)")
    normalmap.add_argument("--bits", type=int, choices=BITS, default=DEFAULT.bits,
                           help="8-bit RGBA (default) or 16-bit RGB PNGs")
    normalmap.add_argument("--height", type=Path, metavar="OUT.png", help="also write the "
                           "height (displacement) map used, grey")
    normalmap.add_argument("--cavity", type=Path, metavar="OUT.png", help="also write a "
                           "cavity (ambient occlusion) map: dark where a texel lies below its "
                           "neighbourhood")
    normalmap.add_argument("--preview", type=Path, metavar="OUT.png", help="also render the "
                           "normal map lit on a sphere, with the GPU")
    normalmap.add_argument("--preview-size", type=size_type, default=(480, 360),
                           help="the preview's size WxH (default 480x360)")
    normalmap.add_argument("--gpu", action="store_true", help="compute on the GPU (render to "
                           "texture) instead of numpy; the answers agree within one step")
    output_options(normalmap)


def run(args) -> int:
    from app.imaging.io import load_image_keeping_depth, write_png
    from app.progress import Progress
    from app.tools import normalmap

    recipe = normalmap_recipe(args)
    targets = {"normal": args.output, "height": args.height, "cavity": args.cavity,
               "preview": args.preview}
    targets = {name: path for name, path in targets.items() if path is not None}
    outputs = Outputs(args.force, inputs=[args.input])
    claim_pngs(outputs, targets)
    progress = Progress("normalmap", 2 + len(targets))
    image = load_image_keeping_depth(args.input)
    if image.ndim == 2 and args.channel not in ("luminance", "r"):
        raise UsageError(f"{args.input}: a grey image has no channel {args.channel!r}")
    height = normalmap.height_from_image(image, args.channel, args.invert)
    progress.step(f"read {image.shape[1]}x{image.shape[0]}")
    maps = _make_maps(height, recipe, args)
    progress.step("the GPU path" if args.gpu else "numpy")
    for name in ("normal", "height", "cavity"):
        if name in targets:
            outputs.write(write_png, targets[name], getattr(maps, name))
            progress.step(targets[name].name)
    if args.preview:
        write_picture_of_preview(maps, recipe, args, outputs)
        progress.step(args.preview.name)
    progress.done(f"{args.output}")
    return EXIT_OK


def normalmap_recipe(args):
    """The Recipe of the parsed options (their ranges are their types')."""
    from app.tools.normalmap import BANDS, Bands, Recipe

    bands = Bands(**{name: getattr(args, name) for name in BANDS})
    if not bands.used():
        raise UsageError("every band's weight is 0: the normal map would be flat")
    return Recipe(args.intensity, bands, args.wrap, args.denoise, args.sharpen,
                  args.convention, args.bits)


def _make_maps(height, recipe, args):
    from app.tools import normalmap

    with_cavity = args.cavity is not None
    if not args.gpu:
        return normalmap.make_maps(height, recipe, with_cavity)
    from app.gpu.context import create_headless
    from app.tools.normalmap_gpu import GpuNormalMapper

    gl = create_headless(args.backend)
    mapper = GpuNormalMapper(gl)
    try:
        return mapper.make_maps(normalmap.quantise(height), recipe, with_cavity)
    finally:
        mapper.release()
        gl.release()


def write_picture_of_preview(maps, recipe, args, outputs) -> None:
    from app.imaging.io import write_picture
    from app.tools.preview import preview_frame, preview_textures

    heights, normals = preview_textures(maps, recipe)
    with open_renderer(args.backend) as renderer:
        picture = renderer.render(preview_frame(heights, normals, args.preview_size),
                                  args.preview_size)
    outputs.write(write_picture, args.preview, picture)
