"""The texture environment of GL 2.1 section 3.8.13 (tables 3.20-3.25) in numpy.

Cp, Ap: the incoming fragment colour (the primary colour for stage 0, else the previous
stage's result); Cs, As: the texture's components as its base format defines them; Cc, Ac:
GL_TEXTURE_ENV_COLOR. The result replaces the fragment colour. Arrays are N x 4 floats in
[0, 1]. Where the tables leave a result undefined (DECAL on ALPHA, LUMINANCE,
LUMINANCE_ALPHA and INTENSITY textures), `apply` says so instead of guessing.
"""

from __future__ import annotations

import numpy as np

from app.core.scene import CombineArg, TexEnvStage
from app.cpu import trace

# Base format -> (holds colour, holds alpha, colour is grey from red, alpha is red).
_FORMATS = {
    "ALPHA": (False, True, False, False),
    "LUMINANCE": (True, False, True, False),
    "LUMINANCE_ALPHA": (True, True, True, False),
    "INTENSITY": (True, True, True, True),
    "RGB": (True, False, False, False),
    "RGBA": (True, True, False, False),
}
DECAL_FORMATS = ("RGB", "RGBA")


def texture_components(base_format: str, texel: np.ndarray):
    """(Cs, As, has colour, has alpha) of RGBA8-stored texels for a base format: L and I are
    kept in red, alpha in alpha. Missing parts read as GL 2.1 table 3.20 gives them: no colour is
    (0, 0, 0), no alpha is 1."""
    has_color, has_alpha, grey, alpha_is_red = _FORMATS[base_format]
    color = np.repeat(texel[:, :1], 3, axis=1) if grey else texel[:, :3]
    if not has_color:
        color = np.zeros_like(color)
    alpha = texel[:, 0] if alpha_is_red else (texel[:, 3] if has_alpha else np.ones(len(texel)))
    return color, alpha, has_color, has_alpha


def apply(stage: TexEnvStage, unit: int, previous: np.ndarray, primary: np.ndarray,
          texels: list[np.ndarray], formats: list[str]):
    """One texture environment stage of unit `unit`. `texels` and `formats` are those of
    every unit (COMBINE may read any). Returns the colour and which fragments are undefined."""
    undefined = np.zeros(len(previous), dtype=bool)
    if stage.mode == "COMBINE":
        return combine(stage, unit, previous, primary, texels, formats), undefined
    base_format = formats[unit]
    cs, as_, has_color, has_alpha = texture_components(base_format, texels[unit])
    cp, ap = previous[:, :3], previous[:, 3]
    cc, ac = np.asarray(stage.color[:3]), stage.color[3]
    color, alpha = cp, ap
    if stage.mode == "REPLACE":
        color = cs if has_color else cp
        alpha = as_ if has_alpha else ap
    elif stage.mode == "MODULATE":
        color = cp * cs if has_color else cp
        alpha = ap * as_ if has_alpha else ap
    elif stage.mode == "DECAL":
        if base_format not in DECAL_FORMATS:
            undefined[:] = True
        elif base_format == "RGB":
            color = cs
        else:
            color = cp * (1 - as_[:, None]) + cs * as_[:, None]
    elif stage.mode == "BLEND":
        color = cp * (1 - cs) + cc * cs if has_color else cp
        if base_format == "INTENSITY":
            alpha = ap * (1 - as_) + ac * as_
        elif has_alpha:
            alpha = ap * as_
    elif stage.mode == "ADD":
        color = cp + cs if has_color else cp
        if base_format == "INTENSITY":
            alpha = ap + as_
        elif has_alpha:
            alpha = ap * as_
    result = np.concatenate([color, alpha[:, None]], axis=1)
    trace.record("texenv", unit=unit, mode=stage.mode, format=base_format, cp=cp, ap=ap, cs=cs,
                 as_=as_, cc=cc, ac=ac, has_color=has_color, has_alpha=has_alpha,
                 result=np.clip(result, 0.0, 1.0), undefined=undefined)
    return np.clip(result, 0.0, 1.0), undefined


