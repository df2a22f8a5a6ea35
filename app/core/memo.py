"""The one memo of scene data: meshes, textures and frames built once from their parameters.

Key rule: a call is looked up by its arguments, positional and keyword, compared with == and
hashed. So every argument must be an immutable value: a string, a number, None, a tuple of
those, a frozen dataclass (a Material, a Sampler), or a Mesh or ImageTexture, which compare
and hash by their content key (app.scene.content_key): the same data is one entry whichever
object carries it, and two different meshes are two entries whatever they are called. A
mutable argument (a numpy array, a list, a dict) is refused with TypeError (unhashable).
Keyword and positional spellings of one call are two entries (as functools.lru_cache does).

Size: at most `size` results per function, the least recently used dropped first, so that
a memo never grows with the states a session visits. A size says how many variants the
caller asks for in turn (the states of one option, the window sizes of a resize).
"""

from __future__ import annotations

from functools import lru_cache


def memo(size: int):
    """Decorate a function of immutable values (see the module's key rule) so that it is
    computed once per distinct call, keeping the last `size` results."""
    if size < 1:
        raise ValueError("a memo keeps at least one result")
    # functools.lru_cache is the mechanism (its C implementation costs a dict lookup per
    # call, which per-frame callers such as the diagrams' labels need); the key rule above
    # is what makes it safe for scene data.
    return lru_cache(maxsize=size)
