"""Progress lines for long work on stderr: count, what is being done, and an estimate of the
time left. On a terminal one line is rewritten; elsewhere a line is printed every few
seconds, so logs stay short."""

from __future__ import annotations

import sys
import time

LOG_INTERVAL_S = 5.0


class Progress:
    def __init__(self, task: str, total: int, stream=None):
        self.task, self.total = task, total
        self.stream = stream or sys.stderr
        self.done_count = 0
        self.start = self.last_line = time.monotonic()
        self.interactive = hasattr(self.stream, "isatty") and self.stream.isatty()

    def step(self, what: str = "") -> None:
        self.done_count += 1
        now = time.monotonic()
        finished = self.done_count == self.total
        if not self.interactive and not finished and now - self.last_line < LOG_INTERVAL_S:
            return
        self.last_line = now
        elapsed = now - self.start
        left = elapsed / self.done_count * (self.total - self.done_count)
        line = f"{self.task} [{self.done_count}/{self.total}] {what} ({left:.0f} s left)"
        if self.interactive:
            self.stream.write("\r\x1b[K" + line)
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def done(self, message: str) -> None:
        elapsed = time.monotonic() - self.start
        prefix = "\r\x1b[K" if self.interactive else ""
        self.stream.write(f"{prefix}{self.task}: {message} in {elapsed:.1f} s\n")
        self.stream.flush()
