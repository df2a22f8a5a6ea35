"""Every texture environment against GL 2.1 tables 3.20-3.25 and ARB_texture_env_dot3,
worked out by hand on colours from {0, 0.5, 1} and others, as the classic conformance tests
do."""

import itertools

import numpy as np
import pytest

from app.core.scene import (
    BASE_FORMATS,
    COMBINE_RGB_FUNCTIONS,
    RGB_OPERANDS,
    TEXENV_MODES,
    Combine,
    CombineArg,
    TexEnvStage,
)
from app.cpu import texenv

Cp = (0.2, 0.5, 1.0, 0.6)  # incoming fragment colour
T = (0.5, 0.25, 0.0, 0.8)  # stored texel: R (also L and I), G, B, A
Cc = (0.9, 0.1, 0.4, 0.3)  # GL_TEXTURE_ENV_COLOR
UNDEFINED = None

# (mode, format) -> (R, G, B, A), by hand from the tables with L = I = 0.5, At = 0.8.
EXPECTED = {
    ("REPLACE", "ALPHA"): (0.2, 0.5, 1.0, 0.8),
    ("REPLACE", "LUMINANCE"): (0.5, 0.5, 0.5, 0.6),
    ("REPLACE", "LUMINANCE_ALPHA"): (0.5, 0.5, 0.5, 0.8),
    ("REPLACE", "INTENSITY"): (0.5, 0.5, 0.5, 0.5),
    ("REPLACE", "RGB"): (0.5, 0.25, 0.0, 0.6),
    ("REPLACE", "RGBA"): (0.5, 0.25, 0.0, 0.8),
    ("MODULATE", "ALPHA"): (0.2, 0.5, 1.0, 0.48),
    ("MODULATE", "LUMINANCE"): (0.1, 0.25, 0.5, 0.6),
    ("MODULATE", "LUMINANCE_ALPHA"): (0.1, 0.25, 0.5, 0.48),
    ("MODULATE", "INTENSITY"): (0.1, 0.25, 0.5, 0.3),
    ("MODULATE", "RGB"): (0.1, 0.125, 0.0, 0.6),
    ("MODULATE", "RGBA"): (0.1, 0.125, 0.0, 0.48),
    ("DECAL", "ALPHA"): UNDEFINED,
    ("DECAL", "LUMINANCE"): UNDEFINED,
    ("DECAL", "LUMINANCE_ALPHA"): UNDEFINED,
    ("DECAL", "INTENSITY"): UNDEFINED,
    ("DECAL", "RGB"): (0.5, 0.25, 0.0, 0.6),
    ("DECAL", "RGBA"): (0.2 * 0.2 + 0.5 * 0.8, 0.5 * 0.2 + 0.25 * 0.8, 1.0 * 0.2, 0.6),
    # BLEND: C = Cp (1 - Cs) + Cc Cs.
    ("BLEND", "ALPHA"): (0.2, 0.5, 1.0, 0.48),
    ("BLEND", "LUMINANCE"): (0.55, 0.3, 0.7, 0.6),
    ("BLEND", "LUMINANCE_ALPHA"): (0.55, 0.3, 0.7, 0.48),
    ("BLEND", "INTENSITY"): (0.55, 0.3, 0.7, 0.6 * 0.5 + 0.3 * 0.5),
    ("BLEND", "RGB"): (0.55, 0.5 * 0.75 + 0.1 * 0.25, 1.0, 0.6),
    ("BLEND", "RGBA"): (0.55, 0.5 * 0.75 + 0.1 * 0.25, 1.0, 0.48),
    # ADD: C = Cp + Cs, clamped.
    ("ADD", "ALPHA"): (0.2, 0.5, 1.0, 0.48),
    ("ADD", "LUMINANCE"): (0.7, 1.0, 1.0, 0.6),
    ("ADD", "LUMINANCE_ALPHA"): (0.7, 1.0, 1.0, 0.48),
    ("ADD", "INTENSITY"): (0.7, 1.0, 1.0, 1.0),  # A = Ap + It = 1.1, clamped
    ("ADD", "RGB"): (0.7, 0.75, 1.0, 0.6),
    ("ADD", "RGBA"): (0.7, 0.75, 1.0, 0.48),
}


