"""Tests of spectral.physics.colour and .display: normalisation, sRGB, white balance and the
gamut policy."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from spectral.physics import colour as sc
from spectral.physics import display as disp
from spectral.physics import illuminants as il
from spectral.physics import rgb_spectra as rs
from spectral.physics import spectrum as sp
from spectral.physics._quiet import colour

CIE_1931 = "CIE 1931 2 Degree Standard Observer"
CMFS = colour.MSDS_CMFS[CIE_1931]


def as_sd(spectrum: sp.Spectrum) -> colour.SpectralDistribution:
    return colour.SpectralDistribution(spectrum.values, sp.WAVELENGTHS_NM)


def hue_angle_xy(xyz) -> np.ndarray:
    """Hue as the angle of the chromaticity around D65's, in radians (dominant wavelength)."""
    xy = colour.XYZ_to_xy(xyz)
    white = colour.XYZ_to_xy(il.d65().to_xyz())
    d = xy - white
    return np.arctan2(d[..., 1], d[..., 0])


def angle_diff(a, b) -> np.ndarray:
    return np.abs((a - b + np.pi) % (2 * np.pi) - np.pi)


# CMFs and normalisation -----------------------------------------------------------------


def test_cmf_table_is_cie_1931_on_the_grid():
    table = sp.cmf_table()
    assert table.shape == (471, 3) and table.dtype == np.float64
    np.testing.assert_array_equal(table, CMFS.values)
    assert sp.CMF_Y_INTEGRAL == pytest.approx(np.sum(CMFS.values[:, 1]) * 1.0, rel=1e-15)
    assert sp.CMF_Y_INTEGRAL == pytest.approx(106.857, abs=1e-3)


def test_flat_spectrum_has_unit_luminance():
    assert sp.spectrum_to_xyz(np.ones(471))[1] == pytest.approx(1.0, rel=1e-15)
    assert sp.constant(0.25).luminance() == pytest.approx(0.25, rel=1e-15)


def _test_spectra():
    return {
        "D65": il.d65(),
        "blackbody 3000 K": il.blackbody(3000.0),
        "reflectance x D65": rs.reflectance_from_srgb([0.8, 0.3, 0.1]) * il.d65(),
        "laser 600 nm": il.laser(600.0, 5.0),
    }


@pytest.mark.parametrize("name", list(_test_spectra()))
def test_xyz_equals_colour_science_integration(name):
    s = _test_spectra()[name]
    # colour's 'Integration' with explicit k = 1/∫ȳ is exactly this module's convention.
    k = 1.0 / np.sum(CMFS.values[:, 1])
    ref = colour.sd_to_XYZ(as_sd(s), CMFS, method="Integration", k=k)
    np.testing.assert_allclose(sp.spectrum_to_xyz(s), ref, rtol=1e-10)
    # With colour's default k (its [0, 100] scale) chromaticity and luminance ratios agree.
    default = colour.sd_to_XYZ(as_sd(s), CMFS, method="Integration")
    flat = colour.sd_to_XYZ(as_sd(sp.constant(1.0)), CMFS, method="Integration")
    np.testing.assert_allclose(colour.XYZ_to_xy(s.to_xyz()), colour.XYZ_to_xy(default),
                               rtol=1e-10)
    assert s.luminance() / sp.constant(1.0).luminance() == pytest.approx(
        default[1] / flat[1], rel=1e-10)


def test_reflectance_luminance_matches_colour_object_colour_convention():
    # colour normalises object colours so that a perfect reflector has Y = 100 under the
    # illuminant; with a unit-luminance D65 ours is the same on the [0, 1] scale.
    refl = rs.reflectance_from_srgb([0.4, 0.7, 0.2])
    d65 = as_sd(il.d65())
    ref = colour.sd_to_XYZ(as_sd(refl), CMFS, d65, method="Integration") / 100.0
    np.testing.assert_allclose((refl * il.d65()).to_xyz(), ref, rtol=1e-10)


def test_spectrum_to_xyz_is_vectorised():
    rng = np.random.default_rng(0)
    values = rng.random((2, 3, 471))
    out = sp.spectrum_to_xyz(values)
    assert out.shape == (2, 3, 3)
    np.testing.assert_allclose(out[1, 2], sp.spectrum_to_xyz(values[1, 2]))
    with pytest.raises(ValueError):
        sp.spectrum_to_xyz(np.ones(470))


# XYZ <-> sRGB ---------------------------------------------------------------------------


