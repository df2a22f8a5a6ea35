"""The command line as a user meets it: outputs, exit codes, and one-line messages."""

import json
import os
import re
import subprocess
import sys
import zlib

import numpy as np
import pytest
from PIL import Image

from app.cli import main

from conftest import ROOT


def texlab(*args, env=None, cwd=None):
    """Run texlab in a fresh process, as a user would."""
    full_env = dict(os.environ, PYTHONPATH=str(ROOT))
    full_env.update(env or {})
    return subprocess.run([sys.executable, "-m", "app", *args], capture_output=True, text=True,
                          env=full_env, cwd=cwd)


def one_line_error(result, code):
    assert result.returncode == code, result.stderr
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("texlab: "), result.stderr
    return lines[0]


def test_shot_writes_the_state_asked_for(gl, tmp_path, capsys):
    out = tmp_path / "clamp.png"
    assert main(["shot", "--technique", "texture-mapping", "--set", "wrap=CLAMP_TO_EDGE",
                 "--set", "scale=3", "--size", "160x100", "-o", str(out)]) == 0
    picture = np.asarray(Image.open(out))
    assert picture.shape == (100, 160, 3)  # opaque, as the window shows it
    default = tmp_path / "default.png"
    assert main(["shot", "--technique", "texture-mapping", "--size", "160x100",
                 "-o", str(default)]) == 0
    assert not np.array_equal(picture, np.asarray(Image.open(default)))


