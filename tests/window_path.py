"""Run by tests/test_window.py in its own process under Xvfb: the real window's path for a
model from a file (`texlab run --mesh FILE`), in-process so that its Python can be counted.
Loads the model, opens the window (glfw, the App), and draws frames while the keys and the
pointer do what a user does: orbit (a drag), the UV layout view, the inspector (F2) and the
reference view (F3). Prints one JSON line: the Python function calls each part made
(sys.setprofile's "call" events: numpy's C functions are not counted, its Python wrappers
are), the scene's draws each part made, the triangle count, and the HUD's rows.

    python tests/window_path.py MODEL_FILE
"""

import json
import sys
from pathlib import Path
from types import SimpleNamespace


class Calls:
    """Counts Python function calls while in a `with` block."""

    def __init__(self):
        self.counts = {}

    def part(self, name):
        self.name = name
        return self

    def __enter__(self):
        self.counts[self.name] = 0

        def profile(frame, event, arg):
            if event == "call":
                self.counts[self.name] += 1

        sys.setprofile(profile)

    def __exit__(self, *exc):
        sys.setprofile(None)


def main(path: Path) -> dict:
    import glfw

    import app.ui.window
    from app import meshfile
    from app.techniques import get
    from app.ui.hud import hud_rows
    from app.ui.window import App, _open

    app.ui.window.HUD_REFRESH_S = float("inf")  # the HUD's frame time is set once: its rows,
    # and the calls that draw them, do not depend on how long the frames took
    calls = Calls()
    with calls.part("load"):
        model = meshfile.load(path)
    glfw.init()
    size = (320, 200)
    window = _open(glfw, size, "large model")
    technique = get("texture-mapping").with_model(model)
    args = SimpleNamespace(texture=None, shots_dir="shots", time=0.0, paused=True)
    shell = App(glfw, window, technique, technique.state(), args, None)
    session = shell.session
    draws = {}
    draw = shell.renderer.draw

    def counted(*args, **kwargs):  # the scene's draws, per part
        draws[calls.name] = draws.get(calls.name, 0) + 1
        return draw(*args, **kwargs)

    shell.renderer.draw = counted

    def frames(count=2):
        for _ in range(count):
            glfw.poll_events()
            shell.draw(size)
            glfw.swap_buffers(window)

    with calls.part("first frames"):
        frames()
    with calls.part("orbit"):
        session.pointer_down(100, 100)
        for step in range(1, 6):
            session.pointer_moved(100 + 8 * step, 100 + 3 * step)
            frames(1)
        session.pointer_up(140, 115)
        frames(1)
    with calls.part("inspector and reference view"):
        session.press("F2")
        frames()
        session.press("F3")
        frames()
        session.press("F2")
        session.press("F3")
        frames()
    view_key = next(o.key for o in technique.options if o.name == "view")
    with calls.part("uv layout view"):
        session.press(view_key)
        frames()
        session.press(view_key)
        frames()
    rows = [row.text for row in hud_rows(session.technique, session.state, 0.0, "", True,
                                          None)]
    shell.release()
    glfw.terminate()
    return {"calls": calls.counts, "draws": draws, "triangles": model.triangles, "hud": rows}


if __name__ == "__main__":
    print(json.dumps(main(Path(sys.argv[1]))))
