"""texlab's command line: `texlab COMMAND ...` (also `python -m app`).

Exit codes: 0 success; 1 an internal error (a bug: the traceback is printed), and for
`compare`, a case outside its tolerance; 2 bad input or usage (one line naming the file or
option and the reason); 3 no OpenGL context could be created (the line names the packages).
"""

from __future__ import annotations

import argparse
import io
import json
import os
import sys
from contextlib import contextmanager
from pathlib import Path

from app import phases
from app.errors import EXIT_BUG, EXIT_OK, TexlabError, UsageError

DEFAULT_INTENSITY = 2.0
GALLERY_SIZE = (640, 400)  # the gallery's pictures: readable, their labels at 1:1
EPILOG = """exit codes: 0 success; 1 internal error (a bug) or, for compare, a case outside its
tolerance; 2 bad input or usage; 3 no OpenGL context (install Mesa's EGL or OSMesa).
environment: TEXLAB_BACKEND=auto|egl|osmesa|x11 picks the headless OpenGL backend."""


class Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line (exit 2), not usage + message."""

    def error(self, message):
        command = self.prog.removeprefix("texlab").strip()
        raise UsageError(f"{command}: {message}" if command else message)


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if not hasattr(args, "handler"):
            parser.print_help()
            return EXIT_OK
        return args.handler(args) or EXIT_OK
    except TexlabError as error:
        print(f"texlab: {error}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print("texlab: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return EXIT_OK


# -- argument types ------------------------------------------------------------------------

def size_type(text: str) -> tuple[int, int]:
    try:
        width, height = (int(part) for part in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT such as 640x400, not {text!r}") from None
    if not (1 <= width <= 8192 and 1 <= height <= 8192):
        raise argparse.ArgumentTypeError(f"{text}: each side must be 1 to 8192 pixels")
    return width, height


def bench_item(text: str) -> str:
    # The items are the registry's (app.bench.ITEMS), imported only when --only is given:
    # the bench modules pull in the whole renderer, which other commands' start-up skips.
    from app.bench import ITEMS

    if text not in ITEMS:
        raise argparse.ArgumentTypeError(f"unknown item {text!r} (choose {', '.join(ITEMS)})")
    return text


def pixel_type(text: str) -> tuple[int, int]:
    from app.probe import parse_pixel

    try:
        return parse_pixel(text)
    except UsageError as error:
        raise argparse.ArgumentTypeError(str(error).removeprefix("--pixel: ")) from None


def jobs_type(text: str) -> int:
    if not text.isdigit() or not 1 <= int(text) <= 256:
        raise argparse.ArgumentTypeError(f"expected a number of workers, 1 to 256, not {text!r}")
    return int(text)


def camera_type(text: str):
    from app.ui.orbit import Orbit

    try:
        return Orbit.parse(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def setting_type(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    if not sep or not name or not value:
        raise argparse.ArgumentTypeError(f"expected OPTION=VALUE such as wrap=REPEAT, not {text!r}")
    return name.strip(), value.strip()


def build_parser() -> Parser:
    parser = Parser(prog="texlab", description="Texture mapping on real GPU hardware, checked "
                    "pixel by pixel against a CPU reference renderer written from the OpenGL "
                    "specification.\n\nexamples:\n  texlab run                      the window "
                    "(keys: H for help)\n  texlab gallery -o gallery       every technique, "
                    "headless\n  texlab COMMAND --help           what a command does, with "
                    "an example", epilog=EPILOG,
                    formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(title="commands", metavar="COMMAND")

    def command(name, handler, help_text, example):
        sub = commands.add_parser(name, help=help_text, description=f"{help_text}\n\nexample:\n"
                                  f"  {example}", epilog=EPILOG,
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
        sub.set_defaults(handler=handler)
        return sub

    run = command("run", cmd_run, "open the interactive window (without a display: render the "
                  "gallery headlessly instead)", "texlab run --technique texture-mapping")
    _technique_options(run, required=False)
    run.add_argument("--size", type=size_type, default=(1024, 640), help="window size WxH")
    run.add_argument("--paused", action="store_true", help="start with the animation paused")
    run.add_argument("--shots-dir", type=Path, default=Path("shots"),
                     help="where the screenshot key (P or F12) writes (default: shots/)")
    _backend_option(run, "for the headless gallery when there is no display")

    shot = command("shot", cmd_shot, "render one state headlessly to a PNG, or an animation to "
                   "a GIF", "texlab shot --technique texture-mapping --set wrap=CLAMP_TO_EDGE "
                   "-o clamp.png")
    _technique_options(shot, required=True)
    shot.add_argument("--size", type=size_type, default=(960, 600), help="image size WxH")
    shot.add_argument("-o", "--output", type=Path, required=True, help="OUT.png, or OUT.gif "
                      "for an animation")
    shot.add_argument("--split", type=setting_type, metavar="OPT=VAL", help="split screen: "
                      "the left half with OPT=VAL, the right half as set")
    shot.add_argument("--camera", type=camera_type, metavar="YAW,PITCH,ZOOM", help="turn the "
                      "camera as the window's mouse does: degrees about the target, and a "
                      "distance factor (a window screenshot's PNG text names its camera)")
    shot.add_argument("--frames", type=int, help="frames of a GIF animation (default 48)")
    shot.add_argument("--fps", type=float, default=24.0, help="GIF frame rate (default 24)")
    _output_options(shot)

    tour = command("tour", cmd_tour, "step through the lecture in its order: each stop a "
                   "state, a camera and a caption (PageDown / PageUp in the window); a tour is "
                   "a TOML file, so you can write your own (see tours/lecture.toml)",
                   "texlab tour --html deck   (or: texlab tour my-lecture.toml)")
    tour.add_argument("file", type=Path, nargs="?", help="the tour (default: "
                      "tours/lecture.toml, the lecture's 35 stops)")
    tour.add_argument("--check", action="store_true", help="only check the tour file: one "
                      "line naming the file, the line and the stop of the first problem "
                      "(exit 2)")
    tour.add_argument("--html", type=Path, metavar="DIR", help="write the tour as a "
                      "self-contained static web page (pictures, captions, before/after "
                      "sliders, GIFs; arrow keys navigate) instead of opening the window")
    tour.add_argument("--start", type=int, default=1, metavar="N", help="open at stop N")
    tour.add_argument("--size", type=size_type, default=None, help="window size WxH "
                      "(default 1024x640), or the deck's picture size (default 640x400)")
    tour.add_argument("--paused", action="store_true", help="start with the animation paused")
    tour.add_argument("--shots-dir", type=Path, default=Path("shots"),
                      help="where the screenshot key (P or F12) writes (default: shots/)")
    _output_options(tour)

    gallery = command("gallery", cmd_gallery, "render every technique in its showcase states, "
                      "and a contact sheet", "texlab gallery -o gallery --size 960x600")
    gallery.add_argument("-o", "--output", type=Path, default=Path("gallery"),
                         help="folder to write into (default: gallery/)")
    gallery.add_argument("--size", type=size_type, default=GALLERY_SIZE, help="picture size "
                         f"WxH (default {GALLERY_SIZE[0]}x{GALLERY_SIZE[1]})")
    gallery.add_argument("--texture", type=Path, help="your image for the 'image' textures")
    gallery.add_argument("--set", dest="settings", action="append", type=setting_type,
                         default=[], metavar="OPT=VAL", help="an option's value in every "
                         "showcase state of the techniques that have it, e.g. bias=0.37")
    _output_options(gallery)

    listing = command("list", cmd_list, "list the techniques, their options, values and keys",
                      "texlab list --json")
    listing.add_argument("--json", action="store_true", help="machine-readable output")

    mipchain = command("mipchain", cmd_mipchain, "write every mipmap level of an image as a "
                       "PNG, down to 1 x 1, averaging 2 x 2 texels (odd sizes: each new texel "
                       "averages the exact area it covers, e.g. 2.5 texels when 5 become 2)",
                       "texlab mipchain photo.png -o levels --srgb --sheet")
    mipchain.add_argument("input", type=Path, help="the image")
    mipchain.add_argument("-o", "--output", type=Path, required=True, help="folder to write")
    averaging = mipchain.add_mutually_exclusive_group()
    averaging.add_argument("--srgb", action="store_true", help="average in linear light "
                           "(decode sRGB, average, encode): gamma-correct")
    averaging.add_argument("--linear", action="store_true", help="average the stored values "
                           "as they are (the default)")
    mipchain.add_argument("--filter", choices=("box",), default="box", help="the 2 x 2 box "
                          "filter (the one there is)")
    mipchain.add_argument("--sheet", action="store_true", help="also a contact sheet: level 0 "
                          "with the smaller levels stacked beside it")
    mipchain.add_argument("--force", action="store_true", help="overwrite existing files")

    normalmap = command("normalmap", cmd_normalmap, "make a normal map from a photo or a "
                        "height map (brighter = higher), like CrazyBump: the lecture's "
                        "differences bU = h(x-1) - h(x+1), bV = h(y-1) - h(y+1) over detail "
                        "bands, n = normalize(bU, bV, 1) * 0.5 + 0.5",
                        "texlab normalmap wall.jpg -o wall-normals.png --medium 1 "
                        "--preview wall-preview.png")
    normalmap.add_argument("input", type=Path, help="the photo or height map (16-bit grey "
                           "PNGs keep all 16 bits)")
    normalmap.add_argument("-o", "--output", type=Path, required=True, help="the normal map, "
                           "a .png")
    normalmap.add_argument("--channel", choices=("luminance", "r", "g", "b", "a"),
                           default="luminance", help="where the height comes from (default: "
                           "luminance, Rec. 709 weights)")
    normalmap.add_argument("--invert", action="store_true", help="darker = higher")
    normalmap.add_argument("--intensity", type=float, default=DEFAULT_INTENSITY,
                           help=f"how steep the slopes are (default {DEFAULT_INTENSITY:g}; "
                           "means the same at every band)")
    from app.imaging.normalmap import BANDS, DEFAULT_BANDS

    for name, radius in BANDS.items():
        band, default = name.replace("_", "-"), getattr(DEFAULT_BANDS, name)
        scale = "the height as it is" if radius == 0 else ("the height blurred over "
                                                  f"{2 * radius + 1} texels")
        normalmap.add_argument(f"--{band}", type=float, default=default, metavar="W",
                               help=f"weight of the {band} detail band: slopes of {scale} "
                               f"(default {default:g})")
    normalmap.add_argument("--denoise", type=int, default=0, metavar="R", help="blur the "
                           "heights first over a (2R + 1)^2 box (default 0: off)")
    normalmap.add_argument("--sharpen", type=float, default=0.0, metavar="A", help="unsharp "
                           "mask of amount A after denoising (default 0: off)")
    edges = normalmap.add_mutually_exclusive_group()
    edges.add_argument("--wrap", dest="wrap", action="store_true", default=True,
                       help="slopes wrap around the edges, so tiling textures tile (default)")
    edges.add_argument("--clamp", dest="wrap", action="store_false", help="slopes stop at the "
                       "edges (for pictures that do not tile)")
    normalmap.add_argument("--convention", choices=("opengl", "directx"), default="opengl",
                           help="green up the picture (OpenGL, default) or down (DirectX)")
    normalmap.add_argument("--bits", type=int, choices=(8, 16), default=8, help="8-bit RGBA "
                           "(default) or 16-bit RGB PNGs")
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
    _output_options(normalmap)

    studio = command("studio", cmd_studio, "the normal-map studio (the lecture's CrazyBump "
                     "experiments): a photo, its normal, height and cavity maps and a lit "
                     "preview that follow the panel's sliders live; Save writes the maps with "
                     "the `texlab normalmap` command the panel shows (without a display: that "
                     "command's default maps and preview, headlessly)",
                     "texlab studio assets/photos/brick-wall.png -o wall")
    studio.add_argument("input", type=Path, nargs="?", help="the photo or height map "
                        "(default: the pebbles photo, assets/photos/gravel.png)")
    studio.add_argument("-o", "--output", type=Path, metavar="STEM", help="where Save writes: "
                        "STEM-normal.png, STEM-height.png, STEM-cavity.png (default: the "
                        "image's name, in the current folder); editable in the panel")
    studio.add_argument("--size", type=size_type, default=(1280, 800), help="window size WxH")
    studio.add_argument("--maps-on", choices=("auto", "numpy", "gpu"), default="auto",
                        help="where the live maps are made: auto (default) times both at "
                        "start and takes the faster; Save then runs the command with --gpu "
                        "where that is the GPU")
    studio.add_argument("--shots-dir", type=Path, default=Path("shots"), help="where P or F12 "
                        "(the preview) and Shift+P (the whole window) write (default: shots/)")

    seamless = command("seamless", cmd_seamless, "make an image tile without seams: "
                       "periodic (the periodic-plus-smooth decomposition: removes the smooth "
                       "shading that makes the wrapped borders jump, keeps every detail) or "
                       "crossfade (blends in the copy offset by half)",
                       "texlab seamless wall.jpg -o wall-tiling.png --check")
    seamless.add_argument("input", type=Path, help="the image (16-bit grey PNGs keep all "
                          "16 bits)")
    seamless.add_argument("-o", "--output", type=Path, help="the tiling image, a .png "
                          "(optional with --check)")
    seamless.add_argument("--method", choices=("periodic", "crossfade"), default="periodic",
                          help="periodic (default) or crossfade")
    seamless.add_argument("--overlap", type=float, default=1.0, metavar="F", help="crossfade: "
                          "the share of the half-width the blend ramps over, 0 to 1 (default 1)")
    seamless.add_argument("--check", action="store_true", help="print the seam: the mean "
                          "jump across the wrapped border against the mean jump between "
                          "neighbours inside, before (and after)")
    seamless.add_argument("--force", action="store_true", help="overwrite an existing output")

    bake = command("bake", cmd_bake, "bake the lightmap room's lightmaps: direct light from "
                   "the area lamp with soft shadows, plus diffuse interreflections (radiosity, "
                   "a per-texel final gather through Embree); writes room-lightmap.png, "
                   "room-lightmap-overbright.png (half intensity, for MODULATE x 2), "
                   "room-irradiance.npy (float) and room-lightmap.json (the parameters). "
                   "With --scene FILE.glb: any scene, its emissive materials the lights, "
                   "unwrapped by xatlas, into FILE-lightmap/",
                   "texlab bake -o my-lightmaps --resolution 16 --bounces 4\n"
                   "  texlab bake --scene room.glb --resolution 8")
    bake.add_argument("-o", "--output", type=Path, default=None,
                      help="folder to write (default: lightmaps; with --scene, "
                      "FILE-lightmap/ beside the scene)")
    from app.imaging import bake_defaults as baked

    bake.add_argument("--scene", type=Path, help="a glTF / GLB scene to bake instead of the "
                      f"room (then --resolution defaults to {baked.SCENE_RESOLUTION} and "
                      f"--shadow-samples to {baked.SCENE_SHADOW_SAMPLES}: points over all its "
                      "emitters)")
    bake.add_argument("--resolution", type=int, default=None, metavar="N",
                      help=f"lightmap texels per metre, 1 to 64 (default {baked.RESOLUTION})")
    bake.add_argument("--bounces", type=int, default=baked.BOUNCES, metavar="K", help="bounces "
                      f"of light after the direct light, 0 to 16 (default {baked.BOUNCES}; 0: "
                      "direct light only)")
    bake.add_argument("--shadow-samples", type=int, default=None, metavar="S",
                      help="shadow rays per lamp patch and texel, 1 to 256 (default "
                      f"{baked.SHADOW_SAMPLES}): the penumbra's smoothness")
    bake.add_argument("--force", action="store_true", help="overwrite existing files")

    bench = command("bench", cmd_bench, "measure the project's performance figures (ratios to "
                    "baselines measured in the same run)", "texlab bench --json")
    bench.add_argument("--json", action="store_true", help="print the figures as JSON")
    bench.add_argument("--markdown", action="store_true", help="print the README's table (the "
                       "default output)")
    bench.add_argument("--only", type=bench_item, metavar="NAME",
                       help="one item: frames, floor, startup, probe, soak... (a wrong name "
                       "lists them all; default: all, several minutes: the CPU reference draws "
                       "every state and the suite runs once)")
    bench.add_argument("--size", type=size_type, help="frame and start-up size WxH (default "
                       "1280x720; 3840x2160 on a real GPU)")
    _backend_option(bench)

    probe = command("probe", cmd_probe, "explain one pixel: the CPU reference's own steps "
                    "for it, in pipeline order with the numbers and the specification section "
                    "of each (triangle, interpolation, derivatives and lambda, texels and "
                    "weights, texture environment or lighting), then the GPU's value there "
                    "and the verdict", "texlab probe --technique minification --set "
                    "filter=LINEAR_MIPMAP_LINEAR --pixel 480,400")
    _technique_options(probe, required=True)
    probe.add_argument("--size", type=size_type, default=(960, 600), help="picture size WxH "
                       "(default 960x600, as texlab shot)")
    probe.add_argument("--pixel", type=pixel_type, required=True, metavar="X,Y",
                       help="the pixel, in picture coordinates: x from the left, y from the "
                       "TOP (origin top-left, as image viewers and texlab shot's PNG have it)")
    probe.add_argument("--model", choices=("conformance", "spec", "llvmpipe"),
                       default="conformance", help="how the GPU's value is judged, as texlab "
                       "compare does: inside the pixel's conformance interval (default), or "
                       "within the tolerance of one reference (spec or llvmpipe arithmetic)")
    probe.add_argument("--json", action="store_true", help="the trace as JSON "
                       "(docs/probe.schema.json)")
    probe.add_argument("--picture", type=Path, metavar="OUT.png", help="also write the "
                       "picture with the window's inspector over it: crosshair, the trace's "
                       "steps, the footprint inset")
    _output_options(probe)

    compare = command("compare", cmd_compare, "render states with the GPU and the CPU "
                      "reference and measure the difference against the declared tolerances",
                      "texlab compare --technique texture-mapping --json")
    which = compare.add_mutually_exclusive_group()
    which.add_argument("--technique", help="one technique (default: --all)")
    which.add_argument("--all", action="store_true", help="every technique")
    compare.add_argument("--set", dest="settings", action="append", type=setting_type,
                         default=[], metavar="OPT=VAL", help="only the states with this value "
                         "(repeatable)")
    compare.add_argument("--size", type=size_type, default=(128, 128), help="image size WxH")
    compare.add_argument("--texture", type=Path, help="your image for the 'image' textures")
    _mesh_option(compare)
    compare.add_argument("--model", choices=("conformance", "profile", "spec", "llvmpipe"),
                         default="conformance",
                         help="how pixels are checked: inside the interval any conformant "
                         "implementation may produce (conformance, default), the same narrowed "
                         "by this driver's card in docs/drivers (profile), or within declared "
                         "tolerances of one reference in float64 (spec) or in llvmpipe's "
                         "measured arithmetic (llvmpipe)")
    compare.add_argument("--json", action="store_true", help="print the results as JSON")
    compare.add_argument("--html", type=Path, metavar="DIR", help="write a report page with "
                         "GPU | CPU | diff per case")
    compare.add_argument("--force", action="store_true", help="overwrite an existing report")
    compare.add_argument("--jobs", type=jobs_type, default=None, metavar="N", help="worker "
                         "processes, each with its own GL context (default: the cores, at "
                         "most one per 8 cases); the results do not depend on N")
    _backend_option(compare)

    mutants = command("mutants", cmd_mutants, "inject real bug classes into the GPU side "
                      "(shaders, sampler set-up) and check the comparison catches each one",
                      "texlab mutants --only 'v flipped' --only 'LOD bias sign'")
    mutants.add_argument("--only", action="append", metavar="NAME", help="one mutant "
                         "(repeatable; --list names them)")
    mutants.add_argument("--list", action="store_true", help="name every mutant and its bug")
    mutants.add_argument("--quick", action="store_true", help="each mutant's first state only "
                         "(the reduced set the test suite runs)")
    mutants.add_argument("--size", type=size_type, default=(96, 96), help="image size WxH")
    mutants.add_argument("--model", help="the reference's precision model (default: the "
                         "comparison's default)")
    mutants.add_argument("--json", action="store_true", help="print the results as JSON, "
                         "not the kill-rate table")
    _backend_option(mutants)

    fingerprint = command("fingerprint", cmd_fingerprint, "measure what this driver does where "
                          "the specification leaves it free (rho, derivatives, weight bits, "
                          "level rounding, fill rule, sub-pixel bits, mipmap generation, "
                          "anisotropy) with small probe renders, and print its card",
                          "GALLIUM_DRIVER=softpipe texlab fingerprint --json -o docs/drivers")
    fingerprint.add_argument("--json", action="store_true", help="print the card as JSON")
    fingerprint.add_argument("-o", "--output", type=Path, metavar="PATH", help="write the card "
                             "(JSON) to PATH, or to PATH/<driver>.json where PATH is a folder")
    fingerprint.add_argument("--force", action="store_true", help="overwrite an existing card")
    _backend_option(fingerprint)

    code = command("code", cmd_code, "the code of the picture: the lecture's legacy OpenGL in "
                   "C (a complete OSMesa program), moderngl Python for the texture and sampler "
                   "state, or the GLSL lines that filter and blend",
                   "texlab code --technique texture-mapping --set wrap=CLAMP_TO_BORDER "
                   "--lang c -o picture/")
    _technique_options(code, required=True)
    code.add_argument("--lang", choices=("c", "python", "glsl"), default="c",
                      help="c (default), python or glsl")
    code.add_argument("--size", type=size_type, default=(640, 400), help="picture size WxH")
    code.add_argument("-o", "--output", type=Path, help="folder to write the code into (for "
                      "C with the texture files it reads); without it, print the code")
    code.add_argument("--force", action="store_true", help="overwrite existing files")
    return parser


def _technique_options(sub, required: bool) -> None:
    sub.add_argument("--technique", required=required, default=None,
                     help="technique name or number (texlab list shows them)")
    sub.add_argument("--set", dest="settings", action="append", type=setting_type, default=[],
                     metavar="OPT=VAL", help="an option's value, e.g. filter=NEAREST (repeatable)")
    sub.add_argument("--texture", type=Path, help="your image (selects texture=image)")
    _mesh_option(sub)
    sub.add_argument("--time", type=float, default=0.0, help="animation time in seconds")


def _mesh_option(sub) -> None:
    sub.add_argument("--mesh", type=Path, help="your model (OBJ with MTL, glTF, GLB or PLY) in "
                     "place of the technique's object, with its own texture and UVs")
    sub.add_argument("--scene", type=Path, help="lightmaps: a scene baked by texlab bake "
                     "--scene FILE (its FILE-lightmap/ folder) in place of the room")


def _output_options(sub) -> None:
    sub.add_argument("--force", action="store_true", help="overwrite existing files")
    _backend_option(sub)


def _backend_option(sub, purpose: str = "") -> None:
    from app.gpu.context import BACKEND_CHOICES

    sub.add_argument("--backend", choices=BACKEND_CHOICES, help="headless OpenGL backend "
                     f"{purpose} (default: $TEXLAB_BACKEND or auto: EGL, then OSMesa, then X11)")


# -- shared steps --------------------------------------------------------------------------

@contextmanager
def open_renderer(backend: str | None):
    """A headless GPU renderer for the length of a `with` block; its context is released."""
    from app.gpu.context import create_headless
    from app.gpu.renderer import GpuRenderer

    gl = create_headless(backend)
    renderer = GpuRenderer(gl)
    try:
        yield renderer
    finally:
        renderer.release_all()
        gl.release()


def load_user_texture(path: Path | None):
    if path is None:
        return None
    from app.imaging.io import load_image
    from app.scene import ImageTexture

    return ImageTexture(load_image(path), label=path.name)


def technique_with_mesh(technique, path, command, scene=None):
    from app.meshfile import technique_with_mesh as configured

    if scene is not None:
        from app.techniques import lightmap_scene

        if technique.name != "lightmaps":
            raise UsageError(f"--scene: {technique.name} draws its own objects (a baked scene "
                             "goes to lightmaps; a model to --mesh)")
        technique = technique.with_scene(lightmap_scene.load(scene))
    return configured(technique, path, command)


def chosen_state(technique, settings, user_texture) -> dict:
    """The state asked for; --texture FILE alone selects the option value that shows it."""
    from app.errors import warn

    overrides = dict(settings)
    if user_texture is None:
        return technique.state(overrides)
    if technique.image_option is None:
        raise UsageError(f"--texture: technique {technique.name} does not use --texture")
    for name, value in technique.image_option.items():
        overrides.setdefault(name, value)
    state = technique.state(overrides)
    name, value = next(iter(technique.image_option.items()))
    if technique.canonical(state)[name] != technique.option(name).parse(value):
        needed = ", ".join(f"{k}={v}" for k, v in technique.image_option.items())
        warn(f"--texture: this state of {technique.name} does not show your image (that "
             f"needs {needed})")
    return state


# -- commands ------------------------------------------------------------------------------

def cmd_shot(args) -> int:
    from app import techniques
    from app.imaging.io import write_bytes, write_picture
    from app.split import labelled_halves
    from app.ui.orbit import Orbit

    phases.mark("import")  # texlab's modules, numpy, Pillow, pyglm
    technique = technique_with_mesh(techniques.get(args.technique), args.mesh, "shot",
                                    args.scene)
    user_texture = load_user_texture(args.texture)
    state = chosen_state(technique, args.settings, user_texture)
    suffix = args.output.suffix.lower()
    if suffix not in (".png", ".gif"):
        raise UsageError(f"{args.output}: the output must be a .png or, for an animation, .gif")
    if suffix == ".png" and args.frames not in (None, 1):
        raise UsageError(f"{args.output}: --frames needs a .gif output")
    if args.fps <= 0:
        raise UsageError(f"--fps: must be positive, not {args.fps}")
    frames = 1 if suffix == ".png" else (args.frames or 48)
    if frames < 1:
        raise UsageError(f"--frames: must be at least 1, not {frames}")
    left_state = split_state(technique, state, args.split)
    orbit = args.camera or Orbit()
    _refuse_existing(args.output, args.force)
    with open_renderer(args.backend) as renderer:
        phases.mark("context")  # moderngl and the OpenGL context
        user_texture = renderer.fit(user_texture, args.texture)
        for shown in (state, left_state or state):
            reason = technique.unavailable(shown, renderer.features)
            if reason:
                raise UsageError(f"{technique.name}: {reason}")
        pictures = []
        for n in range(frames):
            inputs = _inputs(args, user_texture, n / args.fps)
            right = orbit.apply(technique.frame(state, inputs))
            if n == 0:
                _compile_programs(renderer, right)
                phases.mark("shaders")
            if left_state is None:
                pictures.append(renderer.render(right, args.size))
            else:
                halves = labelled_halves(technique, left_state, state,
                                         orbit.apply(technique.frame(left_state, inputs)),
                                         right, args.size)
                pictures.append(renderer.render_split(*halves, args.size))
            if n == 0:
                phases.mark("first frame")
    if suffix == ".png":
        write_picture(args.output, pictures[0], args.force)
    else:
        write_bytes(args.output, gif_bytes(pictures, args.fps), args.force)
    phases.mark("encode")
    print(args.output)
    return EXIT_OK


def split_state(technique, state, split) -> dict | None:
    """The left half's state of `--split OPT=VAL`; a warning where it draws the same."""
    from app.errors import warn
    from app.split import differences

    if split is None:
        return None
    name, value = split
    left = {**state, name: technique.option(name).parse(value)}
    if not differences(technique, left, state):
        warn(f"--split {name}={value}: draws the same as the right half ({name} is "
             f"{state[name]} there, or unused in this state)")
    return left


