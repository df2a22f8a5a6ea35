"""`texlab fingerprint`: the probes' decoders on known inputs, the measured card of this
driver against what was measured of it by other means, and the shipped cards."""

import json

import numpy as np
import pytest

from app import fingerprint
from app.cli import main
from app.core.conformance import card_path, load_profile

# Facts about Mesa 22.3's llvmpipe measured before the fingerprint existed, by the llvmpipe
# precision model matching it bit for bit (README "How the pictures are checked", REFERENCE).
LLVMPIPE = {("derivatives", "mode"): "coarse", ("derivatives", "row"): "lower",
            ("derivatives", "column"): "left", ("lambda", "rho"): "exact",
            ("level_rounding", "rule"): "ceil(lambda + 1/2) - 1",
            ("weights", "bits"): 8, ("lod_fraction", "bits"): 8,
            ("lod_fraction", "rounding"): "floor", ("fill_rule", "rule"): "lower-left",
            ("subpixel", "bits"): 8,
            ("mipmap_generation", "filter"): "two 8-bit lerps (rows then columns, each rounded)"}


def test_weight_quantisation_is_recovered_from_synthetic_values():
    fraction = fingerprint._ramp()
    for bits, rounding in ((6, "floor"), (8, "half-even"), (10, "round")):
        values = fingerprint._quantised(fraction, bits, rounding, "8-bit")
        found = fingerprint.weight_quantisation(fraction, values)
        assert (found["bits"], found["mismatches"]) == (bits, 0)
    assert fingerprint.weight_quantisation(fraction, 255.0 * fraction)["lerp"] == "float"


def test_lambda_decodes_from_the_level_texture():
    lambdas = np.array([[0.0, 0.3, 1.0, 1.97], [2.5, 3.02, 5.75, 6.999]])
    level = np.floor(lambdas)
    weight = lambdas - level
    red = np.where(level % 2 == 0, weight, 1.0 - weight)
    green = np.round(32.0 * lambdas) / 255.0  # green is stored and filtered in 8 bits
    picture = np.stack([red, green, np.zeros_like(red), np.ones_like(red)], axis=-1)
    assert np.allclose(fingerprint.decode_lambda(picture), lambdas)


@pytest.fixture(scope="module")
def measured(gl):
    return fingerprint.fingerprint(gl)


def test_llvmpipe_measures_as_it_was_measured_before(measured):
    if measured["driver"] != "llvmpipe":
        pytest.skip(f"facts of llvmpipe; this is {measured['renderer']}")
    for (section, name), expected in LLVMPIPE.items():
        assert measured["measured"][section][name] == expected, (section, name)
    assert measured["measured"]["lambda"]["lambda_error"] < 0.045  # fast_log2: up to 0.043


def test_the_shipped_card_of_this_driver_is_what_it_measures(measured):
    path = card_path(measured["driver"])
    if not path.exists():
        pytest.skip(f"no card shipped for {measured['driver']} in docs/drivers/")
    shipped = json.loads(path.read_text())
    if shipped["version"] != measured["version"]:
        pytest.skip(f"the card is of {shipped['version']}, this is {measured['version']}")
    assert shipped["precision"] == measured["precision"]
    assert load_profile(measured["driver"]).subpixel_bits == measured["precision"]["subpixel_bits"]


def test_every_shipped_card_loads_as_a_profile():
    for driver in ("llvmpipe", "softpipe"):
        card = json.loads(card_path(driver).read_text())
        precision = load_profile(driver)
        assert precision.name == card["driver"] == driver
        assert list(precision.derivatives) == card["precision"]["derivatives"]


def test_an_existing_card_needs_force(gl, tmp_path, capsys):
    out = tmp_path / "card.json"
    out.write_text("{}")
    assert main(["fingerprint", "-o", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert out.read_text() == "{}"
    assert main(["fingerprint", "--json", "-o", str(tmp_path), "--force"]) == 0
    written = json.loads((tmp_path / f"{fingerprint.driver_name(gl)}.json").read_text())
    assert written == json.loads(capsys.readouterr().out)



def test_anisotropy_is_skipped_with_its_reason_where_the_context_has_none(gl):
    probes = fingerprint.Probes(gl)
    try:
        probes.max_anisotropy = 1.0
        found = fingerprint.anisotropy(probes)
    finally:
        probes.release()
    assert found == {"skipped": "this context has no anisotropic filtering "
                                "(GL_MAX_TEXTURE_MAX_ANISOTROPY is 1)"}
