"""`texlab bake`: the lightmap room's lightmaps, or with --scene any glTF scene's (the
bakers: app.lightmap.baker and app.lightmap.scenebake), with progress."""

from __future__ import annotations

import io
from pathlib import Path

from app.cli.output import Outputs
from app.cli.types import integer
from app.errors import EXIT_OK
from app.progress import Progress

NAME = "bake"
HELP = ("bake the lightmap room's lightmaps: direct light from the area lamp with soft "
        "shadows, plus diffuse interreflections (radiosity, a per-texel final gather through "
        "Embree); writes room-lightmap.png, room-lightmap-overbright.png (half intensity, for "
        "MODULATE x 2), room-irradiance.npy (float) and room-lightmap.json (the parameters). "
        "With --scene FILE.glb: any scene, its emissive materials the lights, unwrapped by "
        "xatlas, into FILE-lightmap/")
EXAMPLE = ("texlab bake -o my-lightmaps --resolution 16 --bounces 4\n"
           "  texlab bake --scene room.glb --resolution 8")


def arguments(bake) -> None:
    bake.add_argument("-o", "--output", type=Path, default=None,
                      help="folder to write (default: lightmaps; with --scene, "
                      "FILE-lightmap/ beside the scene)")
    from app.lightmap import bake_defaults as baked

    bake.add_argument("--scene", type=Path, help="a glTF / GLB scene to bake instead of the "
                      f"room (then --resolution defaults to {baked.SCENE_RESOLUTION} and "
                      f"--shadow-samples to {baked.SCENE_SHADOW_SAMPLES}: points over all its "
                      "emitters)")
    bake.add_argument("--resolution", type=integer(1, 64), default=None, metavar="N",
                      help=f"lightmap texels per metre, 1 to 64 (default {baked.RESOLUTION})")
    bake.add_argument("--bounces", type=integer(0, 16), default=baked.BOUNCES, metavar="K",
                      help="bounces of light after the direct light, 0 to 16 (default "
                      f"{baked.BOUNCES}; 0: direct light only)")
    bake.add_argument("--shadow-samples", type=integer(1, 256), default=None, metavar="S",
                      help="shadow rays per lamp patch and texel, 1 to 256 (default "
                      f"{baked.SHADOW_SAMPLES}): the penumbra's smoothness")
    bake.add_argument("--force", action="store_true", help="overwrite existing files")


def run(args) -> int:
    from app.imaging.io import write_bytes, write_json, write_png
    from app.lightmap import bake_defaults as baked
    from app.lightmap import baker

    scene = args.scene is not None
    if args.resolution is None:
        args.resolution = baked.SCENE_RESOLUTION if scene else baked.RESOLUTION
    if args.shadow_samples is None:
        args.shadow_samples = baked.SCENE_SHADOW_SAMPLES if scene else baked.SHADOW_SAMPLES
    if scene and args.output is None:
        from app.lightmap.scenebake import default_folder

        args.output = default_folder(args.scene)
    args.output = args.output or Path("lightmaps")
    outputs = Outputs(args.force)
    outputs.folder(args.output)
    if scene:
        return bake_scene(args, outputs)
    targets = outputs.files(args.output / name for name in baker.FILES)
    progress = Progress("bake", 100)
    done = [0]

    def report(texels_done, texels):
        while done[0] < texels_done * 100 // texels:
            done[0] += 1
            progress.step(f"{texels_done} of {texels} texels")

    baked = baker.bake(args.resolution, args.bounces, args.shadow_samples, report)
    lightmap_png, overbright_png, irradiance_npy, parameters_json = targets
    outputs.write(write_png, lightmap_png, baked.lightmap())
    outputs.write(write_png, overbright_png, baked.overbright())
    outputs.write(write_bytes, irradiance_npy, npy_bytes(baked.irradiance))
    outputs.write(write_json, parameters_json, baked.parameters)
    progress.done(f"{baked.parameters['texels']} texels, {baked.parameters['patches']} patches "
                  f"into {args.output}")
    return EXIT_OK


def bake_scene(args, outputs: Outputs) -> int:
    """`texlab bake --scene FILE.glb`: app.lightmap.scenebake writes the files claimed here."""
    from app.lightmap import scenebake

    outputs.files(args.output / name for name in scenebake.FILES)
    progress = Progress("bake", scenebake.STAGES + args.bounces)
    baked = scenebake.bake_scene(args.scene, float(args.resolution), args.bounces,
                                 args.shadow_samples, progress=progress.step)
    scenebake.write(baked, args.output, args.force)
    figures = baked.parameters
    seams = figures["seams"]
    progress.done(f"{figures['triangles']:,} triangles, {figures['charts']} charts, "
                  f"{figures['texels']:,} texels into {args.output} (seam jump "
                  f"{seams['before']['seam_jump']:.1%} -> {seams['after']['seam_jump']:.1%} "
                  f"of the level; inside charts {seams['after']['interior_jump']:.1%})")
    return EXIT_OK


def npy_bytes(array) -> bytes:
    import numpy as np

    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()