def _compile_programs(renderer, frame) -> None:
    """Compile the frame's programs ahead of drawing it (so start-up timings can tell shader
    compilation from the first frame)."""
    renderer.prepare_programs(frame)


def _inputs(args, user_texture, extra_time: float = 0.0):
    from app.techniques import Inputs

    return Inputs(args.size, args.time + extra_time, user_texture)


def _refuse_existing(path: Path, force: bool) -> None:
    if path.exists() and not force:
        raise UsageError(f"{path}: already exists (use --force to overwrite)")


def gif_bytes(pictures, fps: float) -> bytes:
    from PIL import Image

    frames = [Image.fromarray(p).convert("RGB") for p in pictures]
    buffer = io.BytesIO()
    frames[0].save(buffer, format="GIF", save_all=True, append_images=frames[1:],
                   duration=round(1000 / fps), loop=0)
    return buffer.getvalue()


def cmd_gallery(args) -> int:
    from app.gallery import render_gallery

    user_texture = load_user_texture(args.texture)
    with open_renderer(args.backend) as renderer:
        render_gallery(renderer, args.output, args.size, args.force,
                       user_texture=renderer.fit(user_texture, args.texture),
                       settings=args.settings)
    return EXIT_OK


def cmd_list(args) -> int:
    from app.techniques import TECHNIQUES
    from app.techniques.base import format_value

    listing = [{"number": number, "name": t.name, "title": t.title, "summary": t.summary,
                "options": [{"name": o.name, "key": o.key, "values": list(o.values),
                             "default": o.default, "doc": o.doc,
                             "range": o.domain.describe() if o.domain else None}
                            for o in t.options]}
               for number, t in enumerate(TECHNIQUES, start=1)]
    if args.json:
        print(json.dumps(listing, indent=2))
        return EXIT_OK
    for entry in listing:
        print(f"{entry['number']}  {entry['name']}: {entry['summary']}")
        for option in entry["options"]:
            values = " | ".join(f"{v}*" if v == option["default"] else str(v)
                                for v in option["values"])
            if option["range"]:  # a range or vector: what it takes, and its default
                values = f"{option['range']} (default {format_value(option['default'])})"
            print(f"   [{option['key']}] {option['name']:<14} {values}")
            print(f"       {option['doc']}")
    print("keys: number = technique, letter = next value, Shift+letter = previous value; "
          "H help, P/F12 screenshot, R reload shaders, Space pause, Esc quit")
    return EXIT_OK


