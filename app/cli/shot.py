"""`texlab shot`: one state rendered headlessly to a PNG, or an animation to a GIF."""

from __future__ import annotations

from pathlib import Path

from app import phases
from app.cli.options import output_options, technique_options
from app.cli.output import Outputs
from app.cli.steps import chosen_state, load_user_texture, open_renderer, technique_with_mesh
from app.cli.types import camera_type, integer, number, setting_type, size_type
from app.errors import EXIT_OK, UsageError
from app.textures import fitted

NAME = "shot"
HELP = "render one state headlessly to a PNG, or an animation to a GIF"
EXAMPLE = "texlab shot --technique texture-mapping --set wrap=CLAMP_TO_EDGE -o clamp.png"


def arguments(shot) -> None:
    technique_options(shot, required=True)
    shot.add_argument("--size", type=size_type, default=(960, 600), help="image size WxH")
    shot.add_argument("-o", "--output", type=Path, required=True, help="OUT.png, or OUT.gif "
                      "for an animation")
    shot.add_argument("--split", type=setting_type, metavar="OPT=VAL", help="split screen: "
                      "the left half with OPT=VAL, the right half as set")
    shot.add_argument("--camera", type=camera_type, metavar="YAW,PITCH,ZOOM", help="turn the "
                      "camera as the window's mouse does: degrees about the target, and a "
                      "distance factor (a window screenshot's PNG text names its camera)")
    shot.add_argument("--frames", type=integer(1), help="frames of a GIF animation (default 48)")
    shot.add_argument("--fps", type=number(0, above_low=True), default=24.0,
                      help="GIF frame rate (default 24)")
    output_options(shot)


def run(args) -> int:
    from app import techniques
    from app.core.orbit import Orbit
    from app.imaging.io import gif_bytes, write_bytes, write_picture

    phases.mark("import")  # texlab's modules, numpy, Pillow, pyglm
    technique = technique_with_mesh(techniques.get(args.technique), args.mesh, "shot",
                                    args.scene)
    if args.mesh is not None:
        phases.mark("mesh")  # read, checked, made a Mesh (app.meshfile)
    user_texture = load_user_texture(args.texture)
    state = chosen_state(technique, args.settings, user_texture)
    suffix = args.output.suffix.lower()
    if suffix not in (".png", ".gif"):
        raise UsageError(f"{args.output}: the output must be a .png or, for an animation, .gif")
    if suffix == ".png" and args.frames not in (None, 1):
        raise UsageError(f"{args.output}: --frames needs a .gif output")
    frames = 1 if suffix == ".png" else (args.frames or 48)
    left_state = split_state(technique, state, args.split)
    orbit = args.camera or Orbit()
    outputs = Outputs(args.force)
    outputs.file(args.output)
    with open_renderer(args.backend) as renderer:
        phases.mark("context")  # moderngl and the OpenGL context
        user_texture = fitted(user_texture, renderer.max_texture_size, args.texture)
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
                from app.split import labelled_halves

                halves = labelled_halves(technique, left_state, state,
                                         orbit.apply(technique.frame(left_state, inputs)),
                                         right, args.size)
                pictures.append(renderer.render_split(*halves, args.size))
            if n == 0:
                phases.first_frame()
    if suffix == ".png":
        outputs.write(write_picture, args.output, pictures[0])
    else:
        outputs.write(write_bytes, args.output, gif_bytes(pictures, args.fps))
    phases.mark("encode")
    print(args.output)
    return EXIT_OK


def split_state(technique, state, split) -> dict | None:
    """The left half's state of `--split OPT=VAL`; a warning where it draws the same."""
    if split is None:
        return None
    from app.errors import warn
    from app.split import differences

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