def _apply(stage, texel=T, previous=Cp, primary=Cp, base_format="RGBA", second=None):
    texels = [np.array([texel], dtype=np.float64)]
    formats = [base_format]
    if second is not None:
        texels.append(np.array([second[0]], dtype=np.float64))
        formats.append(second[1])
    colour, undefined = texenv.apply(stage, 0, np.array([previous], dtype=np.float64),
                                     np.array([primary], dtype=np.float64), texels, formats)
    return colour[0], undefined[0]


@pytest.mark.parametrize("mode, base_format", sorted(EXPECTED))
def test_table_cell(mode, base_format):
    colour, undefined = _apply(TexEnvStage(mode, Cc), base_format=base_format)
    if EXPECTED[mode, base_format] is UNDEFINED:
        assert undefined  # shown as undefined, not guessed
    else:
        assert not undefined
        assert colour == pytest.approx(EXPECTED[mode, base_format])


def test_every_mode_and_base_format_has_a_cell():
    modes = [m for m in TEXENV_MODES if m != "COMBINE"]
    assert set(EXPECTED) == set(itertools.product(modes, BASE_FORMATS))


GRID = (0.0, 0.5, 1.0)


def _combine(rgb, alpha="REPLACE", rgb_args=None, alpha_args=None, scale=1.0, alpha_scale=1.0):
    return TexEnvStage("COMBINE", Cc, Combine(
        rgb, alpha, rgb_args or (CombineArg("TEXTURE", "SRC_COLOR"),
                                 CombineArg("PREVIOUS", "SRC_COLOR"),
                                 CombineArg("CONSTANT", "SRC_COLOR")),
        alpha_args or (CombineArg("TEXTURE", "SRC_ALPHA"), CombineArg("PREVIOUS", "SRC_ALPHA"),
                       CombineArg("CONSTANT", "SRC_ALPHA")), scale, alpha_scale))


def _by_hand(function, a0, a1, a2):
    """GL 2.1 table 3.23, computed the long way for one channel."""
    if function == "REPLACE":
        value = a0
    elif function == "MODULATE":
        value = a0 * a1
    elif function == "ADD":
        value = a0 + a1
    elif function == "ADD_SIGNED":
        value = a0 + a1 - 0.5
    elif function == "INTERPOLATE":
        value = a0 * a2 + a1 * (1 - a2)
    else:
        value = a0 - a1
    return min(1.0, max(0.0, value))


OPERATE = {"SRC_COLOR": lambda rgb, a: rgb, "ONE_MINUS_SRC_COLOR": lambda rgb, a: 1 - rgb,
           "SRC_ALPHA": lambda rgb, a: a, "ONE_MINUS_SRC_ALPHA": lambda rgb, a: 1 - a}


@pytest.mark.parametrize("function", COMBINE_RGB_FUNCTIONS[:6])
@pytest.mark.parametrize("operand", RGB_OPERANDS)
def test_combine_rgb_function_with_every_operand_on_the_grid(function, operand):
    """Arg0 = the texture through `operand`, Arg1 = previous, Arg2 = constant, every input
    from {0, 0.5, 1}: the red channel against the table worked by hand."""
    for s, sa, p, c in itertools.product(GRID, repeat=4):
        stage = TexEnvStage("COMBINE", (c, 0.0, 0.0, 0.0), Combine(
            function, "REPLACE", (CombineArg("TEXTURE", operand),
                                  CombineArg("PREVIOUS", "SRC_COLOR"),
                                  CombineArg("CONSTANT", "SRC_COLOR"))))
        colour, _ = _apply(stage, texel=(s, 0, 0, sa), previous=(p, 0, 0, 1))
        assert colour[0] == pytest.approx(_by_hand(function, OPERATE[operand](s, sa), p, c))


@pytest.mark.parametrize("function", COMBINE_RGB_FUNCTIONS[:6])
@pytest.mark.parametrize("operand", ("SRC_ALPHA", "ONE_MINUS_SRC_ALPHA"))
def test_combine_alpha_function_with_every_operand_on_the_grid(function, operand):
    for sa, pa, ca in itertools.product(GRID, repeat=3):
        stage = TexEnvStage("COMBINE", (0, 0, 0, ca), Combine(
            "REPLACE", function, alpha_args=(CombineArg("TEXTURE", operand),
                                             CombineArg("PREVIOUS", "SRC_ALPHA"),
                                             CombineArg("CONSTANT", "SRC_ALPHA"))))
        colour, _ = _apply(stage, texel=(0, 0, 0, sa), previous=(0, 0, 0, pa))
        a0 = sa if operand == "SRC_ALPHA" else 1 - sa
        assert colour[3] == pytest.approx(_by_hand(function, a0, pa, ca))


