"""`texlab probe`: explain one pixel (app.probe tells the reference's steps), print the
story or its JSON."""

from __future__ import annotations

import json
from pathlib import Path

from app.cli.options import output_options, technique_options
from app.cli.output import Outputs
from app.cli.steps import chosen_state, load_user_texture, open_renderer, technique_with_mesh
from app.cli.types import pixel_type, size_type
from app.errors import EXIT_OK, UsageError
from app.textures import fitted

NAME = "probe"
HELP = ("explain one pixel: the CPU reference's own steps for it, in pipeline order with the "
        "numbers and the specification section of each (triangle, interpolation, derivatives "
        "and lambda, texels and weights, texture environment or lighting), then the GPU's "
        "value there and the verdict")
EXAMPLE = "texlab probe --technique minification --set filter=LINEAR_MIPMAP_LINEAR --pixel 480,400"


def arguments(probe) -> None:
    from app.compare import MODELS

    technique_options(probe, required=True)
    probe.add_argument("--size", type=size_type, default=(960, 600), help="picture size WxH "
                       "(default 960x600, as texlab shot)")
    probe.add_argument("--pixel", type=pixel_type, required=True, metavar="X,Y",
                       help="the pixel, in picture coordinates: x from the left, y from the "
                       "TOP (origin top-left, as image viewers and texlab shot's PNG have it)")
    probe.add_argument("--model", choices=[name for name in MODELS if name != "profile"],
                       default="conformance", help="how the GPU's value is judged, as texlab "
                       "compare does: inside the pixel's conformance interval (default), or "
                       "within the tolerance of one reference (spec or llvmpipe arithmetic)")
    probe.add_argument("--json", action="store_true", help="the trace as JSON "
                       "(docs/probe.schema.json)")
    probe.add_argument("--picture", type=Path, metavar="OUT.png", help="also write the "
                       "picture with the window's inspector over it: crosshair, the trace's "
                       "steps, the footprint inset")
    output_options(probe)


def run(args) -> int:
    from app import techniques
    from app.compare import arithmetic_of, hardware_mipmapped
    from app.cpu import renderer as cpu
    from app.probe import check_pixel, probe_frame
    from app.techniques import Inputs

    technique = technique_with_mesh(techniques.get(args.technique), args.mesh, "probe",
                                    args.scene)  # the CPU reference's triangle limit too
    user_texture = load_user_texture(args.texture)
    state = chosen_state(technique, args.settings, user_texture)
    check_pixel(args.pixel, args.size)
    outputs = Outputs(args.force)
    if args.picture is not None:
        if args.picture.suffix.lower() != ".png":
            raise UsageError(f"{args.picture}: the picture is written as PNG; name it .png")
        outputs.file(args.picture)
    with open_renderer(args.backend) as renderer:
        user_texture = fitted(user_texture, renderer.max_texture_size, args.texture)
        reason = technique.unavailable(state, renderer.features)
        if reason:
            raise UsageError(f"{technique.name}: {reason}")
        frame = technique.frame(state, Inputs(args.size, args.time, user_texture))
        gpu = renderer.render(frame, args.size)
        device = cpu.Device(arithmetic_of(args.model), renderer.max_anisotropy,
                            {t.key: renderer.texture_levels(t) for t in hardware_mipmapped(frame)})
    result = probe_frame(frame, args.size, args.pixel, device, technique.name, state,
                         args.model, args.time, gpu)
    if args.picture:
        from app.imaging.io import write_picture
        from app.ui.inspector import trace_picture

        outputs.write(write_picture, args.picture, trace_picture(result, frame, gpu))
    print(json.dumps(result.as_json(), indent=1) if args.json else result.text())
    return EXIT_OK
