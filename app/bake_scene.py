"""`texlab bake --scene FILE.glb`: the scene baker (app.lightmap.scenebake) with progress."""

from __future__ import annotations

from app.errors import EXIT_OK
from app.progress import Progress


def bake_scene_command(args) -> int:
    from app.lightmap import scenebake

    for name in scenebake.FILES:
        path = args.output / name
        if path.exists() and not args.force:
            from app.errors import UsageError

            raise UsageError(f"{path}: already exists (use --force to overwrite)")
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
