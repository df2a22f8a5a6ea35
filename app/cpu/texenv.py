"""The texture environment of GL 2.1 section 3.8.13 (tables 3.15, 3.20, 3.21) in numpy.

Cp, Ap: the incoming fragment colour (the primary colour for stage 0, else the previous
stage's result); Cs, As: the texture's components as its base format defines them; the
result replaces the fragment colour. Arrays are N x 4 floats in [0, 1].
"""

from __future__ import annotations

import numpy as np

from app.scene import TexEnvStage

# Base format -> (holds colour, holds alpha, colour is grey from red, alpha is red).
_FORMATS = {
    "ALPHA": (False, True, False, False),
    "LUMINANCE": (True, False, True, False),
    "LUMINANCE_ALPHA": (True, True, True, False),
    "INTENSITY": (True, True, True, True),
    "RGB": (True, False, False, False),
    "RGBA": (True, True, False, False),
}


def texture_components(base_format: str, texel: np.ndarray):
    """(Cs, As, has colour, has alpha) of RGBA8-stored texels for a base format: L and I are
    kept in red, alpha in alpha (table 3.15)."""
    has_color, has_alpha, grey, alpha_is_red = _FORMATS[base_format]
    color = np.repeat(texel[:, :1], 3, axis=1) if grey else texel[:, :3]
    alpha = texel[:, 0] if alpha_is_red else texel[:, 3]
    return color, alpha, has_color, has_alpha


def apply(stage: TexEnvStage, base_format: str, previous: np.ndarray,
          texel: np.ndarray) -> np.ndarray:
    """One texture environment stage: REPLACE or MODULATE (tables 3.20 and 3.21)."""
    color, alpha, has_color, has_alpha = texture_components(base_format, texel)
    result = previous.copy()
    if stage.mode == "REPLACE":
        if has_color:
            result[:, :3] = color
        if has_alpha:
            result[:, 3] = alpha
    elif stage.mode == "MODULATE":
        if has_color:
            result[:, :3] = previous[:, :3] * color
        if has_alpha:
            result[:, 3] = previous[:, 3] * alpha
    else:
        raise ValueError(f"texture environment {stage.mode} is not in the reference yet")
    return result