def test_dot3_is_the_dot_product_of_two_encoded_vectors():
    up, right = (0.5, 1.0, 0.5, 1.0), (1.0, 0.5, 0.5, 1.0)  # (0, 1, 0) and (1, 0, 0)
    same, _ = _apply(_combine("DOT3_RGB"), texel=up, previous=up)
    across, _ = _apply(_combine("DOT3_RGB"), texel=up, previous=right)
    opposite, _ = _apply(_combine("DOT3_RGB"), texel=up, previous=(0.5, 0.0, 0.5, 1.0))
    assert same[:3] == pytest.approx([1.0, 1.0, 1.0])
    assert across[:3] == pytest.approx([0.0, 0.0, 0.0])
    assert opposite[:3] == pytest.approx([0.0, 0.0, 0.0])  # -1, clamped
    tilted = (0.5, 0.5 + 0.5 * 0.6, 0.5 + 0.5 * 0.8, 1.0)  # (0, 0.6, 0.8)
    half, _ = _apply(_combine("DOT3_RGB", scale=1.0), texel=up, previous=tilted)
    assert half[:3] == pytest.approx([0.6, 0.6, 0.6])


def test_dot3_rgba_puts_the_dot_product_in_alpha_and_ignores_the_alpha_function():
    up = (0.5, 1.0, 0.5, 0.2)
    tilted = (0.5, 0.8, 0.9, 0.9)  # (0, 0.3, 0.4) against (0, 0.5, 0): 4 * 0.15 = 0.6
    rgba, _ = _apply(_combine("DOT3_RGBA", alpha="SUBTRACT"), texel=up, previous=tilted)
    rgb, _ = _apply(_combine("DOT3_RGB", alpha="SUBTRACT"), texel=up, previous=tilted)
    assert rgba == pytest.approx([0.6, 0.6, 0.6, 0.6])
    assert rgb[3] == pytest.approx(0.0)  # SUBTRACT of alphas: 0.2 - 0.9, clamped


@pytest.mark.parametrize("scale", (1.0, 2.0, 4.0))
def test_rgb_and_alpha_scales_apply_before_the_clamp(scale):
    stage = _combine("MODULATE", "MODULATE", scale=scale, alpha_scale=scale)
    colour, _ = _apply(stage, texel=(0.5, 0.2, 0.1, 0.5), previous=(0.5, 1.0, 1.0, 0.2))
    assert colour == pytest.approx([min(1, 0.25 * scale), min(1, 0.2 * scale),
                                    min(1, 0.1 * scale), min(1, 0.1 * scale)])


def test_sources_read_the_right_colour_through_the_texture_format():
    args = lambda source: (CombineArg(source, "SRC_COLOR"), CombineArg("PREVIOUS", "SRC_COLOR"),  # noqa: E731
                           CombineArg("CONSTANT", "SRC_COLOR"))
    primary = (0.1, 0.2, 0.3, 1.0)
    previous = (0.7, 0.8, 0.9, 1.0)
    for source, expected in (("PRIMARY_COLOR", primary[:3]), ("PREVIOUS", previous[:3]),
                             ("CONSTANT", Cc[:3]), ("TEXTURE", (0.5, 0.5, 0.5)),
                             ("TEXTURE0", (0.5, 0.5, 0.5)), ("TEXTURE1", (0.0, 0.0, 0.0))):
        stage = TexEnvStage("COMBINE", Cc, Combine("REPLACE", "REPLACE", args(source)))
        colour, _ = _apply(stage, texel=T, previous=previous, primary=primary,
                           base_format="LUMINANCE", second=((0.9, 0.9, 0.9, 0.5), "ALPHA"))
        assert colour[:3] == pytest.approx(expected), source


def test_an_alpha_texture_has_no_colour_and_a_luminance_texture_full_alpha():
    colour, alpha, has_color, has_alpha = texenv.texture_components(
        "ALPHA", np.array([[0.3, 0.4, 0.5, 0.6]]))
    assert colour.tolist() == [[0, 0, 0]] and alpha.tolist() == [0.6] and not has_color
    colour, alpha, _, has_alpha = texenv.texture_components("LUMINANCE",
                                                            np.array([[0.3, 0.4, 0.5, 0.6]]))
    assert colour.tolist() == [[0.3, 0.3, 0.3]] and alpha.tolist() == [1.0] and not has_alpha