def combine(stage: TexEnvStage, unit: int, previous, primary, texels, formats) -> np.ndarray:
    """GL_COMBINE (GL 2.1 tables 3.23-3.25): RGB and alpha each a function of up to three
    arguments, then GL_RGB_SCALE / GL_ALPHA_SCALE, then clamped to [0, 1]."""
    settings = stage.combine
    sources = _sources(stage, unit, previous, primary, texels, formats)
    rgb_args = [_rgb_argument(sources, arg) for arg in settings.rgb_args]
    alpha_args = [_alpha_argument(sources, arg) for arg in settings.alpha_args]
    if settings.rgb in ("DOT3_RGB", "DOT3_RGBA"):
        dot = dot3(rgb_args[0], rgb_args[1])
        rgb = np.repeat(dot[:, None], 3, axis=1)
    else:
        rgb = FUNCTIONS[settings.rgb](*rgb_args)
    alpha = dot if settings.rgb == "DOT3_RGBA" else FUNCTIONS[settings.alpha](*alpha_args)
    result = np.concatenate([rgb * settings.rgb_scale,
                             (alpha * settings.alpha_scale)[:, None]], axis=1)
    trace.record("combine", unit=unit, settings=settings, rgb_args=rgb_args,
                 alpha_args=alpha_args, rgb=rgb, alpha=alpha, result=np.clip(result, 0.0, 1.0))
    return np.clip(result, 0.0, 1.0)


def _sources(stage, unit, previous, primary, texels, formats) -> dict[str, np.ndarray]:
    """Every source a COMBINE argument can name, as N x 4 colours. Textures read through
    their base format (GL 2.1 table 3.20)."""
    def texture(index):
        color, alpha, _, _ = texture_components(formats[index], texels[index])
        return np.concatenate([color, alpha[:, None]], axis=1)

    sources = {"PREVIOUS": previous, "PRIMARY_COLOR": primary,
               "CONSTANT": np.tile(np.asarray(stage.color, dtype=np.float64),
                                   (len(previous), 1)),
               "TEXTURE": texture(unit)}
    for index in range(len(texels)):
        sources[f"TEXTURE{index}"] = texture(index)
    return sources


def _rgb_argument(sources, arg: CombineArg) -> np.ndarray:
    value = sources[arg.source]
    if arg.operand == "SRC_COLOR":
        return value[:, :3]
    if arg.operand == "ONE_MINUS_SRC_COLOR":
        return 1.0 - value[:, :3]
    alpha = np.repeat(value[:, 3:], 3, axis=1)
    return alpha if arg.operand == "SRC_ALPHA" else 1.0 - alpha


def _alpha_argument(sources, arg: CombineArg) -> np.ndarray:
    alpha = sources[arg.source][:, 3]
    return alpha if arg.operand == "SRC_ALPHA" else 1.0 - alpha


FUNCTIONS = {
    "REPLACE": lambda a0, a1, a2: a0,
    "MODULATE": lambda a0, a1, a2: a0 * a1,
    "ADD": lambda a0, a1, a2: a0 + a1,
    "ADD_SIGNED": lambda a0, a1, a2: a0 + a1 - 0.5,
    "INTERPOLATE": lambda a0, a1, a2: a0 * a2 + a1 * (1.0 - a2),
    "SUBTRACT": lambda a0, a1, a2: a0 - a1,
}


def dot3(a0: np.ndarray, a1: np.ndarray) -> np.ndarray:
    """DOT3_RGB(A) of ARB_texture_env_dot3: 4 sum over r, g, b of (a0 - 1/2)(a1 - 1/2), the
    dot product of two vectors stored as n * 0.5 + 0.5."""
    return 4.0 * np.sum((a0 - 0.5) * (a1 - 0.5), axis=1)