def test_values_are_case_insensitive(gl, tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert main(["shot", "--technique", "texture-mapping", "--set", "wrap=mirrored_repeat",
                 "--size", "64x64", "-o", str(a)]) == 0
    assert main(["shot", "--technique", "texture-mapping", "--set", "wrap=MIRRORED_REPEAT",
                 "--size", "64x64", "-o", str(b)]) == 0
    assert a.read_bytes() == b.read_bytes()


def test_an_existing_output_is_never_overwritten_without_force(gl, tmp_path, capsys):
    out = tmp_path / "mine.png"
    out.write_bytes(b"the user's own file")
    assert main(["shot", "--technique", "texture-mapping", "-o", str(out)]) == 2
    assert out.read_bytes() == b"the user's own file"
    assert "already exists (use --force" in capsys.readouterr().err
    assert main(["shot", "--technique", "texture-mapping", "--size", "32x32", "-o", str(out),
                 "--force"]) == 0
    assert out.read_bytes().startswith(b"\x89PNG")
    assert [p.name for p in tmp_path.iterdir()] == ["mine.png"]  # no temporary left behind


@pytest.mark.parametrize("args, message", [
    (["shot", "--technique", "texture-mapping", "--set", "wrap=CLAMP", "-o", "x.png"],
     "option wrap: unknown value 'CLAMP' (choose REPEAT, MIRRORED_REPEAT, CLAMP_TO_EDGE, "
     "CLAMP_TO_BORDER)"),
    (["shot", "--technique", "texture-mapping", "--set", "wrp=REPEAT", "-o", "x.png"],
     "technique texture-mapping has no option 'wrp' (options: texture, interpolation, filter, "
     "wrap, scale, rotate, translate_u, translate_v, centre, border, uv, env, view)"),
    (["shot", "--technique", "texture-mapping", "--set", "scale=9", "-o", "x.png"],
     "option scale: '9' is not 0.25 to 4"),
    (["shot", "--technique", "texture-mapping", "--set", "wrap", "-o", "x.png"],
     "expected OPTION=VALUE"),
    (["shot", "--technique", "nope", "-o", "x.png"],
     "--technique: unknown technique 'nope' (choose texture-mapping, blend-modes, seams, "
     "magnification, minification, mipmap-levels, lightmaps, bump-mapping, or its number 1 to 8)"),
    (["shot", "--technique", "texture-mapping", "--size", "12", "-o", "x.png"],
     "shot: --size must be WIDTHxHEIGHT such as 640x400, each side from 1 to 8192 pixels, "
     "got 12"),
    (["shot", "--technique", "texture-mapping", "--size", "0x10", "-o", "x.png"],
     "--size must be WIDTHxHEIGHT such as 640x400, each side from 1 to 8192 pixels, got 0x10"),
    (["shot", "--technique", "texture-mapping", "-o", "x.jpg"], "must be a .png"),
    (["shot", "--technique", "texture-mapping", "--frames", "3", "-o", "x.png"],
     "--frames needs a .gif output"),
    (["shot", "--technique", "texture-mapping", "--bogus", "-o", "x.png"],
     "unrecognized arguments: --bogus"),
    (["frobnicate"], "invalid choice: 'frobnicate'"),
    (["shot", "--technique", "texture-mapping", "--backend", "vulkan", "-o", "x.png"],
     "invalid choice: 'vulkan'"),
    (["shot", "--technique", "texture-mapping", "-o", "no/such/folder/x.png"],
     "folder no/such/folder does not exist"),
])
def test_bad_usage_is_one_line_and_exit_2(tmp_path, args, message):
    line = one_line_error(texlab(*args, cwd=tmp_path), 2)
    assert message in line
    assert not (tmp_path / "x.png").exists()


def test_a_user_texture_is_shown_when_given(gl, tmp_path):
    picture = np.zeros((8, 8, 4), dtype=np.uint8)
    picture[...] = (255, 0, 255, 255)  # pure magenta
    Image.fromarray(picture).save(tmp_path / "mine.png")
    out = tmp_path / "out.png"
    assert main(["shot", "--technique", "texture-mapping", "--texture", str(tmp_path / "mine.png"),
                 "--set", "env=REPLACE", "--size", "96x60", "-o", str(out)]) == 0
    pixels = np.asarray(Image.open(out))[..., :3].reshape(-1, 3)
    assert ((pixels == (255, 0, 255)).all(axis=1)).mean() > 0.2


def test_no_opengl_at_all_exits_3_naming_the_packages(tmp_path):
    env = {"__EGL_VENDOR_LIBRARY_FILENAMES": str(tmp_path / "none.json"),
           "TEXLAB_OSMESA_LIBRARY": str(tmp_path / "libOSMesa.so"), "DISPLAY": ""}
    line = one_line_error(texlab("shot", "--technique", "texture-mapping",
                                 "-o", str(tmp_path / "x.png"), env=env), 3)
    assert "no OpenGL 3.3 context" in line and "libegl1" in line and "libosmesa6" in line
    assert not (tmp_path / "x.png").exists()


def test_backends_can_be_chosen_by_option_and_by_environment(gl, tmp_path):
    pictures = {}
    for backend in ("egl", "osmesa"):
        result = texlab("shot", "--technique", "texture-mapping", "--size", "64x40",
                        "-o", str(tmp_path / f"{backend}.png"), env={"TEXLAB_BACKEND": backend})
        if result.returncode == 3:
            pytest.skip(f"backend {backend} unavailable here: {result.stderr.strip()}")
        assert result.returncode == 0, result.stderr
        pictures[backend] = np.asarray(Image.open(tmp_path / f"{backend}.png"))
    assert np.array_equal(pictures["egl"], pictures["osmesa"])  # the same llvmpipe
    line = one_line_error(texlab("shot", "--technique", "texture-mapping", "-o",
                                 str(tmp_path / "x.png"), env={"TEXLAB_BACKEND": "metal"}), 2)
    assert "TEXLAB_BACKEND: unknown backend 'metal'" in line


def test_list_json_describes_every_option(capsys):
    assert main(["list", "--json"]) == 0
    listing = json.loads(capsys.readouterr().out)
    technique = listing[0]
    assert technique["name"] == "texture-mapping" and technique["number"] == 1
    wrap = next(o for o in technique["options"] if o["name"] == "wrap")
    assert wrap == {"name": "wrap", "key": "w", "default": "REPEAT", "doc": wrap["doc"],
                    "values": ["REPEAT", "MIRRORED_REPEAT", "CLAMP_TO_EDGE", "CLAMP_TO_BORDER"],
                    "range": None}
    scale = next(o for o in technique["options"] if o["name"] == "scale")
    assert scale["range"] == "0.25 to 4" and scale["default"] == 1.0
    keys = [o["key"] for o in technique["options"]]
    assert len(set(keys)) == len(keys)


def test_help_explains_each_command_with_an_example():
    from app.cli import build_parser

    commands = build_parser()._subparsers._group_actions[0].choices
    readme = (ROOT / "README.md").read_text()
    assert set(commands) == set(re.findall(r"^\| `texlab (\w+)", readme, flags=re.M))
    for command in commands:
        result = texlab(command, "--help")
        assert result.returncode == 0
        assert "example:" in result.stdout and "exit codes" in result.stdout
    assert "examples:\n  texlab run" in texlab("--help").stdout


def test_compare_json_reports_every_case_within_tolerance(gl, capsys):
    # 128 x 128, the grid's size: smaller, the textures repeated 3 times are minified so far
    # that most pixels may read any of several texels (unconstrained, over the cap)
    assert main(["compare", "--technique", "texture-mapping", "--set", "view=texture-space",
                 "--set", "scale=3", "--size", "128x128", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["passed"] and report["renderer"] and report["model"] == "conformance"
    # 3 image textures x 2 filters x 4 wraps, and the procedural one (no filter) x 4 wraps
    assert len(report["cases"]) == 28
    for case in report["cases"]:
        assert case["passed"] and case["state"]["view"] == "texture-space"
        assert case["metrics"]["pixels_over"] == 0
        assert case["metrics"]["tie_share"] <= case["tolerance"]["max_unconstrained"]


def test_compare_html_writes_a_page_with_every_picture(gl, tmp_path, capsys):
    report = tmp_path / "report"
    assert main(["compare", "--technique", "texture-mapping", "--set", "texture=bricks",
                 "--set", "wrap=REPEAT", "--set", "scale=1", "--size", "64x40",
                 "--html", str(report)]) == 0
    page = (report / "index.html").read_text()
    images = [part.split('"')[0] for part in page.split('src="')[1:]]
    # scene: 2 interpolations x 2 filters x 2 environments; texture space: 2 filters
    assert len(images) == 4 * 10  # GPU, interval low and high, verdict for each case
    assert all((report / image).is_file() for image in images)
    assert main(["compare", "--technique", "texture-mapping", "--set", "texture=bricks",
                 "--html", str(report)]) == 2  # the page exists: --force to replace it


def test_gallery_writes_every_showcase_state_and_a_contact_sheet(renderer, tmp_path):
    out = tmp_path / "gallery"
    assert main(["gallery", "-o", str(out), "--size", "120x75"]) == 0
    index = json.loads((out / "gallery.json").read_text())
    from app.techniques import TECHNIQUES

    # every showcase state this context can draw (OpenGL 3.3: not the LOD heat map)
    assert [entry["file"] for entry in index] == [
        f"{t.name}-{n:02d}.png" for t in TECHNIQUES
        for n, state in enumerate(t.showcase_states(), 1)
        if not t.unavailable(state, renderer.features)]
    pictures = [np.asarray(Image.open(out / entry["file"])) for entry in index]
    assert all(p.shape == (75, 120, 3) for p in pictures)
    assert len({p.tobytes() for p in pictures}) == len(pictures)  # every state differs
    sheet = Image.open(out / "contact-sheet.png")
    assert sheet.width > 3 * 120
    assert main(["gallery", "-o", str(out), "--size", "120x75"]) == 2  # no silent overwrite


def test_shot_gif_animates_the_cube(gl, tmp_path):
    out = tmp_path / "spin.gif"
    assert main(["shot", "--technique", "texture-mapping", "--size", "80x50", "--frames", "4",
                 "--fps", "2", "-o", str(out)]) == 0
    gif = Image.open(out)
    assert gif.n_frames == 4
    frames = []
    for index in range(4):
        gif.seek(index)
        frames.append(np.asarray(gif.convert("RGB")))
    assert not np.array_equal(frames[0], frames[3])


def test_run_without_a_display_says_so_and_renders_the_gallery(gl, tmp_path):
    result = texlab("run", env={"DISPLAY": "", "WAYLAND_DISPLAY": ""}, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "no display" in result.stderr and "gallery" in result.stderr
    assert (tmp_path / "gallery" / "contact-sheet.png").is_file()
    again = texlab("run", env={"DISPLAY": "", "WAYLAND_DISPLAY": ""}, cwd=tmp_path)
    assert again.returncode == 0 and (tmp_path / "gallery-0001" / "contact-sheet.png").is_file()


def test_python_dash_m_app_is_texlab():
    result = texlab("--help")
    assert result.returncode == 0 and "usage: texlab" in result.stdout
    assert zlib.crc32(result.stdout.encode()) == zlib.crc32(texlab("--help").stdout.encode())


def test_the_same_state_gives_byte_identical_pictures_in_fresh_processes(gl, tmp_path):
    """Same state, same driver: the same PNG bytes, run after run (no time, no randomness,
    no encoder metadata leaks in), for an animated, an anisotropic and a lit state."""
    shots = [("texture-mapping", "scale=2"), ("minification", "anisotropy=16"),
             ("bump-mapping", "method=occlusion")]
    for technique, setting in shots:
        runs = []
        for run in (1, 2):
            out = tmp_path / f"{technique}-{run}.png"
            result = texlab("shot", "--technique", technique, "--set", setting,
                            *(["--set", "filter=LINEAR_MIPMAP_LINEAR"]
                              if technique == "minification" else []),
                            "--time", "1.5", "--size", "160x100", "-o", str(out))
            assert result.returncode == 0, result.stderr
            runs.append(out.read_bytes())
        assert runs[0] == runs[1], technique


def test_the_output_guard_refuses_what_exists_and_writes_only_what_it_claimed(tmp_path):
    from app.cli.output import Outputs
    from app.errors import OutputExists, UsageError
    from app.imaging.io import write_bytes

    mine = tmp_path / "mine.png"
    mine.write_bytes(b"the user's own file")
    with pytest.raises(OutputExists, match=r"mine.png: already exists \(use --force to "
                       r"overwrite, or -o DIR\)"):
        Outputs(force=False).file(mine, hint=", or -o DIR")
    outputs = Outputs(force=False, inputs=[tmp_path / "in.png"])
    with pytest.raises(UsageError, match="is the input; texlab never overwrites it"):
        outputs.file(tmp_path / "in.png")
    outputs.file(tmp_path / "a.png", "normal")
    with pytest.raises(UsageError, match="given for both the normal and the height"):
        outputs.file(tmp_path / "a.png", "height")
    with pytest.raises(RuntimeError, match="without being claimed"):
        outputs.write(write_bytes, tmp_path / "b.png", b"data")
    with pytest.raises(UsageError, match="cannot write, folder .*none does not exist"):
        outputs.file(tmp_path / "none" / "b.png")
    folder = outputs.folder(tmp_path / "new" / "levels")
    outputs.file(folder / "level-00.png")
    assert not folder.exists()  # a claimed folder is made by its first write, not before
    outputs.write(write_bytes, folder / "level-00.png", b"level 0")
    assert (folder / "level-00.png").read_bytes() == b"level 0"
    assert mine.read_bytes() == b"the user's own file"


def test_force_replaces_a_file_whole_in_one_rename(tmp_path):
    from app.cli.output import Outputs
    from app.imaging.io import write_bytes

    out = tmp_path / "card.json"
    out.write_bytes(b"old card")
    reader = out.open("rb")  # a reader that opened the old file keeps it whole
    old_inode = out.stat().st_ino
    outputs = Outputs(force=True)
    outputs.write(write_bytes, outputs.file(out), b"new card")
    assert out.read_bytes() == b"new card" and out.stat().st_ino != old_inode
    assert reader.read() == b"old card"
    reader.close()
    assert [p.name for p in tmp_path.iterdir()] == ["card.json"]  # no temporary left


def test_a_folder_is_no_file_output_and_a_file_no_folder_output(tmp_path):
    taken = tmp_path / "shots.png"  # a folder, named as a picture would be
    taken.mkdir()
    for force in ([], ["--force"]):
        line = one_line_error(texlab("shot", "--technique", "texture-mapping", "-o",
                                     str(taken), *force, env={"TEXLAB_BACKEND": "none"}), 2)
        assert line == f"texlab: {taken}: is a folder, not a file"
    assert list(taken.iterdir()) == []
    image = tmp_path / "in.png"
    Image.fromarray(np.zeros((4, 4, 4), np.uint8)).save(image)
    line = one_line_error(texlab("mipchain", str(image), "-o", str(image), "--force"), 2)
    assert line == f"texlab: {image}: is a file, not a folder"


def test_an_output_is_refused_before_any_work(tmp_path):
    image = tmp_path / "in.png"
    Image.fromarray(np.zeros((8, 8, 4), np.uint8)).save(image)
    levels = tmp_path / "levels"
    levels.mkdir()
    (levels / "level-03-1x1.png").write_bytes(b"mine")
    line = one_line_error(texlab("mipchain", str(image), "-o", str(levels)), 2)
    assert "level-03-1x1.png: already exists (use --force to overwrite)" in line
    assert [p.name for p in levels.iterdir()] == ["level-03-1x1.png"]  # levels 0-2 unwritten


@pytest.mark.parametrize("args, message", [
    (["shot", "--technique", "1", "--size", "0x5"], "shot: --size must be WIDTHxHEIGHT such as "
     "640x400, each side from 1 to 8192 pixels, got 0x5"),
    (["compare", "--jobs", "0"], "compare: --jobs must be an integer from 1 to 256, got 0"),
    (["compare", "--jobs", "two"], "compare: --jobs must be an integer from 1 to 256, got two"),
    (["shot", "--technique", "1", "--time", "-1"], "shot: --time must be a number 0 or more, "
     "got -1"),
    (["shot", "--technique", "1", "--time", "nan"], "shot: --time must be a number 0 or more, "
     "got nan"),
    (["shot", "--technique", "1", "--fps", "0"], "shot: --fps must be a number over 0, got 0"),
    (["shot", "--technique", "1", "--frames", "0"], "shot: --frames must be an integer 1 or "
     "more, got 0"),
    (["seamless", "in.png", "--check", "--overlap", "0"], "seamless: --overlap must be a number "
     "over 0 and up to 1, got 0"),
    (["tour", "--start", "0"], "tour: --start must be an integer 1 or more, got 0"),
    (["tour", "--start", "99"], "--start must be a stop from 1 to 35, got 99"),
    (["probe", "--technique", "1", "--size", "96x64", "--pixel", "96,0"], "--pixel must be "
     "inside the 96x64 picture (x from 0 to 95, y from 0 to 63, origin top-left), got 96,0"),
])
def test_a_number_out_of_its_range_is_refused_naming_the_range(tmp_path, args, message):
    line = one_line_error(texlab(*args, "-o", "x.png") if args[0] == "shot" else
                          texlab(*args, env={"DISPLAY": ""}), 2)
    assert line.startswith("texlab: ") and line.endswith(message)


def test_every_command_is_one_module_of_the_package():
    """Each command module declares its name, help, example, arguments and run, and the
    package lists every one; the rest of app/cli/ is the shared modules."""
    import app.cli as cli

    shared = {"__init__", "options", "output", "steps", "types"}
    modules = {path.stem for path in (ROOT / "app" / "cli").glob("*.py")} - shared
    assert {command.__name__.rsplit(".", 1)[1] for command in cli.COMMANDS} == modules
    for command in cli.COMMANDS:
        assert command.EXAMPLE.startswith(("texlab ", "GALLIUM_DRIVER=")) and command.HELP
        assert callable(command.arguments) and callable(command.run), command.__name__
    assert [command.NAME for command in cli.COMMANDS] == list(
        cli.build_parser()._subparsers._group_actions[0].choices)


def test_no_module_below_the_commands_imports_them():
    """app.cli is the top layer: only `python -m app` reaches it from the rest of app/."""
    import ast

    importers = []
    for path in (ROOT / "app").rglob("*.py"):
        if path.parent.name == "cli" or path.name == "__main__.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([alias.name for alias in node.names] if isinstance(node, ast.Import)
                     else [f"{node.module}.{alias.name}" for alias in node.names]
                     if isinstance(node, ast.ImportFrom) else [])  # app.cli.x, app.x
            if any(name == "app.cli" or name.startswith("app.cli.") for name in names):
                importers.append(str(path.relative_to(ROOT)))
    assert importers == []