def test_d65_is_srgb_white():
    rgb = sc.xyz_to_linear_srgb(il.d65().to_xyz())
    np.testing.assert_allclose(rgb / rgb.max(), 1.0, atol=1e-3)
    np.testing.assert_allclose(rgb, 1.0, atol=1e-12)
    # Independent: colour's own D65 table, integration and IEC sRGB matrix.
    d65 = colour.SDS_ILLUMINANTS["D65"].copy().align(CMFS.shape)
    xyz = colour.sd_to_XYZ(d65, CMFS, method="Integration")
    np.testing.assert_allclose(colour.XYZ_to_sRGB(xyz / xyz[1], apply_cctf_encoding=False),
                               1.0, atol=1e-3)


def test_matrix_agrees_with_iec_srgb():
    xyz = np.random.default_rng(2).random((50, 3))
    ref = colour.XYZ_to_sRGB(xyz, apply_cctf_encoding=False)
    np.testing.assert_allclose(sc.xyz_to_linear_srgb(xyz), ref, atol=5e-4)
    np.testing.assert_allclose(sc.linear_srgb_to_xyz(sc.xyz_to_linear_srgb(xyz)), xyz,
                               atol=1e-12)
    np.testing.assert_allclose(sc.luminance_weights(), [0.2126, 0.7152, 0.0722], atol=2e-4)
    assert sc.luminance_weights().sum() == pytest.approx(1.0, abs=1e-14)


def test_transfer_function_is_iec_61966_2_1():
    x = np.linspace(0.0, 1.0, 1001)
    np.testing.assert_allclose(sc.encode_srgb(x), colour.cctf_encoding(x, "sRGB"), atol=1e-12)
    np.testing.assert_allclose(sc.decode_srgb(x), colour.cctf_decoding(x, "sRGB"), atol=1e-12)
    np.testing.assert_allclose(sc.decode_srgb(sc.encode_srgb(x)), x, atol=1e-12)
    np.testing.assert_allclose(sc.encode_srgb(-x), -sc.encode_srgb(x))


def test_white_furnace_under_e_with_adaptation():
    xyz = il.illuminant_e().to_xyz()  # a flat white reflector under illuminant E
    np.testing.assert_allclose(sc.xyz_to_linear_srgb(xyz, white="E"), 1.0, atol=1e-9)
    # The default is D65-balanced: illuminant E then looks warm (pinkish), not neutral.
    r, g, b = sc.xyz_to_linear_srgb(xyz)
    assert r > g > b
    np.testing.assert_allclose(sc.xyz_to_linear_srgb(il.illuminant_a().to_xyz(), white="A"),
                               1.0, atol=1e-9)


def test_e_adaptation_is_cat02_von_kries():
    xyz = np.random.default_rng(4).random((10, 3))
    w_e, w_d65 = il.illuminant_e().to_xyz(), il.d65().to_xyz()
    adapted = colour.adaptation.chromatic_adaptation_VonKries(xyz, w_e, w_d65, transform="CAT02")
    np.testing.assert_allclose(sc.xyz_to_linear_srgb(xyz, white="E"),
                               sc.xyz_to_linear_srgb(adapted), atol=1e-12)
    with pytest.raises(ValueError):
        sc.xyz_to_linear_srgb(xyz, white="D50")


def test_exposure_stops():
    np.testing.assert_allclose(sc.apply_exposure([0.1, 0.2, 0.3], 1.0), [0.2, 0.4, 0.6])
    np.testing.assert_allclose(sc.apply_exposure([0.4, 0.4, 0.4], -2.0), [0.1, 0.1, 0.1])


# Spectral colours and the gamut policy --------------------------------------------------


def test_laser_hues_run_blue_green_red():
    hues, dominant = [], []
    for lam in (450.0, 550.0, 650.0):
        rgb = sc.xyz_to_linear_srgb(il.laser(lam).to_xyz() * 0.2)
        mapped, oog = disp.gamut_map(rgb)
        assert oog  # pure spectral colours lie outside sRGB
        dominant.append(int(np.argmax(mapped)))
        hue_deg = colour.RGB_to_HSV(mapped)[0] * 360.0
        hues.append((hue_deg + 60.0) % 360.0 - 60.0)  # red near 0 even if slightly magenta
    assert dominant == [2, 1, 0]  # blue, green, red channels
    assert hues[0] > hues[1] > hues[2]
    assert 200 < hues[0] < 280 and 80 < hues[1] < 160 and -30 < hues[2] < 30


