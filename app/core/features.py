"""What the OpenGL context offers beyond the GL 3.3 core texlab needs.

The GPU renderer measures it when it opens a context; techniques read it to say which option
values this context cannot show (anisotropy above its maximum, the LOD heat map without
textureQueryLod), and the window and HUD skip or mark those values."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Features:
    """What the OpenGL context offers beyond the GL 3.3 core texlab needs: some option
    values depend on more, and are shown as unavailable where it is missing."""

    max_anisotropy: float = 16.0  # 1: no anisotropic filtering
    query_lod: bool = True        # textureQueryLod, core since OpenGL 4.0 (GLSL 4.00)