def cmd_mipchain(args) -> int:
    from app.imaging.io import load_image, write_png
    from app.imaging.mipmap import box_chain, contact_sheet
    from app.progress import Progress

    image = load_image(args.input)
    levels = [image, *box_chain(image, srgb=args.srgb)]
    names = [f"level-{k:02d}-{level.shape[1]}x{level.shape[0]}.png"
             for k, level in enumerate(levels)]
    targets = [args.output / name for name in names]
    if args.sheet:
        targets.append(args.output / "contact-sheet.png")
    taken = [str(path) for path in targets if path.exists()]
    if taken and not args.force:
        raise UsageError(f"{taken[0]}: already exists (use --force to overwrite)")
    args.output.mkdir(parents=True, exist_ok=True)
    progress = Progress("mipchain", len(targets))
    for path, level in zip(targets, levels, strict=False):
        write_png(path, level, args.force)
        progress.step(path.name)
    if args.sheet:
        write_png(targets[-1], contact_sheet(levels), args.force)
        progress.step(targets[-1].name)
    progress.done(f"{len(levels)} levels in {args.output}")
    return EXIT_OK


def cmd_normalmap(args) -> int:
    from app.imaging import normalmap
    from app.imaging.io import load_image_keeping_depth, write_png
    from app.progress import Progress

    recipe = normalmap_recipe(args)
    targets = {"normal": args.output, "height": args.height, "cavity": args.cavity,
               "preview": args.preview}
    targets = {name: path for name, path in targets.items() if path is not None}
    _refuse_unwritable(targets, args.input, args.force)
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
            write_png(targets[name], getattr(maps, name), args.force)
            progress.step(targets[name].name)
    if args.preview:
        write_picture_of_preview(maps, recipe, args)
        progress.step(args.preview.name)
    progress.done(f"{args.output}")
    return EXIT_OK