def test_desaturate_keeps_luminance_and_hue_better_than_clip():
    lams = np.arange(400.0, 701.0, 10.0)
    xyz = np.stack([il.laser(lam).to_xyz() * 0.3 for lam in lams])
    rgb = sc.xyz_to_linear_srgb(xyz)
    errors = {}
    for method in ("desaturate", "clip"):
        mapped, oog = disp.gamut_map(rgb, method)
        assert oog.all()
        back = sc.linear_srgb_to_xyz(mapped)
        y_err = np.abs(back[:, 1] - xyz[:, 1])
        hue_err = angle_diff(hue_angle_xy(back), hue_angle_xy(xyz))
        errors[method] = (y_err, hue_err)
    y_d, h_d = errors["desaturate"]
    y_c, h_c = errors["clip"]
    assert y_d.max() < 1e-12 and h_d.max() < 1e-9
    assert y_c.max() > 0.05 and h_c.max() > 0.1
    assert y_d.mean() < y_c.mean() and h_d.mean() < h_c.mean()


def test_in_gamut_colours_unchanged():
    rgb = np.random.default_rng(8).random((100, 3))
    for method in ("desaturate", "clip"):
        mapped, oog = disp.gamut_map(rgb, method)
        np.testing.assert_array_equal(mapped, rgb)
        assert not oog.any()


def test_gamut_extremes():
    mapped, oog = disp.gamut_map(np.array([[2.0, 3.0, 0.5], [-0.5, -0.1, 0.2], [1.0, 1.0, 1.0]]))
    np.testing.assert_array_equal(mapped[0], 1.0)  # Y > 1: display white
    np.testing.assert_array_equal(mapped[1], 0.0)  # Y < 0: black
    np.testing.assert_array_equal(mapped[2], 1.0)
    assert oog.tolist() == [True, True, False]
    with pytest.raises(ValueError):
        disp.gamut_map(np.zeros(3), "nearest")


rgb_arrays = hnp.arrays(np.float64, st.integers(1, 20).map(lambda n: (n, 3)),
                        elements=st.floats(-5.0, 20.0, allow_nan=False))


@settings(max_examples=150, deadline=None)
@given(rgb_arrays)
def test_gamut_map_output_in_range_keeps_y_and_hue(rgb):
    for method in ("desaturate", "clip"):
        mapped, _ = disp.gamut_map(rgb, method)
        assert np.all(np.isfinite(mapped)) and mapped.min() >= 0.0 and mapped.max() <= 1.0
    mapped, _ = disp.gamut_map(rgb, "desaturate")
    y_in, y_out = rgb @ sc.luminance_weights(), mapped @ sc.luminance_weights()
    ok = (y_in > 1e-3) & (y_in < 1.0 - 1e-3)
    np.testing.assert_allclose(y_out[ok], y_in[ok], atol=1e-9)
    # Hue (HSV, which ignores grey added and overall scale) is kept where chroma remains.
    chroma_in = np.ptp(rgb, axis=-1)
    chroma_out = np.ptp(mapped, axis=-1)
    keep = ok & (chroma_in > 1e-6) & (chroma_out > 1e-6)
    h_in = colour.RGB_to_HSV(rgb[keep] - rgb[keep].min(axis=-1, keepdims=True))[..., 0]
    h_out = colour.RGB_to_HSV(mapped[keep])[..., 0]
    np.testing.assert_allclose(angle_diff(h_in * 2 * np.pi, h_out * 2 * np.pi), 0.0, atol=1e-6)


# Images ---------------------------------------------------------------------------------


def test_image_conversion_and_out_of_gamut_fraction():
    white = il.d65().to_xyz()
    img = np.stack([
        np.stack([white, white * 0.18]),
        np.stack([np.zeros(3), il.laser(520.0).to_xyz() * 0.2]),
    ])
    out = disp.xyz_image_to_srgb8(img)
    assert out.dtype == np.uint8 and out.shape == (2, 2, 3)
    assert out[0, 0].tolist() == [255, 255, 255] and out[1, 0].tolist() == [0, 0, 0]
    grey = int(np.rint(colour.cctf_encoding(0.18, "sRGB") * 255))
    assert out[0, 1].tolist() == [grey] * 3
    assert disp.out_of_gamut_fraction(img) == 0.25
    linear = disp.xyz_image_to_linear_srgb(img, exposure_stops=1.0)
    assert linear.dtype == np.float32 and linear.shape == (2, 2, 3)
    np.testing.assert_allclose(linear[0, 1], 0.36, rtol=1e-6)
    raw = disp.xyz_image_to_linear_srgb(img, gamut=None)
    assert raw.min() < 0.0  # unmapped spectral green
    assert disp.xyz_image_to_srgb8(img, gamut="clip").shape == (2, 2, 3)


def test_non_finite_pixels_are_an_error():
    img = np.zeros((2, 2, 3))
    img[1, 1, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        disp.xyz_image_to_srgb8(img)
