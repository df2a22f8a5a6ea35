"""Progress lines for long work: a count, what is being done, and the time left."""

import io

from app import progress as progress_module
from app.progress import Progress


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_a_log_gets_a_line_every_few_seconds_with_an_estimate(monkeypatch):
    clock = Clock()
    monkeypatch.setattr(progress_module.time, "monotonic", clock)
    log = io.StringIO()
    work = Progress("bake", 10, stream=log)
    for step in range(10):
        clock.now += 2.0  # two seconds a step: the estimate is 2 s per step left
        work.step(f"bounce {step}")
    work.done("10 bounces")
    lines = log.getvalue().splitlines()
    assert lines[0] == "bake [3/10] bounce 2 (14 s left)"  # the first after 5 s
    assert lines[-2] == "bake [10/10] bounce 9 (0 s left)"  # the last step always shows
    assert lines[-1] == "bake: 10 bounces in 20.0 s"
    assert len(lines) == 5  # not one per step: logs stay short


def test_a_terminal_gets_one_line_rewritten(monkeypatch):
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    screen = Terminal()
    work = Progress("gallery", 3, stream=screen)
    for name in ("a.png", "b.png", "c.png"):
        work.step(name)
    work.done("3 files")
    assert screen.getvalue().count("\r\x1b[K") == 4 and "\n" not in screen.getvalue()[:-1]
    assert "gallery [2/3] b.png (" in screen.getvalue()