def normalmap_recipe(args):
    from app.imaging.normalmap import BANDS, MAX_DENOISE, Bands, Recipe

    bands = list(BANDS)
    for name in ("intensity", *bands, "sharpen"):
        value = getattr(args, name)
        if not (value >= 0 and value < 1e6):
            raise UsageError(f"--{name.replace('_', '-')}: must be 0 or more, not {value}")
    if not 0 <= args.denoise <= MAX_DENOISE:
        raise UsageError(f"--denoise: a radius of 0 to {MAX_DENOISE} texels, not {args.denoise}")
    bands = Bands(**{name: getattr(args, name) for name in bands})
    if not bands.used():
        raise UsageError("every band's weight is 0: the normal map would be flat")
    return Recipe(args.intensity, bands, args.wrap, args.denoise, args.sharpen,
                  args.convention, args.bits)


def _refuse_unwritable(targets: dict, source: Path, force: bool) -> None:
    """Before any work: outputs must be PNGs, distinct, not the input, and new (or --force)."""
    seen = {}
    for name, path in targets.items():
        if path.suffix.lower() != ".png":
            raise UsageError(f"{path}: the {name} image is written as PNG; name it .png")
        if path.resolve() == source.resolve():
            raise UsageError(f"{path}: is the input; texlab never overwrites it")
        if path.resolve() in seen:
            raise UsageError(f"{path}: given for both the {seen[path.resolve()]} and the {name}")
        seen[path.resolve()] = name
        _refuse_existing(path, force)


