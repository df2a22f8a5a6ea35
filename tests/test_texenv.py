"""REPLACE and MODULATE for every base format, against GL 2.1 tables 3.20 and 3.21 worked out
by hand on colours from {0, 0.5, 1} and others, as the classic conformance tests do."""

import itertools

import numpy as np
import pytest

from app.cpu import texenv
from app.scene import BASE_FORMATS, TexEnvStage

Cp = (0.2, 0.5, 1.0, 0.6)  # incoming fragment colour
T = (0.5, 0.25, 0.0, 0.8)  # stored texel: R (also L and I), G, B, A

# (format, mode) -> expected (R, G, B, A), from the tables with L = I = T.r = 0.5, At = 0.8.
EXPECTED = {
    ("ALPHA", "REPLACE"): (0.2, 0.5, 1.0, 0.8),
    ("LUMINANCE", "REPLACE"): (0.5, 0.5, 0.5, 0.6),
    ("LUMINANCE_ALPHA", "REPLACE"): (0.5, 0.5, 0.5, 0.8),
    ("INTENSITY", "REPLACE"): (0.5, 0.5, 0.5, 0.5),
    ("RGB", "REPLACE"): (0.5, 0.25, 0.0, 0.6),
    ("RGBA", "REPLACE"): (0.5, 0.25, 0.0, 0.8),
    ("ALPHA", "MODULATE"): (0.2, 0.5, 1.0, 0.48),
    ("LUMINANCE", "MODULATE"): (0.1, 0.25, 0.5, 0.6),
    ("LUMINANCE_ALPHA", "MODULATE"): (0.1, 0.25, 0.5, 0.48),
    ("INTENSITY", "MODULATE"): (0.1, 0.25, 0.5, 0.3),
    ("RGB", "MODULATE"): (0.1, 0.125, 0.0, 0.6),
    ("RGBA", "MODULATE"): (0.1, 0.125, 0.0, 0.48),
}


@pytest.mark.parametrize("base_format, mode", sorted(EXPECTED))
def test_table_cell(base_format, mode):
    result = texenv.apply(TexEnvStage(mode), base_format, np.array([Cp]), np.array([T]))
    assert result[0] == pytest.approx(EXPECTED[base_format, mode])


def test_every_base_format_and_mode_has_a_cell():
    assert set(EXPECTED) == set(itertools.product(BASE_FORMATS, ("REPLACE", "MODULATE")))


@pytest.mark.parametrize("cp, cs", list(itertools.product((0.0, 0.5, 1.0), repeat=2)))
def test_modulate_rgba_is_the_product_on_the_conformance_grid(cp, cs):
    previous = np.array([[cp, cp, cp, cp]])
    texel = np.array([[cs, cs, cs, cs]])
    result = texenv.apply(TexEnvStage("MODULATE"), "RGBA", previous, texel)
    assert result[0] == pytest.approx([cp * cs] * 4)


def test_a_mode_the_reference_does_not_have_yet_is_an_error_not_a_guess():
    stage = TexEnvStage.__new__(TexEnvStage)
    object.__setattr__(stage, "mode", "DECAL")
    object.__setattr__(stage, "color", (0, 0, 0, 0))
    with pytest.raises(ValueError, match="DECAL"):
        texenv.apply(stage, "RGBA", np.array([Cp]), np.array([T]))
