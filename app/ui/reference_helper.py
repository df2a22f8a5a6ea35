"""The reference view's second core: a helper process that draws the right part of the CPU
reference while this one draws the left, so an update takes about half the time on two cores.
The cut moves to where both sides finish together (`balanced`).

The reference draws a scissor box exactly as the whole picture has it there (cpu.render: the
2 x 2 quads that give the derivatives stay whole, so the cut is at an even column), so the
two parts side by side are the whole picture, bit for bit
(tests/test_reference_helper.py holds it). Threads would not do: the reference's remaining
cost is numpy calls too small to release the interpreter for long.

The helper is spawned, not forked: a forked child would inherit this process's GL context
and driver threads. It keeps its own TextureStore, so it is sent each texture's read-back
levels once: those of the render, and those this process's store holds from renders drawn
before the helper was up. Where it is still starting, or has died, or a frame cannot be sent
(one that does not pickle), the whole picture is drawn here; a helper that died says so once
on stdout and is not started again.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import time

import numpy as np

from app.compare_jobs import default_jobs
from app.cpu import renderer as cpu

# Below this width each part's fixed costs (a rasterisation per draw, the messages) outweigh
# what the second core saves.
LEAST_WIDTH = 64
# The share of the columns this process draws stays within these: the cut follows the two
# sides' times (`balanced`), and a state whose cost sits on one side moves it only so far.
SHARE_RANGE = (0.3, 0.7)


class ReferenceHelper:
    """cpu.render (the same arguments and Reference) with the right part drawn by a helper
    process where this machine has a second core; `close` ends it."""

    def __init__(self):
        self._connection, self._process = None, None
        self._ready, self._dead = False, default_jobs() < 2
        self._sent: set = set()  # the texture keys whose read-back levels the helper has
        self.share = 0.5  # of the columns, drawn here: the rest are the helper's
        self.built = 0  # textures whose levels the helper built so far (as TextureStore.built)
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
        """Whether the helper is up and draws the next render's right part (waiting up to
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
        cut = min(max(2, int(width * self.share) & ~1), width - 2)  # quads stay whole
        left, right = (0, 0, cut, size[1]), (cut, 0, width - cut, size[1])
        # The levels the GPU generated that the helper lacks: this render's, and those this
        # process's store took from earlier ones (an update drawn here alone, before the
        # helper was up, read them back once; the next updates read back nothing).
        known = {**(textures.read_back if textures is not None else {}), **device.read_back}
        fresh = {key: levels for key, levels in known.items() if key not in self._sent}
        try:
            self._connection.send((frame, size, dataclasses.replace(device, read_back=fresh),
                                   right))
        except OSError:
            self._died()
            return cpu.render(frame, size, device, None, textures)
        except Exception:  # a frame that does not pickle (nothing was sent): drawn here
            return cpu.render(frame, size, device, None, textures)
        self._sent.update(fresh)
        start = time.perf_counter()
        try:
            mine = cpu.render(frame, size, device, left, textures)
        except Exception:
            self._receive()  # its reply read all the same: the next one is the next render's
            raise
        mine_ms = (time.perf_counter() - start) * 1000.0
        reply = self._receive()
        if reply is None:  # it died: its part drawn here
            return _side_by_side(mine, cpu.render(frame, size, device, right, textures))
        kind, theirs, their_ms, built = reply
        if kind == "error":
            raise theirs
        self.built += built
        self.share = balanced(self.share, mine_ms, their_ms)
        return _side_by_side(mine, theirs)

    def _receive(self):
        """The helper's reply, ("reference", Reference, its milliseconds, the textures whose
        levels it built for it) or ("error", exception, None, 0), or None where it has
        died."""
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


def balanced(share: float, mine_ms: float, their_ms: float) -> float:
    """The share of the columns to draw here next: where both sides' time per column stays
    as it was, the one at which they finish together (the helper's side also carries its
    messages, and a process's time per column differs with the scene's left and right), taken
    halfway from `share` so that one state's asymmetry does not swing it, within
    SHARE_RANGE."""
    mine_rate = share / max(mine_ms, 1e-3)  # columns per millisecond, as shares
    their_rate = (1.0 - share) / max(their_ms, 1e-3)
    even = mine_rate / (mine_rate + their_rate)
    return min(max((share + even) / 2.0, SHARE_RANGE[0]), SHARE_RANGE[1])


def _side_by_side(left: cpu.Reference, right: cpu.Reference) -> cpu.Reference:
    """The two parts' pictures joined along their columns (every field is per pixel)."""
    return cpu.Reference(**{field.name: None if getattr(left, field.name) is None else
                            np.concatenate([getattr(left, field.name),
                                            getattr(right, field.name)], axis=1)
                            for field in dataclasses.fields(cpu.Reference)})


def _serve(connection) -> None:
    """The helper: right parts drawn, one per message, until None (or the pipe closes)."""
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
        start, built = time.perf_counter(), textures.built
        try:
            reference = cpu.render(frame, size, device, box, textures)
            reply = ("reference", reference, (time.perf_counter() - start) * 1000.0,
                     textures.built - built)
        except Exception as error:  # raised in the window, as its own part's would be
            reply = ("error", error, None, 0)
        try:
            connection.send(reply)
        except Exception as error:  # an exception that does not pickle: its line
            connection.send(("error", RuntimeError(f"{type(error).__name__}: {error}"), None,
                             0))