def _make_maps(height, recipe, args):
    from app.imaging import normalmap

    with_cavity = args.cavity is not None
    if not args.gpu:
        return normalmap.make_maps(height, recipe, with_cavity)
    from app.gpu.context import create_headless
    from app.gpu.normalmap import GpuNormalMapper

    gl = create_headless(args.backend)
    mapper = GpuNormalMapper(gl)
    try:
        return mapper.make_maps(normalmap.quantise(height), recipe, with_cavity)
    finally:
        mapper.release()
        gl.release()


def write_picture_of_preview(maps, recipe, args) -> None:
    from app.imaging.io import write_picture
    from app.techniques.bump_mapping import preview_frame, preview_textures

    heights, normals = preview_textures(maps, recipe)
    with open_renderer(args.backend) as renderer:
        picture = renderer.render(preview_frame(heights, normals, args.preview_size),
                                  args.preview_size)
    write_picture(args.preview, picture, args.force)


def cmd_studio(args) -> int:
    from app.studio.command import run_studio

    return run_studio(args)


def cmd_seamless(args) -> int:
    from app.imaging.io import load_image_keeping_depth, write_png
    from app.imaging.seamless import make_seamless, seam_report

    if args.output is None and not args.check:
        raise UsageError("seamless: give -o OUT.png, or --check to measure the seam only")
    if not 0.0 < args.overlap <= 1.0:
        raise UsageError(f"--overlap: a share from 0 (excluded) to 1, not {args.overlap}")
    if args.output is not None:
        _refuse_unwritable({"tiling": args.output}, args.input, args.force)
    image = load_image_keeping_depth(args.input)
    if args.check:
        print(f"{args.input}: {seam_report(image).line()}")
    if args.output is None:
        return EXIT_OK
    tiling = make_seamless(image, args.method, args.overlap)
    write_png(args.output, tiling, args.force)
    if args.check:
        print(f"{args.output}: {seam_report(tiling).line()}")
    else:
        print(args.output)
    return EXIT_OK


