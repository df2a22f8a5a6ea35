"""The reference view's second core: a helper process that draws the right half of the CPU
reference while this one draws the left, so an update takes about half the time on two cores.

The reference draws a scissor box exactly as the whole picture has it there (cpu.render: the
2 x 2 quads that give the derivatives stay whole, so each half is cut at an even column), so
the two halves side by side are the whole picture, bit for bit
(tests/test_reference_helper.py holds it). Threads would not do: the reference's remaining
cost is numpy calls too small to release the interpreter for long.

The helper is spawned, not forked: a forked child would inherit this process's GL context
and driver threads. It keeps its own TextureStore, so it is sent each texture's read-back
levels once. Where it is still starting, or has died, the whole picture is drawn here; a
helper that died says so once on stdout and is not started again.
"""

from __future__ import annotations

import dataclasses
import multiprocessing

import numpy as np

from app.compare_jobs import default_jobs
from app.cpu import renderer as cpu

# Below this width each half's fixed costs (a rasterisation per draw, the messages) outweigh
# what the second core saves.
LEAST_WIDTH = 64


class ReferenceHelper:
    """cpu.render (the same arguments and Reference) with the right half drawn by a helper
    process where this machine has a second core; `close` ends it."""

    def __init__(self):
        self._connection, self._process = None, None
        self._ready, self._dead = False, default_jobs() < 2
        self._sent: set = set()  # the texture keys whose read-back levels the helper has
        if not self._dead:
            self._start()

    def _start(self) -> None:
        spawn = multiprocessing.get_context("spawn")
        self._connection, theirs = spawn.Pipe()
        self._process = spawn.Process(target=_serve, args=(theirs,), daemon=True,
                                      name="texlab reference helper")
        self._process.start()
        theirs.close()

    def ready(self, timeout: float = 0.0) -> bool:
        """Whether the helper is up and draws the next render's right half (waiting up to
        `timeout` seconds for it to finish starting)."""
        if not self._ready and not self._dead:
            try:
                if self._connection.poll(timeout):
                    self._ready = self._connection.recv() == "ready"
            except (EOFError, OSError):
                self._died()
        return self._ready

    def render(self, frame, size, device, scissor=None, textures=None) -> cpu.Reference:
        width = size[0]
        if scissor is not None or width < LEAST_WIDTH or not self.ready():
            return cpu.render(frame, size, device, scissor, textures)
        half = (width // 2) & ~1
        left, right = (0, 0, half, size[1]), (half, 0, width - half, size[1])
        fresh = {key: levels for key, levels in device.read_back.items()
                 if key not in self._sent}
        try:
            self._connection.send((frame, size, dataclasses.replace(device, read_back=fresh),
                                   right))
        except OSError:
            self._died()
            return cpu.render(frame, size, device, None, textures)
        self._sent.update(fresh)
        try:
            mine = cpu.render(frame, size, device, left, textures)
        except Exception:
            self._receive()  # its reply read all the same: the next one is the next render's
            raise
        reply = self._receive()
        if reply is None:  # it died: its half drawn here
            return _side_by_side(mine, cpu.render(frame, size, device, right, textures))
        kind, theirs = reply
        if kind == "error":
            raise theirs
        return _side_by_side(mine, theirs)

    def _receive(self):
        """The helper's reply, ("reference", Reference) or ("error", exception), or None
        where it has died."""
        try:
            return self._connection.recv()
        except (EOFError, OSError):
            self._died()
            return None

    def _died(self) -> None:
        if not self._dead:
            print("reference view: its helper process ended; drawing in one process",
                  flush=True)
        self._dead, self._ready = True, False

    def close(self) -> None:
        if self._process is not None and self._process.is_alive():
            try:
                self._connection.send(None)
            except OSError:
                pass
            self._process.join(timeout=2.0)
            if self._process.is_alive():
                self._process.terminate()
        self._dead, self._ready, self._process = True, False, None


def _side_by_side(left: cpu.Reference, right: cpu.Reference) -> cpu.Reference:
    """The two halves' pictures joined along their columns (every field is per pixel)."""
    return cpu.Reference(**{field.name: None if getattr(left, field.name) is None else
                            np.concatenate([getattr(left, field.name),
                                            getattr(right, field.name)], axis=1)
                            for field in dataclasses.fields(cpu.Reference)})


def _serve(connection) -> None:
    """The helper: right halves drawn, one per message, until None (or the pipe closes)."""
    import app.shading  # noqa: F401  the shading models register here, as in the window
    from app.cpu.sampling import TextureStore

    textures = TextureStore()  # levels built once per texture, as the window's store
    connection.send("ready")
    while True:
        try:
            message = connection.recv()
        except (EOFError, OSError):
            return
        if message is None:
            return
        frame, size, device, box = message
        try:
            reply = ("reference", cpu.render(frame, size, device, box, textures))
        except Exception as error:  # raised in the window, as its own half's would be
            reply = ("error", error)
        try:
            connection.send(reply)
        except Exception as error:  # an exception that does not pickle: its line
            connection.send(("error", RuntimeError(f"{type(error).__name__}: {error}")))