def cmd_bake(args) -> int:
    from app.imaging import bake_defaults as baked
    from app.imaging import lightmap
    from app.imaging.io import write_bytes, write_json, write_png
    from app.progress import Progress

    scene = args.scene is not None
    if args.resolution is None:
        args.resolution = baked.SCENE_RESOLUTION if scene else baked.RESOLUTION
    if args.shadow_samples is None:
        args.shadow_samples = baked.SCENE_SHADOW_SAMPLES if scene else baked.SHADOW_SAMPLES
    if scene and args.output is None:
        from app.imaging.scenebake import default_folder

        args.output = default_folder(args.scene)
    args.output = args.output or Path("lightmaps")

    for name, value, top in (("resolution", args.resolution, 64), ("bounces", args.bounces, 16),
                             ("shadow-samples", args.shadow_samples, 256)):
        bottom = 0 if name == "bounces" else 1
        if not bottom <= value <= top:
            raise UsageError(f"--{name}: {bottom} to {top}, not {value}")
    if args.output.exists() and not args.output.is_dir():
        raise UsageError(f"{args.output}: is a file, not a folder")
    if scene:
        from app.bake_scene import bake_scene_command

        return bake_scene_command(args)
    targets = [args.output / name for name in lightmap.FILES]
    for path in targets:
        _refuse_existing(path, args.force)
    progress = Progress("bake", 100)
    done = [0]

    def report(texels_done, texels):
        while done[0] < texels_done * 100 // texels:
            done[0] += 1
            progress.step(f"{texels_done} of {texels} texels")

    baked = lightmap.bake(args.resolution, args.bounces, args.shadow_samples, report)
    args.output.mkdir(parents=True, exist_ok=True)
    lightmap_png, overbright_png, irradiance_npy, parameters_json = targets
    write_png(lightmap_png, baked.lightmap(), args.force)
    write_png(overbright_png, baked.overbright(), args.force)
    write_bytes(irradiance_npy, npy_bytes(baked.irradiance), args.force)
    write_json(parameters_json, baked.parameters, args.force)
    progress.done(f"{baked.parameters['texels']} texels, {baked.parameters['patches']} patches "
                  f"into {args.output}")
    return EXIT_OK


def npy_bytes(array) -> bytes:
    import numpy as np

    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()


def cmd_bench(args) -> int:
    from app import bench

    with open_renderer(args.backend) as renderer:
        report = bench.run(args.only, renderer, {"size": args.size})
    print(json.dumps(report, indent=2) if args.json else bench.markdown(report))
    return EXIT_OK


def cmd_code(args) -> int:
    from app.codegen.command import run_code

    return run_code(args, chosen_state, load_user_texture)


def cmd_compare(args) -> int:
    from app import techniques
    from app.compare import driver_precision, failure_line, summary_line, write_report
    from app.compare_jobs import run_plan
    from app.progress import Progress

    chosen = [techniques.get(args.technique)] if args.technique else list(techniques.TECHNIQUES)
    if args.mesh is not None:
        chosen = [technique_with_mesh(t, args.mesh, "compare") for t in chosen
                  if t.draws_mesh_files or args.technique]
    if args.scene is not None:
        chosen = [technique_with_mesh(t, None, "compare", args.scene) for t in chosen
                  if t.name == "lightmaps" or args.technique]
    user_texture = load_user_texture(args.texture)
    if args.html and (args.html / "index.html").exists() and not args.force:
        raise UsageError(f"{args.html / 'index.html'}: already exists (use --force to overwrite)")
    plan = []
    for technique in chosen:
        names = {option.name for option in technique.options}
        if not args.technique and any(name not in names for name, _ in args.settings):
            continue  # --all --set OPT=VAL: only the techniques that have OPT
        plan += [(technique, state) for state in technique.states_with(dict(args.settings))]
    if not plan:
        raise UsageError("compare: no state has all the --set values asked for")
    with open_renderer(args.backend) as renderer:
        renderer_name, backend = renderer.gl.renderer, renderer.gl.backend
        if args.model == "profile":
            try:
                driver_precision(renderer_name)
            except ValueError as error:
                raise UsageError(f"compare --model profile: {error}") from None
        user_texture = renderer.fit(user_texture, args.texture)
        plan = _drawable(plan, renderer.features, "compare")
        if not plan:
            raise UsageError("compare: this context can draw none of the states asked for")
        progress = Progress("compare", len(plan))
        cases = run_plan(renderer, plan, args, user_texture,
                         lambda case: progress.step(f"{case.technique} {case.label}"))
    failed = [case for case in cases if not case.metrics.passed]
    progress.done(f"{len(cases) - len(failed)} of {len(cases)} within tolerance")
    if args.html:
        page = write_report(args.html, cases, renderer_name)
        print(f"report: {page}", file=sys.stderr)
    if args.json:
        print(json.dumps({"renderer": renderer_name, "backend": backend, "model": args.model,
                          "size": list(args.size), "cases": [c.summary() for c in cases],
                          "passed": not failed}, indent=2))
    else:
        for case in failed:
            print(failure_line(case))
        print(summary_line(cases, renderer_name))
    return EXIT_OK if not failed else EXIT_BUG


def cmd_probe(args) -> int:
    from app.probe import run_command

    return run_command(args)


def cmd_fingerprint(args) -> int:
    from app import fingerprint

    with open_renderer(args.backend) as renderer:
        return fingerprint.command(renderer.gl, args)


def cmd_mutants(args) -> int:
    from app import mutants

    with open_renderer(args.backend) as renderer:
        return mutants.command(renderer, args)


def _drawable(plan, features, command: str) -> list:
    """The (technique, state) pairs this context can draw; the others skipped, said once
    per reason."""
    from app.errors import warn

    kept, skipped = [], {}
    for technique, state in plan:
        reason = technique.unavailable(state, features)
        if reason:
            skipped.setdefault(f"{technique.name} {reason}", []).append(state)
        else:
            kept.append((technique, state))
    for reason, states in skipped.items():
        warn(f"{command}: {len(states)} states skipped, {reason}")
    return kept


def cmd_tour(args) -> int:
    from app import tour as tours

    tour = tours.load(args.file or tours.DEFAULT_TOUR)
    if args.check:
        print(f"{tour.path}: {len(tour.stops)} stops, every one valid")
        return EXIT_OK
    if args.html:
        from app.deck import write_deck

        with open_renderer(args.backend) as renderer:
            page = write_deck(renderer, tour, args.html, args.size or (640, 400), args.force)
        print(page)
        return EXIT_OK
    if not 1 <= args.start <= len(tour.stops):
        raise UsageError(f"--start: a stop from 1 to {len(tour.stops)}, not {args.start}")
    def open_window():
        from functools import partial

        from app.ui.tour import TourApp
        from app.ui.window import run_window

        first = tour.stops[args.start - 1]
        return run_window(first.technique, first.state, args, None, partial(TourApp, tour=tour))

    def without(missing):
        raise UsageError(f"tour: {missing}; `texlab tour --html DIR` writes the tour as a web "
                         "page instead")

    args.size, args.texture, args.time = args.size or (1024, 640), None, 0.0
    return in_window(open_window, without)


def cmd_run(args) -> int:
    from app import techniques

    technique = techniques.get(args.technique) if args.technique else techniques.TECHNIQUES[0]
    technique = technique_with_mesh(technique, args.mesh, "run", args.scene)
    user_texture = load_user_texture(args.texture)
    state = chosen_state(technique, args.settings, user_texture)
    def open_window():
        from app.ui.window import run_window  # glfw and the renderer: only with a display

        return run_window(technique, state, args, user_texture)

    return in_window(open_window, lambda missing: headless_fallback(missing, args, user_texture))


def in_window(open_window, without):
    """open_window() where there is a display to show it; else without(reason), the reason
    being that there is none, or that glfw could not open a window on it."""
    missing = no_display_reason()
    if missing is None:
        from app.ui.window import WindowUnavailable

        try:
            return open_window()
        except WindowUnavailable as error:
            missing = str(error)
    return without(missing)


def no_display_reason() -> str | None:
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                 or os.environ.get("WAYLAND_DISPLAY")):
        return "no display (DISPLAY and WAYLAND_DISPLAY are not set)"
    return None


def headless_fallback(reason: str, args, user_texture) -> int:
    from app.gallery import render_gallery
    from app.imaging.io import unique_path

    folder = Path("gallery")
    if folder.exists():
        folder = unique_path(Path("."), "gallery", "")
    print(f"texlab: {reason}; rendering the gallery headlessly to {folder}/ instead",
          file=sys.stderr)
    with open_renderer(args.backend) as renderer:
        render_gallery(renderer, folder, GALLERY_SIZE,
                       user_texture=renderer.fit(user_texture, args.texture))
    return EXIT_OK
